// Slammot's person evidence on a synthetic log: a room seen by a still
// robot, then a person walking into the part of it the laser has seen
// through (slammot.h: arrival_evidence, tracking.evidence_confirm_hits).
#include "bcm/estimation/slammot/slammot.h"

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/synthetic_scan.h"

namespace bcm::estimation {
namespace {

constexpr double kAppearT = 5.0;  // s: the person walks into view

// 8 s at 10 Hz: the room (10 m x 8 m, two pillars) from a robot standing at
// the origin; from kAppearT a person (a disc of 0.15 m radius at the laser
// height) walks from (3, -1) along +y at 1 m/s.
struct SyntheticLog {
  LogHeader header;
  std::vector<LogRecord> records;
};

SyntheticLog ArrivalLog() {
  SyntheticLog log;
  LaserSetup laser;
  laser.range_max_m = 12.0;
  log.header.source = "slammot_test";
  log.header.laser = laser;
  std::vector<testing::Wall> room = testing::Box(-2.0, -4.0, 8.0, 4.0);
  const std::vector<testing::Disc> pillars = {{{5.0, 2.5}, 0.2}, {{6.0, -2.0}, 0.3}};
  for (int k = 0; k < 80; ++k) {
    const double t = 0.1 * k;
    OdometryRecord odom;
    odom.t = t;
    log.records.push_back(odom);
    std::vector<testing::Disc> discs = pillars;
    if (t >= kAppearT - 1e-9) discs.push_back({{3.0, -1.0 + (t - kAppearT)}, 0.15});
    ScanRecord scan;
    scan.scan = testing::CastScan(room, Pose2(), laser.num_beams, 0.02, 12.0, t, discs);
    log.records.push_back(scan);
  }
  return log;
}

// The time of the first track row near the person (within 0.5 m), or
// +infinity when there is none.
double FirstReport(const Slammot::Options& options) {
  const SyntheticLog log = ArrivalLog();
  Slammot slammot(log.header, options);
  for (const LogRecord& r : log.records) slammot.Add(r);
  slammot.Finish();
  for (const TrackState& row : slammot.tracks()) {
    const Eigen::Vector2d truth(3.0, -1.0 + (row.t - kAppearT));
    if (row.t >= kAppearT - 1e-9 && (row.p_map - truth).norm() < 0.5) return row.t;
  }
  return std::numeric_limits<double>::infinity();
}

TEST(SlammotPersonEvidence, ArrivalInSeenThroughSpaceConfirmsAtTheSecondHit) {
  Slammot::Options with;
  ASSERT_TRUE(with.arrival_evidence);
  ASSERT_EQ(with.tracking.evidence_confirm_hits, 2);
  Slammot::Options without = with;
  without.arrival_evidence = false;
  const double t_with = FirstReport(with);
  const double t_without = FirstReport(without);
  // Hits at 5.0, 5.1, ...: confirmed at the second with the evidence, at
  // the fourth (confirm_hits) without.
  EXPECT_NEAR(t_with, kAppearT + 0.1, 1e-6);
  EXPECT_NEAR(t_without, kAppearT + 0.3, 1e-6);
}

TEST(SlammotPersonEvidence, EvidenceConfirmHitsOfConfirmHitsTurnsItOff) {
  Slammot::Options o;
  o.tracking.evidence_confirm_hits = o.tracking.confirm_hits;
  EXPECT_NEAR(FirstReport(o), kAppearT + 0.3, 1e-6);
}

// A finite odometry pose beyond the coordinate limit (1e19 m crashed the
// voxel map) is refused, and the estimator goes on with the next records.
TEST(Slammot, OdometryBeyondTheCoordinateLimitOrOutOfOrderIsRefused) {
  const SyntheticLog log = ArrivalLog();
  Slammot slammot(log.header, Slammot::Options());
  OdometryRecord far;
  far.T_odom_base = Pose2(1e19, 0.0, 0.0);
  try {
    slammot.Add(far);
    ADD_FAILURE() << "accepted odometry at 1e19 m";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("coordinate limit"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slammot.summary().odometry, 0u);
  for (std::size_t i = 0; i < 40; ++i) slammot.Add(log.records[i]);
  // Odometry older than the last is refused, not taken as the newest.
  OdometryRecord old;
  old.t = -1.0;
  try {
    slammot.Add(old);
    ADD_FAILURE() << "accepted odometry older than the last";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("time order"), std::string::npos) << e.what();
  }
  EXPECT_GT(slammot.robot_poses().size(), 10u);
  EXPECT_LT(slammot.robot_poses().back().translation().norm(), 0.1);
}

TEST(SlammotPersonEvidence, InvalidEvidenceOptionsAreRejected) {
  const SyntheticLog log = ArrivalLog();
  Slammot::Options o;
  o.tracking.evidence_confirm_hits = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("tracking: evidence_confirm_hits 0"), std::string::npos) << why;
  EXPECT_THROW(Slammot(log.header, o), std::invalid_argument);
  o = Slammot::Options();
  o.tracking.reacquire_gate_m = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("reacquire_gate_m"), std::string::npos) << why;
}

}  // namespace
}  // namespace bcm::estimation
