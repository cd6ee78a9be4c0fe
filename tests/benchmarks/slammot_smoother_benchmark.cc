// Figures for docs/slammot.md: the online SLAMMOT update (SlammotSmoother)
// with 20 people observed at every step of a 10 Hz robot and a 3 s window
// (31 steps: 31 robot poses + 620 person states, about 2,000 parameters),
// on one core. Each benchmark iteration is one laser step: AddRobotStep, 20
// AddPersonObservation, Update (solve + marginalisation of the step leaving
// the window). The window is filled before timing starts.
//  - time (manual): Update only, as this thread's CPU time (the machine is
//    shared: wall time would include waiting for a core); the counters
//    are CPU times too: median_ms, p99_ms, max_ms of
//    Update, step_median_ms of the whole step (adding the factors too),
//    iterations_per_update, state_blocks; gating_median_ms / gating_max_ms:
//    the gating predictions after the Update (PredictPerson of every track:
//    one window covariance, as Slammot asks for them at each scan), and
//    step_with_gating_median_ms / _max_ms: the whole step with them.
//  - BM_SlammotBatch: the batch smoother (no marginalisation) over a whole
//    simulated log of the given number of steps, one final Update.
//
//   build-log/tests/benchmarks/slammot_smoother_benchmark
#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/estimation/slammot/slammot_smoother.h"

namespace bcm::estimation {
namespace {

// A robot on a slow arc among `people` walking on circles around it.
class Scene {
 public:
  explicit Scene(int people) : people_(people), rng_(42) {}

  void Initialize(SlammotSmoother* s) {
    s->Initialize(t_, truth_, Eigen::Matrix3d::Identity() * 1e-4);
  }

  void Step(SlammotSmoother* s) {
    std::normal_distribution<double> n01(0.0, 1.0);
    t_ += 0.1;
    const Pose2 motion(0.05, 0.0, 0.01);
    truth_ = truth_ * motion;
    s->AddRobotStep(t_,
                    Pose2(motion.x() + 0.01 * n01(rng_),
                          motion.y() + 0.01 * n01(rng_),
                          motion.theta() + 0.005 * n01(rng_)),
                    Eigen::Vector3d(1e-4, 1e-4, 2.5e-5).asDiagonal());
    const Eigen::Matrix2d C = 0.0025 * Eigen::Matrix2d::Identity();
    for (int k = 0; k < people_; ++k) {
      const double radius = 2.0 + 0.2 * k, phase = 0.3 * k + 0.1 * t_ * (k % 2 == 0 ? 1 : -1);
      const Eigen::Vector2d p_map =
          truth_.translation() + radius * Eigen::Vector2d(std::cos(phase), std::sin(phase));
      const Eigen::Vector2d z =
          truth_.inverse() * p_map + Eigen::Vector2d(0.05 * n01(rng_), 0.05 * n01(rng_));
      s->AddPersonObservation(k, z, C);
    }
  }

  double t() const { return t_; }

 private:
  int people_;
  std::mt19937 rng_;
  double t_ = 0.0;
  Pose2 truth_;
};

// This thread's CPU time (s).
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

void BM_SlammotOnlineUpdate(benchmark::State& state) {
  const int people = static_cast<int>(state.range(0));
  SlammotSmoother::Options o;
  o.window_s = 3.0;
  o.num_threads = 1;
  SlammotSmoother s(o);
  Scene scene(people);
  scene.Initialize(&s);
  for (int i = 0; i < 40; ++i) {
    scene.Step(&s);
    s.Update();
  }
  s.TakeFinalized();
  std::vector<double> update_ms, step_ms, solve_ms, marg_ms, gating_ms, gated_step_ms;
  const std::size_t iterations_before = s.summary().iterations;
  for (auto _ : state) {
    const double t0 = ThreadCpuSeconds();
    scene.Step(&s);
    const double t1 = ThreadCpuSeconds();
    s.Update();
    const double t2 = ThreadCpuSeconds();
    benchmark::DoNotOptimize(s.RobotPose());
    s.TakeFinalized();
    for (const int id : s.Tracks()) benchmark::DoNotOptimize(s.PredictPerson(id, scene.t() + 0.1));
    const double t3 = ThreadCpuSeconds();
    const double u = t2 - t1;
    gating_ms.push_back(1e3 * (t3 - t2));
    gated_step_ms.push_back(1e3 * (t3 - t0));
    state.SetIterationTime(u);
    update_ms.push_back(1e3 * u);
    step_ms.push_back(1e3 * (t2 - t0));
    solve_ms.push_back(s.summary().last_solve_ms);
    marg_ms.push_back(s.summary().last_marginalization_ms);
  }
  state.counters["solve_median_ms"] = Percentile(solve_ms, 0.5);
  state.counters["marginalization_median_ms"] = Percentile(marg_ms, 0.5);
  state.counters["median_ms"] = Percentile(update_ms, 0.5);
  state.counters["p99_ms"] = Percentile(update_ms, 0.99);
  state.counters["max_ms"] = *std::max_element(update_ms.begin(), update_ms.end());
  state.counters["step_median_ms"] = Percentile(step_ms, 0.5);
  state.counters["step_max_ms"] = *std::max_element(step_ms.begin(), step_ms.end());
  state.counters["gating_median_ms"] = Percentile(gating_ms, 0.5);
  state.counters["gating_max_ms"] = *std::max_element(gating_ms.begin(), gating_ms.end());
  state.counters["step_with_gating_median_ms"] = Percentile(gated_step_ms, 0.5);
  state.counters["step_with_gating_max_ms"] =
      *std::max_element(gated_step_ms.begin(), gated_step_ms.end());
  state.counters["iterations_per_update"] =
      static_cast<double>(s.summary().iterations - iterations_before) / update_ms.size();
  state.counters["state_blocks"] = static_cast<double>(s.summary().state_blocks);
}
BENCHMARK(BM_SlammotOnlineUpdate)
    ->Arg(20)
    ->Arg(5)
    ->Iterations(1000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void BM_SlammotBatch(benchmark::State& state) {
  const int steps = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    SlammotSmoother::Options o;
    o.window_s = std::numeric_limits<double>::infinity();
    o.max_iterations = 20;
    SlammotSmoother s(o);
    Scene scene(20);
    scene.Initialize(&s);
    for (int i = 0; i < steps; ++i) scene.Step(&s);
    state.ResumeTiming();
    s.Update();
    state.counters["iterations"] = static_cast<double>(s.summary().iterations);
    state.counters["state_blocks"] = static_cast<double>(s.summary().state_blocks);
  }
}
BENCHMARK(BM_SlammotBatch)->Arg(600)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bcm::estimation
