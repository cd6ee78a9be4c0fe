#include "bcm/estimation/people/track_manager.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/people/assignment.h"

namespace bcm::estimation {
namespace {

MapDetection Det(double x,
                 double y,
                 double t,
                 double confidence = 0.9,
                 DetectionSource source = DetectionSource::kLegPair,
                 double sd_m = 0.05) {
  MapDetection d;
  d.detection.t = t;
  d.detection.p_base = Eigen::Vector2d(x, y);  // the robot at the map origin
  d.detection.covariance_base = sd_m * sd_m * Eigen::Matrix2d::Identity();
  d.detection.confidence = confidence;
  d.detection.source = source;
  d.p_map = Eigen::Vector2d(x, y);
  d.covariance_map = d.detection.covariance_base;
  return d;
}

TrackPrediction Pred(int id, double x, double y, double var_m2) {
  return {id, Eigen::Vector2d(x, y), var_m2 * Eigen::Matrix2d::Identity()};
}

// The gated cost matrix the manager solves: d^2 inside the gate, kForbidden
// outside (no distance cap).
Eigen::MatrixXd GatedCosts(const std::vector<TrackPrediction>& preds,
                           const std::vector<MapDetection>& dets,
                           double gate_chi2) {
  Eigen::MatrixXd cost(preds.size(), dets.size());
  for (std::size_t i = 0; i < preds.size(); ++i) {
    for (std::size_t j = 0; j < dets.size(); ++j) {
      const Eigen::Vector2d e = dets[j].p_map - preds[i].p_map;
      const double d2 = e.dot((preds[i].covariance_map + dets[j].covariance_map).inverse() * e);
      cost(i, j) = d2 <= gate_chi2 ? d2 : kForbidden;
    }
  }
  return cost;
}

// A minimal estimator for driving the manager in tests: each track predicted
// at its last detection moved by the velocity between its last two
// detections, with a standard deviation growing with the time unseen.
class ToyEstimator {
 public:
  std::vector<TrackPrediction> Predict(const TrackManager& m, double t) const {
    std::vector<TrackPrediction> out;
    for (const TrackInfo& info : m.LiveTracks()) {
      const State& s = states_.at(info.id);
      const double dt = t - s.t;
      const double sd = 0.05 + 0.5 * dt;
      out.push_back({info.id, s.p + s.v * dt, sd * sd * Eigen::Matrix2d::Identity()});
    }
    return out;
  }
  AssociationResult Step(TrackManager& m, double t, const std::vector<MapDetection>& dets) {
    AssociationResult r = m.Step(t, Predict(m, t), dets);
    for (const auto& [id, j] : r.matches) {
      State& s = states_.at(id);
      if (t > s.t) s.v = (dets[j].p_map - s.p) / (t - s.t);
      s.p = dets[j].p_map;
      s.t = t;
    }
    for (const auto& [id, j] : r.births) states_[id] = {dets[j].p_map, Eigen::Vector2d::Zero(), t};
    for (int id : r.deaths) states_.erase(id);
    return r;
  }

 private:
  struct State {
    Eigen::Vector2d p;
    Eigen::Vector2d v;
    double t;
  };
  std::map<int, State> states_;
};

void ExpectSameTracks(const std::vector<TrackInfo>& a, const std::vector<TrackInfo>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].status, b[i].status);
    EXPECT_EQ(a[i].born_t, b[i].born_t);
    EXPECT_EQ(a[i].last_seen_t, b[i].last_seen_t);
    EXPECT_EQ(a[i].hits, b[i].hits);
    EXPECT_EQ(a[i].misses, b[i].misses);
  }
}

TEST(TrackManagerOptions, DefaultsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(TrackManager::Options().IsValid(&why)) << why;
  EXPECT_DOUBLE_EQ(TrackManager::Options().gate_chi2, 9.21);
  using O = TrackManager::Options;
  const std::vector<std::pair<std::string, std::function<void(O&)>>> bad = {
      {"gate_chi2", [](O& o) { o.gate_chi2 = 0.0; }},
      {"gate_chi2", [](O& o) { o.gate_chi2 = NAN; }},
      {"max_gate_distance_m", [](O& o) { o.max_gate_distance_m = -1.0; }},
      {"confirm_hits", [](O& o) { o.confirm_hits = 0; }},
      {"confirm_window_s", [](O& o) { o.confirm_window_s = -0.1; }},
      {"tentative_max_coast_s", [](O& o) { o.tentative_max_coast_s = INFINITY; }},
      {"confirmed_max_coast_s", [](O& o) { o.confirmed_max_coast_s = 0.1; }},
      {"reacquire_min_s", [](O& o) { o.reacquire_min_s = 0.0; }},
      {"min_birth_confidence", [](O& o) { o.min_birth_confidence = 1.5; }},
      {"birth_exclusion_m", [](O& o) { o.birth_exclusion_m = -0.5; }},
      {"max_tracks", [](O& o) { o.max_tracks = 0; }},
      {"max_detection_range_m", [](O& o) { o.max_detection_range_m = 0.0; }},
      {"max_detection_time_offset_s", [](O& o) { o.max_detection_time_offset_s = NAN; }},
      {"evidence_confirm_hits", [](O& o) { o.evidence_confirm_hits = 0; }},
      {"reacquire_gate_m", [](O& o) { o.reacquire_gate_m = NAN; }},
  };
  for (const auto& [field, mutate] : bad) {
    O o;
    mutate(o);
    why.clear();
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(TrackManager{o}, std::invalid_argument) << field;
  }
}

TEST(TrackManager, StatusNamesRoundTrip) {
  for (TrackStatus s : {TrackStatus::kTentative,
                        TrackStatus::kConfirmed,
                        TrackStatus::kCoasting,
                        TrackStatus::kDead}) {
    EXPECT_EQ(TrackStatusFromString(ToString(s)), s);
  }
  EXPECT_EQ(ToString(TrackStatus::kCoasting), "coasting");
  EXPECT_THROW(TrackStatusFromString("alive"), InputError);
}

TEST(TrackManager, LifeCycleBirthConfirmationCoastingDeath) {
  TrackManager::Options o;
  o.confirm_hits = 3;
  o.confirmed_max_coast_s = 1.05;
  TrackManager m(o);
  ToyEstimator est;
  AssociationResult r = est.Step(m, 0.0, {Det(1.0, 2.0, 0.0)});
  ASSERT_EQ(r.births.size(), 1u);
  const int id = r.births[0].first;
  EXPECT_EQ(r.births[0].second, 0);
  EXPECT_EQ(m.Track(id)->status, TrackStatus::kTentative);
  est.Step(m, 0.1, {Det(1.0, 2.0, 0.1)});
  EXPECT_EQ(m.Track(id)->status, TrackStatus::kTentative);
  EXPECT_EQ(m.Track(id)->hits, 2);
  r = est.Step(m, 0.2, {Det(1.0, 2.0, 0.2)});
  ASSERT_EQ(r.matches.size(), 1u);
  EXPECT_EQ(r.matches[0], std::make_pair(id, 0));
  EXPECT_EQ(m.Track(id)->status, TrackStatus::kConfirmed);
  EXPECT_TRUE(m.Track(id)->ever_confirmed);
  EXPECT_DOUBLE_EQ(m.Track(id)->confirmed_t, 0.2);
  EXPECT_EQ(m.summary().confirmations, 1u);
  // Unseen: coasting until more than 1.05 s unseen, dead at t = 1.3.
  for (int k = 3; k <= 12; ++k) {
    r = est.Step(m, 0.1 * k, {});
    ASSERT_TRUE(r.deaths.empty()) << "t = " << 0.1 * k;
    EXPECT_EQ(m.Track(id)->status, TrackStatus::kCoasting);
    EXPECT_EQ(m.Track(id)->misses, k - 2);
  }
  r = est.Step(m, 1.3, {});
  ASSERT_EQ(r.deaths, std::vector<int>{id});
  EXPECT_EQ(m.Track(id)->status, TrackStatus::kDead);  // reported at the step it died
  EXPECT_TRUE(m.LiveTracks().empty());
  est.Step(m, 1.4, {});
  EXPECT_FALSE(m.Track(id).has_value());  // then forgotten
  EXPECT_EQ(m.summary().deaths, 1u);
  EXPECT_EQ(m.summary().tentative_deaths, 0u);
  EXPECT_EQ(m.summary().coasting_steps, 10u);
  EXPECT_EQ(m.summary().births, 1u);
  EXPECT_EQ(m.summary().matches, 2u);
}

TEST(TrackManager, TentativeTrackDiesWhenUnseenLongerThanItsCoastTime) {
  TrackManager::Options o;
  o.tentative_max_coast_s = 0.3;
  TrackManager m(o);
  ToyEstimator est;
  const int id = est.Step(m, 0.0, {Det(0.0, 0.0, 0.0)}).births.at(0).first;
  EXPECT_TRUE(est.Step(m, 0.1, {}).deaths.empty());
  EXPECT_TRUE(est.Step(m, 0.2, {}).deaths.empty());
  EXPECT_TRUE(est.Step(m, 0.3, {}).deaths.empty());
  EXPECT_EQ(m.Track(id)->status, TrackStatus::kTentative);  // tentative tracks do not coast
  EXPECT_EQ(est.Step(m, 0.4, {}).deaths, std::vector<int>{id});
  EXPECT_EQ(m.summary().tentative_deaths, 1u);
  EXPECT_EQ(m.summary().deaths, 0u);
  EXPECT_EQ(m.summary().coasting_steps, 0u);
}

TEST(TrackManager, ConfirmationNeedsTheHitsWithinTheWindow) {
  // Hits every 0.6 s: at t = 1.2 there are 2 hits in the last 1.0 s (0.6,
  // 1.2) but 3 in the last 1.3 s.
  for (const double window_s : {1.0, 1.3}) {
    TrackManager::Options o;
    o.confirm_hits = 3;
    o.confirm_window_s = window_s;
    o.tentative_max_coast_s = 1.0;
    TrackManager m(o);
    ToyEstimator est;
    for (int k = 0; k <= 5; ++k) est.Step(m, 0.6 * k, {Det(0.0, 0.0, 0.6 * k)});
    ASSERT_EQ(m.LiveTracks().size(), 1u);
    EXPECT_EQ(m.LiveTracks()[0].hits, 6);
    if (window_s == 1.0) {
      EXPECT_EQ(m.LiveTracks()[0].status, TrackStatus::kTentative);
      EXPECT_EQ(m.summary().confirmations, 0u);
    } else {
      EXPECT_EQ(m.LiveTracks()[0].status, TrackStatus::kConfirmed);
      EXPECT_DOUBLE_EQ(m.LiveTracks()[0].confirmed_t, 1.2);
    }
  }
}

TEST(TrackManager, PersonOccludedForTwoSecondsKeepsItsId) {
  TrackManager m;  // confirmed_max_coast_s 4 s by default
  ToyEstimator est;
  int id = -1;
  for (int k = 0; k <= 70; ++k) {
    const double t = 0.1 * k;
    std::vector<MapDetection> dets;
    const bool occluded = t > 3.0 + 1e-9 && t < 5.0 - 1e-9;
    if (!occluded) dets.push_back(Det(-3.0 + 1.2 * t, 1.0 + 0.2 * t, t));
    const AssociationResult r = est.Step(m, t, dets);
    if (k == 0) {
      ASSERT_EQ(r.births.size(), 1u);
      id = r.births[0].first;
    } else if (!occluded) {
      ASSERT_EQ(r.matches.size(), 1u) << "t = " << t;
      EXPECT_EQ(r.matches[0].first, id) << "t = " << t;
      EXPECT_TRUE(r.births.empty()) << "t = " << t;
    } else {
      EXPECT_EQ(m.Track(id)->status, TrackStatus::kCoasting) << "t = " << t;
    }
  }
  EXPECT_EQ(m.summary().births, 1u);
  EXPECT_EQ(m.summary().reacquisitions, 1u);
  EXPECT_EQ(m.summary().coasting_steps, 19u);  // t = 3.1 .. 4.9
  EXPECT_EQ(m.Track(id)->status, TrackStatus::kConfirmed);
  EXPECT_EQ(m.summary().deaths, 0u);
}

TEST(TrackManager, ShortMissIsNotAReacquisition) {
  TrackManager m;
  ToyEstimator est;
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.1 * k;
    std::vector<MapDetection> dets;
    if (k != 10 && k != 11) dets.push_back(Det(t, 0.0, t));
    est.Step(m, t, dets);
  }
  EXPECT_EQ(m.summary().coasting_steps, 2u);
  EXPECT_EQ(m.summary().reacquisitions, 0u);  // 0.3 s unseen < reacquire_min_s 0.5 s
  EXPECT_EQ(m.summary().births, 1u);
}

TEST(TrackManager, ConfirmedTracksHavePriorityOverTentativeOnes) {
  TrackManager::Options o;
  o.confirm_hits = 3;
  TrackManager m(o);
  for (int k = 0; k < 3; ++k) {
    m.Step(0.1 * k,
           k == 0 ? std::vector<TrackPrediction>{} : std::vector{Pred(1, 0.0, 0.0, 0.04)},
           {Det(0.0, 0.0, 0.1 * k)});
  }
  ASSERT_EQ(m.Track(1)->status, TrackStatus::kConfirmed);
  // A tentative track 0.6 m away (outside the birth exclusion of 0.5 m).
  AssociationResult r =
      m.Step(0.3, {Pred(1, 0.0, 0.0, 0.04)}, {Det(0.0, 0.0, 0.3), Det(0.6, 0.0, 0.3)});
  ASSERT_EQ(r.births.size(), 1u);
  const int tentative = r.births[0].first;
  // One detection at 0.4 m: in both gates, cheaper for the tentative track
  // (d^2 0.94 vs 3.76), but the confirmed track is served first.
  r = m.Step(0.4, {Pred(1, 0.0, 0.0, 0.04), Pred(tentative, 0.6, 0.0, 0.04)}, {Det(0.4, 0.0, 0.4)});
  ASSERT_EQ(r.matches.size(), 1u);
  EXPECT_EQ(r.matches[0], std::make_pair(1, 0));
  ASSERT_EQ(r.match_d2.size(), 1u);
  EXPECT_NEAR(r.match_d2[0], 0.16 / 0.0425, 1e-12);
  EXPECT_EQ(m.Track(tentative)->hits, 1);
}

TEST(TrackManager, AssignmentIsGlobalNotGreedy) {
  // Tracks at x = 0 and x = 1; detections at 0.55 and 1.6. Greedy nearest
  // first would give track 2 the detection at 0.55 (0.45 away) and leave the
  // other outside track 1's gate; the global assignment matches both.
  TrackManager::Options o;
  o.confirm_hits = 1;  // born confirmed: one stage
  TrackManager m(o);
  m.Step(0.0, {}, {Det(0.0, 0.0, 0.0), Det(1.0, 0.0, 0.0)});
  ASSERT_EQ(m.LiveTracks().size(), 2u);
  const AssociationResult r = m.Step(0.1,
                                     {Pred(1, 0.0, 0.0, 0.05), Pred(2, 1.0, 0.0, 0.05)},
                                     {Det(0.55, 0, 0.1), Det(1.6, 0, 0.1)});
  ASSERT_EQ(r.matches.size(), 2u);
  EXPECT_EQ(r.matches[0], std::make_pair(1, 0));
  EXPECT_EQ(r.matches[1], std::make_pair(2, 1));
}

TEST(TrackManager, MatchesAreTheOptimalAssignmentOfTheGatedCosts) {
  // Random tentative tracks and detections, kMostPairs: the manager's
  // matches (solved per connected component of the gate graph) have as many
  // pairs and the same total cost as SolveAssignment on the whole gated cost
  // matrix.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(0.0, 6.0), var(0.01, 0.2);
  for (int trial = 0; trial < 20; ++trial) {
    TrackManager::Options o;
    o.birth_exclusion_m = 0.0;
    o.max_gate_distance_m = 10.0;
    o.assignment = TrackManager::Options::Assignment::kMostPairs;  // as SolveAssignment
    TrackManager m(o);
    std::vector<MapDetection> first;
    for (int i = 0; i < 15; ++i) first.push_back(Det(pos(rng), pos(rng), 0.0));
    m.Step(0.0, {}, first);
    std::vector<TrackPrediction> preds;
    for (const TrackInfo& info : m.LiveTracks()) {
      preds.push_back(Pred(info.id, pos(rng), pos(rng), var(rng)));
    }
    std::vector<MapDetection> dets;
    for (int j = 0; j < 18; ++j) dets.push_back(Det(pos(rng), pos(rng), 0.1));
    const Eigen::MatrixXd cost = GatedCosts(preds, dets, o.gate_chi2);
    const std::vector<int> expected = SolveAssignment(cost);
    int expected_pairs = 0;
    double expected_cost = 0.0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      if (expected[i] >= 0) {
        ++expected_pairs;
        expected_cost += cost(i, expected[i]);
      }
    }
    const AssociationResult r = m.Step(0.1, preds, dets);
    double total = 0.0;
    for (const auto& [id, j] : r.matches) {
      const auto it = std::find_if(
          preds.begin(), preds.end(), [id = id](const TrackPrediction& p) { return p.id == id; });
      total += cost(it - preds.begin(), j);
    }
    EXPECT_EQ(static_cast<int>(r.matches.size()), expected_pairs) << "trial " << trial;
    EXPECT_NEAR(total, expected_cost, 1e-9) << "trial " << trial;
  }
}

TEST(TrackManager, GateCostLetsOneCloseMatchBeatTwoNearGateOnes) {
  // Tracks at x = 0 and x = 1 (variance 0.2 m^2, S = 0.2025 m^2);
  // detections at 0.95 (d^2 4.46 to track 1, 0.012 to track 2) and 2.2
  // (d^2 7.11 to track 2, outside track 1's gate). Most pairs first gives
  // track 1 the detection next to track 2 and sends track 2 1.2 m away (a
  // swap); with the gate (9.21) as the cost of a miss the total 0.012 + 9.21
  // beats 4.46 + 7.11, so track 2 keeps the close detection and track 1
  // coasts.
  using A = TrackManager::Options::Assignment;
  for (const A assignment : {A::kMostPairs, A::kGateCost}) {
    TrackManager::Options o;
    o.confirm_hits = 1;
    o.assignment = assignment;
    TrackManager m(o);
    m.Step(0.0, {}, {Det(0.0, 0.0, 0.0), Det(1.0, 0.0, 0.0)});
    const AssociationResult r = m.Step(0.1,
                                       {Pred(1, 0.0, 0.0, 0.2), Pred(2, 1.0, 0.0, 0.2)},
                                       {Det(0.95, 0, 0.1), Det(2.2, 0, 0.1)});
    if (assignment == A::kMostPairs) {
      ASSERT_EQ(r.matches.size(), 2u);
      EXPECT_EQ(r.matches[0], std::make_pair(1, 0));
      EXPECT_EQ(r.matches[1], std::make_pair(2, 1));
    } else {
      ASSERT_EQ(r.matches.size(), 1u);
      EXPECT_EQ(r.matches[0], std::make_pair(2, 0));
      EXPECT_EQ(m.Track(1)->status, TrackStatus::kCoasting);
    }
  }
}

TEST(TrackManager, WithGateCostTheMatchesMinimiseCostPlusTheGatePerMiss) {
  // Random small instances (the default kGateCost, two gates) against brute
  // force over every partial matching inside the gates: sum of d^2 over the
  // pairs + gate_chi2 per unmatched track.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(0.0, 2.0), var(0.02, 0.3);
  for (int trial = 0; trial < 40; ++trial) {
    TrackManager::Options o;
    o.birth_exclusion_m = 0.0;
    o.max_gate_distance_m = 10.0;
    o.confirm_hits = 1;
    o.gate_chi2 = trial % 2 == 0 ? 9.21 : 3.0;
    TrackManager m(o);
    std::vector<MapDetection> first;
    for (int i = 0; i < 5; ++i) first.push_back(Det(pos(rng), pos(rng), 0.0));
    m.Step(0.0, {}, first);
    std::vector<TrackPrediction> preds;
    for (const TrackInfo& info : m.LiveTracks()) {
      preds.push_back(Pred(info.id, pos(rng), pos(rng), var(rng)));
    }
    std::vector<MapDetection> dets;
    for (int j = 0; j < 4; ++j) dets.push_back(Det(pos(rng), pos(rng), 0.1));
    const Eigen::MatrixXd cost = GatedCosts(preds, dets, o.gate_chi2);
    std::vector<char> used(dets.size(), 0);
    std::function<double(std::size_t)> best = [&](std::size_t i) -> double {
      if (i == preds.size()) return 0.0;
      double b = o.gate_chi2 + best(i + 1);
      for (std::size_t j = 0; j < dets.size(); ++j) {
        if (used[j] || !std::isfinite(cost(i, j))) continue;
        used[j] = 1;
        b = std::min(b, cost(i, j) + best(i + 1));
        used[j] = 0;
      }
      return b;
    };
    const double expected = best(0);
    const AssociationResult r = m.Step(0.1, preds, dets);
    double total = o.gate_chi2 * static_cast<double>(preds.size() - r.matches.size());
    for (const auto& [id, j] : r.matches) {
      const auto it = std::find_if(
          preds.begin(), preds.end(), [id = id](const TrackPrediction& p) { return p.id == id; });
      total += cost(it - preds.begin(), j);
    }
    EXPECT_NEAR(total, expected, 1e-9) << "trial " << trial;
  }
}

TEST(TrackManager, ClutterDoesNotBecomeConfirmedTracks) {
  // 4 clutter detections per step uniformly over 20 m x 20 m for 30 s, and
  // one real person walking: only the person is confirmed.
  TrackManager m;
  ToyEstimator est;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-10.0, 10.0);
  std::map<int, int> person_matches;
  for (int k = 0; k < 300; ++k) {
    const double t = 0.1 * k;
    std::vector<MapDetection> dets = {Det(-5.0 + 0.3 * t, 2.0, t)};
    for (int c = 0; c < 4; ++c) dets.push_back(Det(pos(rng), pos(rng), t));
    const AssociationResult r = est.Step(m, t, dets);
    for (const auto& [id, j] : r.matches) {
      if (j == 0) ++person_matches[id];
    }
  }
  EXPECT_EQ(m.summary().confirmations, 1u);
  EXPECT_GT(m.summary().births, 1000u);
  EXPECT_EQ(m.summary().deaths, 0u);
  ASSERT_EQ(person_matches.size(), 1u);
  EXPECT_EQ(person_matches.begin()->second, 299);
  int confirmed = 0;
  for (const TrackInfo& info : m.LiveTracks()) confirmed += info.ever_confirmed ? 1 : 0;
  EXPECT_EQ(confirmed, 1);
  // Every other birth died tentative or is still tentative.
  EXPECT_EQ(m.summary().tentative_deaths + m.LiveTracks().size(), m.summary().births);
}

TEST(TrackManager, BirthsBeyondMaxTracksAreRefusedAndCounted) {
  TrackManager::Options o;
  o.max_tracks = 5;
  TrackManager m(o);
  std::vector<MapDetection> dets;
  for (int i = 0; i < 8; ++i) dets.push_back(Det(2.0 * i, 0.0, 0.0, 0.9 - 0.01 * i));
  AssociationResult r = m.Step(0.0, {}, dets);
  EXPECT_EQ(r.births.size(), 5u);
  EXPECT_EQ(r.unmatched_detections, (std::vector<int>{5, 6, 7}));  // the least confident
  EXPECT_EQ(m.summary().refused_births_max_tracks, 3u);
  EXPECT_EQ(m.summary().unmatched, 3u);
  std::vector<TrackPrediction> preds;
  for (const TrackInfo& info : m.LiveTracks()) {
    preds.push_back(Pred(info.id, 2.0 * (info.id - 1), 0.0, 0.01));
  }
  for (auto& d : dets) d.detection.t = 0.1;
  r = m.Step(0.1, preds, dets);
  EXPECT_EQ(r.matches.size(), 5u);
  EXPECT_TRUE(r.births.empty());
  EXPECT_EQ(m.summary().refused_births_max_tracks, 6u);
  EXPECT_EQ(m.LiveTracks().size(), 5u);
  EXPECT_EQ(m.summary().max_live_tracks, 5u);

  // 200 people at once with the defaults: bounded at max_tracks = 100.
  TrackManager crowd;
  std::vector<MapDetection> people;
  for (int i = 0; i < 200; ++i) people.push_back(Det(-10.0 + i % 20, -5.0 + i / 20, 0.0));
  r = crowd.Step(0.0, {}, people);
  EXPECT_EQ(r.births.size(), 100u);
  EXPECT_EQ(crowd.summary().refused_births_max_tracks, 100u);
  EXPECT_EQ(crowd.LiveTracks().size(), 100u);
}

TEST(TrackManager, InvalidDetectionsAreRejectedAndCountedByReason) {
  TrackManager m;
  std::vector<MapDetection> dets = {Det(0.0, 0.0, 0.0)};
  dets.push_back(Det(3.0, 0.0, 0.0));
  dets.back().detection.p_base.x() = std::nan("");  // NaN from the detector
  dets.push_back(Det(6.0, 0.0, 0.0));
  dets.back().p_map.y() = std::nan("");  // NaN after the frame change
  dets.push_back(Det(9.0, 0.0, 0.0));
  dets.back().covariance_map << 0.01, 0.02, 0.02, 0.01;  // indefinite
  dets.push_back(Det(35.0, 0.0, 0.0));                   // beyond 30 m
  dets.push_back(Det(12.0, 0.0, 0.5));                   // 0.5 s off the step's time
  dets.push_back(Det(15.0, 0.0, 0.0));
  dets.back().detection.confidence = 0.0;
  const AssociationResult r = m.Step(0.0, {}, dets);
  ASSERT_EQ(r.births.size(), 1u);
  EXPECT_EQ(r.births[0].second, 0);
  ASSERT_EQ(r.rejected_detections.size(), 6u);
  EXPECT_EQ(r.rejected_detections[0].first, 1);
  EXPECT_NE(r.rejected_detections[0].second.find("p_base"), std::string::npos);
  EXPECT_NE(r.rejected_detections[1].second.find("p_map"), std::string::npos);
  EXPECT_NE(r.rejected_detections[2].second.find("covariance_map"), std::string::npos);
  EXPECT_NE(r.rejected_detections[3].second.find("35"), std::string::npos);
  EXPECT_NE(r.rejected_detections[4].second.find("0.5"), std::string::npos);
  EXPECT_NE(r.rejected_detections[5].second.find("confidence"), std::string::npos);
  const auto& s = m.summary();
  EXPECT_EQ(s.rejected_detections, 6u);
  EXPECT_EQ(s.rejections_by_reason.at("invalid_detection"), 2u);
  EXPECT_EQ(s.rejections_by_reason.at("invalid_map_position"), 1u);
  EXPECT_EQ(s.rejections_by_reason.at("invalid_map_covariance"), 1u);
  EXPECT_EQ(s.rejections_by_reason.at("out_of_range"), 1u);
  EXPECT_EQ(s.rejections_by_reason.at("time_offset"), 1u);
  EXPECT_EQ(s.unmatched, 0u);  // rejected detections are not "unmatched"
  EXPECT_NE(s.BriefReport().find("6 rejected (invalid_detection 2"), std::string::npos)
      << s.BriefReport();
}

TEST(TrackManager, BadPredictionsThrowAndLeaveTheStateUnchanged) {
  TrackManager m;
  m.Step(0.0, {}, {Det(0.0, 0.0, 0.0), Det(3.0, 0.0, 0.0)});
  m.Step(0.1, {Pred(1, 0.0, 0.0, 0.01), Pred(2, 3.0, 0.0, 0.01)}, {Det(0.0, 0.0, 0.1)});
  const std::vector<TrackInfo> before = m.LiveTracks();
  const std::string report = m.summary().BriefReport();
  ASSERT_EQ(before.size(), 2u);
  const std::vector<MapDetection> dets = {Det(0.0, 0.0, 0.2), Det(8.0, 0.0, 0.2)};
  auto expect_rejected =
      [&](double t, const std::vector<TrackPrediction>& preds, const std::string& needle) {
        try {
          m.Step(t, preds, dets);
          ADD_FAILURE() << "no throw for " << needle;
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
        ExpectSameTracks(m.LiveTracks(), before);
        EXPECT_EQ(m.summary().BriefReport(), report);
        EXPECT_EQ(*m.last_t(), 0.1);
      };
  expect_rejected(0.2, {Pred(1, 0.0, 0.0, 0.01)}, "live track id 2");
  expect_rejected(0.2, {Pred(1, 0, 0, 0.01), Pred(2, 3, 0, 0.01), Pred(7, 5, 0, 0.01)}, "id 7");
  expect_rejected(
      0.2, {Pred(1, 0, 0, 0.01), Pred(1, 0, 0, 0.01)}, "two predictions for track id 1");
  expect_rejected(0.2, {Pred(1, 0, 0, 0.01), Pred(2, NAN, 0, 0.01)}, "id 2: p_map");
  expect_rejected(0.2, {Pred(1, 0, 0, 0.01), Pred(2, 3, 0, -0.01)}, "id 2: covariance_map");
  expect_rejected(0.05, {Pred(1, 0, 0, 0.01), Pred(2, 3, 0, 0.01)}, "backwards");
  expect_rejected(NAN, {Pred(1, 0, 0, 0.01), Pred(2, 3, 0, 0.01)}, "t = nan");
  // A valid step afterwards works, and a second step at the same time too.
  const AssociationResult r = m.Step(0.2, {Pred(1, 0, 0, 0.01), Pred(2, 3, 0, 0.01)}, dets);
  EXPECT_EQ(r.matches.size(), 1u);
  EXPECT_EQ(r.births.size(), 1u);
  EXPECT_NO_THROW(m.Step(0.2, {Pred(1, 0, 0, 0.01), Pred(2, 3, 0, 0.01), Pred(3, 8, 0, 0.01)}, {}));
}

TEST(TrackManager, NoBirthNextToALiveTrackOrASecondDetectionOfOnePerson) {
  TrackManager m;
  m.Step(0.0, {}, {Det(0.0, 0.0, 0.0)});
  // 0.45 m from the track, outside its (tight) gate, inside the exclusion.
  AssociationResult r = m.Step(0.1, {Pred(1, 0.0, 0.0, 0.0001)}, {Det(0.45, 0.0, 0.1)});
  EXPECT_TRUE(r.matches.empty());
  EXPECT_TRUE(r.births.empty());
  EXPECT_EQ(r.unmatched_detections, std::vector<int>{0});
  EXPECT_EQ(m.summary().refused_births_exclusion, 1u);
  // Two detections 0.2 m apart far from any track: one birth, from the more
  // confident one.
  r = m.Step(0.2, {Pred(1, 0.0, 0.0, 0.01)}, {Det(5.0, 0.0, 0.2, 0.6), Det(5.2, 0.0, 0.2, 0.8)});
  ASSERT_EQ(r.births.size(), 1u);
  EXPECT_EQ(r.births[0].second, 1);
  EXPECT_EQ(r.unmatched_detections, std::vector<int>{0});
  EXPECT_EQ(m.summary().refused_births_exclusion, 2u);
}

TEST(TrackManager, CameraAndLowConfidenceDetectionsDoNotStartTracks) {
  TrackManager m;
  AssociationResult r = m.Step(0.0,
                               {},
                               {Det(0.0, 0.0, 0.0, 0.9, DetectionSource::kCamera),
                                Det(3.0, 0.0, 0.0, 0.3, DetectionSource::kLegPair)});
  EXPECT_TRUE(r.births.empty());
  EXPECT_EQ(r.unmatched_detections, (std::vector<int>{0, 1}));
  EXPECT_EQ(m.summary().refused_births_camera, 1u);
  EXPECT_EQ(m.summary().refused_births_low_confidence, 1u);
  // A camera detection still matches an existing track.
  m.Step(0.1, {}, {Det(0.0, 0.0, 0.1)});
  r = m.Step(0.2, {Pred(1, 0.0, 0.0, 0.01)}, {Det(0.05, 0.0, 0.2, 0.9, DetectionSource::kCamera)});
  EXPECT_EQ(r.matches, (std::vector<std::pair<int, int>>{{1, 0}}));
  // Allowed: a camera detection starts a track.
  TrackManager::Options o;
  o.allow_camera_births = true;
  TrackManager allowed(o);
  r = allowed.Step(0.0, {}, {Det(0.0, 0.0, 0.0, 0.9, DetectionSource::kCamera)});
  EXPECT_EQ(r.births.size(), 1u);
}

TEST(TrackManager, SameInputGivesTheSameDecisions) {
  auto run = [] {
    TrackManager m;
    ToyEstimator est;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> pos(-5.0, 5.0);
    std::vector<std::pair<int, int>> all;
    for (int k = 0; k < 100; ++k) {
      std::vector<MapDetection> dets;
      for (int c = 0; c < 6; ++c) dets.push_back(Det(pos(rng), pos(rng), 0.1 * k));
      const AssociationResult r = est.Step(m, 0.1 * k, dets);
      all.insert(all.end(), r.matches.begin(), r.matches.end());
      all.insert(all.end(), r.births.begin(), r.births.end());
    }
    return std::make_pair(all, m.summary().BriefReport());
  };
  EXPECT_EQ(run(), run());
}

MapDetection Evidence(MapDetection d) {
  d.person_evidence = true;
  return d;
}

TEST(TrackManager, PersonEvidenceConfirmsAtEvidenceConfirmHits) {
  // confirm_hits 4, evidence_confirm_hits 2 (the defaults): a track whose
  // detections carry person evidence is confirmed at its second hit, one
  // without at its fourth.
  TrackManager m;
  ASSERT_EQ(m.options().confirm_hits, 4);
  ASSERT_EQ(m.options().evidence_confirm_hits, 2);
  ToyEstimator est;
  AssociationResult r = est.Step(m, 0.0, {Evidence(Det(0.0, 0.0, 0.0)), Det(5.0, 0.0, 0.0)});
  ASSERT_EQ(r.births.size(), 2u);
  const int with = r.births[0].second == 0 ? r.births[0].first : r.births[1].first;
  const int without = r.births[0].second == 0 ? r.births[1].first : r.births[0].first;
  EXPECT_TRUE(m.Track(with)->person_evidence);
  EXPECT_FALSE(m.Track(without)->person_evidence);
  EXPECT_EQ(m.Track(with)->status, TrackStatus::kTentative);  // one hit is not enough
  // The evidence sticks to the track: later detections need not carry it.
  est.Step(m, 0.1, {Det(0.0, 0.0, 0.1), Det(5.0, 0.0, 0.1)});
  EXPECT_EQ(m.Track(with)->status, TrackStatus::kConfirmed);
  EXPECT_DOUBLE_EQ(m.Track(with)->confirmed_t, 0.1);
  EXPECT_EQ(m.Track(without)->status, TrackStatus::kTentative);
  est.Step(m, 0.2, {Det(0.0, 0.0, 0.2), Det(5.0, 0.0, 0.2)});
  EXPECT_EQ(m.Track(without)->status, TrackStatus::kTentative);
  est.Step(m, 0.3, {Det(0.0, 0.0, 0.3), Det(5.0, 0.0, 0.3)});
  EXPECT_EQ(m.Track(without)->status, TrackStatus::kConfirmed);
  EXPECT_EQ(m.summary().confirmations, 2u);
  EXPECT_EQ(m.summary().evidence_confirmations, 1u);
  EXPECT_NE(m.summary().BriefReport().find("1 on person evidence"), std::string::npos);
}

// Evidence speeds up the confirmation, not the persistence: a track
// confirmed on evidence at 2 hits dies after tentative_max_coast_s (0.2 s)
// unseen, as a tentative one would, until it has confirm_hits (4) hits in
// all; from then on it coasts up to confirmed_max_coast_s (4 s).
TEST(TrackManager, AnEvidenceConfirmedTrackCoastsLikeATentativeOneUntilConfirmHits) {
  TrackManager m;
  ToyEstimator est;
  // Track a: 2 hits with evidence (confirmed at the second), then unseen
  // from t = 0.2. Track b: 4 hits with evidence, then unseen from t = 0.4.
  int a = -1, b = -1;
  for (int k = 0; k < 4; ++k) {
    std::vector<MapDetection> dets{Evidence(Det(5.0, 0.0, 0.1 * k))};
    if (k < 2) dets.push_back(Evidence(Det(0.0, 0.0, 0.1 * k)));
    const AssociationResult r = est.Step(m, 0.1 * k, dets);
    if (k == 0) {
      ASSERT_EQ(r.births.size(), 2u);
      for (const auto& [id, j] : r.births) {
        if (j == 0) {
          b = id;
        } else {
          a = id;
        }
      }
    }
    if (k == 1) {
      EXPECT_EQ(m.Track(a)->status, TrackStatus::kConfirmed);
      EXPECT_EQ(m.Track(a)->hits, 2);
    }
    if (k == 2) {
      EXPECT_EQ(m.Track(a)->status, TrackStatus::kCoasting);  // unseen 0.1 s
    }
  }
  // By t = 0.3 a is unseen for more than 0.2 s: dead, though confirmed.
  EXPECT_FALSE(m.Track(a).has_value() && m.Track(a)->status != TrackStatus::kDead);
  EXPECT_EQ(m.Track(b)->hits, 4);
  // b, with 4 hits, coasts past the tentative limit.
  for (int k = 4; k <= 6; ++k) est.Step(m, 0.1 * k, {});
  ASSERT_TRUE(m.Track(b).has_value());
  EXPECT_EQ(m.Track(b)->status, TrackStatus::kCoasting);
  for (int k = 7; k <= 20; ++k) est.Step(m, 0.1 * k, {});
  ASSERT_TRUE(m.Track(b).has_value());
  EXPECT_EQ(m.Track(b)->status, TrackStatus::kCoasting);
}

TEST(TrackManager, EvidenceConfirmHitsAtOrAboveConfirmHitsChangesNothing) {
  for (const int evidence_hits : {1, 4, 6}) {
    TrackManager::Options o;
    o.evidence_confirm_hits = evidence_hits;
    TrackManager m(o);
    ToyEstimator est;
    int confirmed_at = -1;
    for (int k = 0; k < 6 && confirmed_at < 0; ++k) {
      est.Step(m, 0.1 * k, {Evidence(Det(1.0, 1.0, 0.1 * k))});
      if (m.LiveTracks().at(0).status == TrackStatus::kConfirmed) confirmed_at = k + 1;
    }
    EXPECT_EQ(confirmed_at, std::min(evidence_hits, 4)) << evidence_hits;
  }
}

TEST(TrackManager, AddPersonEvidenceConfirmsATentativeTrackWithEnoughHits) {
  TrackManager m;
  ToyEstimator est;
  const int id = est.Step(m, 0.0, {Det(2.0, 0.0, 0.0)}).births.at(0).first;
  // One hit: marked, still tentative.
  m.AddPersonEvidence(id, 0.05);
  EXPECT_TRUE(m.Track(id)->person_evidence);
  EXPECT_EQ(m.Track(id)->status, TrackStatus::kTentative);
  // The next hit confirms it (the evidence is kept).
  est.Step(m, 0.1, {Det(2.0, 0.0, 0.1)});
  EXPECT_EQ(m.Track(id)->status, TrackStatus::kConfirmed);
  EXPECT_EQ(m.summary().evidence_confirmations, 1u);

  // Two hits first, then the evidence: confirmed at once, at its time.
  TrackManager m2;
  ToyEstimator est2;
  const int id2 = est2.Step(m2, 0.0, {Det(2.0, 0.0, 0.0)}).births.at(0).first;
  est2.Step(m2, 0.1, {Det(2.0, 0.0, 0.1)});
  ASSERT_EQ(m2.Track(id2)->status, TrackStatus::kTentative);
  m2.AddPersonEvidence(id2, 0.15);
  EXPECT_EQ(m2.Track(id2)->status, TrackStatus::kConfirmed);
  EXPECT_DOUBLE_EQ(m2.Track(id2)->confirmed_t, 0.15);
  EXPECT_EQ(m2.summary().confirmations, 1u);
  // Evidence for a confirmed track changes nothing but the mark.
  m2.AddPersonEvidence(id2, 0.18);
  EXPECT_EQ(m2.summary().confirmations, 1u);
}

TEST(TrackManager, AddPersonEvidenceForAnUnknownTrackOrBadTimeThrowsWithoutChange) {
  TrackManager m;
  ToyEstimator est;
  const int id = est.Step(m, 0.0, {Det(2.0, 0.0, 0.0)}).births.at(0).first;
  est.Step(m, 0.1, {Det(2.0, 0.0, 0.1)});
  const std::vector<TrackInfo> before = m.LiveTracks();
  const std::string summary_before = m.summary().BriefReport();
  try {
    m.AddPersonEvidence(id + 7, 0.15);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(id + 7)), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a live track"), std::string::npos) << e.what();
  }
  EXPECT_THROW(m.AddPersonEvidence(id, NAN), InputError);
  ExpectSameTracks(m.LiveTracks(), before);
  EXPECT_FALSE(m.Track(id)->person_evidence);
  EXPECT_EQ(m.summary().BriefReport(), summary_before);
}

TEST(TrackManager, ReacquireGateGivesACoastingTrackADriftedPersonBack) {
  // A person walks along x at 1 m/s, is unseen for 1.1 s and reappears
  // 1.2 m off the straight-line prediction (they turned). The prediction's
  // covariance is small (0.01 m^2), so the detection is far outside the
  // Mahalanobis gate (d^2 = 1.44 / 0.0125 = 115 > 9.21) but within
  // reacquire_gate_m: a birth without stage 3, the old id with it.
  for (const double gate_m : {0.0, 1.5}) {
    TrackManager::Options o;
    o.reacquire_gate_m = gate_m;
    TrackManager m(o);
    int id = -1;
    for (int k = 0; k <= 5; ++k) {
      const double t = 0.1 * k;
      const AssociationResult r =
          m.Step(t,
                 id < 0 ? std::vector<TrackPrediction>{} : std::vector{Pred(id, t, 0.0, 0.01)},
                 {Det(t, 0.0, t)});
      if (k == 0) id = r.births.at(0).first;
    }
    ASSERT_EQ(m.Track(id)->status, TrackStatus::kConfirmed);
    for (int k = 6; k <= 15; ++k) m.Step(0.1 * k, {Pred(id, 0.1 * k, 0.0, 0.01)}, {});
    ASSERT_EQ(m.Track(id)->status, TrackStatus::kCoasting);
    const AssociationResult r = m.Step(1.6, {Pred(id, 1.6, 0.0, 0.01)}, {Det(1.6, 1.2, 1.6)});
    if (gate_m > 0.0) {
      ASSERT_EQ(r.matches.size(), 1u);
      EXPECT_EQ(r.matches[0], std::make_pair(id, 0));
      EXPECT_NEAR(r.match_d2.at(0), 1.44 / 0.0125, 1e-6);
      EXPECT_TRUE(r.births.empty());
      EXPECT_EQ(m.summary().reacquisitions, 1u);
    } else {
      EXPECT_TRUE(r.matches.empty());
      EXPECT_EQ(r.births.size(), 1u);
    }
  }
}

TEST(TrackManager, ReacquireGateNeverTakesADetectionAnotherTrackMatched) {
  TrackManager::Options o;
  o.reacquire_gate_m = 3.0;
  TrackManager m(o);
  // Track a confirmed and coasting at (0, 0); track b confirmed at (1, 0).
  for (int k = 0; k < 4; ++k) {
    const double t = 0.1 * k;
    std::vector<TrackPrediction> p;
    if (k > 0) p = {Pred(1, 0.0, 0.0, 0.01), Pred(2, 1.0, 0.0, 0.01)};
    m.Step(t, p, {Det(0.0, 0.0, t), Det(1.0, 0.0, t)});
  }
  m.Step(0.4, {Pred(1, 0.0, 0.0, 0.01), Pred(2, 1.0, 0.0, 0.01)}, {Det(1.0, 0.0, 0.4)});
  ASSERT_EQ(m.Track(1)->status, TrackStatus::kCoasting);
  const AssociationResult r =
      m.Step(0.5, {Pred(1, 0.0, 0.0, 0.01), Pred(2, 1.0, 0.0, 0.01)}, {Det(1.02, 0.0, 0.5)});
  ASSERT_EQ(r.matches.size(), 1u);
  EXPECT_EQ(r.matches[0], std::make_pair(2, 0));  // b keeps its own detection
  EXPECT_EQ(m.Track(1)->status, TrackStatus::kCoasting);
}

TEST(ToMapFrame, PositionAndFirstOrderCovarianceMatchNumericJacobian) {
  PersonDetection d;
  d.p_base = Eigen::Vector2d(2.0, -1.0);
  d.covariance_base << 0.02, 0.005, 0.005, 0.03;
  const Pose2 T_map_base(1.0, 2.0, 0.7);
  Eigen::Matrix3d sigma;
  sigma << 0.04, 0.01, 0.002, 0.01, 0.09, -0.003, 0.002, -0.003, 0.01;
  const MapDetection m = ToMapFrame(d, T_map_base, sigma);
  EXPECT_TRUE(m.p_map.isApprox(T_map_base * d.p_base, 1e-12));
  // Numeric Jacobian of p_map with respect to (x, y, theta).
  Eigen::Matrix<double, 2, 3> J;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d plus = T_map_base.vector(), minus = T_map_base.vector();
    plus[k] += h;
    minus[k] -= h;
    J.col(k) =
        (Pose2(plus.head<2>(), plus[2]) * d.p_base - Pose2(minus.head<2>(), minus[2]) * d.p_base) /
        (2.0 * h);
  }
  const Eigen::Matrix2d R = T_map_base.rotation();
  const Eigen::Matrix2d expected =
      R * d.covariance_base * R.transpose() + J * sigma * J.transpose();
  EXPECT_TRUE(m.covariance_map.isApprox(expected, 1e-8)) << m.covariance_map << "\n" << expected;
  EXPECT_EQ(m.detection.p_base, d.p_base);  // the detection is kept as is
  // Zero robot covariance: just the rotated detection covariance.
  const MapDetection exact = ToMapFrame(d, T_map_base, Eigen::Matrix3d::Zero());
  EXPECT_TRUE(exact.covariance_map.isApprox(R * d.covariance_base * R.transpose(), 1e-12));
}

TEST(ToMapFrame, BadPoseOrCovarianceThrows) {
  const PersonDetection d;
  EXPECT_THROW(ToMapFrame(d, Pose2(NAN, 0.0, 0.0), Eigen::Matrix3d::Identity()), InputError);
  Eigen::Matrix3d asym = Eigen::Matrix3d::Identity();
  asym(0, 1) = 0.5;
  EXPECT_THROW(ToMapFrame(d, Pose2(), asym), InputError);
  EXPECT_THROW(ToMapFrame(d, Pose2(), -Eigen::Matrix3d::Identity()), InputError);
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(2, 2) = NAN;
  EXPECT_THROW(ToMapFrame(d, Pose2(), nan), InputError);
}

}  // namespace
}  // namespace bcm::estimation
