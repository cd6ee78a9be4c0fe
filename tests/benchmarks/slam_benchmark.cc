// Figures for docs/slam.md: 2D laser SLAM on the Intel 910-scan log
// (../shared/data/slam/intel/intel_910_flaser_abs_time.log), one core.
//  - BM_ConsecutiveScanMatch: ScanMatcher::Match of scan i against a
//    10-scan submap of its predecessors placed at their reference poses (the
//    consecutive match LaserSlam runs), with LaserSlam's default matcher
//    options; one iteration = one match, cycling over the log.
//  - BM_OnlineLaserSlamIntel: the whole log through OnlineLaserSlam (one
//    AddScan per scan, then Finish), as `bcm slam` runs it. Counters:
//    update_median_ms / update_max_ms per AddScan (front end plus any solve
//    closing loops trigger), finish_ms (the final full solve), and the
//    Kuemmerle relations error on intel.relations (trans_mean_m,
//    rot_mean_deg), loops accepted.
//
//   build-slam/tests/benchmarks/slam_benchmark
#include <algorithm>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/estimation/slam/laser_slam.h"
#include "bcm/estimation/slam/scan_matcher.h"
#include "bcm/evaluation/datasets/carmen_reader.h"
#include "bcm/evaluation/datasets/relations_reader.h"
#include "bcm/evaluation/slam/slam_evaluation.h"

#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

using Clock = std::chrono::steady_clock;

const evaluation::CarmenLog& IntelLog() {
  static const evaluation::CarmenLog log = evaluation::CarmenReader().Read(
      bcm::testing::SharedData("slam/intel/intel_910_flaser_abs_time.log"));
  return log;
}

void BM_ConsecutiveScanMatch(benchmark::State& state) {
  const evaluation::CarmenLog& log = IntelLog();
  const LaserSlam::Options options;
  std::vector<std::vector<Eigen::Vector2d>> points;
  for (const evaluation::CarmenScan& s : log.scans) {
    points.push_back(PreprocessScan(s.scan, options.filter).points);
  }
  const ScanMatcher matcher(options.matcher);
  std::size_t i = 10;
  for (auto _ : state) {
    state.PauseTiming();
    // The submap of scans i-10 .. i-1 in the frame of scan i-1, at the
    // reference poses (only to place them; the match starts from odometry).
    std::vector<Eigen::Vector2d> submap;
    const Pose2 T_prev_world = log.scans[i - 1].reference_T_world_base.inverse();
    for (std::size_t k = i - 10; k < i; ++k) {
      const Pose2 T = T_prev_world * log.scans[k].reference_T_world_base;
      for (const auto& p : points[k]) submap.push_back(T * p);
    }
    const Pose2 guess = log.scans[i - 1].T_odom_base.between(log.scans[i].T_odom_base);
    state.ResumeTiming();
    benchmark::DoNotOptimize(matcher.Match(submap, points[i], guess));
    i = i + 1 < log.scans.size() ? i + 1 : 10;
  }
}
BENCHMARK(BM_ConsecutiveScanMatch)->Unit(benchmark::kMillisecond);

void BM_OnlineLaserSlamIntel(benchmark::State& state) {
  const evaluation::CarmenLog& log = IntelLog();
  std::vector<SlamScan> input;
  std::vector<double> times;
  for (const evaluation::CarmenScan& s : log.scans) {
    input.push_back({s.scan, s.T_odom_base});
    times.push_back(s.scan.t);
  }
  const evaluation::RelationsFile relations =
      evaluation::RelationsReader().Read(bcm::testing::SharedData("slam/intel/intel.relations"));
  const evaluation::RelationMatching matching =
      evaluation::MatchRelationsToScans(relations.relations, times);
  std::vector<double> update_ms;
  double finish_ms = 0.0;
  LaserSlamResult result;
  for (auto _ : state) {
    update_ms.clear();
    OnlineLaserSlam slam;
    for (const SlamScan& s : input) {
      const auto t0 = Clock::now();
      benchmark::DoNotOptimize(slam.AddScan(s));
      update_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    const auto t0 = Clock::now();
    result = slam.Finish();
    finish_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  std::sort(update_ms.begin(), update_ms.end());
  const evaluation::RelationsScore score =
      ScoreRelations(relations.relations, matching.matched, result.T_world_scan);
  state.counters["update_median_ms"] = update_ms[update_ms.size() / 2];
  state.counters["update_max_ms"] = update_ms.back();
  state.counters["finish_ms"] = finish_ms;
  state.counters["trans_mean_m"] = score.trans_mean_m;
  state.counters["rot_mean_deg"] = score.rot_mean_deg;
  state.counters["relations"] = static_cast<double>(score.n);
  state.counters["loops_accepted"] = static_cast<double>(result.summary.loops_accepted);
}
BENCHMARK(BM_OnlineLaserSlamIntel)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace bcm::estimation
