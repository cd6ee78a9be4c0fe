// Figures for docs/pipeline.md "Smoothing a recorded log": the pipeline
// with Options::smooth_body_beliefs on a simulated exhibition log (the
// builtin scenario, its random visitors, 600 s; seeds 1-3, one benchmark
// each), a GRU-DHN trained at start-up as the tour guide trains it
// (simulation::TrainSimulatedBodyModel, scale 0.5, the log's seed). The
// timed part is Pipeline::SmoothedBodyBeliefs() after Finish (every
// track's windows smoothed). The counters compare each window's filtered
// and smoothed belief with the simulator's truth:
//   windows      windows classified (all tracks)
//   labelled     windows with a true behavior: the track's position at the
//                nearest decision step (within 1 s) has one true person
//                within 0.5 m (and no second one) at the nearest truth
//                record
//   filtered_acc / smoothed_acc   the share of labelled windows whose most
//                probable behavior is the true one
//   filtered_p / smoothed_p       the mean probability given to the true
//                behavior
//   sit, pick_up labelled windows whose true behavior is sit, pick up
//   filtered_acc_other / smoothed_acc_other   filtered_acc / smoothed_acc
//                over those (not standing) windows only
//   kept_kb      the windows kept (sizeof(BodyWindow) each), kB
//
//   build/tests/benchmarks/pipeline_smoothing_benchmark --benchmark_min_time=0.5
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/pipeline/pipeline.h"
#include "bcm/simulation/body_training.h"
#include "bcm/simulation/scenario.h"

#include "pipeline/pipeline_testing.h"
#include "testing/simulated_log.h"

namespace bcm::pipeline {
namespace {

namespace est = bcm::estimation;

struct Run {
  std::unique_ptr<Pipeline> pipeline;
  // Per track id, the decision steps' (time, position).
  std::map<int, std::map<double, Eigen::Vector2d>> positions;
  std::map<double, std::vector<est::PersonTruth>> truth;
};

Run MakeRun(int seed) {
  const double duration_s = 600.0;
  const testing::SimulatedLog log =
      testing::SimulateExhibition(duration_s, true, seed, "pipeline_smoothing_benchmark");
  const simulation::Scenario scenario = simulation::BuiltinExhibitionScenario();
  const perception::BodyModel model =
      simulation::TrainSimulatedBodyModel(*scenario.camera,
                                          scenario.robot.options.max_v_mps,
                                          scenario.robot.options.max_omega_radps,
                                          0.5,
                                          seed,
                                          nullptr);
  Pipeline::Options o = testing::OptionsForWorld(log, duration_s);
  o.slammot.initial_pose = log.start;
  o.reorder_latency_s = 0.0;
  o.smooth_body_beliefs = true;
  Run run;
  run.pipeline = std::make_unique<Pipeline>(log.header, o, model);
  for (const est::LogRecord& r : log.records) {
    if (const auto* g = std::get_if<est::GroundTruthRecord>(&r)) {
      run.truth[g->t] = g->people;
      continue;
    }
    (void)run.pipeline->Add(r);
    for (const Snapshot& s : run.pipeline->TakeSnapshots()) {
      for (const TrackOutput& t : s.tracks) run.positions[t.id][s.t_s] = t.p_map;
    }
  }
  run.pipeline->Finish();
  return run;
}

// The entry of `m` nearest to t (nullptr for an empty map).
template <typename T>
const std::pair<const double, T>* Nearest(const std::map<double, T>& m, double t) {
  if (m.empty()) return nullptr;
  auto it = m.lower_bound(t);
  if (it == m.end()) return &*std::prev(it);
  if (it != m.begin() && t - std::prev(it)->first < it->first - t) --it;
  return &*it;
}

// The true behavior of track `id` at t, when one person alone is near it.
std::optional<int> TrueBehavior(const Run& run, int id, double t) {
  const auto track = run.positions.find(id);
  if (track == run.positions.end()) return std::nullopt;
  const auto* p = Nearest(track->second, t);
  const auto* people = Nearest(run.truth, t);
  if (!p || !people || std::abs(p->first - t) > 1.0) return std::nullopt;
  std::optional<int> found;
  for (const est::PersonTruth& person : people->second) {
    if ((person.p_map - p->second).norm() > 0.5) continue;
    if (found) return std::nullopt;  // two people near: no label
    found = static_cast<int>(person.body);
  }
  return found;
}

int ArgMax(const perception::BodyProbabilities& b) {
  int k = 0;
  for (int i = 1; i < perception::kNumBodyBehaviors; ++i) k = b[i] > b[k] ? i : k;
  return k;
}

void BM_SmoothedBodyBeliefs(benchmark::State& state) {
  static std::map<int, Run> runs;
  const int seed = static_cast<int>(state.range(0));
  if (!runs.count(seed)) runs.emplace(seed, MakeRun(seed));
  const Run& run = runs.at(seed);
  std::map<int, std::vector<BodyBeliefStep>> smoothed;
  for (auto _ : state) {
    smoothed = run.pipeline->SmoothedBodyBeliefs();
    benchmark::DoNotOptimize(smoothed);
  }
  double windows = 0, labelled = 0, filtered_ok = 0, smoothed_ok = 0, filtered_p = 0,
         smoothed_p = 0;
  double per_class[perception::kNumBodyBehaviors] = {};
  double other_filtered_ok = 0, other_smoothed_ok = 0;
  for (const auto& [id, steps] : smoothed) {
    for (const BodyBeliefStep& s : steps) {
      ++windows;
      const std::optional<int> truth = TrueBehavior(run, id, s.t_s);
      if (!truth) continue;
      ++labelled;
      filtered_ok += ArgMax(s.filtered) == *truth;
      smoothed_ok += ArgMax(s.smoothed) == *truth;
      filtered_p += s.filtered[*truth];
      smoothed_p += s.smoothed[*truth];
      ++per_class[*truth];
      if (*truth != static_cast<int>(perception::BodyBehavior::kStand)) {
        other_filtered_ok += ArgMax(s.filtered) == *truth;
        other_smoothed_ok += ArgMax(s.smoothed) == *truth;
      }
    }
  }
  state.counters["windows"] = windows;
  state.counters["labelled"] = labelled;
  state.counters["filtered_acc"] = labelled > 0 ? filtered_ok / labelled : 0.0;
  state.counters["smoothed_acc"] = labelled > 0 ? smoothed_ok / labelled : 0.0;
  state.counters["filtered_p"] = labelled > 0 ? filtered_p / labelled : 0.0;
  state.counters["smoothed_p"] = labelled > 0 ? smoothed_p / labelled : 0.0;
  const double other = labelled - per_class[static_cast<int>(perception::BodyBehavior::kStand)];
  state.counters["sit"] = per_class[static_cast<int>(perception::BodyBehavior::kSit)];
  state.counters["pick_up"] = per_class[static_cast<int>(perception::BodyBehavior::kPickUp)];
  state.counters["filtered_acc_other"] = other > 0 ? other_filtered_ok / other : 0.0;
  state.counters["smoothed_acc_other"] = other > 0 ? other_smoothed_ok / other : 0.0;
  state.counters["kept_kb"] = windows * sizeof(BodyWindow) / 1000.0;
}
BENCHMARK(BM_SmoothedBodyBeliefs)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bcm::pipeline
