#include "bcm/perception/pose/openpose_json.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

Skeleton2D Person(double offset) {
  Skeleton2D s;
  for (int j = 0; j < kNumCoco18; ++j) {
    s.keypoints[j] = Keypoint2D{Eigen::Vector2d(offset + 3.25 * j, 200.5 - j), 0.25 + 0.04 * j};
  }
  s.SetMissing(Coco18::kREar);
  return s;
}

std::string Values(int n, double c = 0.5) {
  std::string out;
  for (int i = 0; i < n; ++i) {
    out += (i ? "," : "") + std::to_string(i % 3 == 2 ? c : 1.0 + i);
  }
  return out;
}

TEST(OpenPoseJson, RoundTripCoco18) {
  const std::vector<Skeleton2D> people = {Person(0.0), Person(100.0)};
  const std::string path = testing::TempDir() + "/a_000000000001_keypoints.json";
  WriteOpenPoseJson(path, people);
  const OpenPoseFrame frame = ReadOpenPoseJson(path);
  EXPECT_EQ(frame.layout, KeypointLayout::kCoco18);
  ASSERT_EQ(frame.people.size(), 2u);
  EXPECT_EQ(frame.people[0], people[0]);  // doubles are written exactly
  EXPECT_EQ(frame.people[1], people[1]);
  EXPECT_FALSE(frame.people[0].IsPresent(Coco18::kREar));
}

TEST(OpenPoseJson, RoundTripBody25KeepsTheCocoPoints) {
  const std::vector<Skeleton2D> people = {Person(7.0)};
  const std::string text = ToOpenPoseJson(people, KeypointLayout::kBody25);
  EXPECT_NE(text.find("\"version\":1.3"), std::string::npos);
  const OpenPoseFrame frame = ParseOpenPoseJson(text, "mem");
  EXPECT_EQ(frame.layout, KeypointLayout::kBody25);
  ASSERT_EQ(frame.people.size(), 1u);
  EXPECT_EQ(frame.people[0], people[0]);
}

TEST(OpenPoseJson, ReadsOpenPoseStyleBody25) {
  // As OpenPose writes it: other fields, mid-hip at index 8, missing = 0,0,0.
  std::string kp;
  for (int k = 0; k < kNumBody25; ++k) {
    const double c = (k == 17) ? 0.0 : 0.8;
    kp += (k ? "," : "") + std::to_string(k * 10.0) + "," + std::to_string(k + 0.5) + "," +
          std::to_string(c);
  }
  const std::string text =
      "{\"version\":1.3,\"people\":[{\"person_id\":[-1],\"pose_keypoints_2d\":[" + kp +
      "],\"face_keypoints_2d\":[]}]}";
  const OpenPoseFrame frame = ParseOpenPoseJson(text, "f.json");
  ASSERT_EQ(frame.people.size(), 1u);
  const Skeleton2D& s = frame.people[0];
  EXPECT_EQ(s[Coco18::kRHip].p, Eigen::Vector2d(90.0, 9.5));    // BODY_25 index 9
  EXPECT_EQ(s[Coco18::kLEar].p, Eigen::Vector2d(180.0, 18.5));  // BODY_25 index 18
  EXPECT_FALSE(s.IsPresent(Coco18::kREar));                     // BODY_25 17, c = 0
  EXPECT_EQ(s.NumPresent(), 17);
}

TEST(OpenPoseJson, EmptyFrame) {
  const OpenPoseFrame frame = ParseOpenPoseJson("{\"version\":1.3,\"people\":[]}", "x");
  EXPECT_TRUE(frame.people.empty());
  EXPECT_TRUE(ParseOpenPoseJson(ToOpenPoseJson({}), "x").people.empty());
}

TEST(OpenPoseJson, WrongLengthNamesFilePersonAndLength) {
  const std::string text = "{\"people\":[{\"pose_keypoints_2d\":[" + Values(54) +
                           "]},{\"pose_keypoints_2d\":[" + Values(51) + "]}]}";
  try {
    (void)ParseOpenPoseJson(text, "clip/f_000000000003_keypoints.json");
    FAIL() << "no throw";
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.path(), "clip/f_000000000003_keypoints.json");
    EXPECT_EQ(e.field(), "people[1].pose_keypoints_2d");
    EXPECT_NE(what.find("person 1"), std::string::npos) << what;
    EXPECT_NE(what.find("51 values"), std::string::npos) << what;
  }
}

TEST(OpenPoseJson, BadContentIsParseError) {
  const std::string p = "p.json";
  auto message = [&](const std::string& text) -> std::string {
    try {
      (void)ParseOpenPoseJson(text, p);
    } catch (const ParseError& e) {
      return e.what();
    }
    return "no throw";
  };
  EXPECT_NE(message("{\"people\":[}").find("invalid JSON"), std::string::npos);
  EXPECT_NE(message("{\n\"people\":\n[}").find("p.json:3"), std::string::npos);  // the line
  EXPECT_NE(message("[1,2]").find("object"), std::string::npos);
  EXPECT_NE(message("{\"version\":1.3}").find("people"), std::string::npos);
  EXPECT_NE(message("{\"people\":{}}").find("not an array"), std::string::npos);
  EXPECT_NE(message("{\"people\":[{}]}").find("people[0].pose_keypoints_2d"), std::string::npos);
  EXPECT_NE(message("{\"people\":[{\"pose_keypoints_2d\":[\"a\"," + Values(53) + "]}]}")
                .find("not a number"),
            std::string::npos);
  EXPECT_NE(message("{\"people\":[{\"pose_keypoints_2d\":[" + Values(54, 1.5) + "]}]}")
                .find("outside [0, 1]"),
            std::string::npos);
  // 18 and 25 keypoints in one frame.
  EXPECT_NE(message("{\"people\":[{\"pose_keypoints_2d\":[" + Values(54) +
                    "]},{\"pose_keypoints_2d\":[" + Values(75) + "]}]}")
                .find("one layout"),
            std::string::npos);
}

TEST(OpenPoseJson, FolderInNameOrderAndOnlyKeypointFiles) {
  const std::string dir = testing::TempDir() + "/clip";
  std::filesystem::create_directories(dir);
  WriteOpenPoseJson(dir + "/v_000000000002_keypoints.json", {Person(2.0)});
  WriteOpenPoseJson(dir + "/v_000000000000_keypoints.json", {});
  WriteOpenPoseJson(dir + "/v_000000000001_keypoints.json", {Person(1.0), Person(5.0)});
  std::ofstream(dir + "/notes.json") << "not json";
  const auto files = ReadOpenPoseFolder(dir);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_NE(files[0].path.find("000000000000"), std::string::npos);
  EXPECT_EQ(files[0].frame.people.size(), 0u);
  EXPECT_EQ(files[1].frame.people.size(), 2u);
  EXPECT_EQ(files[2].frame.people[0], Person(2.0));
}

TEST(OpenPoseJson, FolderWithABadFileThrowsNamingIt) {
  const std::string dir = testing::TempDir() + "/bad";
  std::filesystem::create_directories(dir);
  WriteOpenPoseJson(dir + "/v_0_keypoints.json", {Person(2.0)});
  std::ofstream(dir + "/v_1_keypoints.json") << "{\"people\":[{\"pose_keypoints_2d\":[1,2]}]}";
  try {
    (void)ReadOpenPoseFolder(dir);
    FAIL() << "no throw";
  } catch (const ParseError& e) {
    EXPECT_NE(e.path().find("v_1_keypoints.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("2 values"), std::string::npos);
  }
}

TEST(OpenPoseJson, MissingFileAndFolderAreInputErrors) {
  EXPECT_THROW((void)ReadOpenPoseJson(testing::TempDir() + "/nope.json"), InputError);
  EXPECT_THROW((void)ReadOpenPoseJson(testing::TempDir()), InputError);
  EXPECT_THROW((void)ReadOpenPoseFolder(testing::TempDir() + "/nope"), InputError);
  const std::string empty = testing::TempDir() + "/empty";
  std::filesystem::create_directories(empty);
  EXPECT_THROW((void)ReadOpenPoseFolder(empty), InputError);
}

TEST(OpenPoseJson, WritingBadSkeletonThrowsAndWritesNothing) {
  Skeleton2D s = Person(0.0);
  s.Set(Coco18::kNose, {std::nan(""), 1.0}, 0.5);
  const std::string path = testing::TempDir() + "/bad_keypoints.json";
  EXPECT_THROW(WriteOpenPoseJson(path, {Person(1.0), s}), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THROW(WriteOpenPoseJson(testing::TempDir() + "/no/such/dir/x.json", {}), IoError);
}

}  // namespace
}  // namespace bcm::perception
