// Behavior as part of the track (pipeline/track_behavior.h): the Bayes
// filter's step, the forward-backward smoother against the enumeration of
// every behavior path, the class-set check, the per-track streams and
// their kept windows.
#include "bcm/pipeline/track_behavior.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "pipeline_testing.h"

namespace bcm::pipeline {
namespace {

using perception::BodyProbabilities;

Eigen::VectorXd Q(double stand, double sit, double pick_up) {
  Eigen::VectorXd q(3);
  q << stand, sit, pick_up;
  return q;
}

const BodyProbabilities kUniform{1.0 / 3, 1.0 / 3, 1.0 / 3};

TEST(FilterBodyBelief, RepeatedEvidenceGrowsMoreCertainThanOneWindow) {
  BodyProbabilities b = kUniform;
  b = FilterBodyBelief(b, Q(0.6, 0.3, 0.1), 0.0, 0.05, 0.2);
  // One window of a 5-frame stream counts a fifth: less certain than q.
  EXPECT_GT(b[0], 1.0 / 3);
  EXPECT_LT(b[0], 0.6);
  for (int i = 0; i < 25; ++i) b = FilterBodyBelief(b, Q(0.6, 0.3, 0.1), 0.2, 0.05, 0.2);
  EXPECT_GT(b[0], 0.9);
  EXPECT_NEAR(b[0] + b[1] + b[2], 1.0, 1e-12);
}

TEST(FilterBodyBelief, APersonWhoSitsDownIsFollowedWithinSecondsNotOneFrame) {
  BodyProbabilities b = kUniform;
  for (int i = 0; i < 50; ++i) b = FilterBodyBelief(b, Q(0.9, 0.05, 0.05), 0.2, 0.05, 0.2);
  ASSERT_GT(b[0], 0.99);
  // The network now says sit, frame after frame (5 fps).
  int windows = 0;
  while (b[1] <= b[0] && windows < 100) {
    b = FilterBodyBelief(b, Q(0.05, 0.9, 0.05), 0.2, 0.05, 0.2);
    ++windows;
  }
  EXPECT_GT(windows, 1);   // one odd window does not flip the belief
  EXPECT_LE(windows, 15);  // but three seconds of sitting do
}

TEST(FilterBodyBelief, ALongGapForgetsThePastBelief) {
  BodyProbabilities b{0.98, 0.01, 0.01};
  const BodyProbabilities soon = FilterBodyBelief(b, Q(0.2, 0.7, 0.1), 0.2, 0.05, 1.0);
  const BodyProbabilities later = FilterBodyBelief(b, Q(0.2, 0.7, 0.1), 600.0, 0.05, 1.0);
  EXPECT_GT(soon[0], soon[1]);
  // After 10 minutes the prediction is uniform: the window alone decides.
  EXPECT_NEAR(later[1], 0.7, 1e-6);
  // Rate 0: a behavior never changes, the evidence only accumulates.
  const BodyProbabilities frozen = FilterBodyBelief(b, Q(0.2, 0.7, 0.1), 600.0, 0.0, 1.0);
  EXPECT_GT(frozen[0], frozen[1]);
}

TEST(FilterBodyBelief, AZeroOutputDoesNotRuleABehaviorOutForEver) {
  BodyProbabilities b = FilterBodyBelief(kUniform, Q(1.0, 0.0, 0.0), 0.2, 0.05, 1.0);
  EXPECT_GT(b[1], 0.0);
  for (int i = 0; i < 40; ++i) b = FilterBodyBelief(b, Q(0.01, 0.98, 0.01), 0.2, 0.05, 1.0);
  EXPECT_GT(b[1], 0.9);
}

TEST(FilterBodyBelief, BadInputIsRefused) {
  EXPECT_THROW(FilterBodyBelief(kUniform, Q(0.5, 0.5, 0.0), -0.1, 0.05, 0.2), InputError);
  EXPECT_THROW(FilterBodyBelief(kUniform, Q(0.5, 0.5, NAN), 0.1, 0.05, 0.2), InputError);
  EXPECT_THROW(FilterBodyBelief(kUniform, Q(0.0, 0.0, 0.0), 0.1, 0.05, 0.2), InputError);
  EXPECT_THROW(FilterBodyBelief(kUniform, Eigen::VectorXd::Ones(2), 0.1, 0.05, 0.2), InputError);
}

// P(behavior at window t = k | windows 0..last) by summing the weight of
// every path of behaviors over windows 0..last (one segment): the uniform
// start, A(dt) between windows, the floored, powered outputs as evidence.
BodyProbabilities Enumerated(const std::vector<BodyWindow>& w,
                             std::size_t t,
                             std::size_t last,
                             double rate_hz,
                             double exponent) {
  const std::size_t n = last + 1;
  std::size_t paths = 1;
  for (std::size_t i = 0; i < n; ++i) paths *= 3;
  BodyProbabilities m{0.0, 0.0, 0.0};
  for (std::size_t code = 0; code < paths; ++code) {
    std::vector<int> x(n);
    std::size_t c = code;
    for (std::size_t i = 0; i < n; ++i, c /= 3) x[i] = static_cast<int>(c % 3);
    double weight = 1.0 / 3;
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) {
        const double e = std::exp(-rate_hz * w[i].dt_s);
        weight *= (x[i] == x[i - 1] ? e : 0.0) + (1.0 - e) / 3;
      }
      weight *= std::pow(std::max(w[i].q[x[i]], 1e-12), exponent);
    }
    m[x[t]] += weight;
  }
  const double sum = m[0] + m[1] + m[2];
  for (double& v : m) v /= sum;
  return m;
}

BodyWindow Window(double t_s, double dt_s, const BodyProbabilities& q, bool restart = false) {
  BodyWindow w;
  w.t_s = t_s;
  w.dt_s = dt_s;
  w.q = q;
  w.restart = restart;
  return w;
}

TEST(SmoothBodyBeliefs, EqualsTheEnumerationOfEveryBehaviorPath) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double dts[] = {0.05, 0.2, 1.0, 7.0, 40.0};
  int cases = 0;
  for (std::size_t n = 3; n <= 5; ++n) {
    for (double rate : {0.05, 0.5, 0.0}) {
      for (double exponent : {0.2, 1.0}) {
        std::vector<BodyWindow> w;
        double t = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          const double dt = i == 0 ? 0.0 : dts[(n + i + cases) % 5];
          t += dt;
          BodyProbabilities q{u(rng), u(rng), u(rng)};
          if (i == 1 && n == 4) q[2] = 0.0;  // the floor, too
          const double sum = q[0] + q[1] + q[2];
          for (double& v : q) v /= sum;
          w.push_back(Window(t, dt, q, i == 0));
        }
        const std::vector<BodyBeliefStep> s = SmoothBodyBeliefs(w, rate, exponent);
        ASSERT_EQ(s.size(), n);
        for (std::size_t i = 0; i < n; ++i) {
          const BodyProbabilities filtered = Enumerated(w, i, i, rate, exponent);
          const BodyProbabilities smoothed = Enumerated(w, i, n - 1, rate, exponent);
          EXPECT_EQ(s[i].t_s, w[i].t_s);
          for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(s[i].filtered[k], filtered[k], 1e-12) << n << " " << i << " " << k;
            EXPECT_NEAR(s[i].smoothed[k], smoothed[k], 1e-12) << n << " " << i << " " << k;
          }
        }
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 18);
}

TEST(SmoothBodyBeliefs, TheFilteredBeliefIsTheFiltersAndTheLastIsNotChanged) {
  std::vector<BodyWindow> w;
  BodyProbabilities b = kUniform;
  for (int i = 0; i < 30; ++i) {
    const BodyProbabilities q =
        i < 15 ? BodyProbabilities{0.7, 0.2, 0.1} : BodyProbabilities{0.1, 0.8, 0.1};
    const double dt = i == 0 ? 0.0 : 0.2;
    b = FilterBodyBelief(b, Q(q[0], q[1], q[2]), dt, 0.05, 0.2);
    w.push_back(Window(0.2 * i, dt, q, i == 0));
  }
  const std::vector<BodyBeliefStep> s = SmoothBodyBeliefs(w, 0.05, 0.2);
  ASSERT_EQ(s.size(), w.size());
  EXPECT_EQ(s.back().filtered, b);  // the same arithmetic as online
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.back().smoothed[k], s.back().filtered[k], 1e-15);
  for (const BodyBeliefStep& x : s)
    EXPECT_NEAR(x.smoothed[0] + x.smoothed[1] + x.smoothed[2], 1.0, 1e-12);
  // The windows just before the change already lean to what followed.
  EXPECT_GT(s[13].smoothed[1], s[13].filtered[1]);
  EXPECT_TRUE(SmoothBodyBeliefs({}, 0.05, 0.2).empty());
}

TEST(SmoothBodyBeliefs, AWeakWindowBeforeStrongSitWindowsIsSmoothedTowardSit) {
  std::vector<BodyWindow> w{Window(0.0, 0.0, {0.4, 0.35, 0.25}, true)};
  for (int i = 1; i <= 6; ++i) w.push_back(Window(0.2 * i, 0.2, {0.05, 0.9, 0.05}));
  const std::vector<BodyBeliefStep> s = SmoothBodyBeliefs(w, 0.05, 0.2);
  // Alone, the first window says stand a little; with the sitting after
  // it, sit.
  EXPECT_GT(s[0].filtered[0], s[0].filtered[1]);
  EXPECT_GT(s[0].smoothed[1], s[0].smoothed[0]);
  EXPECT_GT(s[0].smoothed[1], s[0].filtered[1] + 0.2);
}

TEST(SmoothBodyBeliefs, SegmentsSplitByARestartAreIndependent) {
  const std::vector<BodyWindow> a{Window(0.0, 0.0, {0.6, 0.3, 0.1}, true),
                                  Window(0.2, 0.2, {0.5, 0.3, 0.2}),
                                  Window(0.4, 0.2, {0.4, 0.4, 0.2})};
  const std::vector<BodyWindow> b{Window(9.0, 0.0, {0.1, 0.1, 0.8}, true),
                                  Window(9.2, 0.2, {0.1, 0.2, 0.7})};
  std::vector<BodyWindow> ab = a;
  ab.insert(ab.end(), b.begin(), b.end());
  const std::vector<BodyBeliefStep> sa = SmoothBodyBeliefs(a, 0.05, 0.2);
  const std::vector<BodyBeliefStep> sb = SmoothBodyBeliefs(b, 0.05, 0.2);
  const std::vector<BodyBeliefStep> sab = SmoothBodyBeliefs(ab, 0.05, 0.2);
  ASSERT_EQ(sab.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const BodyBeliefStep& alone = i < 3 ? sa[i] : sb[i - 3];
    EXPECT_EQ(sab[i].filtered, alone.filtered) << i;
    EXPECT_EQ(sab[i].smoothed, alone.smoothed) << i;
  }
  // The first window starts a segment whatever its flag; without the
  // restart, the pick-up windows would reach back across the gap.
  ab[0].restart = false;
  EXPECT_EQ(SmoothBodyBeliefs(ab, 0.05, 0.2)[0].smoothed, sa[0].smoothed);
  ab[3].restart = false;
  ab[3].dt_s = 0.2;
  EXPECT_GT(SmoothBodyBeliefs(ab, 0.05, 0.2)[2].smoothed[2], sa[2].smoothed[2] + 0.01);
}

TEST(SmoothBodyBeliefs, BadInputIsRefusedNamingTheWindowAndField) {
  const std::vector<BodyWindow> good{Window(0.0, 0.0, {0.6, 0.3, 0.1}, true),
                                     Window(0.2, 0.2, {0.5, 0.3, 0.2})};
  ASSERT_NO_THROW((void)SmoothBodyBeliefs(good, 0.05, 0.2));
  auto expect_refused = [&](std::vector<BodyWindow> w, const std::string& needle) {
    try {
      (void)SmoothBodyBeliefs(w, 0.05, 0.2);
      ADD_FAILURE() << "accepted; expected " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  std::vector<BodyWindow> w = good;
  w[1].q[1] = NAN;
  expect_refused(w, "windows[1].q");
  w = good;
  w[1].q[0] = INFINITY;
  expect_refused(w, "windows[1].q");
  w = good;
  w[0].q = {-0.1, 0.6, 0.5};
  expect_refused(w, "windows[0].q");
  w = good;
  w[1].q = {0.0, 0.0, 0.0};
  expect_refused(w, "not all 0");
  w = good;
  w[1].dt_s = -0.2;
  expect_refused(w, "windows[1].dt_s");
  w = good;
  w[0].t_s = NAN;
  expect_refused(w, "windows[0].t_s");
  EXPECT_THROW((void)SmoothBodyBeliefs(good, -1.0, 0.2), std::invalid_argument);
  EXPECT_THROW((void)SmoothBodyBeliefs(good, 0.05, 0.0), std::invalid_argument);
}

perception::BodyModel RandomModel(std::vector<std::string> classes) {
  return testing::RandomBodyModel(std::move(classes));
}

TEST(CheckBodyModelClasses, AModelOfOtherClassesIsRefusedNamingBothSets) {
  EXPECT_NO_THROW(CheckBodyModelClasses(RandomModel({"stand", "sit", "pick_up"}), "m"));
  try {
    CheckBodyModelClasses(RandomModel({"sitDown", "standUp", "pickUp"}), "model.bcmbody");
    FAIL() << "a UTKinect transition model was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("model.bcmbody"), std::string::npos) << what;
    EXPECT_NE(what.find("sitDown, standUp, pickUp"), std::string::npos) << what;
    EXPECT_NE(what.find("stand, sit, pick_up"), std::string::npos) << what;
  }
  std::vector<std::string> ten;
  for (int i = 0; i < 10; ++i) ten.push_back("c" + std::to_string(i));
  EXPECT_THROW(TrackBehaviors(RandomModel(ten), {}), InputError);
  // The right names in another order would read sit as stand.
  EXPECT_THROW(CheckBodyModelClasses(RandomModel({"sit", "stand", "pick_up"}), "m"), InputError);
}

// A standing person's COCO-18 skeleton (pixels), moved by `dx`.
perception::Skeleton2D Person(double dx) {
  perception::Skeleton2D s;
  const double xy[perception::kNumCoco18][2] = {{320, 100},
                                                {320, 140},
                                                {290, 140},
                                                {280, 190},
                                                {275, 240},
                                                {350, 140},
                                                {360, 190},
                                                {365, 240},
                                                {305, 250},
                                                {300, 330},
                                                {300, 410},
                                                {335, 250},
                                                {340, 330},
                                                {340, 410},
                                                {315, 95},
                                                {325, 95},
                                                {310, 98},
                                                {330, 98}};
  for (int j = 0; j < perception::kNumCoco18; ++j) {
    s.keypoints[j].p = Eigen::Vector2d(xy[j][0] + dx, xy[j][1]);
    s.keypoints[j].confidence = 0.9;
  }
  return s;
}

TEST(TrackBehaviors, EachTrackHasItsOwnWindowAndBelief) {
  TrackBehaviors::Options o;
  o.max_gap_s = 0.3;
  TrackBehaviors b(RandomModel({"stand", "sit", "pick_up"}), o);
  EXPECT_EQ(b.Find(1), nullptr);
  int classified = 0;
  for (int i = 0; i < 12; ++i) {
    const double t = 0.2 * i;
    classified += b.Push(1, Person(i), t).has_value();
    if (i < 6) (void)b.Push(2, Person(-i), t);
  }
  // A 5-frame window: the 5th frame completes the first.
  EXPECT_EQ(classified, 12 - 4);
  ASSERT_NE(b.Find(1), nullptr);
  EXPECT_EQ(b.Find(1)->windows, 8);
  EXPECT_EQ(b.Find(2)->windows, 2);
  EXPECT_EQ(b.tracks_classified(), 2);
  EXPECT_EQ(b.windows_classified(), 10);
  const auto& p = b.Find(1)->belief;
  EXPECT_NEAR(p[0] + p[1] + p[2], 1.0, 1e-12);
  // A gap restarts the track's window and belief.
  EXPECT_FALSE(b.Push(1, Person(0), 10.0).has_value());
  EXPECT_EQ(b.Find(1)->windows, 0);
  EXPECT_FALSE(b.Find(1)->classified_s.has_value());
  // An earlier or repeated frame time is refused, the track unchanged.
  EXPECT_THROW(b.Push(1, Person(0), 10.0), InputError);
  EXPECT_THROW(b.Push(1, Person(0), NAN), InputError);
  EXPECT_DOUBLE_EQ(b.Find(1)->last_seen_s, 10.0);
  // Forget: tracks last seen long ago go.
  b.Forget(10.0, 5.0);
  EXPECT_EQ(b.Find(2), nullptr);
  EXPECT_NE(b.Find(1), nullptr);
}

TEST(TrackBehaviors, KeptWindowsAreTheFiltersAndOutliveForget) {
  TrackBehaviors::Options o;
  TrackBehaviors plain(RandomModel({"stand", "sit", "pick_up"}), o);
  EXPECT_THROW((void)plain.history(), InputError);
  EXPECT_THROW((void)plain.Smoothed(1), InputError);
  o.keep_history = true;
  TrackBehaviors b(RandomModel({"stand", "sit", "pick_up"}), o);
  for (int i = 0; i < 8; ++i) (void)b.Push(1, Person(i), 0.2 * i);
  // A gap: the belief restarts; 6 more windows.
  std::optional<BodyProbabilities> last;
  for (int i = 0; i < 10; ++i) last = b.Push(1, Person(i), 5.0 + 0.2 * i);
  ASSERT_TRUE(last.has_value());
  const std::vector<BodyWindow>& w = b.history().at(1);
  ASSERT_EQ(w.size(), 4u + 6u);
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_EQ(w[i].restart, i == 0 || i == 4) << i;
    EXPECT_NEAR(w[i].dt_s, w[i].restart ? 0.0 : 0.2, 1e-12) << i;
  }
  EXPECT_EQ(w.back().filtered, *last);
  const std::vector<BodyBeliefStep> s = b.Smoothed(1);
  ASSERT_EQ(s.size(), w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_EQ(s[i].t_s, w[i].t_s);
    EXPECT_EQ(s[i].filtered, w[i].filtered) << i;  // recomputed from q and dt: the same
  }
  EXPECT_THROW((void)b.Smoothed(2), InputError);
  b.Forget(100.0, 5.0);
  EXPECT_EQ(b.Find(1), nullptr);
  ASSERT_EQ(b.Smoothed().count(1), 1u);
  EXPECT_EQ(b.Smoothed().at(1).size(), w.size());
}

TEST(TrackBehaviors, OptionsAreValidated) {
  const auto model = RandomModel({"stand", "sit", "pick_up"});
  TrackBehaviors::Options o;
  o.evidence_exponent = 0.0;
  EXPECT_THROW(TrackBehaviors(model, o), std::invalid_argument);
  o = {};
  o.switch_rate_hz = -1.0;
  EXPECT_THROW(TrackBehaviors(model, o), std::invalid_argument);
  o = {};
  o.max_gap_s = 0.0;
  EXPECT_THROW(TrackBehaviors(model, o), std::invalid_argument);
}

}  // namespace
}  // namespace bcm::pipeline
