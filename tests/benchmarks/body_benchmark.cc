// Figures for docs/body-behavior.md: inference of the paper's 10 x 128
// GRU-DHN (m = 128 pass units, n = 128 growing units per layer, 10 layers,
// 5-frame windows of 54 features, 3 classes) for one person (B = 1) on one
// core. The inputs are real encoded windows (UTKinect-Action3D s01 body-3,
// projected to 2D, 5 fps); the weights are seeded random (the time does not
// depend on their values).
//  - BM_BodyWindowFloat: BodyGruDhnInference::ClassifyWindow, a full
//    5-frame window from a zero state (the trained semantics).
//  - BM_BodyStreamingStepFloat: BodyGruDhnInference::Step, one new frame
//    with the recurrent state carried.
//  - BM_BodyWindowDouble: BodyNetwork::Forward (double, the training code
//    path), the reference.
//  - BM_BodyClassifierPush: BodyBehaviorClassifier::Push, one new frame of
//    the streaming classifier (encodes and runs its 5-frame window on the
//    float path).
// Counter GFLOP/s: 2 x multiply-adds of the matrix products per second
// (BodyGruDhnInference::FlopsPerWindow / FlopsPerStep).
//
//   build/tests/benchmarks/body_benchmark --benchmark_min_time=2
#include <stdexcept>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/evaluation/body/body_evaluation.h"
#include "bcm/perception/body/body_classifier.h"
#include "bcm/perception/body/body_gru_dhn_inference.h"
#include "bcm/perception/body/body_network.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

BodyNetwork PaperNetwork() {
  BodyNetworkConfig config;
  config.width = 128;
  config.layers = 10;
  config.growing_units.assign(10, 128);
  config.num_classes = 3;
  BodyNetwork net(config);
  net.InitializeRandom(1);
  return net;
}

const std::vector<BodySample>& RealWindows() {
  static const std::vector<BodySample> windows = [] {
    evaluation::UtkinectOptions o;
    o.subjects = {"s01"};
    const auto data = evaluation::LoadUtkinect(testing::SharedData("skeletons/utkinect"), o);
    auto w = evaluation::MakeUtkinectWindows(data, evaluation::UtkinectProtocol::kBody3, {});
    if (w.samples.empty()) throw std::runtime_error("no UTKinect s01 body-3 windows");
    return w.samples;
  }();
  return windows;
}

void BM_BodyWindowFloat(benchmark::State& state) {
  BodyGruDhnInference fast(PaperNetwork());
  const auto& windows = RealWindows();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fast.ClassifyWindow(windows[i].window).data());
    i = (i + 1) % windows.size();
  }
  state.counters["MFLOP"] = fast.FlopsPerWindow() / 1e6;
  state.counters["GFLOP/s"] =
      benchmark::Counter(fast.FlopsPerWindow() * 1e-9 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BodyWindowFloat)->Unit(benchmark::kMillisecond);

void BM_BodyStreamingStepFloat(benchmark::State& state) {
  BodyGruDhnInference fast(PaperNetwork());
  const auto& windows = RealWindows();
  std::vector<Eigen::VectorXd> frames;
  for (const auto& w : windows) frames.push_back(w.window.col(kBodyWindowFrames - 1));
  fast.Step(frames[0]);  // the state is non-zero from here on
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fast.Step(frames[i]).data());
    i = (i + 1) % frames.size();
  }
  state.counters["MFLOP"] = fast.FlopsPerStep() / 1e6;
  state.counters["GFLOP/s"] =
      benchmark::Counter(fast.FlopsPerStep() * 1e-9 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BodyStreamingStepFloat)->Unit(benchmark::kMillisecond);

void BM_BodyWindowDouble(benchmark::State& state) {
  const BodyNetwork net = PaperNetwork();
  const BodyGruDhnInference fast(net);  // for the FLOP count only
  const auto& windows = RealWindows();
  BodyNetwork::Workspace ws;
  std::size_t i = 0;
  for (auto _ : state) {
    net.Forward(windows[i].window, &ws);
    benchmark::DoNotOptimize(ws.probabilities.data());
    i = (i + 1) % windows.size();
  }
  state.counters["MFLOP"] = fast.FlopsPerWindow() / 1e6;
  state.counters["GFLOP/s"] =
      benchmark::Counter(fast.FlopsPerWindow() * 1e-9 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BodyWindowDouble)->Unit(benchmark::kMillisecond);

void BM_BodyClassifierPush(benchmark::State& state) {
  BodyModel model;
  model.network = PaperNetwork();
  BodyBehaviorClassifier classifier(model);
  // A standing person: neck above hips, so that every window normalises.
  Skeleton2D s;
  for (int k = 0; k < static_cast<int>(s.keypoints.size()); ++k) {
    s.keypoints[k].p = Eigen::Vector2d(300.0 + 3.0 * k, 100.0 + 15.0 * k);
    s.keypoints[k].confidence = 0.9;
  }
  int ready = 0;
  for (auto _ : state) {
    s.keypoints[0].p.x() += 0.1;
    ready += classifier.Push(s) == BodyBehaviorClassifier::Status::kReady ? 1 : 0;
  }
  state.counters["ready"] = ready;
}
BENCHMARK(BM_BodyClassifierPush)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bcm::perception
