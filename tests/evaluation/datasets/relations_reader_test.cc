#include "bcm/evaluation/datasets/relations_reader.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/evaluation/datasets/carmen_reader.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

void ExpectParseError(const std::string& path,
                      const RelationsReader::Options& options,
                      std::size_t line,
                      const std::string& field,
                      const std::string& text) {
  try {
    (void)RelationsReader(options).Read(path);
    FAIL() << "no ParseError for " << path;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(RelationsReader, DefaultOptionsAreValid) {
  std::string why;
  EXPECT_TRUE(RelationsReader::Options().IsValid(&why)) << why;
}

TEST(RelationsReader, RejectsEachBadOption) {
  RelationsReader::Options o;
  std::string why;
  o.max_out_of_plane = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_out_of_plane"), std::string::npos) << why;
  EXPECT_THROW(RelationsReader{o}, std::invalid_argument);
  o = {};
  o.max_out_of_plane = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.max_skip_messages = -2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_skip_messages"), std::string::npos) << why;
}

TEST(RelationsReader, SkipReasonNamesRoundTrip) {
  for (int i = 0; i < kNumRelationSkipReasons; ++i) {
    const auto reason = static_cast<RelationSkipReason>(i);
    EXPECT_EQ(RelationSkipReasonFromString(ToString(reason)), reason);
  }
  EXPECT_THROW(RelationSkipReasonFromString("bogus"), InputError);
}

TEST(RelationsReader, ParsesThePlanarRelation) {
  const std::string path =
      testing::WriteTempFile("r.relations",
                             "# comment\n"
                             "10.5 11.5 0.25 -0.5 0 0 0 1.0\n"
                             "\n"
                             "12.0 11.0 1 2 0.000000 0.000000 0.000000 -3.5\n");
  const RelationsFile file = RelationsReader().Read(path);
  ASSERT_EQ(file.relations.size(), 2u);
  EXPECT_DOUBLE_EQ(file.relations[0].t1_s, 10.5);
  EXPECT_DOUBLE_EQ(file.relations[0].t2_s, 11.5);
  EXPECT_EQ(file.relations[0].T_1_2, estimation::Pose2(0.25, -0.5, 1.0));
  EXPECT_EQ(file.relations[0].line, 2u);
  // t1 after t2 is allowed; the angle is wrapped.
  EXPECT_DOUBLE_EQ(file.relations[1].t1_s, 12.0);
  EXPECT_NEAR(file.relations[1].T_1_2.theta(), -3.5 + 2 * M_PI, 1e-12);
  EXPECT_EQ(file.summary.comments, 1u);
  EXPECT_EQ(file.summary.blank_lines, 1u);
  EXPECT_EQ(file.summary.lines, 4u);
  EXPECT_NE(file.summary.BriefReport().find("2 relations"), std::string::npos);
}

TEST(RelationsReader, StrictAndLenientModesOnBadLines) {
  struct Case {
    std::string bad;
    std::string field;
    std::string text;
    RelationSkipReason reason;
  };
  const Case cases[] = {
      {"1 2 0.1 0.2 0 0 0", "", "found 7 tokens", RelationSkipReason::kWrongTokenCount},
      {"1 2 0.1 0.2 0 0 0 0.3 9", "", "found 9 tokens", RelationSkipReason::kWrongTokenCount},
      {"1 2 nan 0.2 0 0 0 0.3", "dx", "NaN", RelationSkipReason::kBadNumber},
      {"1 2 0.1 inf 0 0 0 0.3", "dy", "infinite", RelationSkipReason::kBadNumber},
      {"1 two 0.1 0.2 0 0 0 0.3", "t2", "not a number", RelationSkipReason::kBadNumber},
      {"1 2 0.1 0.2 0.5 0 0 0.3", "dz", "not 0", RelationSkipReason::kOutOfPlane},
      {"1 2 0.1 0.2 0 0 0.01 0.3", "dpitch", "not 0", RelationSkipReason::kOutOfPlane},
      {"2 2 0.1 0.2 0 0 0 0.3", "t2", "two different times", RelationSkipReason::kSameTime},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.bad);
    const std::string path = testing::WriteTempFile(
        "bad.relations", "5 6 0 0 0 0 0 0\n" + c.bad + "\n7 8 0 0 0 0 0 0\n");
    ExpectParseError(path, RelationsReader::Options(), 2, c.field, c.text);
    RelationsReader::Options lenient;
    lenient.lenient = true;
    const RelationsFile file = RelationsReader(lenient).Read(path);
    ASSERT_EQ(file.relations.size(), 2u);
    EXPECT_EQ(file.relations[1].line, 3u);
    EXPECT_EQ(file.summary.skipped(), 1u);
    EXPECT_EQ(file.summary.skipped(c.reason), 1u);
    ASSERT_EQ(file.summary.skip_messages.size(), 1u);
    EXPECT_NE(file.summary.skip_messages[0].find(c.text), std::string::npos);
  }
}

TEST(RelationsReader, OutOfPlaneToleranceIsConfigurable) {
  const std::string path = testing::WriteTempFile("tilt.relations", "1 2 0.1 0.2 0.001 0 0 0.3\n");
  RelationsReader::Options options;
  options.max_out_of_plane = 0.01;
  EXPECT_EQ(RelationsReader(options).Read(path).relations.size(), 1u);
  EXPECT_THROW((void)RelationsReader().Read(path), ParseError);
}

TEST(RelationsReader, RefusesEmptyFilesDirectoriesAndMissingFiles) {
  ExpectParseError(
      testing::WriteTempFile("empty.relations", ""), RelationsReader::Options(), 0, "", "empty");
  ExpectParseError(testing::WriteTempFile("comments.relations", "# nothing\n\n"),
                   RelationsReader::Options(),
                   0,
                   "",
                   "no relation in 2 lines");
  const std::string dir = testing::TempDir();
  try {
    (void)RelationsReader().Read(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos);
  }
  EXPECT_THROW((void)RelationsReader().Read(dir + "/missing.relations"), InputError);
}

std::vector<Relation> Relations(std::initializer_list<std::pair<double, double>> times) {
  std::vector<Relation> out;
  for (const auto& [t1, t2] : times) out.push_back(Relation{t1, t2, estimation::Pose2(), 0});
  return out;
}

TEST(MatchRelationsToScans, MatchesTheNearestScanWithinTolerance) {
  // Unsorted scan times (a clock stepping back) are fine.
  const std::vector<double> scans = {1.0, 2.0, 1.5, 3.0, 3.0015};
  const auto relations = Relations({{1.0004, 2.0},       // both found
                                    {1.5, 3.0006},       // 3.0 is nearer than 3.0015
                                    {1.0, 2.5},          // t2 missing
                                    {0.9, 5.0},          // both missing
                                    {3.0012, 1.4995}});  // 3.0015 nearer; 1.5 found
  const RelationMatching m = MatchRelationsToScans(relations, scans);
  ASSERT_EQ(m.matched.size(), 3u);
  EXPECT_EQ(m.matched[0].relation, 0u);
  EXPECT_EQ(m.matched[0].scan1, 0u);
  EXPECT_EQ(m.matched[0].scan2, 1u);
  EXPECT_EQ(m.matched[1].scan1, 2u);
  EXPECT_EQ(m.matched[1].scan2, 3u);
  EXPECT_EQ(m.matched[2].relation, 4u);
  EXPECT_EQ(m.matched[2].scan1, 4u);
  EXPECT_EQ(m.matched[2].scan2, 2u);
  EXPECT_EQ(m.unmatched, 2u);
  EXPECT_EQ(m.unmatched_t1, 1u);
  EXPECT_EQ(m.unmatched_t2, 2u);
  // A tighter tolerance loses the 0.4 ms and 0.9 ms matches.
  EXPECT_EQ(MatchRelationsToScans(relations, scans, 1e-4).matched.size(), 0u);
}

TEST(MatchRelationsToScans, NoMatchIsANormalResult) {
  const RelationMatching m = MatchRelationsToScans(Relations({{100, 200}}), {1.0, 2.0});
  EXPECT_TRUE(m.matched.empty());
  EXPECT_EQ(m.unmatched, 1u);
  EXPECT_NE(m.BriefReport().find("0 relations matched, 1 unmatched"), std::string::npos);
}

TEST(MatchRelationsToScans, RefusesBadToleranceAndScanTimes) {
  const auto relations = Relations({{1, 2}});
  EXPECT_THROW((void)MatchRelationsToScans(relations, {1, 2}, 0.0), InputError);
  EXPECT_THROW((void)MatchRelationsToScans(relations, {1, 2}, -1.0), InputError);
  EXPECT_THROW((void)MatchRelationsToScans(relations, {1, 2}, std::nan("")), InputError);
  try {
    (void)MatchRelationsToScans(relations, {1, std::numeric_limits<double>::infinity()});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan_times_s[1]"), std::string::npos) << e.what();
  }
}

TEST(RelationsReaderRealData, IntelHas2984RelationsAnd97OnTheScans) {
  const RelationsFile file =
      RelationsReader().Read(testing::SharedData("slam/intel/intel.relations"));
  EXPECT_EQ(file.relations.size(), 2984u);
  EXPECT_EQ(file.summary.skipped(), 0u);

  const CarmenLog log =
      CarmenReader().Read(testing::SharedData("slam/intel/intel_910_flaser_abs_time.log"));
  std::vector<double> times;
  for (const auto& s : log.scans) times.push_back(s.scan.t);
  const RelationMatching m = MatchRelationsToScans(file.relations, times);
  EXPECT_EQ(m.matched.size(), 97u) << m.BriefReport();
  EXPECT_EQ(m.unmatched, 2984u - 97u);

  // The convention T_1_2 = T_w_1^-1 T_w_2: the reference (GMapping)
  // trajectory scores about 0.036 m / 0.56 deg against these (data README).
  // The raw odometry of the same scans scores about 3.25 m / 17.1 deg.
  double trans_sum = 0.0;
  double rot_sum = 0.0;
  double odom_trans_sum = 0.0;
  double odom_rot_sum = 0.0;
  for (const RelationMatch& match : m.matched) {
    const CarmenScan& scan1 = log.scans[match.scan1];
    const CarmenScan& scan2 = log.scans[match.scan2];
    const estimation::Pose2& truth = file.relations[match.relation].T_1_2;
    const estimation::Pose2 error =
        truth.between(scan1.reference_T_world_base.between(scan2.reference_T_world_base));
    trans_sum += error.translation().norm();
    rot_sum += std::abs(error.theta());
    const estimation::Pose2 odom_error =
        truth.between(scan1.T_odom_base.between(scan2.T_odom_base));
    odom_trans_sum += odom_error.translation().norm();
    odom_rot_sum += std::abs(odom_error.theta());
  }
  const double n = static_cast<double>(m.matched.size());
  EXPECT_NEAR(trans_sum / n, 0.036, 0.002);
  EXPECT_NEAR(rot_sum / n * 180.0 / M_PI, 0.56, 0.02);
  EXPECT_NEAR(odom_trans_sum / n, 3.25, 0.01);
  EXPECT_NEAR(odom_rot_sum / n * 180.0 / M_PI, 17.1, 0.05);
}

}  // namespace
}  // namespace bcm::evaluation
