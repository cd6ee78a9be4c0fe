// Figures for docs/pose.md:
//  - PAF decoding (PafDecoder, default options: decoding at map resolution)
//    of 46 x 54 x 57 maps rendered by PafRenderer from 1 and 8 people, i.e.
//    the shared network's output size for its 432 x 368 input. The decoder
//    at upsample_factor 1 runs on the calling thread only.
//  - The pose CNN per frame on images/p1.jpg (640 x 480) with one OpenCV
//    thread (PoseNetwork::Options::num_threads = 1): letterbox + blob +
//    forward (ComputeMaps), and the whole Estimate (+ decoding).
//
//   build/tests/benchmarks/pose_benchmark --benchmark_min_time=2
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/core/image.h"
#include "bcm/perception/pose/network.h"
#include "bcm/perception/pose/paf_decoder.h"
#include "bcm/perception/pose/paf_render.h"
#include "bcm/perception/skeleton.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

// A standing person facing the camera, in units of body height, neck at 0
// (the person's right side on the image's left); the round-trip test's
// template.
constexpr double kTemplate[kNumCoco18][2] = {{0.0, -0.10},
                                             {0.0, 0.0},
                                             {-0.11, 0.01},
                                             {-0.15, 0.17},
                                             {-0.16, 0.32},
                                             {0.11, 0.01},
                                             {0.15, 0.17},
                                             {0.16, 0.32},
                                             {-0.07, 0.33},
                                             {-0.08, 0.57},
                                             {-0.08, 0.80},
                                             {0.07, 0.33},
                                             {0.08, 0.57},
                                             {0.08, 0.80},
                                             {-0.03, -0.12},
                                             {0.03, -0.12},
                                             {-0.07, -0.11},
                                             {0.07, -0.11}};

Skeleton2D Person(const Eigen::Vector2d& neck, double height_px) {
  Skeleton2D s;
  for (int j = 0; j < kNumCoco18; ++j) {
    s.keypoints[j] =
        Keypoint2D{neck + height_px * Eigen::Vector2d(kTemplate[j][0], kTemplate[j][1]), 1.0};
  }
  return s;
}

// 1 person in the middle of the 432 x 368 image, or 8 in a 4 x 2 grid
// (140 px tall, 108 px apart: no two joints of one type closer than 3 cells).
std::vector<Skeleton2D> Scene(int num_people) {
  if (num_people == 1) return {Person({216.0, 90.0}, 220.0)};
  std::vector<Skeleton2D> people;
  for (int i = 0; i < num_people; ++i) {
    people.push_back(Person({54.0 + 108.0 * (i % 4), 40.0 + 175.0 * (i / 4)}, 140.0));
  }
  return people;
}

void BM_PafDecode(benchmark::State& state) {
  const int num_people = static_cast<int>(state.range(0));
  const PoseMaps maps = PafRenderer(PafRenderer::Options{}).Render(Scene(num_people));
  const PafDecoder decoder(PafDecoder::Options{});
  const PafDecoder::Result check = decoder.Decode(maps);
  if (static_cast<int>(check.people.size()) != num_people) {
    state.SkipWithError("the decoder does not find the rendered people");
    return;
  }
  for (auto _ : state) {
    PafDecoder::Result r = decoder.Decode(maps);
    benchmark::DoNotOptimize(r);
  }
  state.counters["people"] = static_cast<double>(check.people.size());
  state.counters["peaks"] = check.num_peaks;
  state.counters["maps"] = static_cast<double>(maps.heatmaps.size() + maps.pafs.size());
}
BENCHMARK(BM_PafDecode)->Arg(1)->Arg(8)->Unit(benchmark::kMicrosecond);

// The real network, loaded once (loading takes about a second).
PoseNetwork& Network() {
  static std::unique_ptr<PoseNetwork> network = [] {
    PoseNetwork::Options options;
    options.model_path =
        testing::SharedDir() + "/models/pose/mobilenet_v2_small_graph_opt_opencv_368x432.pb";
    options.num_threads = 1;
    return std::make_unique<PoseNetwork>(options);
  }();
  return *network;
}

void BM_PoseNetworkComputeMaps(benchmark::State& state) {
  const Image image = PoseNetwork::ReadImage(testing::SharedData("images/p1.jpg"));
  PoseNetwork& network = Network();
  for (auto _ : state) {
    InputTransform t;
    PoseMaps maps = network.ComputeMaps(image, &t);
    benchmark::DoNotOptimize(maps);
  }
}
BENCHMARK(BM_PoseNetworkComputeMaps)->Unit(benchmark::kMillisecond);

void BM_PoseNetworkEstimate(benchmark::State& state) {
  const Image image = PoseNetwork::ReadImage(testing::SharedData("images/p1.jpg"));
  PoseNetwork& network = Network();
  int people = 0;
  for (auto _ : state) {
    PafDecoder::Result r = network.Estimate(image);
    people = static_cast<int>(r.people.size());
    benchmark::DoNotOptimize(r);
  }
  state.counters["people"] = people;
}
BENCHMARK(BM_PoseNetworkEstimate)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bcm::perception
