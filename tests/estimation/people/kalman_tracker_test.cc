#include "bcm/estimation/people/kalman_tracker.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::estimation {
namespace {

MapDetection Det(const Eigen::Vector2d& p, double t, double sd_m) {
  MapDetection d;
  d.detection.t = t;
  d.detection.p_base = p;  // the robot at the map origin
  d.detection.covariance_base = sd_m * sd_m * Eigen::Matrix2d::Identity();
  d.detection.confidence = 0.9;
  d.p_map = p;
  d.covariance_map = d.detection.covariance_base;
  return d;
}

TEST(KalmanPeopleTrackerOptions, DefaultsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(KalmanPeopleTracker::Options().IsValid(&why)) << why;
  using O = KalmanPeopleTracker::Options;
  const std::vector<std::pair<std::string, std::function<void(O&)>>> bad = {
      {"manager.gate_chi2", [](O& o) { o.manager.gate_chi2 = -1.0; }},
      {"acceleration_sd_mps2", [](O& o) { o.acceleration_sd_mps2 = 0.0; }},
      {"acceleration_sd_mps2", [](O& o) { o.acceleration_sd_mps2 = INFINITY; }},
      {"initial_velocity_sd_mps", [](O& o) { o.initial_velocity_sd_mps = -1.0; }},
      {"report_coasting_max_s", [](O& o) { o.report_coasting_max_s = -0.1; }},
      {"report_coasting_max_s", [](O& o) { o.report_coasting_max_s = 10.0; }},
  };
  for (const auto& [field, mutate] : bad) {
    O o;
    mutate(o);
    why.clear();
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(KalmanPeopleTracker{o}, std::invalid_argument) << field;
  }
}

TEST(ConstantVelocityModel, ProcessNoiseIsTheIntegralOfWhiteAcceleration) {
  // Q(dt) = integral_0^dt F(s) G q G^T F(s)^T ds, G = [0; I]: Simpson's rule
  // (exact for the cubic integrand).
  const double dt = 0.37, sd = 0.8;
  Eigen::Matrix<double, 4, 2> G = Eigen::Matrix<double, 4, 2>::Zero();
  G.bottomRows<2>().setIdentity();
  auto integrand = [&](double s) {
    const Eigen::Matrix4d F = ConstantVelocityTransition(s);
    return Eigen::Matrix4d(F * G * (sd * sd) * G.transpose() * F.transpose());
  };
  const int n = 10;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  for (int i = 0; i < n; ++i) {
    const double a = dt * i / n, b = dt * (i + 1) / n;
    Q += (b - a) / 6.0 * (integrand(a) + 4.0 * integrand(0.5 * (a + b)) + integrand(b));
  }
  EXPECT_TRUE(ConstantVelocityProcessNoise(dt, sd).isApprox(Q, 1e-12))
      << ConstantVelocityProcessNoise(dt, sd) << "\n"
      << Q;
  const Eigen::Vector4d x(1.0, 2.0, 0.5, -0.25);
  EXPECT_TRUE(
      (ConstantVelocityTransition(2.0) * x).isApprox(Eigen::Vector4d(2.0, 1.5, 0.5, -0.25)));
  // Composition: two half steps give the same prediction as one step.
  const Eigen::Matrix4d F = ConstantVelocityTransition(dt / 2);
  const Eigen::Matrix4d Qh = ConstantVelocityProcessNoise(dt / 2, sd);
  EXPECT_TRUE((F * Qh * F.transpose() + Qh).isApprox(ConstantVelocityProcessNoise(dt, sd), 1e-12));
}

TEST(KalmanPeopleTracker, StraightWalkVelocityConverges) {
  KalmanPeopleTracker tracker;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Eigen::Vector2d p0(-4.0, 1.0), v(1.2, -0.4);
  std::vector<KalmanPeopleTracker::TrackState> out;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    const Eigen::Vector2d p = p0 + v * t;
    out = tracker.Step(t, {Det(p + Eigen::Vector2d(noise(rng), noise(rng)), t, 0.05)});
    if (k < 3) {
      EXPECT_TRUE(out.empty()) << "tentative tracks are not returned";
    } else {
      ASSERT_EQ(out.size(), 1u) << "t = " << t;
    }
  }
  EXPECT_EQ(out[0].id, 1);
  EXPECT_EQ(out[0].status, TrackStatus::kConfirmed);
  EXPECT_DOUBLE_EQ(out[0].t, 10.0);
  EXPECT_LT((out[0].x.tail<2>() - v).norm(), 0.1) << out[0].x.transpose();
  EXPECT_LT((out[0].x.head<2>() - (p0 + v * 10.0)).norm(), 0.06) << out[0].x.transpose();
  // The filter knows its velocity to about the same precision.
  EXPECT_LT(std::sqrt(out[0].P(2, 2)), 0.3);
  EXPECT_GT(std::sqrt(out[0].P(2, 2)), 0.02);
  EXPECT_EQ(tracker.manager().summary().births, 1u);
}

// The average normalised estimation error squared over runs whose truth
// follows the filter's model: white-noise acceleration with sd
// `truth_acceleration_sd`, the initial velocity drawn from the filter's prior,
// detection noise as declared.
struct NeesResult {
  double average = 0.0;
  int lost_runs = 0;  // runs where another track started (the person's track not followed)
};

NeesResult AverageNees(double filter_acceleration_sd, double truth_acceleration_sd) {
  KalmanPeopleTracker::Options o;
  o.acceleration_sd_mps2 = filter_acceleration_sd;
  o.initial_velocity_sd_mps = 0.8;
  // A wide gate (P(chi2_2 > 25) = 4e-6): this measures the filter, not the
  // 1 % of true detections a 99 % gate drops.
  o.manager.gate_chi2 = 25.0;
  o.manager.max_gate_distance_m = 3.0;
  std::mt19937 rng(1234);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double dt = 0.1, sd_m = 0.08;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();  // the truth's own model, written out
  F(0, 2) = F(1, 3) = dt;
  const Eigen::Matrix4d L = ConstantVelocityProcessNoise(dt, truth_acceleration_sd).llt().matrixL();
  double sum = 0.0;
  int count = 0;
  NeesResult result;
  for (int run = 0; run < 200; ++run) {
    KalmanPeopleTracker tracker(o);
    Eigen::Vector4d x(
        0.0, 0.0, o.initial_velocity_sd_mps * unit(rng), o.initial_velocity_sd_mps * unit(rng));
    for (int k = 0; k < 60; ++k) {
      if (k > 0) x = F * x + L * Eigen::Vector4d(unit(rng), unit(rng), unit(rng), unit(rng));
      const Eigen::Vector2d z = x.head<2>() + sd_m * Eigen::Vector2d(unit(rng), unit(rng));
      tracker.Step(dt * k, {Det(z, dt * k, sd_m)});
      const auto live = tracker.LiveTracks();
      if (live.size() != 1 || live[0].id != 1) {
        ++result.lost_runs;
        break;
      }
      if (k >= 10) {
        const Eigen::Vector4d e = live[0].x - x;
        sum += e.dot(live[0].P.llt().solve(e));
        ++count;
      }
    }
  }
  result.average = sum / count;
  return result;
}

TEST(KalmanPeopleTracker, NeesIsConsistentOverManyRuns) {
  // E[NEES] = 4 (the state dimension) for a consistent filter; 200 runs x
  // 50 steps make the average's spread ~0.1.
  const NeesResult consistent = AverageNees(0.5, 0.5);
  EXPECT_EQ(consistent.lost_runs, 0);
  EXPECT_GT(consistent.average, 3.6);
  EXPECT_LT(consistent.average, 4.4);
  // The test sees inconsistency both ways: a filter whose acceleration sd is
  // 4x too small (q 16x) is overconfident, one 2x too large (q 4x)
  // underconfident.
  EXPECT_GT(AverageNees(0.125, 0.5).average, 5.0);
  EXPECT_LT(AverageNees(1.0, 0.5).average, 3.6);
}

// Position of person `who` (0, 1) at time t: an X crossing at a shallow
// angle, B trailing A by 0.25 m at the crossing.
Eigen::Vector2d Crossing(int who, double t) {
  if (who == 0) return {-4.0 + t, -1.2 + 0.3 * t};
  return {-4.25 + t, 1.2 - 0.3 * t};
}

TEST(KalmanPeopleTracker, TwoPeopleCrossingPathsKeepTheirIds) {
  KalmanPeopleTracker tracker;
  std::mt19937 rng(9);
  const double sd_m = 0.08;
  std::normal_distribution<double> noise(0.0, sd_m);
  std::map<int, std::set<int>> ids_of;  // person -> track ids nearest to it
  double min_gap = 1e9;
  for (int k = 0; k <= 80; ++k) {
    const double t = 0.1 * k;
    std::vector<MapDetection> dets;
    for (int who = 0; who < 2; ++who) {
      dets.push_back(Det(Crossing(who, t) + Eigen::Vector2d(noise(rng), noise(rng)), t, sd_m));
    }
    min_gap = std::min(min_gap, (Crossing(0, t) - Crossing(1, t)).norm());
    const auto out = tracker.Step(t, dets);
    if (k < 5) continue;
    ASSERT_EQ(out.size(), 2u) << "t = " << t;
    for (int who = 0; who < 2; ++who) {
      const auto& s0 = out[0];
      const auto& s1 = out[1];
      const bool first =
          (s0.x.head<2>() - Crossing(who, t)).norm() < (s1.x.head<2>() - Crossing(who, t)).norm();
      ids_of[who].insert(first ? s0.id : s1.id);
    }
  }
  EXPECT_LT(min_gap, 0.3);  // the paths do come close
  EXPECT_EQ(ids_of[0], std::set<int>{1});
  EXPECT_EQ(ids_of[1], std::set<int>{2});
  EXPECT_EQ(tracker.manager().summary().births, 2u);
}

TEST(KalmanPeopleTracker, PersonOccludedForTwoSecondsIsReacquiredWithItsId) {
  KalmanPeopleTracker tracker;
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.05);
  double last_detection_t = 0.0;
  for (int k = 0; k <= 80; ++k) {
    const double t = 0.1 * k;
    const bool occluded = k > 30 && k < 50;  // 3.0 s < t < 5.0 s
    const Eigen::Vector2d p(-3.0 + 1.2 * t, 2.0 - 0.3 * t);
    std::vector<MapDetection> dets;
    if (!occluded) {
      dets.push_back(Det(p + Eigen::Vector2d(noise(rng), noise(rng)), t, 0.05));
      last_detection_t = t;
    }
    const auto out = tracker.Step(t, dets);
    if (k < 3) continue;
    if (t - last_detection_t > tracker.options().report_coasting_max_s) {
      EXPECT_TRUE(out.empty()) << "t = " << t;  // coasting, not reported
      ASSERT_EQ(tracker.LiveTracks().size(), 1u);
      EXPECT_EQ(tracker.LiveTracks()[0].status, TrackStatus::kCoasting);
    } else {
      ASSERT_EQ(out.size(), 1u) << "t = " << t;
      EXPECT_EQ(out[0].id, 1) << "t = " << t;
    }
  }
  const auto& s = tracker.manager().summary();
  EXPECT_EQ(s.births, 1u);
  EXPECT_EQ(s.reacquisitions, 1u);
  EXPECT_EQ(s.coasting_steps, 19u);
}

TEST(KalmanPeopleTracker, ClutterDoesNotBecomeConfirmedTracks) {
  KalmanPeopleTracker tracker;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> pos(-10.0, 10.0);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::set<int> reported;
  for (int k = 0; k < 300; ++k) {
    const double t = 0.1 * k;
    std::vector<MapDetection> dets = {Det(
        Eigen::Vector2d(-5.0 + 0.4 * t, 3.0) + Eigen::Vector2d(noise(rng), noise(rng)), t, 0.05)};
    for (int c = 0; c < 3; ++c) dets.push_back(Det(Eigen::Vector2d(pos(rng), pos(rng)), t, 0.05));
    for (const auto& s : tracker.Step(t, dets)) reported.insert(s.id);
  }
  EXPECT_EQ(reported, std::set<int>{1});
  const auto& s = tracker.manager().summary();
  EXPECT_EQ(s.confirmations, 1u) << s.BriefReport();
  EXPECT_GT(s.births, 500u) << s.BriefReport();
  EXPECT_GT(s.tentative_deaths, 500u) << s.BriefReport();
}

TEST(KalmanPeopleTracker, BadTimeThrowsAndLeavesTheStateUnchanged) {
  KalmanPeopleTracker tracker;
  for (int k = 0; k < 4; ++k) {
    tracker.Step(0.1 * k, {Det(Eigen::Vector2d(0.1 * k, 0.0), 0.1 * k, 0.05)});
  }
  const auto before = tracker.LiveTracks();
  ASSERT_EQ(before.size(), 1u);
  const std::vector<MapDetection> dets = {Det(Eigen::Vector2d(0.2, 0.0), 0.2, 0.05)};
  EXPECT_THROW(tracker.Step(0.2, dets), InputError);
  EXPECT_THROW(tracker.Step(NAN, dets), InputError);
  const auto after = tracker.LiveTracks();
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].x, before[0].x);
  EXPECT_EQ(after[0].P, before[0].P);
  EXPECT_EQ(after[0].t, before[0].t);
  EXPECT_EQ(tracker.manager().summary().steps, 4u);
}

TEST(KalmanPeopleTracker, NanDetectionIsRejectedAndCounted) {
  KalmanPeopleTracker tracker;
  MapDetection bad = Det(Eigen::Vector2d(1.0, 1.0), 0.0, 0.05);
  bad.p_map.x() = std::nan("");
  tracker.Step(0.0, {bad, Det(Eigen::Vector2d(0.0, 0.0), 0.0, 0.05)});
  EXPECT_EQ(tracker.LiveTracks().size(), 1u);
  EXPECT_TRUE(tracker.LiveTracks()[0].x.allFinite());
  EXPECT_EQ(tracker.manager().summary().rejected_detections, 1u);
  EXPECT_EQ(tracker.manager().summary().rejections_by_reason.at("invalid_map_position"), 1u);
}

TEST(KalmanPeopleTracker, SameInputGivesTheSameOutput) {
  auto run = [] {
    KalmanPeopleTracker tracker;
    std::mt19937 rng(8);
    std::normal_distribution<double> noise(0.0, 0.05);
    std::vector<double> values;
    for (int k = 0; k < 60; ++k) {
      const double t = 0.1 * k;
      std::vector<MapDetection> dets;
      for (int who = 0; who < 2; ++who) {
        dets.push_back(Det(Crossing(who, t) + Eigen::Vector2d(noise(rng), noise(rng)), t, 0.05));
      }
      for (const auto& s : tracker.Step(t, dets)) {
        values.push_back(s.id);
        values.insert(values.end(), s.x.data(), s.x.data() + 4);
      }
    }
    return values;
  };
  EXPECT_EQ(run(), run());
}

}  // namespace
}  // namespace bcm::estimation
