#include "bcm/evaluation/datasets/carmen_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

// A FLASER line with n beams all at `range`, timestamp t.
std::string Flaser(int n, double t, double range = 1.5, const std::string& range_token = "") {
  std::ostringstream out;
  out << "FLASER " << n;
  for (int i = 0; i < n; ++i) {
    if (!range_token.empty() && i == 7) {
      out << " " << range_token;
    } else {
      out << " " << range;
    }
  }
  out << " 10.0 20.0 0.5 1.0 2.0 0.25 " << t << " host " << t;
  return out.str();
}

std::string Odom(double x, double t) {
  std::ostringstream out;
  out << "ODOM " << x << " 0.0 0.1 0.3 0.0 0.0 " << t << " host " << t;
  return out.str();
}

std::string Join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// Expects a ParseError at `line`, `field`, whose message contains `text`.
void ExpectParseError(const std::string& path,
                      const CarmenReader::Options& options,
                      std::size_t line,
                      const std::string& field,
                      const std::string& text) {
  try {
    (void)CarmenReader(options).Read(path);
    FAIL() << "no ParseError for " << path;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(CarmenReader, DefaultOptionsAreValid) {
  std::string why;
  EXPECT_TRUE(CarmenReader::Options().IsValid(&why)) << why;
}

TEST(CarmenReader, RejectsEachBadOption) {
  auto expect_bad = [](CarmenReader::Options o, const std::string& field) {
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(CarmenReader{o}, std::invalid_argument);
  };
  CarmenReader::Options o;
  o.min_range_m = -0.1;
  expect_bad(o, "min_range_m");
  o = {};
  o.min_range_m = std::numeric_limits<double>::quiet_NaN();
  expect_bad(o, "min_range_m");
  o = {};
  o.max_range_m = 0.005;  // below min_range_m
  expect_bad(o, "max_range_m");
  o = {};
  o.max_range_m = std::numeric_limits<double>::infinity();
  expect_bad(o, "max_range_m");
  o = {};
  o.max_skip_messages = -1;
  expect_bad(o, "max_skip_messages");
}

TEST(CarmenReader, SkipReasonNamesRoundTrip) {
  for (int i = 0; i < kNumCarmenSkipReasons; ++i) {
    const auto reason = static_cast<CarmenSkipReason>(i);
    EXPECT_EQ(CarmenSkipReasonFromString(ToString(reason)), reason);
  }
  EXPECT_THROW(CarmenSkipReasonFromString("no_such_reason"), InputError);
}

TEST(CarmenReader, BeamIncrementFollowsTheBeamCount) {
  EXPECT_DOUBLE_EQ(CarmenBeamIncrement(180), M_PI / 180);
  EXPECT_DOUBLE_EQ(CarmenBeamIncrement(181), M_PI / 180);
  EXPECT_DOUBLE_EQ(CarmenBeamIncrement(360), M_PI / 360);
  EXPECT_DOUBLE_EQ(CarmenBeamIncrement(361), M_PI / 360);
  EXPECT_THROW(CarmenBeamIncrement(179), InputError);
}

TEST(CarmenReader, ParsesRecordsPairsOdometryAndKeepsTheReferenceApart) {
  const std::string path =
      testing::WriteTempFile("small.log",
                             Join({"# a comment with a synthetic clock, 0.01 s per line",
                                   "PARAM robot_frontlaser_offset 0.0 nohost 0",
                                   Odom(0.5, 1.0),
                                   Odom(0.6, 1.0),  // repeated timestamp: allowed
                                   Flaser(181, 1.0, 60.0),
                                   "NEFF 30",
                                   "",
                                   Odom(0.7, 1.1),
                                   Flaser(181, 1.2, 2.0)}));
  const CarmenLog log = CarmenReader().Read(path);
  ASSERT_EQ(log.scans.size(), 2u);
  ASSERT_EQ(log.odometry.size(), 3u);
  EXPECT_TRUE(log.synthetic_clock);
  ASSERT_EQ(log.comments.size(), 1u);
  EXPECT_EQ(log.comments[0], " a comment with a synthetic clock, 0.01 s per line");

  const CarmenScan& s = log.scans[0];
  EXPECT_EQ(s.line, 5u);
  EXPECT_EQ(s.odometry_before, 2u);
  EXPECT_EQ(log.scans[1].odometry_before, 3u);
  EXPECT_EQ(s.scan.ranges_m.size(), 181u);
  EXPECT_DOUBLE_EQ(s.scan.t, 1.0);
  EXPECT_DOUBLE_EQ(s.logger_t_s, 1.0);
  EXPECT_EQ(s.host, "host");
  EXPECT_DOUBLE_EQ(s.scan.angle_min_rad, -M_PI / 2);
  EXPECT_NEAR(s.scan.BeamAngle(180), M_PI / 2, 1e-12);
  // Raw odometry and the reference come from their own fields.
  EXPECT_EQ(s.T_odom_base, estimation::Pose2(1.0, 2.0, 0.25));
  EXPECT_EQ(s.reference_T_world_base, estimation::Pose2(10.0, 20.0, 0.5));
  // 60 m is above the default max range 50 m: no return, value kept.
  EXPECT_DOUBLE_EQ(s.scan.ranges_m[0], 60.0);
  EXPECT_FALSE(s.scan.IsReturn(0));
  EXPECT_TRUE(log.scans[1].scan.IsReturn(0));

  const CarmenOdometry& o = log.odometry[2];
  EXPECT_EQ(o.line, 8u);
  EXPECT_EQ(o.T_odom_base, estimation::Pose2(0.7, 0.0, 0.1));
  EXPECT_DOUBLE_EQ(o.tv_mps, 0.3);
  EXPECT_DOUBLE_EQ(o.t, 1.1);

  const CarmenReadSummary& sum = log.summary;
  EXPECT_EQ(sum.lines, 9u);
  EXPECT_EQ(sum.scans, 2u);
  EXPECT_EQ(sum.odometry, 3u);
  EXPECT_EQ(sum.comments, 1u);
  EXPECT_EQ(sum.blank_lines, 1u);
  EXPECT_EQ(sum.ignored_by_kind.at("PARAM"), 1u);
  EXPECT_EQ(sum.ignored_by_kind.at("NEFF"), 1u);
  EXPECT_EQ(sum.skipped(), 0u);
  EXPECT_EQ(sum.no_return_beams, 181u);
  EXPECT_EQ(sum.beams_per_scan, 181);
  EXPECT_DOUBLE_EQ(sum.max_reading_m, 60.0);
  EXPECT_NE(sum.BriefReport().find("2 scans (181 beams)"), std::string::npos) << sum.BriefReport();
}

TEST(CarmenReader, MaxRangeIsConfigurable) {
  const std::string path = testing::WriteTempFile("range.log", Join({Flaser(180, 1.0, 30.0)}));
  CarmenReader::Options options;
  options.max_range_m = 30.0;
  const CarmenLog log = CarmenReader(options).Read(path);
  EXPECT_DOUBLE_EQ(log.scans[0].scan.range_max_m, 30.0);
  EXPECT_FALSE(log.scans[0].scan.IsReturn(0));  // at the max: no return
  EXPECT_EQ(log.summary.no_return_beams, 180u);
  options.max_range_m = 30.5;
  EXPECT_TRUE(CarmenReader(options).Read(path).scans[0].scan.IsReturn(0));
}

TEST(CarmenReader, ReadsRearLaserSeparately) {
  std::string rear = Flaser(361, 2.0);
  rear.replace(0, 6, "RLASER");
  const std::string path =
      testing::WriteTempFile("rear.log", Join({Flaser(180, 1.0), rear, Flaser(180, 3.0)}));
  const CarmenLog log = CarmenReader().Read(path);
  EXPECT_EQ(log.scans.size(), 2u);
  ASSERT_EQ(log.rear_scans.size(), 1u);
  EXPECT_EQ(log.rear_scans[0].scan.ranges_m.size(), 361u);  // its own beam count
  CarmenReader::Options options;
  options.read_rear_laser = false;
  const CarmenLog without = CarmenReader(options).Read(path);
  EXPECT_TRUE(without.rear_scans.empty());
  EXPECT_EQ(without.summary.ignored_by_kind.at("RLASER"), 1u);
}

struct BadCase {
  std::string name;
  std::vector<std::string> lines;
  std::size_t line;
  std::string field;
  std::string text;
  CarmenSkipReason reason;
};

std::vector<BadCase> BadCases() {
  std::string short_line = Flaser(180, 2.0);
  short_line.resize(short_line.size() / 2);
  std::string short_odom = Odom(0.1, 3.0);
  short_odom.resize(20);
  return {
      {"wrong_count",
       {Flaser(180, 1.0), Flaser(180, 2.0) + " extra", Flaser(180, 3.0)},
       2,
       "",
       "needs 191 tokens, found 192",
       CarmenSkipReason::kWrongTokenCount},
      {"bad_n",
       {Flaser(180, 1.0), Flaser(180, 2.0).replace(7, 3, "179"), Flaser(180, 3.0)},
       2,
       "n",
       "not one of 180, 181, 360, 361",
       CarmenSkipReason::kUnsupportedBeamCount},
      {"n_changes",
       {Flaser(180, 1.0), Flaser(360, 2.0), Flaser(180, 3.0)},
       2,
       "n",
       "beam count changes mid-log: n = 360, but the first FLASER (line 1) has 180",
       CarmenSkipReason::kBeamCountChanged},
      {"nan_range",
       {Flaser(180, 1.0), Flaser(180, 2.0, 1.5, "nan"), Flaser(180, 3.0)},
       2,
       "r_8",
       "'nan'",
       CarmenSkipReason::kBadNumber},
      {"inf_range",
       {Flaser(180, 1.0), Flaser(180, 2.0, 1.5, "inf"), Flaser(180, 3.0)},
       2,
       "r_8",
       "infinite",
       CarmenSkipReason::kBadNumber},
      {"text_range",
       {Flaser(180, 1.0), Flaser(180, 2.0, 1.5, "1.2x"), Flaser(180, 3.0)},
       2,
       "r_8",
       "not a number",
       CarmenSkipReason::kBadNumber},
      {"negative_range",
       {Flaser(180, 1.0), Flaser(180, 2.0, 1.5, "-0.5"), Flaser(180, 3.0)},
       2,
       "r_8",
       "negative",
       CarmenSkipReason::kNegativeRange},
      {"text_odom",
       {Flaser(180, 1.0), "ODOM 0.1 zero 0.1 0 0 0 1.5 host 1.5", Flaser(180, 3.0)},
       2,
       "y",
       "not a number",
       CarmenSkipReason::kBadNumber},
      {"scan_time_backwards",
       {Flaser(180, 1.0), Flaser(180, 0.5), Flaser(180, 3.0)},
       2,
       "t",
       "time goes backwards",
       CarmenSkipReason::kTimeBackwards},
      {"odom_time_backwards",
       {Odom(0.1, 1.0), Flaser(180, 1.0), Odom(0.2, 0.9), Flaser(180, 3.0)},
       3,
       "t",
       "ODOM t = 0.9 is before t = 1",
       CarmenSkipReason::kTimeBackwards},
      {"truncated_scan",
       {Flaser(180, 1.0), Flaser(180, 1.5), short_line},
       3,
       "",
       "the last line of the file is truncated",
       CarmenSkipReason::kTruncatedLastLine},
      {"truncated_odom",
       {Flaser(180, 1.0), Flaser(180, 1.5), short_odom},
       3,
       "",
       "ODOM needs 10 tokens, found 5 (the last line of the file is truncated)",
       CarmenSkipReason::kTruncatedLastLine},
      {"unknown_kind",
       {Flaser(180, 1.0), "GARBAGE 1 2 3", Flaser(180, 3.0)},
       2,
       "kind",
       "unknown message kind 'GARBAGE'",
       CarmenSkipReason::kUnknownKind},
  };
}

TEST(CarmenReader, StrictModeThrowsAtTheBadLineAndField) {
  for (const BadCase& c : BadCases()) {
    SCOPED_TRACE(c.name);
    const std::string path = testing::WriteTempFile(c.name + ".log", Join(c.lines));
    ExpectParseError(path, CarmenReader::Options(), c.line, c.field, c.text);
  }
}

TEST(CarmenReader, LenientModeSkipsAndCountsEachBadLine) {
  CarmenReader::Options options;
  options.lenient = true;
  for (const BadCase& c : BadCases()) {
    SCOPED_TRACE(c.name);
    const std::string path = testing::WriteTempFile(c.name + ".log", Join(c.lines));
    const CarmenLog log = CarmenReader(options).Read(path);
    EXPECT_EQ(log.summary.skipped(), 1u) << log.summary.BriefReport();
    EXPECT_EQ(log.summary.skipped(c.reason), 1u) << log.summary.BriefReport();
    ASSERT_EQ(log.summary.skip_messages.size(), 1u);
    EXPECT_NE(log.summary.skip_messages[0].find(c.text), std::string::npos);
    // Every line that is not bad is kept.
    std::size_t good_scans = 0;
    for (const auto& l : c.lines) good_scans += l.rfind("FLASER", 0) == 0 ? 1 : 0;
    const bool bad_is_scan = c.lines[c.line - 1].rfind("FLASER", 0) == 0;
    EXPECT_EQ(log.scans.size(), good_scans - (bad_is_scan ? 1 : 0));
    for (const auto& s : log.scans) EXPECT_NE(s.line, c.line);
  }
}

TEST(CarmenReader, SkipMessagesAreCapped) {
  CarmenReader::Options options;
  options.lenient = true;
  options.max_skip_messages = 2;
  std::vector<std::string> lines = {Flaser(180, 1.0)};
  for (int i = 0; i < 5; ++i) lines.push_back("FLASER 99");
  const CarmenLog log = CarmenReader(options).Read(testing::WriteTempFile("many.log", Join(lines)));
  EXPECT_EQ(log.summary.skipped(CarmenSkipReason::kUnsupportedBeamCount), 5u);
  EXPECT_EQ(log.summary.skip_messages.size(), 2u);
}

TEST(CarmenReader, TimeRegressionsCanBeKeptAndCounted) {
  const std::string path = testing::WriteTempFile(
      "regress.log",
      Join({Odom(0.0, 1.0), Flaser(180, 1.0), Odom(0.1, 0.8), Flaser(180, 0.9), Flaser(180, 2.0)}));
  CarmenReader::Options options;
  options.allow_time_regressions = true;
  const CarmenLog log = CarmenReader(options).Read(path);
  ASSERT_EQ(log.scans.size(), 3u);  // file order kept
  EXPECT_DOUBLE_EQ(log.scans[1].scan.t, 0.9);
  EXPECT_EQ(log.summary.scan_time_regressions, 1u);
  EXPECT_EQ(log.summary.odometry_time_regressions, 1u);
  EXPECT_EQ(log.summary.skipped(), 0u);
}

TEST(CarmenReader, RefusesEmptyFilesDirectoriesAndMissingFiles) {
  const std::string empty = testing::WriteTempFile("empty.log", "");
  ExpectParseError(empty, CarmenReader::Options(), 0, "", "empty file");
  const std::string no_scans =
      testing::WriteTempFile("no_scans.log", Join({"# only", Odom(0.0, 1.0)}));
  ExpectParseError(no_scans, CarmenReader::Options(), 0, "", "no FLASER or RLASER scan");
  // Lenient mode with every scan bad is still an error, naming the skips.
  CarmenReader::Options lenient;
  lenient.lenient = true;
  const std::string all_bad =
      testing::WriteTempFile("all_bad.log", Join({"FLASER 99", "FLASER 98"}));
  ExpectParseError(all_bad, lenient, 0, "", "(2 skipped)");

  const std::string dir = testing::TempDir();
  try {
    (void)CarmenReader().Read(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
  const std::string missing = dir + "/no_such.log.gz";
  try {
    (void)CarmenReader().Read(missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

TEST(CarmenReader, RefusesATruncatedGzipFileInBothModes) {
  // The first 40 kB of a real compressed log: the gzip stream ends early.
  std::ifstream in(testing::SharedData("slam/radish/aces-corrected.log.gz"), std::ios::binary);
  ASSERT_TRUE(in.good());
  std::string bytes(40000, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const std::string path = testing::WriteTempFile("cut.log.gz", bytes);
  EXPECT_THROW((void)CarmenReader().Read(path), ParseError);
  CarmenReader::Options lenient;
  lenient.lenient = true;
  EXPECT_THROW((void)CarmenReader(lenient).Read(path), ParseError);
}

// Reads a real log into *out and checks what every real log must satisfy.
void ReadAndCheckRealLog(const std::string& relative,
                         std::size_t expected_scans,
                         int expected_beams,
                         bool allow_time_regressions,
                         CarmenLog* out) {
  CarmenReader::Options options;
  options.allow_time_regressions = allow_time_regressions;
  *out = CarmenReader(options).Read(testing::SharedData(relative));
  const CarmenLog& log = *out;
  const CarmenReadSummary& s = log.summary;
  EXPECT_EQ(log.scans.size(), expected_scans) << relative << ": " << s.BriefReport();
  EXPECT_EQ(s.scans, expected_scans);
  EXPECT_EQ(s.skipped(), 0u) << s.BriefReport();
  EXPECT_EQ(s.beams_per_scan, expected_beams);
  const double increment =
      expected_beams % 2 == 0 ? M_PI / expected_beams : M_PI / (expected_beams - 1);
  std::size_t backwards = 0;
  for (std::size_t k = 0; k < log.scans.size(); ++k) {
    const CarmenScan& scan = log.scans[k];
    ASSERT_EQ(scan.scan.ranges_m.size(), static_cast<std::size_t>(expected_beams));
    ASSERT_DOUBLE_EQ(scan.scan.angle_min_rad, -M_PI / 2);
    ASSERT_DOUBLE_EQ(scan.scan.angle_increment_rad, increment);
    ASSERT_NO_THROW(ValidateScan(scan.scan, relative));
    ASSERT_TRUE(scan.T_odom_base.IsFinite());
    if (k > 0 && scan.scan.t < log.scans[k - 1].scan.t) ++backwards;
    // In these logs the FLASER raw odometry is the last ODOM record before
    // the scan (file-order pairing).
    if (scan.odometry_before > 0) {
      const estimation::Pose2& odom = log.odometry[scan.odometry_before - 1].T_odom_base;
      ASSERT_NEAR((odom.translation() - scan.T_odom_base.translation()).norm(), 0.0, 1e-9)
          << relative << " line " << scan.line;
      ASSERT_NEAR(estimation::WrapAngle(odom.theta() - scan.T_odom_base.theta()), 0.0, 1e-9);
    }
  }
  EXPECT_EQ(backwards, s.scan_time_regressions);
}

TEST(CarmenReaderRealData, IntelAbsoluteTimeLogHas910ScansOf180Beams) {
  CarmenLog log;
  ReadAndCheckRealLog("slam/intel/intel_910_flaser_abs_time.log", 910, 180, false, &log);
  EXPECT_EQ(log.summary.comments, 3u);
  EXPECT_TRUE(log.odometry.empty());
  EXPECT_EQ(log.summary.scan_time_regressions, 0u);
  EXPECT_GT(log.scans.front().scan.t, 9.7e8);  // absolute time
  EXPECT_EQ(log.summary.no_return_beams, 4172u);
  EXPECT_DOUBLE_EQ(log.summary.max_reading_m, 81.83);
  // The raw odometry and the reference are different trajectories.
  const auto& last = log.scans.back();
  EXPECT_GT((last.T_odom_base.translation() - last.reference_T_world_base.translation()).norm(),
            0.5);
}

struct RadishLog {
  const char* name;
  std::size_t scans;
  int beams;
  std::size_t odometry;
  bool synthetic_clock;
  std::size_t no_return_beams;  // at or above the default 50 m
};

class CarmenReaderRadish : public ::testing::TestWithParam<RadishLog> {};

TEST_P(CarmenReaderRadish, LogHasItsScanCountAndGeometry) {
  const RadishLog& e = GetParam();
  std::string file = e.name;  // test names cannot hold '-'
  std::replace(file.begin(), file.end(), '_', '-');
  CarmenLog log;
  ReadAndCheckRealLog("slam/radish/" + file + "-corrected.log.gz", e.scans, e.beams, false, &log);
  EXPECT_EQ(log.odometry.size(), e.odometry);
  EXPECT_EQ(log.synthetic_clock, e.synthetic_clock);
  EXPECT_EQ(log.summary.ignored_by_kind.at("NEFF"), e.scans);
  EXPECT_EQ(log.summary.scan_time_regressions, 0u);
  EXPECT_EQ(log.summary.odometry_time_regressions, 0u);
  EXPECT_EQ(log.summary.no_return_beams, e.no_return_beams);
}

// Counts from the data README (scans) and from the files themselves.
INSTANTIATE_TEST_SUITE_P(
    RealData,
    CarmenReaderRadish,
    ::testing::Values(RadishLog{"aces", 440, 180, 7374, false, 620},
                      RadishLog{"csail", 406, 361, 1988, true, 3907},
                      RadishLog{"freiburg_079", 4791, 360, 4934, false, 36004},
                      RadishLog{"freiburg_101", 292, 360, 4277, false, 12573},
                      RadishLog{"infinite_corridor", 1941, 180, 16250, true, 4684},
                      RadishLog{"seattle", 241, 361, 19070, false, 707}),
    [](const ::testing::TestParamInfo<RadishLog>& info) { return std::string(info.param.name); });

TEST(CarmenReaderRealData, RadishIntelHasTimeRegressions) {
  const std::string path = testing::SharedData("slam/radish/intel-corrected.log.gz");
  // Strict: the first step back of the ODOM clock (4.8909 -> 4.88503).
  ExpectParseError(path, CarmenReader::Options(), 33, "t", "time goes backwards");
  // Kept in file order and counted: 910 scans, the 4 FLASER and 629 ODOM
  // steps back of the original log's clock.
  CarmenLog log;
  ReadAndCheckRealLog("slam/radish/intel-corrected.log.gz", 910, 180, true, &log);
  EXPECT_EQ(log.odometry.size(), 13631u);
  EXPECT_EQ(log.summary.scan_time_regressions, 4u);
  EXPECT_EQ(log.summary.odometry_time_regressions, 629u);
  EXPECT_EQ(log.summary.ignored_by_kind.at("PARAM"), 2u);
  EXPECT_EQ(log.summary.no_return_beams, 4172u);
}

}  // namespace
}  // namespace bcm::evaluation
