// Figures for docs/body-behavior.md: training time of the body behavior
// networks on the simulated 3-class set (bcm/simulation/skeleton_dataset.h,
// the paper's Table 2 counts: 10622 windows, seed 1), one fold of the
// 3-fold cross-validation by person as the training set (two thirds of
// the people, about 7100 windows), the experiment's network (m = 32,
// L = 2, n = 8 per layer, growth off so every iteration does the same
// work), batch 32, augmentation on, no validation.
//  - BM_SimulatedDataset: generating the whole set (render + windows).
//  - BM_TrainGruDhnEpoch / BM_TrainDhnEpoch: one training epoch (forward,
//    backpropagation through time, Adam) over the training fold; counter
//    windows/s.
// A full cross-validation run trains for up to --epochs epochs per fold
// and network (early stopping), so its time is about epochs x this.
//
//   build/tests/benchmarks/body_training_benchmark --benchmark_min_time=1
#include <stdexcept>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/perception/body/body_network.h"
#include "bcm/perception/body/body_trainer.h"
#include "bcm/perception/body/body_window.h"
#include "bcm/simulation/skeleton_dataset.h"

namespace bcm::perception {
namespace {

const std::vector<BodySample>& TrainingFold() {
  static const std::vector<BodySample> samples = [] {
    const auto data = simulation::MakeSkeletonDataset({}, 1);
    std::vector<BodySample> out;
    for (const auto& w : data.windows) {
      BodySample s;
      if (w.person % 3 == 0 || !EncodeBodyWindow(w.frames, &s.window)) continue;
      s.label = static_cast<int>(w.body);
      s.group = w.episode;
      out.push_back(std::move(s));
    }
    if (out.empty()) throw std::runtime_error("no simulated windows");
    return out;
  }();
  return samples;
}

void BM_SimulatedDataset(benchmark::State& state) {
  std::size_t windows = 0;
  for (auto _ : state) {
    const auto data = simulation::MakeSkeletonDataset({}, 1);
    windows = data.windows.size();
    benchmark::DoNotOptimize(data.windows.data());
  }
  state.counters["windows"] = static_cast<double>(windows);
  state.counters["windows/s"] = benchmark::Counter(static_cast<double>(windows),
                                                   benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimulatedDataset)->Unit(benchmark::kMillisecond);

void TrainEpoch(benchmark::State& state, BodyNetworkKind kind) {
  const auto& samples = TrainingFold();
  BodyNetworkConfig config;
  config.kind = kind;
  BodyNetwork initial(config);
  initial.InitializeRandom(1);
  BodyTrainerOptions options;
  options.max_epochs = 1;
  options.validation_fraction = 0.0;
  options.growth.enabled = false;
  for (auto _ : state) {
    BodyNetwork net = initial;
    const auto summary = TrainBodyNetwork(options, samples, &net);
    benchmark::DoNotOptimize(summary.epochs.back().train_loss);
  }
  state.counters["windows"] = static_cast<double>(samples.size());
  state.counters["windows/s"] = benchmark::Counter(static_cast<double>(samples.size()),
                                                   benchmark::Counter::kIsIterationInvariantRate);
}

void BM_TrainGruDhnEpoch(benchmark::State& state) { TrainEpoch(state, BodyNetworkKind::kGruDhn); }
BENCHMARK(BM_TrainGruDhnEpoch)->Unit(benchmark::kMillisecond);

void BM_TrainDhnEpoch(benchmark::State& state) { TrainEpoch(state, BodyNetworkKind::kDhn); }
BENCHMARK(BM_TrainDhnEpoch)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bcm::perception
