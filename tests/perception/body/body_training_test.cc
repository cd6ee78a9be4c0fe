// Window encoding and augmentation, training (Adam, growth, early
// stopping, repeatability) and the streaming classifier.

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/perception/body/body_classifier.h"
#include "bcm/perception/body/body_trainer.h"
#include "bcm/perception/body/body_window.h"

// Counts heap allocations (Eigen's and operator new's both go through
// malloc), to show that the streaming step does not allocate. glibc's
// __libc_malloc is the allocator underneath.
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

// A frontal stick figure (pixels, y down): class 0 upright, class 1 with
// the hips low and knees forward (seated), class 2 bending over as the
// window goes on (picking up). `jitter` in pixels.
Skeleton2D Figure(int cls, double phase, double jitter, BodyRandom* rng) {
  auto j = [&] {
    return Eigen::Vector2d(rng->Uniform(-jitter, jitter), rng->Uniform(-jitter, jitter));
  };
  const double bend = cls == 2 ? 60.0 * phase : 0.0;
  const double knee = cls == 1 ? 40.0 : 0.0;
  Skeleton2D s;
  auto set = [&](Coco18 k, double x, double y) { s.Set(k, Eigen::Vector2d(x, y) + j(), 1.0); };
  set(Coco18::kNose, 320 + 0.3 * bend, 100 + bend);
  set(Coco18::kNeck, 320 + 0.2 * bend, 140 + bend);
  set(Coco18::kRShoulder, 290, 140 + bend);
  set(Coco18::kLShoulder, 350, 140 + bend);
  set(Coco18::kRElbow, 280, 190 + bend);
  set(Coco18::kLElbow, 360, 190 + bend);
  set(Coco18::kRWrist, 275, 240 + 1.5 * bend);
  set(Coco18::kLWrist, 365, 240 + 1.5 * bend);
  set(Coco18::kRHip, 300, 260);
  set(Coco18::kLHip, 340, 260);
  set(Coco18::kRKnee, 300 - knee, 330 - knee);
  set(Coco18::kLKnee, 340 + knee, 330 - knee);
  set(Coco18::kRAnkle, 300 - knee, 400);
  set(Coco18::kLAnkle, 340 + knee, 400);
  set(Coco18::kREye, 312, 95 + bend);
  set(Coco18::kLEye, 328, 95 + bend);
  s.SetMissing(Coco18::kREar);
  s.SetMissing(Coco18::kLEar);
  return s;
}

std::vector<Skeleton2D> FigureWindow(int cls, double jitter, BodyRandom* rng, int frames = 5) {
  std::vector<Skeleton2D> w;
  for (int t = 0; t < frames; ++t) w.push_back(Figure(cls, t / 4.0, jitter, rng));
  return w;
}

std::vector<BodySample> Samples(int per_class, std::uint64_t seed) {
  BodyRandom rng(seed);
  std::vector<BodySample> out;
  for (int i = 0; i < per_class; ++i) {
    for (int cls = 0; cls < 3; ++cls) {
      BodySample s;
      EXPECT_TRUE(EncodeBodyWindow(FigureWindow(cls, 8.0, &rng), &s.window));
      s.label = cls;
      s.group = i;  // one group per "recording"
      out.push_back(s);
    }
  }
  return out;
}

BodyNetworkConfig SmallConfig(BodyNetworkKind kind) {
  BodyNetworkConfig c;
  c.kind = kind;
  c.width = 8;
  c.layers = 1;
  c.growing_units = {4};
  return c;
}

BodyTrainerOptions FastOptions() {
  BodyTrainerOptions o;
  o.max_epochs = 12;
  o.batch_size = 8;
  o.learning_rate = 1e-2;
  o.growth.every_epochs = 3;
  return o;
}

std::vector<Eigen::MatrixXd> Weights(const BodyNetwork& net) {
  std::vector<Eigen::MatrixXd> out;
  BodyNetworkParams::ForEach(
      net.params(), "", [&](const std::string&, const Eigen::MatrixXd& t) { out.push_back(t); });
  return out;
}

// ---- windows ----

TEST(BodyWindow, CentresOnHipsAndScalesByTorso) {
  BodyRandom rng(1);
  std::vector<Skeleton2D> w = FigureWindow(0, 0.0, &rng, 2);
  w[1].Set(Coco18::kNeck, {320, 160}, 1.0);  // torso 100 in frame 0 and 120 in frame 1
  Eigen::MatrixXd e;
  ASSERT_TRUE(EncodeBodyWindow(w, &e));
  ASSERT_EQ(e.rows(), 54);
  ASSERT_EQ(e.cols(), 2);
  const int neck = static_cast<int>(Coco18::kNeck) * 3;
  // Centre (320, 260), scale 110.
  EXPECT_NEAR(e(neck, 0), 0.0, 1e-12);
  EXPECT_NEAR(e(neck + 1, 0), -120.0 / 110.0, 1e-12);
  EXPECT_NEAR(e(neck + 1, 1), -100.0 / 110.0, 1e-12);
  EXPECT_EQ(e(neck + 2, 0), 1.0);
  const int rhip = static_cast<int>(Coco18::kRHip) * 3;
  EXPECT_NEAR(e(rhip, 0), -20.0 / 110.0, 1e-12);
}

TEST(BodyWindow, MissingKeypointsAreMaskedNotData) {
  BodyRandom rng(2);
  std::vector<Skeleton2D> w = FigureWindow(0, 0.0, &rng, 1);
  w[0].Set(Coco18::kRWrist, {320, 260}, 1.0);  // exactly at the centre
  Eigen::MatrixXd e;
  ASSERT_TRUE(EncodeBodyWindow(w, &e));
  const int rw = static_cast<int>(Coco18::kRWrist) * 3;
  const int ear = static_cast<int>(Coco18::kREar) * 3;
  // Same (0, 0) coordinates, told apart by the mask.
  EXPECT_EQ(e(rw, 0), 0.0);
  EXPECT_EQ(e(rw + 1, 0), 0.0);
  EXPECT_EQ(e(rw + 2, 0), 1.0);
  EXPECT_EQ(e(ear, 0), 0.0);
  EXPECT_EQ(e(ear + 2, 0), 0.0);
}

TEST(BodyWindow, WindowWithoutTorsoIsNotEncodedAndUntouched) {
  BodyRandom rng(3);
  std::vector<Skeleton2D> w = FigureWindow(0, 0.0, &rng, 2);
  for (auto& s : w) s.SetMissing(Coco18::kLHip);
  Eigen::MatrixXd e = Eigen::MatrixXd::Constant(2, 2, 7.0);
  std::string why;
  EXPECT_FALSE(EncodeBodyWindow(w, &e, &why));
  EXPECT_NE(why.find("torso"), std::string::npos) << why;
  EXPECT_EQ(e, Eigen::MatrixXd::Constant(2, 2, 7.0));
  for (auto& s : w) s.SetMissing(Coco18::kNeck);
  EXPECT_FALSE(EncodeBodyWindow(w, &e, &why));
  EXPECT_NE(why.find("centre"), std::string::npos) << why;
}

TEST(BodyWindow, RejectsNanAndEmpty) {
  BodyRandom rng(4);
  std::vector<Skeleton2D> w = FigureWindow(0, 0.0, &rng, 2);
  w[1][Coco18::kLKnee].p.x() = std::nan("");
  Eigen::MatrixXd e;
  try {
    EncodeBodyWindow(w, &e);
    FAIL();
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("frame 1"), std::string::npos) << err.what();
  }
  EXPECT_THROW(EncodeBodyWindow({}, &e), InputError);
}

TEST(BodyWindow, MirrorSwapsSidesNegatesXAndIsAnInvolution) {
  BodyRandom rng(5);
  Eigen::MatrixXd e;
  ASSERT_TRUE(EncodeBodyWindow(FigureWindow(2, 3.0, &rng), &e));
  Eigen::MatrixXd m = e;
  MirrorBodyWindow(&m);
  const int rw = static_cast<int>(Coco18::kRWrist) * 3, lw = static_cast<int>(Coco18::kLWrist) * 3;
  const int rear = static_cast<int>(Coco18::kREar) * 3;
  EXPECT_EQ(m(rw, 2), -e(lw, 2));
  EXPECT_EQ(m(rw + 1, 2), e(lw + 1, 2));
  EXPECT_EQ(m(rear + 2, 0), e(rear + 2 + 3, 0));  // ear masks swapped
  MirrorBodyWindow(&m);
  EXPECT_EQ(m, e);
  Eigen::MatrixXd wrong(10, 5);
  EXPECT_THROW(MirrorBodyWindow(&wrong), InputError);
}

TEST(BodyWindow, AugmentationScalesAndShiftsPresentKeypointsOnly) {
  BodyRandom rng(6);
  Eigen::MatrixXd e;
  ASSERT_TRUE(EncodeBodyWindow(FigureWindow(1, 3.0, &rng), &e));
  BodyAugmentation options;
  options.mirror = false;
  options.min_scale = 0.5;
  options.max_shift = 0.3;
  BodyRandom aug_rng(7);
  Eigen::MatrixXd a = e;
  AugmentBodyWindow(options, &aug_rng, &a);
  EXPECT_NE(a, e);
  // Masks unchanged; missing keypoints stay (0, 0, 0); one affine map x' =
  // s x + dx for all present keypoints: recover s from two of them.
  const int neck = 3, rhip = static_cast<int>(Coco18::kRHip) * 3;
  const double s = (a(neck, 0) - a(rhip, 0)) / (e(neck, 0) - e(rhip, 0));
  EXPECT_GE(s, 0.5);
  EXPECT_LE(s, 1.0);
  for (int k = 0; k < kNumCoco18; ++k) {
    for (int f = 0; f < 5; ++f) {
      EXPECT_EQ(a(3 * k + 2, f), e(3 * k + 2, f));
      if (e(3 * k + 2, f) == 0.0) {
        EXPECT_EQ(a(3 * k, f), 0.0);
      } else {
        EXPECT_NEAR(a(3 * k, f) - s * e(3 * k, f), a(neck, 0) - s * e(neck, 0), 1e-12);
        EXPECT_LE(std::abs(a(3 * k, f) - s * e(3 * k, f)), 0.3 + 1e-12);
      }
    }
  }
}

TEST(BodyAugmentation, DefaultsValidAndBadFieldsRejected) {
  std::string why;
  EXPECT_TRUE(BodyAugmentation{}.IsValid(&why)) << why;
  BodyAugmentation a;
  a.min_scale = 0.0;
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_NE(why.find("min_scale"), std::string::npos);
  a = {};
  a.min_scale = 1.5;
  EXPECT_FALSE(a.IsValid(&why));
  a = {};
  a.max_shift = -0.1;
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_NE(why.find("max_shift"), std::string::npos);
  BodyRandom rng(1);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(54, 5);
  EXPECT_THROW(AugmentBodyWindow(a, &rng, &w), std::invalid_argument);
}

// ---- training ----

TEST(TrainBodyNetwork, LearnsSeparableClassesAndReportsProgress) {
  const auto train = Samples(20, 1);
  const auto test = Samples(10, 2);
  BodyNetwork net(SmallConfig(BodyNetworkKind::kGruDhn));
  net.InitializeRandom(3);
  int calls = 0;
  const auto summary =
      TrainBodyNetwork(FastOptions(), train, &net, [&](const BodyEpochRecord&) { ++calls; });
  EXPECT_EQ(calls, static_cast<int>(summary.epochs.size()));
  EXPECT_EQ(summary.train_samples + summary.validation_samples, 60);
  EXPECT_GT(summary.validation_samples, 0);
  EXPECT_EQ(summary.validation_samples % 3, 0);  // whole groups of 3
  EXPECT_GE(summary.best_epoch, 1);
  EXPECT_LT(summary.epochs.back().train_loss, summary.epochs.front().train_loss);
  const auto predicted = PredictBodyClasses(net, test);
  int correct = 0;
  for (std::size_t i = 0; i < test.size(); ++i) correct += predicted[i] == test[i].label;
  EXPECT_GE(correct, 27) << summary.BriefReport();
  EXPECT_EQ(summary.growing_units, net.config().growing_units);
}

TEST(TrainBodyNetwork, SameSeedGivesIdenticalWeights) {
  const auto train = Samples(8, 4);
  auto run = [&](std::uint64_t seed) {
    BodyNetwork net(SmallConfig(BodyNetworkKind::kGruDhn));
    net.InitializeRandom(5);
    BodyTrainerOptions o = FastOptions();
    o.max_epochs = 7;
    o.seed = seed;
    o.growth.gate_threshold = 0.01;  // grows at epochs 3 and 6
    (void)TrainBodyNetwork(o, train, &net);
    return net;
  };
  const BodyNetwork a = run(9), b = run(9), c = run(10);
  EXPECT_EQ(a.config().growing_units, b.config().growing_units);
  EXPECT_EQ(Weights(a), Weights(b));
  EXPECT_NE(Weights(a), Weights(c));
}

TEST(TrainBodyNetwork, GrowsWhileNewestGatesAreOpenUpToMax) {
  const auto train = Samples(6, 5);
  for (auto kind : {BodyNetworkKind::kGruDhn, BodyNetworkKind::kDhn}) {
    BodyNetwork net(SmallConfig(kind));
    net.InitializeRandom(6);
    BodyTrainerOptions o = FastOptions();
    o.validation_fraction = 0.0;  // keep the last network
    o.max_epochs = 10;
    o.growth.every_epochs = 2;
    o.growth.step = 3;
    o.growth.max_units = 9;
    o.growth.gate_threshold = 0.01;  // gates are always above: grow 4 -> 7 -> 9, then stop
    const auto s = TrainBodyNetwork(o, train, &net);
    EXPECT_EQ(s.growing_units, std::vector<int>{9}) << ToString(kind);
    EXPECT_EQ(net.config().growing_units, std::vector<int>{9});
    ASSERT_EQ(s.growth.size(), 3u);
    EXPECT_NE(s.growth[2].find("at max_units"), std::string::npos) << s.growth[2];
  }
}

TEST(TrainBodyNetwork, StopsGrowingWhenNewestGatesAreClosed) {
  const auto train = Samples(6, 6);
  BodyNetwork net(SmallConfig(BodyNetworkKind::kGruDhn));
  net.InitializeRandom(7);
  BodyTrainerOptions o = FastOptions();
  o.validation_fraction = 0.0;
  o.max_epochs = 6;
  o.growth.gate_threshold = 0.99;
  const auto s = TrainBodyNetwork(o, train, &net);
  EXPECT_EQ(s.growing_units, std::vector<int>{4});
  ASSERT_EQ(s.growth.size(), 1u);
  EXPECT_NE(s.growth[0].find("<= threshold"), std::string::npos) << s.growth[0];
}

TEST(TrainBodyNetwork, BadInputThrowsAndLeavesNetworkUnchanged) {
  BodyNetwork net(SmallConfig(BodyNetworkKind::kDhn));
  net.InitializeRandom(8);
  const auto before = Weights(net);
  const auto good = Samples(4, 7);
  auto expect_error = [&](std::vector<BodySample> samples, const std::string& text) {
    try {
      (void)TrainBodyNetwork(FastOptions(), samples, &net);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
    EXPECT_EQ(Weights(net), before);
  };
  expect_error({}, "empty");
  auto s = good;
  s[3].window = Eigen::MatrixXd::Zero(54, 4);
  expect_error(s, "sample 3");
  s = good;
  s[2].window(5, 1) = std::nan("");
  expect_error(s, "non-finite");
  s = good;
  s[1].label = 3;
  expect_error(s, "label 3");
  s.clear();
  for (const auto& x : good)
    if (x.label != 1) s.push_back(x);
  expect_error(s, "class 1 has no samples");
  BodyTrainerOptions bad = FastOptions();
  bad.learning_rate = 0.0;
  EXPECT_THROW((void)TrainBodyNetwork(bad, good, &net), std::invalid_argument);
  EXPECT_EQ(Weights(net), before);
  // A step so large that the weights overflow: refused, not a NaN model
  // (bcm body train --lr 1e300 saved one, "validation accuracy 1").
  BodyTrainerOptions huge = FastOptions();
  huge.learning_rate = 1e300;
  try {
    (void)TrainBodyNetwork(huge, good, &net);
    ADD_FAILURE() << "a diverged training returned a network";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("diverged"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Weights(net), before);
}

TEST(BodyTrainerOptions, DefaultsValidAndEachBadFieldRejected) {
  std::string why;
  EXPECT_TRUE(BodyTrainerOptions{}.IsValid(&why)) << why;
  auto bad = [](auto mutate, const std::string& field) {
    BodyTrainerOptions o;
    mutate(o);
    std::string w;
    EXPECT_FALSE(o.IsValid(&w)) << field;
    EXPECT_NE(w.find(field), std::string::npos) << w;
  };
  bad([](BodyTrainerOptions& o) { o.max_epochs = 0; }, "max_epochs");
  bad([](BodyTrainerOptions& o) { o.batch_size = 0; }, "batch_size");
  bad([](BodyTrainerOptions& o) { o.learning_rate = -1; }, "learning_rate");
  bad([](BodyTrainerOptions& o) { o.beta1 = 1.0; }, "beta1");
  bad([](BodyTrainerOptions& o) { o.beta2 = -0.1; }, "beta2");
  bad([](BodyTrainerOptions& o) { o.epsilon = 0; }, "epsilon");
  bad([](BodyTrainerOptions& o) { o.weight_decay = -1; }, "weight_decay");
  bad([](BodyTrainerOptions& o) { o.validation_fraction = 0.95; }, "validation_fraction");
  bad([](BodyTrainerOptions& o) { o.patience = 0; }, "patience");
  bad([](BodyTrainerOptions& o) { o.augmentation.min_scale = 2; }, "augmentation.min_scale");
  bad([](BodyTrainerOptions& o) { o.growth.every_epochs = 0; }, "growth.every_epochs");
  bad([](BodyTrainerOptions& o) { o.growth.step = 0; }, "growth.step");
  bad([](BodyTrainerOptions& o) { o.growth.max_units = 0; }, "growth.max_units");
  bad([](BodyTrainerOptions& o) { o.growth.gate_threshold = 1.0; }, "growth.gate_threshold");
}

// ---- streaming ----

BodyModel TrainedModel() {
  BodyModel model;
  model.network = BodyNetwork(SmallConfig(BodyNetworkKind::kGruDhn));
  model.network.InitializeRandom(11);
  BodyTrainerOptions o = FastOptions();
  o.max_epochs = 6;
  (void)TrainBodyNetwork(o, Samples(10, 12), &model.network);
  return model;
}

TEST(BodyBehaviorClassifier, StreamingMatchesBatchOnSlidingWindows) {
  const BodyModel model = TrainedModel();
  BodyBehaviorClassifier classifier(model);
  BodyRandom rng(13);
  std::vector<Skeleton2D> frames;
  for (int t = 0; t < 9; ++t) frames.push_back(Figure(t < 5 ? 0 : 2, (t % 5) / 4.0, 5.0, &rng));
  for (int t = 0; t < 9; ++t) {
    const auto status = classifier.Push(frames[t]);
    if (t < 4) {
      EXPECT_EQ(status, BodyBehaviorClassifier::Status::kFilling);
      EXPECT_EQ(classifier.predicted_class(), -1);
      continue;
    }
    ASSERT_EQ(status, BodyBehaviorClassifier::Status::kReady);
    BodySample s;
    ASSERT_TRUE(EncodeBodyWindow(
        std::vector<Skeleton2D>(frames.begin() + t - 4, frames.begin() + t + 1), &s.window));
    const Eigen::MatrixXd batch = PredictBodyProbabilities(model.network, {s});
    // The GRU-DHN runs on the float inference path (body_gru_dhn_inference.h).
    EXPECT_LT((classifier.probabilities() - batch.col(0)).cwiseAbs().maxCoeff(), 2e-5) << "t " << t;
    EXPECT_NEAR(classifier.probabilities().sum(), 1.0, 1e-5);
    EXPECT_EQ(classifier.predicted_name(), model.class_names[classifier.predicted_class()]);
  }
  EXPECT_EQ(classifier.windows_classified(), 5);
  EXPECT_EQ(classifier.last_state().cols(), 1);
  EXPECT_GT(classifier.last_state().norm(), 0.0);
  classifier.Reset();
  EXPECT_EQ(classifier.Push(frames[0]), BodyBehaviorClassifier::Status::kFilling);
}

TEST(BodyBehaviorClassifier, StreamingStepDoesNotAllocate) {
#if !defined(BCM_COUNT_ALLOCATIONS)
  GTEST_SKIP() << "allocation counting is not available under AddressSanitizer";
#endif
  BodyBehaviorClassifier classifier(TrainedModel());
  BodyRandom rng(14);
  for (int t = 0; t < 6; ++t) classifier.Push(Figure(1, 0.0, 5.0, &rng));
  const Skeleton2D next = Figure(1, 0.0, 5.0, &rng);
  {
    // The counter sees Eigen's allocations.
    const long start = g_allocations.load();
    Eigen::MatrixXd big(100, 100);
    big.setZero();
    EXPECT_GT(g_allocations.load(), start);
  }
  const long before = g_allocations.load();
  const auto status = classifier.Push(next);
  const long after = g_allocations.load();
  EXPECT_EQ(status, BodyBehaviorClassifier::Status::kReady);
  EXPECT_EQ(after - before, 0);
}

TEST(BodyBehaviorClassifier, InvalidFrameThrowsAndChangesNothing) {
  BodyBehaviorClassifier classifier(TrainedModel());
  BodyRandom rng(15);
  for (int t = 0; t < 5; ++t) classifier.Push(Figure(0, 0.0, 5.0, &rng));
  const Eigen::VectorXd p = classifier.probabilities();
  Skeleton2D bad = Figure(0, 0.0, 5.0, &rng);
  bad[Coco18::kNeck].confidence = 1.5;
  EXPECT_THROW(classifier.Push(bad), InputError);
  EXPECT_EQ(classifier.frames_pushed(), 5);
  EXPECT_EQ(classifier.probabilities(), p);
  Skeleton2D no_hips = Figure(0, 0.0, 5.0, &rng);
  no_hips.SetMissing(Coco18::kRHip);
  no_hips.SetMissing(Coco18::kNeck);
  BodyBehaviorClassifier other(classifier.model());
  for (int t = 0; t < 5; ++t) {
    EXPECT_NE(other.Push(no_hips), BodyBehaviorClassifier::Status::kReady);
  }
  EXPECT_EQ(other.windows_not_normalisable(), 1);
  BodyModel wrong = classifier.model();
  wrong.class_names.pop_back();
  EXPECT_THROW(BodyBehaviorClassifier{wrong}, InputError);
}

}  // namespace
}  // namespace bcm::perception
