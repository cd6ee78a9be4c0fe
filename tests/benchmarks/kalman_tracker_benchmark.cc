// Figures for docs/tracking.md: the constant-velocity Kalman baseline
// (KalmanPeopleTracker, association by TrackManager) on synthetic scenes.
//  - BM_KalmanTrackerStep/N: one Step at 10 Hz with N people walking in a
//    20 m x 20 m room (about 1 m/s, smooth turns, reflected at the walls),
//    each detected with probability 0.9 and 0.05 m noise, plus 2 uniform
//    clutter detections per scan. Scenes of 3000 steps (5 min) are made
//    before timing; the tracker restarts (untimed) when a scene is used up.
//    Counter tracks: confirmed tracks returned per step.
//  - BM_ClutterFalseConfirmations/hits/coast_ms/clutter: 50 scenes of 30 s
//    (seeds 0..49), one person walking and `clutter` uniform clutter
//    detections per scan over 20 m x 20 m; counts the clutter tracks that
//    got confirmed, for TrackManager::Options confirm_hits and
//    tentative_max_coast_s (ms). Not a timing: the counters are the result.
//
//   build/tests/benchmarks/kalman_tracker_benchmark
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/estimation/people/kalman_tracker.h"

namespace bcm::estimation {
namespace {

MapDetection Det(const Eigen::Vector2d& p, double t, double sd_m) {
  MapDetection d;
  d.detection.t = t;
  d.detection.p_base = p;  // the robot at the room's centre, the map origin
  d.detection.covariance_base = sd_m * sd_m * Eigen::Matrix2d::Identity();
  d.detection.confidence = 0.9;
  d.p_map = p;
  d.covariance_map = d.detection.covariance_base;
  return d;
}

std::vector<std::vector<MapDetection>> MakeScene(int people, int steps, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> room(-10.0, 10.0), angle(-M_PI, M_PI), u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.05), turn(0.0, 0.3);
  std::vector<Eigen::Vector2d> p(people);
  std::vector<double> heading(people), speed(people);
  for (int i = 0; i < people; ++i) {
    p[i] = Eigen::Vector2d(room(rng), room(rng));
    heading[i] = angle(rng);
    speed[i] = 0.6 + 0.8 * u(rng);
  }
  const double dt = 0.1;
  std::vector<std::vector<MapDetection>> scene(steps);
  for (int k = 0; k < steps; ++k) {
    const double t = dt * k;
    for (int i = 0; i < people; ++i) {
      heading[i] += turn(rng) * std::sqrt(dt);
      p[i] += speed[i] * dt * Eigen::Vector2d(std::cos(heading[i]), std::sin(heading[i]));
      for (int a = 0; a < 2; ++a) {
        if (std::abs(p[i][a]) > 10.0) {
          p[i][a] = std::copysign(20.0, p[i][a]) - p[i][a];
          heading[i] = a == 0 ? M_PI - heading[i] : -heading[i];
        }
      }
      if (u(rng) < 0.9)
        scene[k].push_back(Det(p[i] + Eigen::Vector2d(noise(rng), noise(rng)), t, 0.05));
    }
    for (int c = 0; c < 2; ++c)
      scene[k].push_back(Det(Eigen::Vector2d(room(rng), room(rng)), t, 0.05));
  }
  return scene;
}

void BM_KalmanTrackerStep(benchmark::State& state) {
  const int people = static_cast<int>(state.range(0));
  const int steps = 3000;
  const auto scene = MakeScene(people, steps, 1);
  auto tracker = std::make_unique<KalmanPeopleTracker>();
  int k = 0;
  std::size_t reported = 0, step_count = 0;
  for (auto _ : state) {
    if (k == steps) {
      state.PauseTiming();
      tracker = std::make_unique<KalmanPeopleTracker>();
      k = 0;
      state.ResumeTiming();
    }
    const auto out = tracker->Step(0.1 * k, scene[k]);
    benchmark::DoNotOptimize(out.data());
    reported += out.size();
    ++step_count;
    ++k;
  }
  state.counters["tracks"] = static_cast<double>(reported) / static_cast<double>(step_count);
}
BENCHMARK(BM_KalmanTrackerStep)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);

void BM_ClutterFalseConfirmations(benchmark::State& state) {
  KalmanPeopleTracker::Options o;
  o.manager.confirm_hits = static_cast<int>(state.range(0));
  o.manager.tentative_max_coast_s = 1e-3 * static_cast<double>(state.range(1));
  o.report_coasting_max_s = 0.0;
  const int clutter = static_cast<int>(state.range(2));
  double false_confirmations = 0.0, births = 0.0;
  unsigned seed = 0;
  for (auto _ : state) {
    KalmanPeopleTracker tracker(o);
    std::mt19937 rng(seed++);
    std::uniform_real_distribution<double> room(-10.0, 10.0);
    std::normal_distribution<double> noise(0.0, 0.05);
    for (int k = 0; k < 300; ++k) {
      const double t = 0.1 * k;
      std::vector<MapDetection> dets = {Det(
          Eigen::Vector2d(-5.0 + 0.4 * t, 3.0) + Eigen::Vector2d(noise(rng), noise(rng)), t, 0.05)};
      for (int c = 0; c < clutter; ++c) {
        dets.push_back(Det(Eigen::Vector2d(room(rng), room(rng)), t, 0.05));
      }
      benchmark::DoNotOptimize(tracker.Step(t, dets).size());
    }
    // The person's track is the one confirmation that is not clutter.
    false_confirmations += static_cast<double>(tracker.manager().summary().confirmations) - 1.0;
    births += static_cast<double>(tracker.manager().summary().births);
  }
  state.counters["false_confirmations"] = false_confirmations;
  state.counters["births"] = births;
  state.counters["false_per_1000_births"] = 1000.0 * false_confirmations / births;
}
BENCHMARK(BM_ClutterFalseConfirmations)
    ->Args({3, 300, 3})
    ->Args({3, 200, 3})
    ->Args({4, 300, 3})
    ->Args({4, 200, 3})
    ->Args({4, 200, 6})
    ->Iterations(50)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bcm::estimation
