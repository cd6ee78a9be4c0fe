// Figures for docs/people-detection.md: PeopleDetector::Detect per scan.
//  - Synthetic 361-beam scan (LaserSetup's default, 180 deg at 0.5 deg) of
//    a room (three walls) with three people (two leg pairs and one seated
//    torso) and a pole (a single leg without a map), without a map and with
//    a static map (the LikelihoodField of an OccupancyGrid built from a scan
//    of the room with the pole and without the people).
//  - The real 768-beam leg_tracker scans of positive_1 (197 scans), one
//    Detect per iteration, cycling over them.
//  - DetectFromSkeleton with the laser range (runs the detector on the scan).
//
//   build/tests/benchmarks/people_detector_benchmark --benchmark_min_time=1
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/estimation/people/people_detector.h"
#include "bcm/estimation/slam/likelihood_field.h"
#include "bcm/estimation/slam/occupancy_grid.h"
#include "bcm/evaluation/datasets/leg_tracker_reader.h"

#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

struct Circle {
  Eigen::Vector2d c;
  double r;
};
struct Segment {
  Eigen::Vector2d a, b;
};

LaserScan Cast(const std::vector<Circle>& circles, const std::vector<Segment>& segments) {
  LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 360;
  scan.range_min_m = 0.02;
  scan.range_max_m = 8.0;
  scan.ranges_m.assign(361, scan.range_max_m);
  for (int i = 0; i < 361; ++i) {
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = std::numeric_limits<double>::infinity();
    for (const Circle& k : circles) {
      const double b = d.dot(k.c);
      const double disc = b * b - (k.c.squaredNorm() - k.r * k.r);
      if (disc >= 0.0 && b - std::sqrt(disc) > 0.0) best = std::min(best, b - std::sqrt(disc));
    }
    for (const Segment& s : segments) {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = -d.x() * e.y() + d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const double t = (-s.a.x() * e.y() + s.a.y() * e.x()) / den;
      const double u = (d.x() * s.a.y() - d.y() * s.a.x()) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    if (best < scan.range_max_m) scan.ranges_m[i] = best + 0.005 * std::sin(12.9898 * i);
  }
  return scan;
}

const std::vector<Segment> kRoom = {
    {{-1.0, 3.0}, {6.0, 3.0}}, {{6.0, 3.0}, {6.0, -3.0}}, {{6.0, -3.0}, {-1.0, -3.0}}};
const std::vector<Circle> kPeople = {{{2.0, 0.15}, 0.06},
                                     {{2.1, -0.12}, 0.06},
                                     {{3.5, 1.5}, 0.06},
                                     {{3.4, 1.8}, 0.06},
                                     {{4.0, -1.5}, 0.2},
                                     {{1.0, -1.0}, 0.05}};

void BM_DetectSyntheticNoMap(benchmark::State& state) {
  const LaserScan scan = Cast(kPeople, kRoom);
  const PeopleDetector detector;
  for (auto _ : state) {
    PeopleDetector::Result r = detector.Detect(scan, Pose2());
    benchmark::DoNotOptimize(r);
  }
  state.counters["people"] = detector.Detect(scan, Pose2()).people.size();
}
BENCHMARK(BM_DetectSyntheticNoMap)->Unit(benchmark::kMicrosecond);

void BM_DetectSyntheticWithMap(benchmark::State& state) {
  OccupancyGrid grid;
  (void)grid.Build({Cast({kPeople.back()}, kRoom)}, {Pose2()});  // the room and the pole
  const LikelihoodField field(grid);
  const StaticMap map(field);
  const LaserScan scan = Cast(kPeople, kRoom);
  const PeopleDetector detector;
  for (auto _ : state) {
    PeopleDetector::Result r = detector.Detect(scan, Pose2(), &map, Pose2());
    benchmark::DoNotOptimize(r);
  }
  state.counters["people"] = detector.Detect(scan, Pose2(), &map, Pose2()).people.size();
}
BENCHMARK(BM_DetectSyntheticWithMap)->Unit(benchmark::kMicrosecond);

void BM_DetectLegTrackerPositive1(benchmark::State& state) {
  const evaluation::LegTrackerScans file = evaluation::LegTrackerReader().ReadScans(
      testing::SharedData("people/leg_tracker/positive_1_extracted_scans.txt"));
  const PeopleDetector detector;
  std::size_t i = 0;
  for (auto _ : state) {
    PeopleDetector::Result r = detector.Detect(file.scans[i].scan, Pose2());
    benchmark::DoNotOptimize(r);
    i = (i + 1) % file.scans.size();
  }
  state.counters["beams"] = file.scans[0].scan.ranges_m.size();
}
BENCHMARK(BM_DetectLegTrackerPositive1)->Unit(benchmark::kMicrosecond);

void BM_DetectFromSkeletonWithLaser(benchmark::State& state) {
  const LaserScan scan = Cast(kPeople, kRoom);
  CameraSetup camera;
  perception::Skeleton2D s;
  // A person at (2.05, 0.0), 1.7 m tall, seen by the default camera.
  const double z = 2.05, fy = camera.fy_px, cy = camera.cy_px, cx = camera.cx_px;
  s.Set(perception::Coco18::kNeck, {cx, cy - fy * (1.39 - camera.height_m) / z}, 0.9);
  s.Set(perception::Coco18::kRHip, {cx - 20.0, cy - fy * (0.90 - camera.height_m) / z}, 0.8);
  s.Set(perception::Coco18::kLHip, {cx + 20.0, cy - fy * (0.90 - camera.height_m) / z}, 0.8);
  s.Set(perception::Coco18::kRAnkle, {cx - 20.0, cy - fy * (0.066 - camera.height_m) / z}, 0.7);
  const CameraDetectionOptions options;
  for (auto _ : state) {
    auto d = DetectFromSkeleton(s, camera, 0.0, &scan, Pose2(), options);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_DetectFromSkeletonWithLaser)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bcm::estimation
