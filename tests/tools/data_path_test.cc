// The data file search of the tools (tools/data_path.h): the order of the
// places, a later place used only when the earlier ones lack the file, the
// source tree only for a build-tree run, and the error listing every place.
#include "data_path.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::tools {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRelative = "models/pose/net.pb";

// Four data folders under a fresh temp dir, none holding the file yet.
struct Folders {
  Folders() : root(testing::TempDir()) {
    for (const char* name : {"data", "install", "shared", "source"}) {
      fs::create_directories(root + "/" + name + "/models/pose");
    }
    env.data_dir = root + "/data";
    env.install_data_dir = root + "/install";
    env.shared_dir = root + "/shared";
    env.build_tree_run = true;
    env.source_shared_dir = root + "/source";
  }
  std::string Put(const std::string& folder) const {
    const std::string path = root + "/" + folder + "/" + kRelative;
    std::ofstream(path) << "x";
    return path;
  }
  std::string Find() const {
    return FindDataFile(DataPlaces(kRelative, env), "pose", "net", "--model");
  }

  std::string root;
  DataEnv env;
};

TEST(DataPath, PlacesAreInTheDocumentedOrder) {
  const Folders f;
  const std::vector<DataPlace> places = DataPlaces(kRelative, f.env);
  ASSERT_EQ(places.size(), 4u);
  EXPECT_EQ(places[0].source, "$BCM_DATA_DIR");
  EXPECT_EQ(places[0].path, f.root + "/data/" + kRelative);
  EXPECT_EQ(places[1].source, "the install");
  EXPECT_EQ(places[1].path, f.root + "/install/" + kRelative);
  EXPECT_EQ(places[2].source, "$BCM_SHARED_DIR");
  EXPECT_EQ(places[3].source, "the source tree");
  EXPECT_EQ(places[3].path, f.root + "/source/" + kRelative);
}

TEST(DataPath, EachPlaceWinsOverTheOnesAfterIt) {
  const Folders f;
  const std::string source = f.Put("source");
  EXPECT_EQ(f.Find(), source);
  const std::string shared = f.Put("shared");
  EXPECT_EQ(f.Find(), shared);
  const std::string install = f.Put("install");
  EXPECT_EQ(f.Find(), install);
  const std::string data = f.Put("data");
  EXPECT_EQ(f.Find(), data);
}

TEST(DataPath, SourceTreeOnlyForABuildTreeRun) {
  Folders f;
  f.Put("source");
  f.env.build_tree_run = false;
  EXPECT_EQ(DataPlaces(kRelative, f.env).size(), 3u);
  EXPECT_THROW(f.Find(), InputError);
}

TEST(DataPath, UnsetVariablesAreSkipped) {
  Folders f;
  f.env.data_dir.clear();
  f.env.shared_dir.clear();
  const std::string install = f.Put("install");
  EXPECT_EQ(f.Find(), install);
}

TEST(DataPath, AFolderWhereTheFileShouldBeIsNotFound) {
  Folders f;
  fs::create_directories(f.root + "/data/" + kRelative);  // a folder named net.pb
  const std::string shared = f.Put("shared");
  EXPECT_EQ(f.Find(), shared);
}

TEST(DataPath, MissingFileErrorListsEveryPlaceInOrder) {
  Folders f;
  f.env.shared_dir.clear();
  fs::create_directories(f.root + "/install/" + kRelative);
  try {
    f.Find();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("pose: no net found; looked in, in order:", 0), 0u) << m;
    const std::vector<std::string> lines = {
        "1. $BCM_DATA_DIR: " + f.root + "/data/" + kRelative + " (missing)",
        "2. the install: " + f.root + "/install/" + kRelative + " (not a file)",
        "3. $BCM_SHARED_DIR: not set",
        "4. the source tree: " + f.root + "/source/" + kRelative + " (missing)",
        "give --model FILE",
    };
    size_t at = 0;
    for (const std::string& line : lines) {
      const size_t found = m.find(line, at);
      ASSERT_NE(found, std::string::npos) << line << "\nin\n" << m;
      at = found + line.size();
    }
  }
}

}  // namespace
}  // namespace bcm::tools
