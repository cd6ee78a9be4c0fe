// Policy geometry and decision costs (docs/policy.md): an 8 m x 6 m room at
// 5 cm cells with walls and a dividing wall, the default robot (0.3 m circle,
// 0.1 m clearance) and a few people.
#include <benchmark/benchmark.h>

#include "bcm/policy/policy.h"

namespace bcm::policy {
namespace {

ObstacleMap Room() {
  ObstacleMap map(160, 120, 0.05, Eigen::Vector2d::Zero());
  map.MarkBox({0.0, 0.0}, {8.0, 0.1});
  map.MarkBox({0.0, 5.9}, {8.0, 6.0});
  map.MarkBox({0.0, 0.0}, {0.1, 6.0});
  map.MarkBox({7.9, 0.0}, {8.0, 6.0});
  map.MarkBox({5.0, 0.0}, {5.1, 4.5});
  return map;
}

TrackedPerson Person(int id, double x, double y) {
  TrackedPerson p;
  p.id = id;
  p.p_map = {x, y};
  return p;
}

const std::vector<Eigen::Vector2d> kPath = {{1.0, 3.0}, {4.0, 3.0}, {4.0, 5.0}, {7.0, 5.0}};
const std::vector<TrackedPerson> kPeople = {
    Person(1, 3.0, 3.2), Person(2, 5.7, 2.0), Person(3, 6.5, 5.0), Person(4, 2.0, 1.0)};

void BM_GeometryConstruction(benchmark::State& state) {
  const ObstacleMap map = Room();
  for (auto _ : state) {
    PolicyGeometry g(map);
    benchmark::DoNotOptimize(g.InflatedRadius());
  }
}
BENCHMARK(BM_GeometryConstruction)->Unit(benchmark::kMillisecond);

void BM_PoseFree(benchmark::State& state) {
  PolicyGeometry g(Room());
  for (auto _ : state)
    benchmark::DoNotOptimize(g.PoseFree(estimation::Pose2(2.8, 3.0, 0.0), kPeople));
}
BENCHMARK(BM_PoseFree)->Unit(benchmark::kMicrosecond);

void BM_SweepPath(benchmark::State& state) {
  PolicyGeometry g(Room());
  for (auto _ : state) benchmark::DoNotOptimize(g.SweepPath(kPath, kPeople).collides);
}
BENCHMARK(BM_SweepPath)->Unit(benchmark::kMicrosecond);

void BM_ShortestPathAroundWall(benchmark::State& state) {
  PolicyGeometry g(Room());
  for (auto _ : state) benchmark::DoNotOptimize(g.ShortestPath({3.0, 2.0}, {6.5, 2.0}).length_m);
}
BENCHMARK(BM_ShortestPathAroundWall)->Unit(benchmark::kMicrosecond);

// The person behind the wall: most candidates occluded, the robot goes around.
void BM_ApproachPoseBehindWall(benchmark::State& state) {
  PolicyGeometry g(Room());
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        g.ApproachPose(kPeople[1], estimation::Pose2(3.0, 2.0, 0.0), kPeople, kPath).pose);
  }
}
BENCHMARK(BM_ApproachPoseBehindWall)->Unit(benchmark::kMicrosecond);

// A tick with nobody to respond to (the common case) and one that plans an approach.
void BM_PolicyTickQuiet(benchmark::State& state) {
  Policy policy(Room(), kPath);
  PolicyInput in;
  in.T_map_robot = estimation::Pose2(1.5, 3.0, 0.0);
  in.people = kPeople;
  double t = 0.0;
  for (auto _ : state) {
    in.t_s = t += 0.1;
    benchmark::DoNotOptimize(policy.Tick(in).state);
  }
}
BENCHMARK(BM_PolicyTickQuiet)->Unit(benchmark::kMicrosecond);

void BM_PolicyTickStartsApproach(benchmark::State& state) {
  PolicyInput in;
  in.T_map_robot = estimation::Pose2(1.5, 3.0, 0.0);
  in.people = kPeople;
  in.events = {{1, {{10, 10}, 0.0, 3.5}}};
  Policy::Options o;
  o.cooldown_s = 0.0;
  const ObstacleMap map = Room();
  for (auto _ : state) {
    state.PauseTiming();
    Policy policy(map, kPath, o);
    state.ResumeTiming();
    benchmark::DoNotOptimize(policy.Tick(in).state);
  }
}
BENCHMARK(BM_PolicyTickStartsApproach)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bcm::policy
