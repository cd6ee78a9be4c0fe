// Figures for docs/pipeline.md "Camera images": the per-frame cost of the
// image path inside the pipeline, Pipeline::AddImage on images/p3.jpg
// (three people) resized to the network's 432 x 368 input (no letterbox
// padding), one OpenCV thread (ImageSkeletons::Options::network.num_threads
// = 1): the rate check, the pose network, the PAF decoding and the hand-over
// of the camera frame to the reorder buffer. Each iteration is one image
// 0.25 s after the previous one (max_rate_hz 4: every image runs); every
// 0.5 s of sensor time an odometry record and a scan keep the reorder
// buffer moving, added and flushed (SLAMMOT's scan steps) with the timing
// paused. An image's hand-over releases the frame before it, so SLAMMOT's
// camera step on that frame is timed (an empty room: no track to
// associate). The `skipped` case times an image the rate
// limit skips (max_rate_hz 1e-9: one image, then none; no sensors added).
//
//   build/tests/benchmarks/pipeline_image_benchmark --benchmark_min_time=2
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "bcm/core/image.h"
#include "bcm/perception/pose/network.h"
#include "bcm/pipeline/pipeline.h"

#include "pipeline/pipeline_testing.h"
#include "testing/image_pipeline.h"
#include "testing/test_data.h"

namespace bcm::pipeline {
namespace {

namespace est = bcm::estimation;

// p3.jpg resized (nearest pixel) to the network's input size.
Image NetworkSizedPhoto(int width, int height) {
  const Image photo = perception::PoseNetwork::ReadImage(testing::SharedData("images/p3.jpg"));
  Image out(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int sx =
          std::min(photo.width() - 1, static_cast<int>((x + 0.5) * photo.width() / width));
      const int sy =
          std::min(photo.height() - 1, static_cast<int>((y + 0.5) * photo.height() / height));
      out.Set(x, y, photo.At(sx, sy));
    }
  }
  return out;
}

std::unique_ptr<Pipeline> MakePipeline(int width, int height, double max_rate_hz) {
  return std::make_unique<Pipeline>(testing::HeaderWithCamera(width, height),
                                    testing::RoomOptions(testing::SharedImageOptions(max_rate_hz)),
                                    testing::RandomBodyModel());
}

void BM_PipelineAddImage(benchmark::State& state) {
  const bool skipped = state.range(0) != 0;
  const perception::PoseNetwork::Options net;
  const Image image = NetworkSizedPhoto(net.input_width, net.input_height);
  std::unique_ptr<Pipeline> p = MakePipeline(image.width(), image.height(), skipped ? 1e-9 : 4.0);
  (void)testing::AddRoomSensors(p.get(), 0.0);
  if (skipped && p->AddImage(0.0, image) != Pipeline::AddResult::kAccepted) {
    state.SkipWithError("the first image was not accepted");
    return;
  }
  double t = 0.0;
  for (auto _ : state) {
    t += 0.25;
    if (!skipped && std::fmod(t, 0.5) == 0.0) {
      state.PauseTiming();
      (void)testing::AddRoomSensors(p.get(), t);
      p->Flush();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(p->AddImage(t, image));
  }
  const Pipeline::Summary& s = p->summary();
  const std::size_t expected_images = skipped ? 1 : state.iterations();
  if (s.images != expected_images || s.skipped > 0) {
    state.SkipWithError(("images " + std::to_string(s.images) + " of " +
                         std::to_string(expected_images) + " expected")
                            .c_str());
    return;
  }
  state.counters["people"] =
      p->last_image_frame() ? static_cast<double>(p->last_image_frame()->people.size()) : 0.0;
  state.counters["pose_cpu_ms"] =
      1e3 * s.pose.cpu_s / static_cast<double>(s.images + s.images_skipped_by_rate);
}
BENCHMARK(BM_PipelineAddImage)->ArgName("skipped")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bcm::pipeline
