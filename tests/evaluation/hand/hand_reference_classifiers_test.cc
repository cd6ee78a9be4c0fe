#include "bcm/evaluation/hand/hand_reference_classifiers.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::evaluation {
namespace {

IntervalVector Vec(std::vector<double> v) {
  IntervalVector x;
  x.value = Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  x.present.assign(v.size(), true);
  return x;
}

// Two classes in 2D, means (-1, 0) and (1, 0), one covariance with
// correlation 0.9: the Bayes error is Phi(-sqrt(4 / 0.19) / 2) = 1.1 %, the
// nearest class mean by Euclidean distance (which ignores the correlation)
// errs Phi(-1) = 15.9 %.
void Correlated(int n, std::mt19937* rng, std::vector<IntervalVector>* x, std::vector<int>* y) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const int c = i % 2;
    const double a = g(*rng), b = g(*rng);
    const double u = a, v = 0.9 * a + std::sqrt(1.0 - 0.81) * b;
    x->push_back(Vec({(c ? 1.0 : -1.0) + u, v}));
    y->push_back(c);
  }
}

double Accuracy(const IntervalClassifier& m,
                const std::vector<IntervalVector>& x,
                const std::vector<int>& y) {
  int ok = 0;
  for (std::size_t i = 0; i < x.size(); ++i) ok += m.Predict(x[i]) == y[i];
  return static_cast<double>(ok) / x.size();
}

TEST(IntervalClassifierTest, LdaUsesThePooledCovarianceAndReachesTheBayesError) {
  std::mt19937 rng(3);
  std::vector<IntervalVector> xtr, xte;
  std::vector<int> ytr, yte;
  Correlated(2000, &rng, &xtr, &ytr);
  Correlated(4000, &rng, &xte, &yte);
  IntervalClassifier::Options o;
  o.method = IntervalClassifierMethod::kShrinkageLda;
  o.shrinkage = 0.0;
  IntervalClassifier lda(o);
  lda.Fit(xtr, ytr, 2);
  EXPECT_GT(Accuracy(lda, xte, yte), 0.975);  // Bayes 0.989
  // Full shrinkage is the nearest class mean (in z-scored units): the
  // correlation is lost.
  o.shrinkage = 1.0;
  IntervalClassifier nearest_mean(o);
  nearest_mean.Fit(xtr, ytr, 2);
  const double a = Accuracy(nearest_mean, xte, yte);
  EXPECT_GT(a, 0.80);
  EXPECT_LT(a, 0.88);
}

TEST(IntervalClassifierTest, SoftmaxLearnsTheSameBoundary) {
  std::mt19937 rng(4);
  std::vector<IntervalVector> xtr, xte;
  std::vector<int> ytr, yte;
  Correlated(1000, &rng, &xtr, &ytr);
  Correlated(4000, &rng, &xte, &yte);
  IntervalClassifier::Options o;
  o.method = IntervalClassifierMethod::kSoftmax;
  o.l2 = 0.0;
  IntervalClassifier m(o);
  m.Fit(xtr, ytr, 2);
  EXPECT_GT(Accuracy(m, xte, yte), 0.975);
  // Strong weight decay pulls it towards the class means' direction.
  o.l2 = 10.0;
  IntervalClassifier decayed(o);
  decayed.Fit(xtr, ytr, 2);
  EXPECT_LT(Accuracy(decayed, xte, yte), 0.95);
}

TEST(IntervalClassifierTest, NearestNeighbourVotesAndBreaksTiesByTheNearer) {
  const std::vector<IntervalVector> x = {Vec({0.0}), Vec({1.0}), Vec({2.0}), Vec({10.0})};
  const std::vector<int> y = {0, 1, 1, 2};
  IntervalClassifier::Options o;
  o.k = 1;
  IntervalClassifier one(o);
  one.Fit(x, y, 3);
  EXPECT_EQ(one.Predict(Vec({0.2})), 0);
  EXPECT_EQ(one.Predict(Vec({9.0})), 2);
  o.k = 3;
  IntervalClassifier three(o);
  three.Fit(x, y, 3);
  EXPECT_EQ(three.Predict(Vec({0.2})), 1);  // 0, 1, 2 nearest: class 1 twice
  o.k = 2;
  IntervalClassifier two(o);
  two.Fit(x, y, 3);
  EXPECT_EQ(two.Predict(Vec({0.4})), 0);  // one vote each: the nearer (0.0) wins
  EXPECT_EQ(two.Predict(Vec({0.6})), 1);
}

TEST(IntervalClassifierTest, AMissingValueIsTheTrainingMeanAndMovesNoScore) {
  // Dimension 0 tells the classes apart, dimension 1 is noise.
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<IntervalVector> x;
  std::vector<int> y;
  for (int i = 0; i < 400; ++i) {
    x.push_back(Vec({(i % 2 ? 3.0 : -3.0) + g(rng), 100.0 + 50.0 * g(rng)}));
    y.push_back(i % 2);
  }
  x[0].present[1] = false;  // a missing training value does not count
  x[0].value(1) = 0.0;
  for (auto method : {IntervalClassifierMethod::kNearestNeighbour,
                      IntervalClassifierMethod::kShrinkageLda,
                      IntervalClassifierMethod::kSoftmax}) {
    IntervalClassifier::Options o;
    o.method = method;
    o.k = 15;
    IntervalClassifier m(o);
    m.Fit(x, y, 2);
    EXPECT_EQ(m.dimensions_used(), 2u);
    IntervalVector probe = Vec({2.5, -1e6});
    probe.present[1] = false;  // a raw -1e6 (or 0) would dominate if it were used
    EXPECT_EQ(m.Predict(probe), 1) << ToString(method);
    probe.value(0) = -2.5;
    EXPECT_EQ(m.Predict(probe), 0) << ToString(method);
  }
}

TEST(IntervalClassifierTest, DimensionsWithoutSpreadOrValuesAreLeftOut) {
  std::vector<IntervalVector> x = {
      Vec({0.0, 5.0, 1.0}), Vec({1.0, 5.0, 2.0}), Vec({2.0, 5.0, 3.0})};
  for (auto& v : x) v.present[2] = false;
  IntervalClassifier m;
  m.Fit(x, {0, 1, 1}, 2);
  EXPECT_EQ(m.dimensions_used(), 1u);
  EXPECT_EQ(m.Predict(Vec({0.1, 100.0, 100.0})), 0);
  std::vector<IntervalVector> flat = {Vec({1.0}), Vec({1.0})};
  IntervalClassifier n;
  EXPECT_THROW(n.Fit(flat, {0, 1}, 2), InputError);
  EXPECT_FALSE(n.fitted());
}

TEST(IntervalClassifierTest, BadTrainingDataIsRejectedAndLeavesTheModelAsItWas) {
  const std::vector<IntervalVector> good = {Vec({0.0, 0.0}), Vec({1.0, 1.0})};
  IntervalClassifier m;
  m.Fit(good, {0, 1}, 2);
  ASSERT_EQ(m.Predict(Vec({0.9, 0.9})), 1);
  EXPECT_THROW(m.Fit({}, {}, 2), InputError);
  EXPECT_THROW(m.Fit(good, {0}, 2), InputError);
  EXPECT_THROW(m.Fit(good, {0, 1}, 1), InputError);
  EXPECT_THROW(m.Fit(good, {0, 2}, 2), InputError);
  EXPECT_THROW(m.Fit(good, {0, -1}, 2), InputError);
  EXPECT_THROW(m.Fit({Vec({0.0, 0.0}), Vec({1.0})}, {0, 1}, 2), InputError);
  EXPECT_THROW(m.Fit({Vec({0.0, 0.0}), Vec({1.0, std::nan("")})}, {0, 1}, 2), InputError);
  IntervalVector bad_mask = Vec({1.0, 1.0});
  bad_mask.present.pop_back();
  EXPECT_THROW(m.Fit({Vec({0.0, 0.0}), bad_mask}, {0, 1}, 2), InputError);
  try {
    m.Fit({Vec({0.0, 0.0}), Vec({1.0, std::numeric_limits<double>::infinity()})}, {0, 1}, 2);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vector 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("value 1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(m.Predict(Vec({0.9, 0.9})), 1);
  EXPECT_EQ(m.Predict(Vec({0.1, 0.1})), 0);
  EXPECT_THROW((void)m.Predict(Vec({0.1})), InputError);
  EXPECT_THROW((void)m.Predict(Vec({0.1, std::nan("")})), InputError);
  IntervalClassifier unfitted;
  EXPECT_THROW((void)unfitted.Predict(Vec({0.1, 0.1})), std::logic_error);
}

TEST(IntervalClassifierTest, OptionsAreChecked) {
  EXPECT_TRUE(IntervalClassifier::Options{}.IsValid(nullptr));
  auto bad = [](auto change, const std::string& field) {
    IntervalClassifier::Options o;
    change(&o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(IntervalClassifier{o}, std::invalid_argument) << field;
  };
  bad([](auto* o) { o->k = 0; }, "k");
  bad([](auto* o) { o->shrinkage = -0.1; }, "shrinkage");
  bad([](auto* o) { o->shrinkage = 1.5; }, "shrinkage");
  bad([](auto* o) { o->shrinkage = std::nan(""); }, "shrinkage");
  bad([](auto* o) { o->l2 = -1.0; }, "l2");
  bad([](auto* o) { o->l2 = std::numeric_limits<double>::infinity(); }, "l2");
  bad([](auto* o) { o->iterations = 0; }, "iterations");
  bad([](auto* o) { o->step = 0.0; }, "step");
  EXPECT_EQ(IntervalClassifierMethodFromString("lda"), IntervalClassifierMethod::kShrinkageLda);
  EXPECT_EQ(IntervalClassifierMethodFromString("softmax"), IntervalClassifierMethod::kSoftmax);
  EXPECT_EQ(IntervalClassifierMethodFromString("knn"), IntervalClassifierMethod::kNearestNeighbour);
  try {
    (void)IntervalClassifierMethodFromString("svm");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("svm"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("softmax"), std::string::npos);
  }
}

TEST(FlattenIntervalTest, FeatureMajorWithTheMissingFeaturesMasked) {
  perception::LmaInterval in;
  Eigen::VectorXd a(3), b(3);
  a << 1, 2, 3;
  b << 7, 8, 9;
  in.values[0] = a;
  in.values[21] = b;
  const IntervalVector v = FlattenInterval(in, 3);
  ASSERT_EQ(v.value.size(), 66);
  EXPECT_EQ(v.value(0), 1.0);
  EXPECT_EQ(v.value(2), 3.0);
  EXPECT_EQ(v.value(63), 7.0);
  EXPECT_EQ(v.value(65), 9.0);
  EXPECT_TRUE(v.present[1]);
  EXPECT_FALSE(v.present[3]);
  EXPECT_FALSE(v.present[62]);
  EXPECT_TRUE(v.present[64]);
  EXPECT_EQ(v.value(10), 0.0);
  try {
    (void)FlattenInterval(in, 5);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r_hand_r_shoulder_distance"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)FlattenInterval(in, 0), InputError);
}

}  // namespace
}  // namespace bcm::evaluation
