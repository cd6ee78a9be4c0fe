// BodyGruDhnInference (float inference of a trained GRU-DHN): agreement
// with the double-precision BodyNetwork::Forward, the streaming Step's
// relation to the window, bad input (type, message, state unchanged) and
// no heap allocation per window or step.
#include "bcm/perception/body/body_gru_dhn_inference.h"

#include <atomic>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

// Counts heap allocations (Eigen's and operator new's both go through
// malloc); glibc's __libc_malloc is the allocator underneath.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
// Under AddressSanitizer the sanitizer owns malloc: no counting there.
#if !defined(__SANITIZE_ADDRESS__)
#define BCM_COUNT_ALLOCATIONS 1
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  ++g_allocations;
  return __libc_malloc(size);
}
#endif

namespace bcm::perception {
namespace {

BodyNetwork MakeNetwork(std::uint64_t seed) {
  BodyNetworkConfig config;
  config.width = 16;
  config.layers = 3;
  config.growing_units = {5, 7, 9};
  config.num_classes = 4;
  BodyNetwork net(config);
  net.InitializeRandom(seed);
  // Non-default gates and biases, so that every term of the fold matters.
  BodyNetworkParams& p = net.mutable_params();
  std::srand(static_cast<unsigned>(seed));
  for (auto& l : p.gru_dhn) {
    l.b_t1 = Eigen::MatrixXd::Random(l.b_t1.rows(), 1) * 2.0;
    l.b_t2 = Eigen::MatrixXd::Random(l.b_t2.rows(), 1) * 2.0;
    l.gru1.b = Eigen::MatrixXd::Random(l.gru1.b.rows(), 1);
    l.gru2.b = Eigen::MatrixXd::Random(l.gru2.b.rows(), 1);
  }
  p.b_in = Eigen::MatrixXd::Random(p.b_in.rows(), 1);
  p.b_out = Eigen::MatrixXd::Random(p.b_out.rows(), 1);
  return net;
}

Eigen::MatrixXd RandomWindow(int seed) {
  std::srand(static_cast<unsigned>(seed));
  return Eigen::MatrixXd::Random(kBodyFrameFeatures, kBodyWindowFrames) * 1.5;
}

TEST(BodyGruDhnInference, ClassifyWindowMatchesDoubleForward) {
  const BodyNetwork net = MakeNetwork(3);
  BodyGruDhnInference fast(net);
  EXPECT_EQ(fast.num_classes(), 4);
  BodyNetwork::Workspace ws;
  double max_error = 0.0;
  for (int i = 0; i < 20; ++i) {
    const Eigen::MatrixXd window = RandomWindow(100 + i);
    net.Forward(window, &ws);
    const Eigen::VectorXf& p = fast.ClassifyWindow(window);
    ASSERT_EQ(p.size(), 4);
    EXPECT_NEAR(p.sum(), 1.0f, 1e-5f);
    max_error =
        std::max(max_error, (p.cast<double>() - ws.probabilities.col(0)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(max_error, 2e-5) << "float vs double probabilities";
}

TEST(BodyGruDhnInference, ClassifyWindowDependsOnEveryFrame) {
  const BodyNetwork net = MakeNetwork(4);
  BodyGruDhnInference fast(net);
  const Eigen::MatrixXd window = RandomWindow(7);
  const Eigen::VectorXf base = fast.ClassifyWindow(window);
  for (int t = 0; t < kBodyWindowFrames; ++t) {
    Eigen::MatrixXd changed = window;
    changed.col(t).array() += 0.5;
    EXPECT_GT((fast.ClassifyWindow(changed) - base).cwiseAbs().maxCoeff(), 1e-6f) << "frame " << t;
  }
}

TEST(BodyGruDhnInference, StepsFromResetEqualTheWindow) {
  const BodyNetwork net = MakeNetwork(5);
  BodyGruDhnInference fast(net);
  const Eigen::MatrixXd window = RandomWindow(11);
  const Eigen::VectorXf expected = fast.ClassifyWindow(window);
  fast.ResetState();
  Eigen::VectorXf p;
  for (int t = 0; t < kBodyWindowFrames; ++t) p = fast.Step(window.col(t));
  EXPECT_EQ(fast.steps_since_reset(), kBodyWindowFrames);
  EXPECT_LT((p - expected).cwiseAbs().maxCoeff(), 1e-6f);
  // The state is carried: one more frame differs from the window of the
  // last five frames run from a zero state.
  Eigen::MatrixXd shifted(window.rows(), window.cols());
  shifted.leftCols(kBodyWindowFrames - 1) = window.rightCols(kBodyWindowFrames - 1);
  shifted.col(kBodyWindowFrames - 1) = window.col(0);
  const Eigen::VectorXf carried = fast.Step(window.col(0));
  const Eigen::VectorXf fresh = fast.ClassifyWindow(shifted);
  EXPECT_GT((carried - fresh).cwiseAbs().maxCoeff(), 1e-6f);
  // ResetState really resets.
  fast.ResetState();
  const Eigen::VectorXf first = fast.Step(window.col(0));
  fast.ResetState();
  EXPECT_EQ(fast.Step(window.col(0)), first);
}

TEST(BodyGruDhnInference, RejectsOtherKinds) {
  BodyNetworkConfig config;
  config.kind = BodyNetworkKind::kDhn;
  BodyNetwork net(config);
  try {
    BodyGruDhnInference fast(net);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'dhn', not gru_dhn"), std::string::npos) << e.what();
  }
}

TEST(BodyGruDhnInference, BadInputThrowsAndLeavesTheStateUnchanged) {
  const BodyNetwork net = MakeNetwork(6);
  BodyGruDhnInference fast(net), reference(net);
  const Eigen::MatrixXd window = RandomWindow(13);
  fast.Step(window.col(0));
  reference.Step(window.col(0));
  Eigen::VectorXd nan_frame = window.col(1);
  nan_frame(7) = std::numeric_limits<double>::quiet_NaN();
  try {
    fast.Step(nan_frame);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("value (7, 0) is nan, must be finite"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(fast.Step(Eigen::VectorXd::Zero(kBodyFrameFeatures + 1)), InputError);
  try {
    fast.ClassifyWindow(Eigen::MatrixXd::Zero(kBodyFrameFeatures, kBodyWindowFrames - 1));
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("input is 54 x 4, the network takes 54 x 5"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(fast.steps_since_reset(), 1);
  EXPECT_EQ(fast.Step(window.col(1)), reference.Step(window.col(1)));
}

TEST(BodyGruDhnInference, WindowAndStepDoNotAllocate) {
#if !defined(BCM_COUNT_ALLOCATIONS)
  GTEST_SKIP() << "allocation counting is not available under AddressSanitizer";
#endif
  const BodyNetwork net = MakeNetwork(8);
  BodyGruDhnInference fast(net);
  const Eigen::MatrixXd window = RandomWindow(17);
  const Eigen::VectorXd frame = window.col(2);
  {
    const long start = g_allocations.load();
    Eigen::MatrixXf big(100, 100);
    big.setZero();
    EXPECT_GT(g_allocations.load(), start) << "the counter sees Eigen's allocations";
  }
  const long before = g_allocations.load();
  float sink = fast.ClassifyWindow(window)(0);
  sink += fast.Step(frame)(0);
  sink += fast.Step(frame)(0);
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace bcm::perception
