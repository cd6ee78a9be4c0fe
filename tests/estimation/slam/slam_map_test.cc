#include "bcm/estimation/slam/slam_map.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/binary_io.h"
#include "bcm/core/error.h"

#include "testing/synthetic_scan.h"
#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

SlamMap SmallMap() {
  const auto room = testing::Box(-4, -3, 4, 3);
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
  for (int i = 0; i < 3; ++i) {
    poses.emplace_back(-1.0 + i, 0.3 * i, 0.2 * i);
    scans.push_back(testing::CastScan(room, poses.back(), 19, 0.05, 20.0, 0.5 * i));
  }
  SlamMap map = MakeSlamMap(scans, poses, "synthetic room");
  map.keyframes[2].submap = 1;
  Eigen::Matrix3d information;
  information << 100, 1, 2, 1, 200, 3, 2, 3, 400;
  map.constraints.push_back(
      {0, 1, poses[0].between(poses[1]), information, ConstraintKind::kScanMatch});
  map.constraints.push_back(
      {2, 0, poses[2].between(poses[0]), information * 0.5, ConstraintKind::kLoopClosure});
  return map;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The payload bytes of a valid file with the given tail after the sensor
// and source, wrapped with a correct checksum (so the parse reaches it).
std::string FileWithPayloadTail(const std::string& tail) {
  binary_io::Writer w;
  w.U32(19);
  for (double v : {-M_PI / 2, M_PI / 18, 0.05, 20.0}) w.F64(v);
  w.String("crafted");
  return binary_io::Wrap({"BCMSLAM1", 1, "SLAM map"}, w.str() + tail);
}

// The bytes of one keyframe of FileWithPayloadTail's 19-beam sensor at the
// origin, every range 1 m but beam `odd_beam`, which reads `odd_range`.
std::string Keyframe(int odd_beam = -1, double odd_range = 1.0) {
  binary_io::Writer w;
  for (double v : {0.0, 0.0, 0.0}) w.F64(v);
  w.I32(0);
  w.F64(0.0);
  for (int i = 0; i < 19; ++i) w.F64(i == odd_beam ? odd_range : 1.0);
  return w.str();
}

std::string U64(std::uint64_t v) {
  binary_io::Writer w;
  w.U64(v);
  return w.str();
}

void ExpectParseError(const std::string& bytes, const std::string& field, const std::string& text) {
  try {
    (void)DeserializeSlamMap(bytes, "crafted.bcmslam");
    ADD_FAILURE() << "accepted, expected field " << field << ": " << text;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), "crafted.bcmslam");
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(SlamMapFile, LoadOfSaveIsTheSameMap) {
  const SlamMap map = SmallMap();
  const std::string path = testing::TempDir() + "/map.bcmslam";
  SaveSlamMap(map, path);
  const SlamMap again = LoadSlamMap(path);
  EXPECT_TRUE(again == map);
  EXPECT_EQ(SerializeSlamMap(again), ReadAll(path));
  // Equality is not trivially true.
  SlamMap other = map;
  other.keyframes[1].scan.ranges_m[4] += 0.01;
  EXPECT_FALSE(other == map);
  other = map;
  other.constraints[1].information(2, 1) = 7.0;
  EXPECT_FALSE(other == map);
}

TEST(SlamMapFile, EveryTruncatedPrefixIsRefused) {
  const std::string bytes = SerializeSlamMap(SmallMap());
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
    try {
      (void)DeserializeSlamMap(bytes.substr(0, cut), "cut.bcmslam");
      ADD_FAILURE() << "a prefix of " << cut << " of " << bytes.size() << " bytes was accepted";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.path(), "cut.bcmslam");
      EXPECT_EQ(e.field(), cut < 20 ? "magic" : "payload_size") << cut << ": " << e.what();
    }
  }
  ExpectParseError(bytes + "x", "payload_size", "truncated or corrupt SLAM map");
}

TEST(SlamMapFile, AFlippedPayloadByteFailsTheChecksum) {
  const std::string bytes = SerializeSlamMap(SmallMap());
  for (std::size_t i = 20; i + 4 < bytes.size(); i += 7) {
    std::string flipped = bytes;
    flipped[i] ^= 0x04;
    ExpectParseError(flipped, "crc32", "checksum mismatch");
  }
  std::string crc = bytes;
  crc.back() ^= 0x01;
  ExpectParseError(crc, "crc32", "checksum mismatch");
}

TEST(SlamMapFile, OtherVersionAndOtherMagicAreRefused) {
  const std::string bytes = SerializeSlamMap(SmallMap());
  std::string version = bytes;
  version[8] = 2;
  ExpectParseError(version, "version", "version 2, this build reads version 1");
  std::string magic = bytes;
  magic[3] = 'C';
  ExpectParseError(magic, "magic", "not a bcm SLAM map");
}

// Counts far beyond the file are refused by the size check before any
// allocation: allocating them would throw std::bad_alloc or length_error,
// not ParseError.
TEST(SlamMapFile, ACountLargerThanTheFileIsRefusedWithoutAllocating) {
  ExpectParseError(FileWithPayloadTail(U64(std::uint64_t{1} << 60)), "keyframes", "more than the");
  ExpectParseError(
      FileWithPayloadTail(U64(1) + Keyframe() + U64(std::numeric_limits<std::uint64_t>::max())),
      "constraints",
      "more than");
  // Two keyframes announced, one present (then a constraint count of 0).
  ExpectParseError(FileWithPayloadTail(U64(2) + Keyframe() + U64(0)), "keyframes", "more than the");
  // A source string longer than the file.
  binary_io::Writer source;
  source.U32(19);
  for (double v : {-M_PI / 2, M_PI / 18, 0.05, 20.0}) source.F64(v);
  source.U64(std::uint64_t{1} << 62);
  ExpectParseError(
      binary_io::Wrap({"BCMSLAM1", 1, "SLAM map"}, source.str()), "source", "more than");
}

TEST(SlamMapFile, InvalidValuesInAWellFormedFileAreRefused) {
  ExpectParseError(FileWithPayloadTail(U64(0)), "keyframes", "at least one keyframe");
  ExpectParseError(
      FileWithPayloadTail(U64(1) + Keyframe(5, -1.0) + U64(0)), "keyframe.range", "negative");
  ExpectParseError(
      FileWithPayloadTail(U64(1) + Keyframe(5, std::nan("")) + U64(0)), "keyframe.range", "NaN");
  binary_io::Writer constraint;
  constraint.I64(0);
  constraint.I64(3);
  for (int i = 0; i < 12; ++i) constraint.F64(0.0);
  constraint.U8(0);
  ExpectParseError(FileWithPayloadTail(U64(1) + Keyframe() + U64(1) + constraint.str()),
                   "constraint.from",
                   "keyframes 0 -> 3");
  // And the well-formed file these are made from loads.
  const SlamMap one = DeserializeSlamMap(FileWithPayloadTail(U64(1) + Keyframe() + U64(0)), "ok");
  EXPECT_EQ(one.keyframes.size(), 1u);
  EXPECT_EQ(one.source, "crafted");
}

TEST(SlamMapFile, ARefusedSaveLeavesThePreviousFileIntact) {
  const SlamMap good = SmallMap();
  const std::string path = testing::TempDir() + "/keep.bcmslam";
  SaveSlamMap(good, path);
  const std::string before = ReadAll(path);
  auto expect_refused = [&](const SlamMap& bad, const std::string& text) {
    try {
      SaveSlamMap(bad, path);
      ADD_FAILURE() << "saved: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
    EXPECT_EQ(ReadAll(path), before);
  };
  SlamMap empty = good;
  empty.keyframes.clear();
  empty.constraints.clear();
  expect_refused(empty, "no keyframe");
  SlamMap nan_pose = good;
  nan_pose.keyframes[1].T_world_scan = Pose2(std::nan(""), 0.0, 0.0);
  expect_refused(nan_pose, "keyframe 1: T_world_scan is not finite");
  SlamMap other_laser = good;
  other_laser.keyframes[2].scan.ranges_m.push_back(1.0);
  expect_refused(other_laser, "keyframe 2: scan beam count 20 differs from the map's 19");
  SlamMap other_increment = good;
  other_increment.keyframes[0].scan.angle_increment_rad *= 1.01;
  expect_refused(other_increment, "angle_increment_rad");
  SlamMap missing = good;
  missing.constraints[1].to = 3;
  expect_refused(missing, "constraint 1: to 3 names no keyframe");
  SlamMap bad_range = good;
  bad_range.keyframes[0].scan.ranges_m[3] = -0.5;
  expect_refused(bad_range, "range 3 is -0.5");
  EXPECT_TRUE(LoadSlamMap(path) == good);
  EXPECT_THROW(LoadSlamMap(testing::TempDir() + "/missing.bcmslam"), InputError);
}

TEST(SlamMap, CheckScanFitsMapNamesBothValues) {
  const SlamMap map = SmallMap();
  const auto room = testing::Box(-4, -3, 4, 3);
  EXPECT_NO_THROW(CheckScanFitsMap(map, testing::CastScan(room, Pose2(), 19, 0.05, 20.0), "here"));
  try {
    CheckScanFitsMap(map, testing::CastScan(room, Pose2(), 181, 0.05, 20.0), "here");
    ADD_FAILURE() << "a 181-beam scan fits a 19-beam map";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("here: the scan does not fit the map: beam count 181 "
                                         "differs from the map's 19"),
              std::string::npos)
        << e.what();
  }
  try {
    CheckScanFitsMap(map, testing::CastScan(room, Pose2(), 19, 0.05, 30.0), "here");
    ADD_FAILURE() << "another range_max fits";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("range_max_m 30 differs from the map's 20"),
              std::string::npos)
        << e.what();
  }
  LaserScan turned = testing::CastScan(room, Pose2(), 19, 0.05, 20.0);
  turned.angle_min_rad += 0.01;
  EXPECT_THROW(CheckScanFitsMap(map, turned, "here"), InputError);
}

TEST(SlamMap, WithoutDropsTheKeyframesAndRenumbersTheConstraints) {
  const SlamMap map = SmallMap();
  const SlamMap without = SlamMapWithout(map, 1, 1);
  ASSERT_EQ(without.keyframes.size(), 2u);
  EXPECT_TRUE(without.keyframes[0] == map.keyframes[0]);
  EXPECT_TRUE(without.keyframes[1] == map.keyframes[2]);
  // 0 -> 1 named the dropped keyframe; 2 -> 0 is now 1 -> 0.
  ASSERT_EQ(without.constraints.size(), 1u);
  EXPECT_EQ(without.constraints[0].from, 1);
  EXPECT_EQ(without.constraints[0].to, 0);
  EXPECT_NO_THROW(ValidateSlamMap(without, "test"));
  EXPECT_EQ(SlamMapWithout(map, 2, 99).keyframes.size(), 2u);
  EXPECT_THROW(SlamMapWithout(map, 0, 2), InputError);
  EXPECT_THROW(SlamMapWithout(map, 2, 1), InputError);
}

TEST(SlamMap, MakeSlamMapRefusesMismatchedInput) {
  const auto room = testing::Box(-4, -3, 4, 3);
  const LaserScan scan = testing::CastScan(room, Pose2(), 19, 0.05, 20.0);
  EXPECT_THROW(MakeSlamMap({scan, scan}, {Pose2()}, ""), InputError);
  EXPECT_THROW(MakeSlamMap({}, {}, ""), InputError);
  const SlamMap map = MakeSlamMap({scan}, {Pose2(1, 2, 3)}, "one");
  EXPECT_EQ(map.sensor.beams, 19);
  EXPECT_EQ(map.keyframes.size(), 1u);
}

}  // namespace
}  // namespace bcm::estimation
