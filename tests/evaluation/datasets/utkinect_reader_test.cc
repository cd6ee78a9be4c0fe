#include "bcm/evaluation/datasets/utkinect_reader.h"

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

std::string Folder() { return bcm::testing::SharedData("skeletons/utkinect"); }

// A joints line: frame id and 20 joints (x, y, z) = (j, 1, 2).
std::string JointsLine(long long frame_id) {
  std::string line = std::to_string(frame_id);
  for (int j = 0; j < kNumKinectJoints; ++j) line += " " + std::to_string(j) + " 1.0 2.0";
  return line + "\n";
}

// Expects `f` to throw ParseError whose text contains each of `parts`.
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

TEST(UtkinectAction, ToStringFromStringRoundTripsAndRejectsUnknown) {
  for (int i = 0; i < kNumUtkinectActions; ++i) {
    const UtkinectAction a = static_cast<UtkinectAction>(i);
    EXPECT_EQ(UtkinectActionFromString(ToString(a)), a);
  }
  EXPECT_EQ(ToString(UtkinectAction::kSitDown), "sitDown");
  try {
    (void)UtkinectActionFromString("sit_down");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("known: walk, sitDown, standUp"), std::string::npos);
  }
}

TEST(UtkinectProtocol, NamesAndActions) {
  EXPECT_EQ(UtkinectProtocolFromString("body-3"), UtkinectProtocol::kBody3);
  EXPECT_EQ(UtkinectProtocolFromString("all-10"), UtkinectProtocol::kAll10);
  EXPECT_EQ(ToString(UtkinectProtocol::kAll10), "all-10");
  EXPECT_THROW((void)UtkinectProtocolFromString("body3"), InputError);
  const auto body3 = ProtocolActions(UtkinectProtocol::kBody3);
  ASSERT_EQ(body3.size(), 3u);
  EXPECT_EQ(body3[0], UtkinectAction::kSitDown);
  EXPECT_EQ(body3[1], UtkinectAction::kStandUp);
  EXPECT_EQ(body3[2], UtkinectAction::kPickUp);
  EXPECT_EQ(ProtocolActions(UtkinectProtocol::kAll10).size(), 10u);
}

TEST(UtkinectReader, LoadsTheTenSharedSequencesWithTheirLabels) {
  const UtkinectDataset data = LoadUtkinect(Folder());
  ASSERT_EQ(data.sequences.size(), 10u);
  const char* names[] = {"s01_e01",
                         "s01_e02",
                         "s02_e01",
                         "s02_e02",
                         "s03_e01",
                         "s03_e02",
                         "s04_e01",
                         "s04_e02",
                         "s05_e01",
                         "s05_e02"};
  for (int i = 0; i < 10; ++i) {
    const UtkinectSequence& seq = data.sequences[i];
    EXPECT_EQ(seq.name(), names[i]);
    EXPECT_EQ(seq.intervals.size(), 10u) << seq.name();
    for (int a = 0; a < kNumUtkinectActions; ++a) {
      EXPECT_NE(seq.Find(static_cast<UtkinectAction>(a)), nullptr) << seq.name() << " " << a;
    }
    EXPECT_NO_THROW(ValidateSkeleton3DSequence(seq.skeletons, seq.name()));
  }
  // Exact values from actionLabel.txt.
  const UtkinectInterval* walk = data.sequences[0].Find(UtkinectAction::kWalk);
  EXPECT_EQ(walk->start_frame, 252);
  EXPECT_EQ(walk->end_frame, 390);
  EXPECT_DOUBLE_EQ(walk->start_s, 252.0 / 30.0);
  const UtkinectInterval* carry = data.sequences[7].Find(UtkinectAction::kCarry);  // "carry:  1868"
  EXPECT_EQ(carry->start_frame, 1868);
  EXPECT_EQ(carry->end_frame, 2122);
  const UtkinectInterval* pull = data.sequences[9].Find(UtkinectAction::kPull);
  EXPECT_EQ(pull->start_frame, 2104);
  EXPECT_EQ(pull->end_frame, 2156);
  // Lines per file minus repeated frame ids (15 in s01_e01, 241 in all).
  const UtkinectSequence& s01 = data.sequences[0];
  EXPECT_EQ(s01.skeletons.frames.size(), 560u - 15u);
  EXPECT_EQ(s01.duplicate_frames, 15);
  EXPECT_EQ(s01.skeletons.frames.front().frame, 190);
  EXPECT_DOUBLE_EQ(s01.skeletons.frames.front().t_s, 190.0 / 30.0);
  EXPECT_DOUBLE_EQ(s01.skeletons.frames.front()[KinectJoint::kHipCenter].p_kinect.x(), 0.807139);
  EXPECT_DOUBLE_EQ(s01.skeletons.frames.front()[KinectJoint::kHead].p_kinect.y(), 0.472591);
  EXPECT_EQ(data.summary.sequences, 10);
  EXPECT_EQ(data.summary.duplicate_frames, 241);
  EXPECT_EQ(data.summary.frames, 7463 - 241);
  EXPECT_EQ(data.summary.intervals, 100);
  EXPECT_EQ(data.summary.zero_frames, 0);
  EXPECT_TRUE(data.summary.missing_labels.empty());
  EXPECT_TRUE(data.summary.sequences_without_labels.empty());
  EXPECT_TRUE(data.summary.empty_intervals.empty()) << data.summary.empty_intervals.front();
  // Adjacent intervals share a frame: s01_e01 pull ends at 1686 where push starts.
  const auto both = s01.ActionsAt(1686.0 / 30.0);
  EXPECT_EQ(both.size(), 2u);
  EXPECT_TRUE(s01.ActionsAt(100.0).empty());
}

TEST(UtkinectReader, SelectsSubjects) {
  UtkinectOptions options;
  options.subjects = {"s03", "s01", "s02"};
  const UtkinectDataset train = LoadUtkinect(Folder(), options);
  ASSERT_EQ(train.sequences.size(), 6u);
  EXPECT_EQ(train.sequences.front().subject, "s01");
  EXPECT_EQ(train.sequences.back().name(), "s03_e02");
  options.subjects = {"s04", "s05"};
  const UtkinectDataset test = LoadUtkinect(Folder(), options);
  ASSERT_EQ(test.sequences.size(), 4u);
  EXPECT_EQ(test.sequences.front().name(), "s04_e01");
}

TEST(UtkinectReader, RejectsUnknownOrMalformedSubjects) {
  UtkinectOptions options;
  options.subjects = {"s01", "s09"};
  try {
    (void)LoadUtkinect(Folder(), options);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'s09'"), std::string::npos) << what;
    EXPECT_NE(what.find("s01, s02, s03, s04, s05"), std::string::npos) << what;
  }
  std::string why;
  options.subjects = {"1"};
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("'1'"), std::string::npos);
  options.subjects = {"s01", "s01"};
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THROW((void)LoadUtkinect(Folder(), options), InputError);
  EXPECT_TRUE(UtkinectOptions{}.IsValid(&why));
}

TEST(UtkinectReader, RejectsAMissingFolderOrLabelFile) {
  EXPECT_THROW((void)LoadUtkinect(Folder() + "/no_such"), InputError);
  // A folder with joints but no actionLabel.txt.
  const std::string dir = bcm::testing::TempDir();
  bcm::testing::WriteTempFile("joints_s01_e01.txt", JointsLine(1));
  EXPECT_THROW((void)LoadUtkinect(dir), InputError);
}

TEST(UtkinectJoints, KeepsTheFirstOfRepeatedFrameIds) {
  const std::string path = bcm::testing::WriteTempFile(
      "joints_s01_e01.txt", JointsLine(10) + JointsLine(12) + JointsLine(12) + JointsLine(15));
  UtkinectJointsSummary summary;
  const Skeleton3DSequence seq = ReadUtkinectJoints(path, &summary);
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(summary.lines, 4);
  EXPECT_EQ(summary.frames, 3);
  EXPECT_EQ(summary.duplicate_frames, 1);
  EXPECT_EQ(seq.frames[2].frame, 15);
  EXPECT_DOUBLE_EQ(seq.frames[2].t_s, 0.5);
  EXPECT_EQ(seq.frames[1][KinectJoint::kFootR].p_kinect, Eigen::Vector3d(19.0, 1.0, 2.0));
  EXPECT_EQ(seq.frames[1].NumValid(), kNumKinectJoints);
}

TEST(UtkinectJoints, MarksAllZeroFramesInvalid) {
  std::string zero = "14";
  for (int i = 0; i < 3 * kNumKinectJoints; ++i) zero += " 0.000000";
  const std::string path = bcm::testing::WriteTempFile(
      "joints_s01_e01.txt", JointsLine(10) + zero + "\n" + JointsLine(18));
  UtkinectJointsSummary summary;
  const Skeleton3DSequence seq = ReadUtkinectJoints(path, &summary);
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(summary.zero_frames, 1);
  EXPECT_EQ(seq.frames[1].frame, 14);
  EXPECT_EQ(seq.frames[1].NumValid(), 0);
  EXPECT_EQ(seq.frames[2].NumValid(), kNumKinectJoints);
}

TEST(UtkinectJoints, RejectsBadInputNamingFileLineAndField) {
  std::string line = JointsLine(12);
  const std::string truncated = line.substr(0, line.size() / 2) + "\n";
  const std::string p1 = bcm::testing::WriteTempFile("truncated.txt", JointsLine(10) + truncated);
  ExpectParseError([&] { (void)ReadUtkinectJoints(p1); }, {p1 + ":2", "expected 61 columns"});

  const std::string extra = JointsLine(12).substr(0, line.size() - 1) + " 3.0\n";
  const std::string p2 = bcm::testing::WriteTempFile("extra.txt", extra);
  ExpectParseError([&] { (void)ReadUtkinectJoints(p2); }, {p2 + ":1", "got 62"});

  std::string nan_line = JointsLine(12);
  nan_line.replace(nan_line.find(" 1.0 2.0"), 4, " nan");  // hip_center.y
  const std::string p3 = bcm::testing::WriteTempFile("nan.txt", nan_line);
  ExpectParseError([&] { (void)ReadUtkinectJoints(p3); }, {p3 + ":1", "hip_center.y", "NaN"});

  std::string inf_line = JointsLine(12);
  inf_line.replace(inf_line.rfind(" 2.0"), 4, " inf");  // foot_r.z
  const std::string p4 = bcm::testing::WriteTempFile("inf.txt", inf_line);
  ExpectParseError([&] { (void)ReadUtkinectJoints(p4); }, {p4 + ":1", "foot_r.z", "infinite"});

  const std::string p5 =
      bcm::testing::WriteTempFile("decreasing.txt", JointsLine(20) + JointsLine(18));
  ExpectParseError([&] { (void)ReadUtkinectJoints(p5); },
                   {p5 + ":2", "frame_id", "18", "must not decrease"});

  const std::string p6 = bcm::testing::WriteTempFile("empty.txt", "");
  ExpectParseError([&] { (void)ReadUtkinectJoints(p6); }, {p6, "empty"});

  const std::string p7 =
      bcm::testing::WriteTempFile("blank.txt", JointsLine(1) + "\n" + JointsLine(2));
  ExpectParseError([&] { (void)ReadUtkinectJoints(p7); }, {p7 + ":2", "empty line"});

  const std::string p8 = bcm::testing::WriteTempFile("badid.txt", "1.5" + JointsLine(1).substr(1));
  ExpectParseError([&] { (void)ReadUtkinectJoints(p8); }, {p8 + ":1", "frame_id"});

  EXPECT_THROW((void)ReadUtkinectJoints(bcm::testing::TempDir()), InputError);  // a directory
  EXPECT_THROW((void)ReadUtkinectJoints(bcm::testing::TempDir() + "/missing.txt"), InputError);
}

TEST(UtkinectLabels, NaNAndAbsentActionsAreReportedAsMissing) {
  const std::string path = bcm::testing::WriteTempFile("actionLabel.txt",
                                                       "s01_e01\n"
                                                       "walk: 10 20\n"
                                                       "sitDown: NaN NaN\n"
                                                       "standUp : 30 40\n"
                                                       "pickUp: 50 60\n"
                                                       "carry: 70 80\n"
                                                       "throw: 90 100\n"
                                                       "push: 110 120\n"
                                                       "pull: 130 140\n"
                                                       "waveHands: 150 160\n"
                                                       "\n"
                                                       "s01_e02\n"
                                                       "walk: 1 2\n");
  const UtkinectLabels labels = ReadUtkinectLabels(path);
  ASSERT_EQ(labels.intervals.size(), 2u);
  const auto& first = labels.intervals.at("s01_e01");
  ASSERT_EQ(first.size(), 8u);
  EXPECT_EQ(first[1].action, UtkinectAction::kStandUp);  // "standUp :" with a space
  EXPECT_EQ(first[1].start_frame, 30);
  EXPECT_EQ(labels.intervals.at("s01_e02").size(), 1u);
  ASSERT_EQ(labels.missing.size(), 2u + 9u);
  EXPECT_EQ(labels.missing[0], "s01_e01 sitDown (NaN)");
  EXPECT_EQ(labels.missing[1], "s01_e01 clapHands (absent)");
  EXPECT_EQ(labels.missing[2], "s01_e02 sitDown (absent)");
}

TEST(UtkinectLabels, RejectsMalformedLinesNamingFileLineAndField) {
  auto check = [](const std::string& name,
                  const std::string& content,
                  std::initializer_list<std::string> parts) {
    const std::string path = bcm::testing::WriteTempFile(name, content);
    ExpectParseError([&] { (void)ReadUtkinectLabels(path); }, parts);
  };
  check("unknown.txt", "s01_e01\njump: 1 2\n", {":2", "action", "'jump'", "known: walk"});
  check("twice.txt", "s01_e01\nwalk: 1 2\nwalk: 3 4\n", {":3", "appears twice"});
  check("order.txt", "s01_e01\nwalk: 5 2\n", {":2", "end_frame", "start_frame <= end_frame"});
  check("columns.txt", "s01_e01\nwalk: 5\n", {":2", "got 1 numbers"});
  check("number.txt", "s01_e01\nwalk: 5 x7\n", {":2", "end_frame", "'x7'"});
  check("before.txt", "walk: 1 2\n", {":1", "before any sequence"});
  check("name.txt", "sequence one\n", {":1", "neither a sequence name"});
  check("badname.txt", "s1_e1\n", {":1", "sequence", "not a sequence name"});
  check("dup.txt", "s01_e01\nwalk: 1 2\ns01_e01\n", {":3", "appears twice"});
  check("empty.txt", "", {"no sequence"});
  EXPECT_THROW((void)ReadUtkinectLabels(bcm::testing::TempDir()), InputError);
}

TEST(UtkinectReader, ReportsSequencesWithoutLabelsAndIntervalsWithoutFrames) {
  const std::string dir = bcm::testing::TempDir();
  bcm::testing::WriteTempFile("joints_s01_e01.txt", JointsLine(10) + JointsLine(20));
  bcm::testing::WriteTempFile("joints_s02_e01.txt", JointsLine(10));
  bcm::testing::WriteTempFile("README", "not a joints file\n");
  bcm::testing::WriteTempFile("actionLabel.txt", "s01_e01\nwalk: 10 15\ncarry: 30 40\n");
  const UtkinectDataset data = LoadUtkinect(dir);
  ASSERT_EQ(data.sequences.size(), 2u);
  EXPECT_EQ(data.sequences[0].intervals.size(), 2u);
  EXPECT_TRUE(data.sequences[1].intervals.empty());
  ASSERT_EQ(data.summary.sequences_without_labels.size(), 1u);
  EXPECT_EQ(data.summary.sequences_without_labels[0], "s02_e01");
  ASSERT_EQ(data.summary.empty_intervals.size(), 1u);
  EXPECT_EQ(data.summary.empty_intervals[0], "s01_e01 carry");
  EXPECT_EQ(data.summary.missing_labels.size(), 8u);
  EXPECT_EQ(data.summary.frames, 3);
  EXPECT_NE(data.summary.BriefReport().find("2 sequences"), std::string::npos);
}

}  // namespace
}  // namespace bcm::evaluation
