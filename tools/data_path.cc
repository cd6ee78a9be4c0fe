#include "data_path.h"

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "bcm/core/error.h"

#if !defined(BCM_INSTALL_DATA_FROM_BINDIR) || !defined(BCM_BUILD_BIN_DIR) || \
    !defined(BCM_SHARED_DIR_DEFAULT)
#error \
    "BCM_INSTALL_DATA_FROM_BINDIR, BCM_BUILD_BIN_DIR, BCM_SHARED_DIR_DEFAULT: tools/CMakeLists.txt"
#endif

namespace bcm::tools {
namespace {

namespace fs = std::filesystem;

std::string Getenv(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? value : "";
}

std::string Join(const std::string& dir, const std::string& relative) {
  return dir.empty() ? "" : (fs::path(dir) / relative).lexically_normal().string();
}

}  // namespace

std::vector<DataPlace> DataPlaces(const std::string& relative, const DataEnv& env) {
  std::vector<DataPlace> places = {
      {"$BCM_DATA_DIR", Join(env.data_dir, relative)},
      {"the install", Join(env.install_data_dir, relative)},
      {"$BCM_SHARED_DIR", Join(env.shared_dir, relative)},
  };
  if (env.build_tree_run)
    places.push_back({"the source tree", Join(env.source_shared_dir, relative)});
  return places;
}

std::string FindDataFile(const std::vector<DataPlace>& places,
                         const std::string& context,
                         const std::string& what,
                         const std::string& flag) {
  std::ostringstream looked;
  int n = 0;
  for (const DataPlace& place : places) {
    looked << "\n  " << ++n << ". " << place.source << ": ";
    if (place.path.empty()) {
      looked << "not set";
      continue;
    }
    std::error_code ec;
    if (fs::is_regular_file(place.path, ec)) return place.path;
    looked << place.path << (fs::exists(place.path, ec) ? " (not a file)" : " (missing)");
  }
  throw InputError(context + ": no " + what + " found; looked in, in order:" + looked.str() +
                   "\ngive " + flag +
                   " FILE, or put the file at one of these paths (BCM_DATA_DIR=DIR for a folder "
                   "of your own; docs/install.md)");
}

DataEnv DataEnvFromProcess() {
  DataEnv env;
  env.data_dir = Getenv("BCM_DATA_DIR");
  env.shared_dir = Getenv("BCM_SHARED_DIR");
  env.source_shared_dir = BCM_SHARED_DIR_DEFAULT;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path bin = exe.parent_path();
    env.install_data_dir = (bin / BCM_INSTALL_DATA_FROM_BINDIR).lexically_normal().string();
    env.build_tree_run = fs::equivalent(bin, BCM_BUILD_BIN_DIR, ec) && !ec;
  }
  return env;
}

}  // namespace bcm::tools
