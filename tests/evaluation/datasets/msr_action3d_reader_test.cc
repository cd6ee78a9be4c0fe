#include "bcm/evaluation/datasets/msr_action3d_reader.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

std::string Folder() { return bcm::testing::SharedData("skeletons/msr_action3d"); }

// `frames` frames of 20 lines "x y z c"; joint j of frame f at (j, f, 3).
std::string Frames(int frames) {
  std::string s;
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < kNumMsrJoints; ++j) {
      s += std::to_string(j) + " " + std::to_string(f) + " 3.0 1.0\n";
    }
  }
  return s;
}

std::string ZeroFrame() {
  std::string s;
  for (int j = 0; j < kNumMsrJoints; ++j) s += "0.000000 0.000000 0.000000 0.000000\n";
  return s;
}

template <typename F>
void ExpectParseError(F f, std::initializer_list<std::string> parts) {
  try {
    f();
    FAIL() << "no exception";
  } catch (const ParseError& e) {
    const std::string what = e.what();
    for (const std::string& p : parts) EXPECT_NE(what.find(p), std::string::npos) << what;
  }
}

TEST(MsrJoint, NamesRoundTripAndMapToKinectJoints) {
  for (int i = 0; i < kNumMsrJoints; ++i) {
    const MsrJoint j = static_cast<MsrJoint>(i);
    EXPECT_EQ(MsrJointFromString(ToString(j)), j);
  }
  EXPECT_EQ(ToString(MsrJoint::kRShoulder), "R_shoulder");
  EXPECT_EQ(ToString(MsrJoint::kHead), "head");
  EXPECT_THROW((void)MsrJointFromString("shoulder_r"), InputError);
  // Every canonical joint is hit exactly once, in both side conventions.
  for (bool swap : {false, true}) {
    std::map<KinectJoint, int> hits;
    for (int i = 0; i < kNumMsrJoints; ++i) ++hits[ToKinectJoint(static_cast<MsrJoint>(i), swap)];
    EXPECT_EQ(hits.size(), static_cast<std::size_t>(kNumKinectJoints));
  }
  EXPECT_EQ(ToKinectJoint(MsrJoint::kNeck, true), KinectJoint::kShoulderCenter);
  EXPECT_EQ(ToKinectJoint(MsrJoint::kHead, true), KinectJoint::kHead);
  EXPECT_EQ(ToKinectJoint(MsrJoint::kRShoulder, false), KinectJoint::kShoulderR);
  EXPECT_EQ(ToKinectJoint(MsrJoint::kRShoulder, true), KinectJoint::kShoulderL);
  EXPECT_EQ(ToKinectJoint(MsrJoint::kLWrist, true), KinectJoint::kWristR);
}

TEST(MsrAction3dFileName, ParsesAndRejectsNames) {
  const MsrAction3dFileName n = ParseMsrAction3dFileName("/x/a07_s03_e02_skeleton3D.txt");
  EXPECT_EQ(n.action, 7);
  EXPECT_EQ(n.subject, 3);
  EXPECT_EQ(n.episode, 2);
  EXPECT_THROW((void)ParseMsrAction3dFileName("a07_s03_e02.txt"), InputError);
  EXPECT_THROW((void)ParseMsrAction3dFileName("a7_s03_e02_skeleton3D.txt"), InputError);
  try {
    (void)ParseMsrAction3dFileName("a21_s03_e02_skeleton3D.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("action 21 is outside 1..20"), std::string::npos);
  }
  EXPECT_THROW((void)ParseMsrAction3dFileName("a01_s11_e01_skeleton3D.txt"), InputError);
  EXPECT_THROW((void)ParseMsrAction3dFileName("a01_s01_e00_skeleton3D.txt"), InputError);
  EXPECT_EQ(MsrActionName(1), "high arm wave");
  EXPECT_EQ(MsrActionName(20), "pick up & throw");
  EXPECT_THROW((void)MsrActionName(0), InputError);
}

TEST(MsrActionSet, NamesAndActions) {
  EXPECT_EQ(MsrActionSetFromString("hand-5"), MsrActionSet::kHand5);
  EXPECT_EQ(ToString(MsrActionSet::kAll20), "all-20");
  EXPECT_EQ(MsrActionSetFromString(ToString(MsrActionSet::kAll20)), MsrActionSet::kAll20);
  try {
    (void)MsrActionSetFromString("hand5");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("known: hand-5, all-20"), std::string::npos);
  }
  EXPECT_EQ(MsrActionSetActions(MsrActionSet::kHand5), (std::vector<int>{1, 3, 5, 6, 10}));
  const std::vector<int> all = MsrActionSetActions(MsrActionSet::kAll20);
  ASSERT_EQ(all.size(), 20u);
  EXPECT_EQ(all.front(), 1);
  EXPECT_EQ(all.back(), 20);
}

TEST(MsrAction3dOptions, DefaultsValidAndBadFieldsRejected) {
  std::string why;
  EXPECT_TRUE(MsrAction3dOptions{}.IsValid(&why));
  MsrAction3dOptions o;
  o.actions = {1, 21};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("actions: 21"), std::string::npos) << why;
  o = MsrAction3dOptions{};
  o.subjects = {3, 3};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("given twice"), std::string::npos) << why;
  o.subjects = {0};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW((void)LoadMsrAction3d(Folder(), o), InputError);
}

TEST(MsrAction3dReader, CountsTheSharedFilesPerActionAndSubject) {
  const MsrAction3dDataset data = LoadMsrAction3d(Folder());
  EXPECT_EQ(data.summary.files, 292);
  // a13_s09_e02 has only all-zero frames: skipped and named.
  ASSERT_EQ(data.summary.skipped_all_zero.size(), 1u);
  EXPECT_EQ(data.summary.skipped_all_zero[0], "a13_s09_e02");
  EXPECT_EQ(data.summary.sequences, 291);
  // All-zero frames inside kept sequences: a13_s09_e01 12, a13_s09_e03
  // 740, a14_s03_e01 9, a20_s07_e01 19, a20_s07_e03 7.
  EXPECT_EQ(data.summary.zero_frames, 787);
  EXPECT_EQ(data.summary.other_files, 0);
  std::map<int, int> per_action, per_subject;
  for (const MsrAction3dSequence& s : data.sequences) {
    ++per_action[s.action];
    ++per_subject[s.subject];
  }
  per_action[13] += 1;  // count the skipped file too: files per action
  per_subject[9] += 1;
  EXPECT_EQ(per_action.size(), 20u);
  for (const auto& [a, n] : per_action) {
    const int expected = a == 4 || a == 7 ? 14 : a == 15 ? 9 : 15;
    EXPECT_EQ(n, expected) << "action " << a;
  }
  const std::map<int, int> subjects = {{1, 60}, {3, 56}, {5, 57}, {7, 59}, {9, 60}};
  EXPECT_EQ(per_subject, subjects);  // odd subjects only
}

TEST(MsrAction3dReader, SelectsTheHand5TrainingSplit) {
  MsrAction3dOptions options;
  options.actions = MsrActionSetActions(MsrActionSet::kHand5);
  options.subjects = {1, 3, 5};
  const MsrAction3dDataset data = LoadMsrAction3d(Folder(), options);
  EXPECT_EQ(data.summary.files, 45);  // 5 actions x 3 subjects x 3 episodes
  ASSERT_EQ(data.sequences.size(), 45u);
  EXPECT_EQ(data.sequences.front().name(), "a01_s01_e01");
  EXPECT_EQ(data.sequences.back().name(), "a10_s05_e03");
  options.subjects = {2};  // even subjects are not in the shared folder
  EXPECT_THROW((void)LoadMsrAction3d(Folder(), options), InputError);
}

TEST(MsrAction3dReader, ReadsTheFramesOfOneFile) {
  const MsrAction3dSequence seq = ReadMsrAction3dFile(Folder() + "/a01_s01_e01_skeleton3D.txt");
  EXPECT_EQ(seq.name(), "a01_s01_e01");
  ASSERT_EQ(seq.skeletons.frames.size(), 54u);  // 1080 lines
  EXPECT_EQ(seq.zero_frames, 0);
  EXPECT_DOUBLE_EQ(seq.skeletons.frames[15].t_s, 1.0);
  const Skeleton3D& f0 = seq.skeletons.frames[0];
  // Line 1: R_shoulder -0.371736 0.371031 2.674849 1 -> the person's left shoulder.
  EXPECT_EQ(f0[KinectJoint::kShoulderL].p_kinect, Eigen::Vector3d(-0.371736, 0.371031, 2.674849));
  EXPECT_EQ(f0[KinectJoint::kShoulderL].confidence, 1.0);
  // Line 3: neck, c = 0 (inferred) but valid.
  EXPECT_EQ(f0[KinectJoint::kShoulderCenter].p_kinect.x(), -0.190055);
  EXPECT_TRUE(f0[KinectJoint::kShoulderCenter].valid);
  EXPECT_EQ(f0[KinectJoint::kShoulderCenter].confidence, 0.0);
  // Line 20: head.
  EXPECT_EQ(f0[KinectJoint::kHead].p_kinect.y(), 0.659618);
  EXPECT_EQ(f0.NumValid(), kNumKinectJoints);
  // Literal sides on request.
  const MsrAction3dSequence literal =
      ReadMsrAction3dFile(Folder() + "/a01_s01_e01_skeleton3D.txt", false);
  EXPECT_EQ(literal.skeletons.frames[0][KinectJoint::kShoulderR].p_kinect.x(), -0.371736);
}

TEST(MsrAction3dReader, ActingArmIsTheRightOneForEverySubject) {
  // The evidence for swap_sides (see the header): a05 forward punch and a06
  // high throw are done with the right arm, which comes towards the camera.
  for (int subject : {1, 3, 5, 7, 9}) {
    for (int action : {5, 6}) {
      char name[64];
      std::snprintf(name, sizeof(name), "/a%02d_s%02d_e01_skeleton3D.txt", action, subject);
      const MsrAction3dSequence seq = ReadMsrAction3dFile(Folder() + name);
      double min_right = 1e9, min_left = 1e9;
      for (const Skeleton3D& f : seq.skeletons.frames) {
        if (!f[KinectJoint::kWristR].valid) continue;
        min_right = std::min(min_right, f[KinectJoint::kWristR].p_kinect.z());
        min_left = std::min(min_left, f[KinectJoint::kWristL].p_kinect.z());
      }
      EXPECT_LT(min_right + 0.1, min_left) << name;  // closer to the camera by > 10 cm
    }
  }
  // a01 high arm wave: the right wrist goes above the head.
  const MsrAction3dSequence wave = ReadMsrAction3dFile(Folder() + "/a01_s07_e02_skeleton3D.txt");
  int right_above = 0, left_above = 0;
  for (const Skeleton3D& f : wave.skeletons.frames) {
    const double head_y = f[KinectJoint::kHead].p_kinect.y();
    right_above += f[KinectJoint::kWristR].p_kinect.y() > head_y ? 1 : 0;
    left_above += f[KinectJoint::kWristL].p_kinect.y() > head_y ? 1 : 0;
  }
  EXPECT_GT(right_above, 5);
  EXPECT_EQ(left_above, 0);
}

TEST(MsrAction3dReader, MarksAllZeroFramesInvalid) {
  const std::string path = bcm::testing::WriteTempFile("a13_s09_e02_skeleton3D.txt",
                                                       Frames(1) + ZeroFrame() + Frames(1));
  const MsrAction3dSequence seq = ReadMsrAction3dFile(path);
  ASSERT_EQ(seq.skeletons.frames.size(), 3u);
  EXPECT_EQ(seq.zero_frames, 1);
  EXPECT_FALSE(seq.AllZero());
  EXPECT_EQ(seq.skeletons.frames[1].NumValid(), 0);
  EXPECT_EQ(seq.skeletons.frames[2].NumValid(), kNumKinectJoints);
  EXPECT_DOUBLE_EQ(seq.skeletons.frames[2].t_s, 2.0 / 15.0);
  const MsrAction3dSequence real = ReadMsrAction3dFile(Folder() + "/a13_s09_e02_skeleton3D.txt");
  EXPECT_TRUE(real.AllZero());
  EXPECT_EQ(real.skeletons.frames.size(), 38u);
}

TEST(MsrAction3dReader, RejectsBadInputNamingFileLineAndField) {
  const std::string p1 =
      bcm::testing::WriteTempFile("a01_s01_e01_skeleton3D.txt", Frames(1) + "1 2 3 1\n");
  ExpectParseError([&] { (void)ReadMsrAction3dFile(p1); }, {p1 + ":21", "not a multiple of 20"});

  std::string three = Frames(1);
  three.replace(three.find(" 1.0\n"), 4, "");  // first line: "0 0 3.0"
  const std::string p2 = bcm::testing::WriteTempFile("a01_s01_e02_skeleton3D.txt", three);
  ExpectParseError([&] { (void)ReadMsrAction3dFile(p2); }, {p2 + ":1", "expected 4 numbers"});

  std::string nan = Frames(1);
  nan.replace(nan.find("3.0"), 3, "nan");
  const std::string p3 = bcm::testing::WriteTempFile("a01_s01_e03_skeleton3D.txt", nan);
  ExpectParseError([&] { (void)ReadMsrAction3dFile(p3); }, {p3 + ":1", "R_shoulder.z", "NaN"});

  std::string conf = Frames(1);
  conf.replace(conf.rfind("1.0"), 3, "1.5");  // head.c
  const std::string p4 = bcm::testing::WriteTempFile("a02_s01_e01_skeleton3D.txt", conf);
  ExpectParseError([&] { (void)ReadMsrAction3dFile(p4); }, {p4 + ":20", "head.c", "[0, 1]"});

  const std::string p5 = bcm::testing::WriteTempFile("a02_s01_e02_skeleton3D.txt", "");
  ExpectParseError([&] { (void)ReadMsrAction3dFile(p5); }, {p5, "empty"});

  std::string inf = Frames(1);
  inf.replace(inf.find("0 0"), 1, "-inf");
  const std::string p6 = bcm::testing::WriteTempFile("a02_s01_e03_skeleton3D.txt", inf);
  ExpectParseError([&] { (void)ReadMsrAction3dFile(p6); }, {p6 + ":1", "R_shoulder.x", "infinite"});

  const std::string p7 =
      bcm::testing::WriteTempFile("a03_s01_e01_skeleton3D.txt", Frames(1) + "\n" + Frames(1));
  ExpectParseError([&] { (void)ReadMsrAction3dFile(p7); }, {p7 + ":21", "got 0"});

  const std::string bad_name = bcm::testing::WriteTempFile("skeleton.txt", Frames(1));
  EXPECT_THROW((void)ReadMsrAction3dFile(bad_name), InputError);
  // A directory named like a skeleton file.
  const std::string dir = bcm::testing::TempDir() + "/a04_s01_e01_skeleton3D.txt";
  std::filesystem::create_directories(dir);
  EXPECT_THROW((void)ReadMsrAction3dFile(dir), InputError);
  EXPECT_THROW((void)LoadMsrAction3d(Folder() + "/a01_s01_e01_skeleton3D.txt"), InputError);
}

TEST(MsrAction3dReader, FolderLoadCountsOtherFilesAndRejectsBadNames) {
  bcm::testing::WriteTempFile("a01_s01_e01_skeleton3D.txt", Frames(2));
  bcm::testing::WriteTempFile("notes.txt", "hello\n");
  const MsrAction3dDataset data = LoadMsrAction3d(bcm::testing::TempDir());
  EXPECT_EQ(data.summary.sequences, 1);
  EXPECT_EQ(data.summary.frames, 2);
  EXPECT_EQ(data.summary.other_files, 1);
  EXPECT_NE(data.summary.BriefReport().find("1 other files"), std::string::npos);
  bcm::testing::WriteTempFile("a31_s01_e01_skeleton3D.txt", Frames(2));
  EXPECT_THROW((void)LoadMsrAction3d(bcm::testing::TempDir()), InputError);
}

}  // namespace
}  // namespace bcm::evaluation
