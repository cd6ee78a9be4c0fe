#include "bcm/evaluation/datasets/leg_tracker_reader.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

// A 4-beam scan line: stamp, frame "laser", -1.0 rad, 0.5 rad steps, [0.1, 10] m.
std::string ScanLine(double stamp, const std::string& ranges = "1 2 3 4") {
  return std::to_string(stamp) + " laser -1.0 0.5 0.1 10 4 " + ranges;
}

void ExpectParseError(const std::string& path,
                      bool scans,
                      const LegTrackerReader::Options& options,
                      std::size_t line,
                      const std::string& field,
                      const std::string& text) {
  try {
    LegTrackerReader reader(options);
    if (scans) {
      (void)reader.ReadScans(path);
    } else {
      (void)reader.ReadLegs(path);
    }
    FAIL() << "no ParseError for " << path;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(LegTrackerReader, DefaultOptionsAreValid) {
  std::string why;
  EXPECT_TRUE(LegTrackerReader::Options().IsValid(&why)) << why;
  LegTrackerReader::Options bad;
  bad.max_skip_messages = -1;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_skip_messages"), std::string::npos) << why;
  EXPECT_THROW(LegTrackerReader{bad}, std::invalid_argument);
}

TEST(LegTrackerReader, SkipReasonNamesRoundTrip) {
  for (int i = 0; i < kNumLegTrackerSkipReasons; ++i) {
    const auto reason = static_cast<LegTrackerSkipReason>(i);
    EXPECT_EQ(LegTrackerSkipReasonFromString(ToString(reason)), reason);
  }
  EXPECT_THROW(LegTrackerSkipReasonFromString("bogus"), InputError);
}

TEST(LegTrackerReader, ParsesScansAndMapsSpecialReadings) {
  const std::string path =
      testing::WriteTempFile("scans.txt",
                             "# stamp frame ...\n" + ScanLine(100.0, "inf 0.05 -inf 12") + "\n\n" +
                                 ScanLine(100.1, "1.5 2.5 3.5 4.5") + "\n");
  const LegTrackerScans scans = LegTrackerReader().ReadScans(path);
  ASSERT_EQ(scans.scans.size(), 2u);
  const LegTrackerScan& s = scans.scans[0];
  EXPECT_EQ(s.frame, "laser");
  EXPECT_EQ(s.line, 2u);
  EXPECT_EQ(s.record, 0u);
  EXPECT_EQ(scans.scans[1].record, 1u);
  EXPECT_DOUBLE_EQ(s.scan.t, 100.0);
  EXPECT_DOUBLE_EQ(s.scan.angle_min_rad, -1.0);
  EXPECT_DOUBLE_EQ(s.scan.BeamAngle(3), 0.5);
  EXPECT_DOUBLE_EQ(s.scan.range_min_m, 0.1);
  EXPECT_DOUBLE_EQ(s.scan.range_max_m, 10.0);
  // inf -> range_max (no return); 0.05 below min (invalid); -inf -> 0
  // (invalid); 12 at/above max (no return, kept as read).
  EXPECT_DOUBLE_EQ(s.scan.ranges_m[0], 10.0);
  EXPECT_DOUBLE_EQ(s.scan.ranges_m[2], 0.0);
  EXPECT_DOUBLE_EQ(s.scan.ranges_m[3], 12.0);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(s.scan.IsReturn(i)) << i;
  EXPECT_TRUE(scans.scans[1].scan.IsReturn(0));
  EXPECT_NO_THROW(ValidateScan(s.scan, path));
  const LegTrackerReadSummary& sum = scans.summary;
  EXPECT_EQ(sum.inf_beams, 1u);
  EXPECT_EQ(sum.minus_inf_beams, 1u);
  EXPECT_EQ(sum.below_min_beams, 1u);
  EXPECT_EQ(sum.at_or_above_max_beams, 1u);
  EXPECT_EQ(sum.nan_beams, 0u);
  EXPECT_EQ(sum.comments, 1u);
  EXPECT_EQ(sum.blank_lines, 1u);
  EXPECT_EQ(sum.kept, 2u);
  EXPECT_NE(sum.BriefReport().find("2 kept of 2 records"), std::string::npos);
}

TEST(LegTrackerReader, NanIsRefusedUnlessAskedFor) {
  const std::string path =
      testing::WriteTempFile("nan.txt", ScanLine(1.0) + "\n" + ScanLine(2.0, "1 nan 3 4") + "\n");
  ExpectParseError(path, true, LegTrackerReader::Options(), 2, "r_1", "is NaN");
  LegTrackerReader::Options options;
  options.nan_as_invalid = true;
  const LegTrackerScans scans = LegTrackerReader(options).ReadScans(path);
  EXPECT_EQ(scans.summary.nan_beams, 1u);
  EXPECT_DOUBLE_EQ(scans.scans[1].scan.ranges_m[1], 0.0);
  EXPECT_FALSE(scans.scans[1].scan.IsReturn(1));
  // With range_min 0 an invalid reading has no representation.
  const std::string zero_min =
      testing::WriteTempFile("zero_min.txt", "1.0 laser -1.0 0.5 0 10 2 1 nan\n");
  ExpectParseError(zero_min, true, options, 1, "r_1", "range_min is 0");
}

TEST(LegTrackerReader, BadScanLinesThrowOrAreSkipped) {
  struct Case {
    std::string bad;
    std::string field;
    std::string text;
    LegTrackerSkipReason reason;
  };
  const Case cases[] = {
      {ScanLine(2.0, "1 2 3"),
       "",
       "needs 11 tokens, found 10",
       LegTrackerSkipReason::kWrongTokenCount},
      {"2.0 laser -1.0", "", "at least 7 tokens", LegTrackerSkipReason::kWrongTokenCount},
      {ScanLine(2.0, "1 2 x 4"), "r_2", "not a number", LegTrackerSkipReason::kBadNumber},
      {ScanLine(2.0, "1 2 3 -4"), "r_3", "negative", LegTrackerSkipReason::kNegativeRange},
      {"2.0 laser -1.0 0 0.1 10 4 1 2 3 4",
       "angle_increment",
       "> 0",
       LegTrackerSkipReason::kBadGeometry},
      {"2.0 laser -1.0 0.5 10 1 4 1 2 3 4",
       "range_min",
       "range limits",
       LegTrackerSkipReason::kBadGeometry},
      {"2.0 laser -1.0 0.5 0.1 10 0", "n", "n = 0 < 1", LegTrackerSkipReason::kBadGeometry},
      {"2.0 other -1.0 0.5 0.1 10 4 1 2 3 4",
       "frame",
       "geometry changes",
       LegTrackerSkipReason::kGeometryChanged},
      {"2.0 laser -1.0 0.5 0.1 10 3 1 2 3",
       "n",
       "geometry changes",
       LegTrackerSkipReason::kGeometryChanged},
      {"2.0 laser -1.0 0.5 0.1 11 4 1 2 3 4",
       "range_max",
       "geometry changes",
       LegTrackerSkipReason::kGeometryChanged},
      {ScanLine(0.5), "stamp", "time goes backwards", LegTrackerSkipReason::kTimeBackwards},
      {"nan laser -1.0 0.5 0.1 10 4 1 2 3 4", "stamp", "NaN", LegTrackerSkipReason::kBadNumber},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.bad);
    const std::string path = testing::WriteTempFile(
        "bad_scans.txt", ScanLine(1.0) + "\n" + c.bad + "\n" + ScanLine(3.0) + "\n");
    ExpectParseError(path, true, LegTrackerReader::Options(), 2, c.field, c.text);
    LegTrackerReader::Options lenient;
    lenient.lenient = true;
    const LegTrackerScans scans = LegTrackerReader(lenient).ReadScans(path);
    ASSERT_EQ(scans.scans.size(), 2u);
    EXPECT_EQ(scans.scans[1].record, 2u);  // the skipped line keeps its record
    EXPECT_EQ(scans.summary.records, 3u);
    EXPECT_EQ(scans.summary.skipped(), 1u);
    EXPECT_EQ(scans.summary.skipped(c.reason), 1u) << scans.summary.BriefReport();
    ASSERT_EQ(scans.summary.skip_messages.size(), 1u);
  }
}

TEST(LegTrackerReader, ParsesLegsAndRefusesBadLegLines) {
  const std::string path = testing::WriteTempFile(
      "legs.txt", "# frame n x1 y1 ..\nlaser 2 1.0 -0.5 2.0 0.25\nlaser 0\n");
  const LegTrackerLegsFile legs = LegTrackerReader().ReadLegs(path);
  ASSERT_EQ(legs.lines.size(), 2u);
  ASSERT_EQ(legs.lines[0].legs_m.size(), 2u);
  EXPECT_EQ(legs.lines[0].legs_m[1], Eigen::Vector2d(2.0, 0.25));
  EXPECT_TRUE(legs.lines[1].legs_m.empty());
  EXPECT_EQ(legs.summary.legs, 2u);

  struct Case {
    std::string bad;
    std::string field;
    std::string text;
  };
  const Case cases[] = {
      {"laser 2 1.0 -0.5 2.0", "", "needs 6 tokens, found 5"},
      {"laser", "", "at least 2 tokens"},
      {"laser two 1 1", "n", "not an integer"},
      {"laser -1", "n", "< 0"},
      {"laser 1 1.0 inf", "y_1", "infinite"},
      {"laser 1 nan 1.0", "x_1", "NaN"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.bad);
    const std::string bad_path = testing::WriteTempFile("bad_legs.txt", "laser 0\n" + c.bad + "\n");
    ExpectParseError(bad_path, false, LegTrackerReader::Options(), 2, c.field, c.text);
    LegTrackerReader::Options lenient;
    lenient.lenient = true;
    const LegTrackerLegsFile skipped = LegTrackerReader(lenient).ReadLegs(bad_path);
    EXPECT_EQ(skipped.lines.size(), 1u);
    EXPECT_EQ(skipped.summary.skipped(), 1u);
  }
}

TEST(LegTrackerReader, RefusesEmptyFilesDirectoriesAndMissingFiles) {
  const LegTrackerReader::Options defaults;
  const std::string empty = testing::WriteTempFile("empty.txt", "");
  ExpectParseError(empty, true, defaults, 0, "", "empty file");
  ExpectParseError(empty, false, defaults, 0, "", "empty file");
  const std::string comments = testing::WriteTempFile("comments.txt", "# header only\n");
  ExpectParseError(comments, true, defaults, 0, "", "no scans in 1 lines");
  ExpectParseError(comments, false, defaults, 0, "", "no leg lines in 1 lines");
  const std::string dir = testing::TempDir();
  for (const std::string& path : {dir, dir + "/missing_scans.txt"}) {
    try {
      (void)LegTrackerReader().ReadScans(path);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)LegTrackerReader().ReadLegs(path), InputError);
  }
}

TEST(PairScansWithLegs, PairsByRecordAndChecksCountsAndFrames) {
  const std::string scans_path = testing::WriteTempFile(
      "p_scans.txt",
      ScanLine(1.0) + "\n" + ScanLine(2.0, "1 2 bad 4") + "\n" + ScanLine(3.0) + "\n");
  const std::string legs_path =
      testing::WriteTempFile("p_legs.txt", "laser 1 1 1\nlaser 1 2 2\nlaser 1 3 3\n");
  LegTrackerReader::Options lenient;
  lenient.lenient = true;
  const LegTrackerScans scans = LegTrackerReader(lenient).ReadScans(scans_path);
  const LegTrackerLegsFile legs = LegTrackerReader().ReadLegs(legs_path);
  const LegPairing pairing = PairScansWithLegs(scans, legs);
  ASSERT_EQ(pairing.scans.size(), 2u);
  EXPECT_EQ(pairing.unpaired, 1u);
  // The skipped middle scan does not shift the pairing: scan 3 gets leg 3.
  EXPECT_DOUBLE_EQ(pairing.scans[1].scan.t, 3.0);
  EXPECT_EQ(pairing.scans[1].legs_m[0], Eigen::Vector2d(3, 3));

  const std::string short_legs = testing::WriteTempFile("short_legs.txt", "laser 0\nlaser 0\n");
  try {
    (void)PairScansWithLegs(scans, LegTrackerReader().ReadLegs(short_legs));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(scans_path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(short_legs), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3 scan lines"), std::string::npos) << e.what();
  }
  const std::string other_frame =
      testing::WriteTempFile("frame_legs.txt", "laser 0\nlaser 0\nfront 0\n");
  try {
    (void)PairScansWithLegs(scans, LegTrackerReader().ReadLegs(other_frame));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 'laser'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(other_frame + "':3"), std::string::npos) << e.what();
  }
}

TEST(LegTrackerReaderRealData, PositiveFilesPairWithTheirLegs) {
  struct Expected {
    int id;
    std::size_t scans;
    std::size_t legs;
    std::size_t minus_inf;
  };
  const Expected expected[] = {
      {1, 197, 324, 145}, {2, 83, 116, 54}, {3, 175, 309, 177}, {4, 295, 415, 256}};
  std::size_t total_legs = 0;
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.id);
    const std::string base = "people/leg_tracker/positive_" + std::to_string(e.id) + "_extracted_";
    const LegTrackerScans scans =
        LegTrackerReader().ReadScans(testing::SharedData(base + "scans.txt"));
    const LegTrackerLegsFile legs =
        LegTrackerReader().ReadLegs(testing::SharedData(base + "legs.txt"));
    EXPECT_EQ(scans.scans.size(), e.scans);
    EXPECT_EQ(legs.lines.size(), e.scans);
    EXPECT_EQ(legs.summary.legs, e.legs);
    EXPECT_EQ(scans.summary.minus_inf_beams, e.minus_inf);
    EXPECT_EQ(scans.summary.nan_beams, 0u);
    const LegPairing pairing = PairScansWithLegs(scans, legs);
    ASSERT_EQ(pairing.scans.size(), e.scans);
    EXPECT_EQ(pairing.unpaired, 0u);
    for (const LabeledLegScan& s : pairing.scans) {
      ASSERT_EQ(s.frame, "right_laser");
      ASSERT_EQ(s.scan.ranges_m.size(), 768u);
      ASSERT_NEAR(s.scan.angle_min_rad, -2.3561945, 1e-9);
      ASSERT_NO_THROW(ValidateScan(s.scan, base));
      ASSERT_GE(s.legs_m.size(), 1u);
      // Annotated legs lie within the laser's range.
      for (const Eigen::Vector2d& leg : s.legs_m) ASSERT_LT(leg.norm(), s.scan.range_max_m);
    }
    total_legs += legs.summary.legs;
  }
  EXPECT_EQ(total_legs, 1164u);
}

TEST(LegTrackerReaderRealData, DemoFileHas1265ScansWithNanReadings) {
  const std::string path =
      testing::SharedData("people/leg_tracker/demo_stationary_simple_environment_scans.txt");
  // Strict: its first "nan" reading is refused.
  EXPECT_THROW((void)LegTrackerReader().ReadScans(path), ParseError);
  LegTrackerReader::Options options;
  options.nan_as_invalid = true;
  const LegTrackerScans scans = LegTrackerReader(options).ReadScans(path);
  ASSERT_EQ(scans.scans.size(), 1265u);
  const LegTrackerReadSummary& s = scans.summary;
  EXPECT_EQ(s.skipped(), 0u);
  EXPECT_EQ(s.nan_beams, 4413u);
  EXPECT_EQ(s.inf_beams, 426298u);
  EXPECT_EQ(
      s.inf_beams + s.nan_beams + s.minus_inf_beams + s.below_min_beams + s.at_or_above_max_beams,
      1265u * 512u - 216969u);  // all beams minus the returns
  EXPECT_EQ(scans.scans.front().frame, "laser");
  EXPECT_DOUBLE_EQ(scans.scans.front().scan.range_max_m, 5.6);
  const double duration_s = scans.scans.back().scan.t - scans.scans.front().scan.t;
  EXPECT_NEAR(duration_s, 126.0, 1.0);
  for (std::size_t k = 1; k < scans.scans.size(); ++k) {
    ASSERT_GE(scans.scans[k].scan.t, scans.scans[k - 1].scan.t);
  }
}

}  // namespace
}  // namespace bcm::evaluation
