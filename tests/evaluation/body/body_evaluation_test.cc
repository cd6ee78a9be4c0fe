// Metrics, the nearest-class-mean baseline and the UTKinect windows (real
// data: UTKinect-Action3D, Xia, Chen, Aggarwal, CVPRW 2012).
#include "bcm/evaluation/body/body_evaluation.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

TEST(ClassificationMetrics, MatchesHandCountedExample) {
  // truth:     0 0 0 1 1 2
  // predicted: 0 0 1 1 2 2
  const auto m = ComputeClassificationMetrics(
      {0, 0, 0, 1, 1, 2}, {0, 0, 1, 1, 2, 2}, {"stand", "sit", "pick_up"});
  EXPECT_EQ(m.windows, 6);
  EXPECT_DOUBLE_EQ(m.accuracy, 4.0 / 6.0);
  EXPECT_EQ(m.confusion(0, 0), 2);
  EXPECT_EQ(m.confusion(0, 1), 1);
  EXPECT_EQ(m.confusion(1, 2), 1);
  EXPECT_EQ(m.confusion.sum(), 6);
  EXPECT_DOUBLE_EQ(m.precision[0], 1.0);
  EXPECT_DOUBLE_EQ(m.recall[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.f1[0], 0.8);
  EXPECT_DOUBLE_EQ(m.precision[1], 0.5);
  EXPECT_DOUBLE_EQ(m.recall[1], 0.5);
  EXPECT_DOUBLE_EQ(m.precision[2], 0.5);
  EXPECT_DOUBLE_EQ(m.recall[2], 1.0);
  EXPECT_EQ(m.support, (std::vector<int>{3, 2, 1}));
  const std::string json = m.ToJson();
  EXPECT_EQ(json.find("{\"accuracy\":0.666667,\"per_class\":{\"stand\":{\"precision\":1,"), 0u)
      << json;
  EXPECT_NE(json.find("\"confusion\":[[2,1,0],[0,1,1],[0,0,1]],\"windows\":6}"), std::string::npos)
      << json;
  EXPECT_NE(m.ToTable().find("accuracy 0.666667 over 6 windows"), std::string::npos);
}

TEST(ClassificationMetrics, ClassNeverPredictedHasZeroPrecisionNotNan) {
  const auto m = ComputeClassificationMetrics({0, 1}, {0, 0}, {"a", "b"});
  EXPECT_EQ(m.precision[1], 0.0);
  EXPECT_EQ(m.recall[1], 0.0);
  EXPECT_EQ(m.f1[1], 0.0);
}

TEST(ClassificationMetrics, RejectsBadInput) {
  EXPECT_THROW(ComputeClassificationMetrics({0}, {0, 1}, {"a", "b"}), InputError);
  EXPECT_THROW(ComputeClassificationMetrics({}, {}, {"a", "b"}), InputError);
  EXPECT_THROW(ComputeClassificationMetrics({0}, {2}, {"a", "b"}), InputError);
  EXPECT_THROW(ComputeClassificationMetrics({0}, {0}, {"a"}), InputError);
}

perception::BodySample Sample(double value, int label) {
  perception::BodySample s;
  s.window = Eigen::MatrixXd::Constant(2, 2, value);
  s.label = label;
  return s;
}

TEST(NearestClassMean, PredictsTheClosestMean) {
  NearestClassMean ncm;
  EXPECT_THROW(ncm.Predict(Eigen::MatrixXd::Zero(2, 2)), InputError);
  ncm.Fit({Sample(0.0, 0), Sample(2.0, 0), Sample(10.0, 1)}, 2);
  EXPECT_EQ(ncm.means()[0], Eigen::MatrixXd::Constant(2, 2, 1.0));
  EXPECT_EQ(ncm.Predict(Eigen::MatrixXd::Constant(2, 2, 5.4)), 0);
  EXPECT_EQ(ncm.Predict(Eigen::MatrixXd::Constant(2, 2, 5.6)), 1);
  EXPECT_THROW(ncm.Predict(Eigen::MatrixXd::Zero(3, 2)), InputError);
  EXPECT_THROW(ncm.Fit({Sample(0.0, 0)}, 2), InputError);  // class 1 empty
  EXPECT_THROW(ncm.Fit({Sample(0.0, 0), Sample(1.0, 2)}, 2), InputError);
  EXPECT_EQ(ncm.means().size(), 2u);  // unchanged by the failed fits
}

TEST(UtkinectWindows, Body3WindowsLieInsideTheirIntervals) {
  UtkinectOptions load;
  load.subjects = {"s01"};
  const auto data = LoadUtkinect(testing::SharedData("skeletons/utkinect"), load);
  ASSERT_EQ(data.sequences.size(), 2u);
  const auto w = MakeUtkinectWindows(data, UtkinectProtocol::kBody3, {});
  EXPECT_EQ(w.class_names, (std::vector<std::string>{"sitDown", "standUp", "pickUp"}));
  ASSERT_EQ(w.samples.size(), w.sources.size());
  EXPECT_EQ(w.summary.windows, static_cast<int>(w.samples.size()));
  int per_class_sum = 0;
  for (int n : w.summary.per_class) {
    EXPECT_GT(n, 0);
    per_class_sum += n;
  }
  EXPECT_EQ(per_class_sum, w.summary.windows);
  EXPECT_GT(w.summary.outside, w.summary.windows);  // most of a sequence is other actions
  // s01_e01 sitDown is frames 572-686 (19.07-22.87 s): at 5 fps 19 frames,
  // so 15 windows of 5; standUp 704-752 (23.47-25.07 s): 8 or 9 frames.
  std::set<int> groups;
  for (std::size_t i = 0; i < w.samples.size(); ++i) {
    const perception::BodySample& s = w.samples[i];
    EXPECT_EQ(s.window.rows(), 54);
    EXPECT_EQ(s.window.cols(), 5);
    EXPECT_TRUE(s.window.allFinite());
    const std::string seq = w.sources[i].substr(0, 7);
    const double t = std::stod(w.sources[i].substr(w.sources[i].find("t=") + 2));
    const auto& sequence = data.sequences[seq == "s01_e01" ? 0 : 1];
    const UtkinectInterval* interval =
        sequence.Find(ProtocolActions(UtkinectProtocol::kBody3)[s.label]);
    ASSERT_NE(interval, nullptr);
    EXPECT_TRUE(interval->Contains(t)) << w.sources[i];
    EXPECT_TRUE(interval->Contains(t + 0.8 - 1e-6)) << w.sources[i];
    groups.insert(s.group);
  }
  EXPECT_EQ(groups.size(), 6u);  // 2 sequences x 3 intervals
  int sit_e01 = 0;
  for (std::size_t i = 0; i < w.samples.size(); ++i)
    sit_e01 += w.samples[i].label == 0 && w.sources[i].rfind("s01_e01", 0) == 0;
  EXPECT_GE(sit_e01, 14);
  EXPECT_LE(sit_e01, 16);

  UtkinectWindowOptions two;
  two.phases = 2;
  const auto w2 = MakeUtkinectWindows(data, UtkinectProtocol::kBody3, two);
  EXPECT_GE(w2.summary.windows, 2 * w.summary.windows - 6);
  EXPECT_LE(w2.summary.windows, 2 * w.summary.windows + 6);
  const auto all = MakeUtkinectWindows(data, UtkinectProtocol::kAll10, {});
  EXPECT_EQ(all.class_names.size(), 10u);
  EXPECT_GT(all.summary.windows, w.summary.windows);
  UtkinectWindowOptions bad;
  bad.phases = 0;
  EXPECT_THROW(MakeUtkinectWindows(data, UtkinectProtocol::kBody3, bad), std::invalid_argument);
}

}  // namespace
}  // namespace bcm::evaluation
