#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/core/error.h"

#include "testing/test_data.h"
#include <signal.h>

namespace bcm::cognition {
namespace {

PersonInterval At(double t, double x, double y, perception::BodyProbabilities p) {
  PersonInterval in;
  in.t_s = t;
  in.p_map_person = {x, y};
  in.covariance_map << 0.02, 0.004, 0.004, 0.01;
  in.body_probabilities = p;
  return in;
}

// A map after `n` steps of a fixed script (deterministic in n).
CognitiveMap Scripted(int n) {
  CognitiveMap::Options o;
  o.half_life_s = 900.0;
  CognitiveMap map(o);
  for (int t = 0; t < n; ++t) {
    PersonInterval in = At(t, 1.0 + 0.05 * (t % 40), 2.0 + 0.03 * (t % 17), {0.7, 0.2, 0.1});
    if (t % 2 == 0) {
      perception::LmaInterval hands;
      for (int f = 0; f < perception::kNumLmaFeatures; f += 2) {
        hands.values[f] = Eigen::VectorXd::Constant(5, 0.1 * (t % 7) + 0.01 * f);
      }
      in.hand_features = hands;
    }
    (void)map.Record({in});
    (void)map.RecordEmpty({{t % 24, 20}}, t);
  }
  return map;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

TEST(CognitiveMapFile, LoadOfSaveIsTheSameMap) {
  const CognitiveMap map = Scripted(300);
  const std::string path = testing::TempDir() + "/m.bcmmap";
  map.Save(path);
  const CognitiveMap again = CognitiveMap::Load(path);
  EXPECT_TRUE(again == map);
  EXPECT_EQ(again.Serialize(), map.Serialize());
  EXPECT_GT(again.Query(*again.CellAt({1.5, 2.2})).prototypes[0], 0);
  // Empty maps too (time -inf).
  CognitiveMap empty;
  empty.Save(path);
  EXPECT_TRUE(CognitiveMap::Load(path) == empty);
  // And the map differs from a different one (equality is not trivially true).
  EXPECT_FALSE(CognitiveMap::Load(path) == map);
}

TEST(CognitiveMapFile, CorruptTruncatedAndOtherVersionFilesAreRefused) {
  const CognitiveMap good = Scripted(100);
  const std::string dir = testing::TempDir();
  const std::string good_path = dir + "/good.bcmmap", bad_path = dir + "/bad.bcmmap";
  good.Save(good_path);
  const std::string bytes = ReadAll(good_path);
  CognitiveMap loaded = CognitiveMap::Load(good_path);
  auto expect_refused =
      [&](const std::string& content, const std::string& field, const std::string& text) {
        WriteAll(bad_path, content);
        try {
          loaded = CognitiveMap::Load(bad_path);
          ADD_FAILURE() << "accepted: " << text;
        } catch (const ParseError& e) {
          EXPECT_EQ(e.path(), bad_path);
          EXPECT_EQ(e.field(), field) << e.what();
          EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
        }
        EXPECT_TRUE(loaded == good);  // the last good map is kept
      };
  for (std::size_t cut :
       {std::size_t{0}, std::size_t{5}, std::size_t{20}, bytes.size() / 2, bytes.size() - 1}) {
    expect_refused(bytes.substr(0, cut),
                   cut < 20 ? "magic" : "payload_size",
                   cut < 20 ? "not a bcm cognitive map" : "truncated");
  }
  std::string flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x10;
  expect_refused(flipped, "crc32", "checksum mismatch");
  std::string version = bytes;
  version[8] = 3;
  expect_refused(version, "version", "version 3, this build reads version 2");
  std::string magic = bytes;
  magic[0] = 'X';
  expect_refused(magic, "magic", "not a bcm cognitive map");
  expect_refused(bytes + "x", "payload_size", "truncated or corrupt");
  EXPECT_THROW(CognitiveMap::Load(dir + "/missing.bcmmap"), InputError);
}

// A child saves ever larger maps to one path; it is killed with SIGKILL at a
// random point after its first save has completed (it says so through a
// pipe, so the test does not depend on how fast the machine is). Whatever
// was on disk then must load and be one of the maps the child completed
// (the one of its last finished save or the next).
TEST(CognitiveMapFile, SurvivesAWriterKilledAtRandomPoints) {
  const std::string path = testing::TempDir() + "/crash.bcmmap";
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> delay_us(0, 40000);
  for (int round = 0; round < 12; ++round) {
    std::remove(path.c_str());
    int ready[2];
    ASSERT_EQ(pipe(ready), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(ready[0]);
      for (int n = 1;; ++n) {
        CognitiveMap map = Scripted(n % 200 + 1);
        try {
          map.Save(path);
        } catch (...) {
          _exit(3);
        }
        if (n == 1) {
          const char one = 1;
          if (write(ready[1], &one, 1) != 1) _exit(4);
          close(ready[1]);
        }
      }
    }
    close(ready[1]);
    char one = 0;
    ASSERT_EQ(read(ready[0], &one, 1), 1) << "the writer died before its first save";
    close(ready[0]);
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer ended by itself: status " << status;
    const CognitiveMap loaded = CognitiveMap::Load(path);  // throws if missing or damaged
    const int n = static_cast<int>(loaded.time_s()) + 1;
    ASSERT_GE(n, 1);
    ASSERT_LE(n, 200);
    EXPECT_TRUE(loaded == Scripted(n)) << "round " << round << " n " << n;
  }
}

}  // namespace
}  // namespace bcm::cognition
