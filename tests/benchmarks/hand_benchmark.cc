// Figures for docs/hand-behavior.md: one 1 s interval of the hand behavior
// identifier, on one core, against a library of 5 behaviors x 50 recordings
// (MSR Action3D hand-5, subjects s01, s03, s05, projected to 2D at 5 fps;
// densities and feature scales learnt by EvaluateHandBehaviors' protocol):
//  - BM_HandIdentifyInterval: the 22 LMA features of the interval's 8
//    frames (5 samples + 3 for the jerk), the interval recording and
//    Identify (per-feature similarity to 250 recordings + Sugeno fusion).
//  - BM_HandIdentifyOnly: Identify alone on a recorded interval.
// Each with argument 0: the default options of EvaluateHandBehaviors
// (design D: fixed scales, F-score densities), and 1: the opt-in LOSO
// design of docs/hand-behavior.md (within-class scales, leave-one-subject-
// out densities, adaptive scales: Identify computes 250 x 22 distances, 22
// medians and 250 fusions).
//
//   build/tests/benchmarks/hand_benchmark --benchmark_min_time=2
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/evaluation/datasets/msr_action3d_reader.h"
#include "bcm/evaluation/hand/hand_evaluation.h"
#include "bcm/perception/hand/hand_behavior_library.h"
#include "bcm/perception/hand/lma_features.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

constexpr int kRecordingsPerBehavior = 50;

struct Fixture {
  HandBehaviorLibrary library;
  std::vector<evaluation::StampedSkeleton2D> stream;  // a test sequence (s07)
  LmaInterval observed;
};

std::vector<evaluation::LabelledSkeletonSequence> Load(const std::vector<int>& subjects) {
  evaluation::MsrAction3dOptions o;
  o.actions = evaluation::MsrActionSetActions(evaluation::MsrActionSet::kHand5);
  o.subjects = subjects;
  return evaluation::LabelMsrAction3d(
      evaluation::LoadMsrAction3d(bcm::testing::SharedData("skeletons/msr_action3d"), o));
}

std::vector<LmaInterval> Intervals(const std::vector<evaluation::StampedSkeleton2D>& frames) {
  std::vector<double> t;
  std::vector<Skeleton2D> sk;
  for (const auto& f : frames) {
    t.push_back(f.t_s);
    sk.push_back(f.skeleton);
  }
  std::vector<LmaInterval> out;
  for (auto& r : IntervalRecorder().RecordSliding(ExtractLmaFeatures(t, sk))) {
    if (r.interval) out.push_back(std::move(*r.interval));
  }
  return out;
}

// The defaults (false) or the LOSO design (true).
evaluation::HandEvaluationOptions Options(bool loso_design) {
  return loso_design ? evaluation::HandEvaluationOptions::LosoDesign()
                     : evaluation::HandEvaluationOptions{};
}

Fixture MakeFixture(bool loso_design) {
  const auto train = Load({1, 3, 5});
  const auto test = Load({7});
  const evaluation::HandEvaluationOptions options = Options(loso_design);
  const evaluation::HandEvaluation e = EvaluateHandBehaviors(train, test, options);
  // The library with the options and learnt densities and scales of
  // EvaluateHandBehaviors, with 50 of the training intervals per behavior.
  Fixture f{HandBehaviorLibrary(options.library), {}, {}};
  f.library.SetDensities(e.densities_used);
  f.library.SetFeatureScales(e.feature_scales);
  std::map<std::string, int> count;
  for (const auto& s : train) {
    for (const LmaInterval& in : Intervals(s.frames)) {
      if (count[s.label] < kRecordingsPerBehavior) {
        f.library.AddRecording(s.label, in);
        ++count[s.label];
      }
    }
  }
  if (f.library.num_recordings() != 5u * kRecordingsPerBehavior) {
    throw std::runtime_error("hand_benchmark: fewer than 50 intervals for some behavior");
  }
  f.stream = test.front().frames;
  f.observed = Intervals(f.stream).back();
  return f;
}

const Fixture& GetFixture(bool loso_design) {
  static const Fixture defaults = MakeFixture(false);
  if (!loso_design) return defaults;
  static const Fixture loso = MakeFixture(true);
  return loso;
}

std::string Label(const Fixture& f, bool loso_design) {
  return std::to_string(f.library.num_recordings()) + " recordings, " +
         (loso_design ? "LOSO design" : "defaults (D)");
}

void BM_HandIdentifyInterval(benchmark::State& state) {
  const bool loso_design = state.range(0) != 0;
  const Fixture& f = GetFixture(loso_design);
  const std::size_t n = f.stream.size();
  LmaFeatureExtractor extractor;
  IntervalRecorder recorder;
  std::vector<LmaFrame> frames;
  for (auto _ : state) {
    extractor.Reset();
    frames.clear();
    for (std::size_t k = n - 8; k < n; ++k) {
      frames.push_back(extractor.Add(f.stream[k].t_s, f.stream[k].skeleton));
    }
    const IntervalResult r = recorder.Record(frames, frames.back().t_s);
    const HandBehaviorLibrary::Match m = f.library.Identify(*r.interval);
    benchmark::DoNotOptimize(m.score);
  }
  state.SetLabel(Label(f, loso_design));
}
BENCHMARK(BM_HandIdentifyInterval)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_HandIdentifyOnly(benchmark::State& state) {
  const bool loso_design = state.range(0) != 0;
  const Fixture& f = GetFixture(loso_design);
  for (auto _ : state) {
    const HandBehaviorLibrary::Match m = f.library.Identify(f.observed);
    benchmark::DoNotOptimize(m.score);
  }
  state.SetLabel(Label(f, loso_design));
}
BENCHMARK(BM_HandIdentifyOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bcm::perception
