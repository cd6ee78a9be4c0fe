#include "bcm/evaluation/datasets/skeleton3d.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::evaluation {
namespace {

// A sequence at `rate_hz` whose joint j at frame f is (j, f, 2 + f / 100).
Skeleton3DSequence MakeSequence(int frames, double rate_hz, double t0 = 0.0) {
  Skeleton3DSequence seq;
  seq.source = "synthetic";
  seq.rate_hz = rate_hz;
  for (int f = 0; f < frames; ++f) {
    Skeleton3D s;
    s.t_s = t0 + f / rate_hz;
    s.frame = f;
    for (int j = 0; j < kNumKinectJoints; ++j) {
      s.joints[j].p_kinect = Eigen::Vector3d(j, f, 2.0 + f / 100.0);
      s.joints[j].valid = true;
      s.joints[j].confidence = 1.0;
    }
    seq.frames.push_back(s);
  }
  return seq;
}

TEST(KinectJoint, ToStringFromStringRoundTripsEveryJoint) {
  for (int i = 0; i < kNumKinectJoints; ++i) {
    const KinectJoint j = static_cast<KinectJoint>(i);
    EXPECT_EQ(KinectJointFromString(ToString(j)), j) << i;
  }
  EXPECT_EQ(ToString(KinectJoint::kHipCenter), "hip_center");
  EXPECT_EQ(ToString(KinectJoint::kHead), "head");
  EXPECT_EQ(ToString(KinectJoint::kWristR), "wrist_r");
  EXPECT_EQ(ToString(KinectJoint::kFootR), "foot_r");
}

TEST(KinectJoint, UnknownNameIsRejectedWithTheKnownList) {
  try {
    (void)KinectJointFromString("R_wrist");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'R_wrist'"), std::string::npos) << what;
    EXPECT_NE(what.find("hip_center, spine, shoulder_center, head"), std::string::npos) << what;
  }
}

TEST(Skeleton3D, NumValidCountsValidJoints) {
  Skeleton3D s;
  EXPECT_EQ(s.NumValid(), 0);
  s[KinectJoint::kHead].valid = true;
  s[KinectJoint::kSpine].valid = true;
  EXPECT_EQ(s.NumValid(), 2);
}

TEST(ValidateSkeleton3DSequence, RejectsTimesNotStrictlyIncreasing) {
  Skeleton3DSequence seq = MakeSequence(4, 10.0);
  EXPECT_NO_THROW(ValidateSkeleton3DSequence(seq, "seq"));
  seq.frames[2].t_s = seq.frames[1].t_s;
  try {
    ValidateSkeleton3DSequence(seq, "my seq");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("my seq: frame 2"), std::string::npos) << what;
    EXPECT_NE(what.find("strictly increase"), std::string::npos) << what;
  }
  seq.frames[2].t_s = 0.05;  // before frame 1
  EXPECT_THROW(ValidateSkeleton3DSequence(seq, "s"), InputError);
  seq.frames[2].t_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ValidateSkeleton3DSequence(seq, "s"), InputError);
}

TEST(ValidateSkeleton3DSequence, RejectsValidNonFiniteJointButNotInvalidOne) {
  Skeleton3DSequence seq = MakeSequence(2, 10.0);
  seq.frames[1][KinectJoint::kElbowL].p_kinect.y() = std::numeric_limits<double>::infinity();
  try {
    ValidateSkeleton3DSequence(seq, "s");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 1 joint elbow_l"), std::string::npos) << e.what();
  }
  seq.frames[1][KinectJoint::kElbowL].valid = false;  // carries no information
  EXPECT_NO_THROW(ValidateSkeleton3DSequence(seq, "s"));
}

TEST(ResampleOptions, DefaultsAreValidAndBadFieldsRejected) {
  std::string why;
  EXPECT_TRUE(ResampleOptions{}.IsValid(&why)) << why;
  EXPECT_EQ(ResampleOptions{}.rate_hz, 5.0);
  ResampleOptions o;
  o.rate_hz = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("rate_hz"), std::string::npos) << why;
  o = ResampleOptions{};
  o.max_gap_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_gap_s"), std::string::npos) << why;
  EXPECT_THROW((void)ResampleSkeleton3D(MakeSequence(3, 30.0), o), InputError);
}

TEST(ResampleSkeleton3D, ThirtyToFiveFpsGivesTheRightCountAndTimes) {
  // 3 s at 30 fps (91 frames, t = 0 .. 3 s) -> 16 frames at 5 fps.
  const Skeleton3DSequence seq = MakeSequence(91, 30.0, 10.0);
  ResampleSummary summary;
  const Skeleton3DSequence out = ResampleSkeleton3D(seq, {}, &summary);
  ASSERT_EQ(out.frames.size(), 16u);
  EXPECT_EQ(out.rate_hz, 5.0);
  for (int k = 0; k < 16; ++k) {
    EXPECT_NEAR(out.frames[k].t_s, 10.0 + 0.2 * k, 1e-12) << k;
    EXPECT_EQ(out.frames[k].frame, k);
    // Every 6th input frame lies on the grid: copied exactly (y = frame).
    EXPECT_NEAR(out.frames[k][KinectJoint::kHead].p_kinect.y(), 6.0 * k, 1e-6) << k;
    EXPECT_EQ(out.frames[k].NumValid(), kNumKinectJoints);
  }
  EXPECT_EQ(summary.input_frames, 91);
  EXPECT_EQ(summary.output_frames, 16);
  EXPECT_EQ(summary.frames_in_gaps, 0);
  EXPECT_EQ(summary.joints_invalid, 0);
}

TEST(ResampleSkeleton3D, InterpolatesLinearlyBetweenIrregularFrames) {
  Skeleton3DSequence seq = MakeSequence(3, 1.0);  // t = 0, 1, 2
  seq.frames[1].t_s = 0.5;                        // irregular: 0, 0.5, 2
  ResampleOptions options;
  options.rate_hz = 4.0;  // t = 0, 0.25, ..., 2
  options.max_gap_s = 2.0;
  const Skeleton3DSequence out = ResampleSkeleton3D(seq, options);
  ASSERT_EQ(out.frames.size(), 9u);
  // t = 0.25: halfway between frame 0 (y 0) and frame 1 (y 1).
  EXPECT_NEAR(out.frames[1][KinectJoint::kSpine].p_kinect.y(), 0.5, 1e-12);
  EXPECT_NEAR(out.frames[1][KinectJoint::kSpine].p_kinect.x(), 1.0, 1e-12);  // joint index
  // t = 1.25: a half of the way from 0.5 (y 1) to 2 (y 2).
  EXPECT_NEAR(out.frames[5][KinectJoint::kSpine].p_kinect.y(), 1.5, 1e-12);
  EXPECT_NEAR(out.frames[5][KinectJoint::kSpine].p_kinect.z(), 2.015, 1e-12);
}

TEST(ResampleSkeleton3D, GapsAndInvalidNeighboursGiveInvalidJointsCounted) {
  Skeleton3DSequence seq = MakeSequence(3, 1.0);  // t = 0, 1, 2: gaps of 1 s
  seq.frames[2][KinectJoint::kHandL].valid = false;
  ResampleOptions options;
  options.rate_hz = 2.0;  // t = 0, 0.5, 1, 1.5, 2
  options.max_gap_s = 1.5;
  ResampleSummary summary;
  Skeleton3DSequence out = ResampleSkeleton3D(seq, options, &summary);
  ASSERT_EQ(out.frames.size(), 5u);
  EXPECT_TRUE(out.frames[3][KinectJoint::kHandR].valid);
  EXPECT_FALSE(out.frames[3][KinectJoint::kHandL].valid);  // neighbour at t = 2 invalid
  EXPECT_FALSE(out.frames[4][KinectJoint::kHandL].valid);  // copied from t = 2
  EXPECT_EQ(summary.joints_invalid, 2);
  EXPECT_EQ(summary.frames_in_gaps, 0);

  options.max_gap_s = 0.9;  // now every interval between frames is a gap
  out = ResampleSkeleton3D(seq, options, &summary);
  ASSERT_EQ(out.frames.size(), 5u);
  EXPECT_EQ(out.frames[1].NumValid(), 0);
  EXPECT_EQ(out.frames[3].NumValid(), 0);
  EXPECT_EQ(out.frames[2].NumValid(), kNumKinectJoints);  // on a recorded frame
  EXPECT_EQ(summary.frames_in_gaps, 2);
  EXPECT_EQ(summary.joints_invalid, 2 * kNumKinectJoints + 1);
  EXPECT_NE(summary.BriefReport().find("2 in gaps"), std::string::npos) << summary.BriefReport();
}

TEST(ResampleSkeleton3D, RejectsABadSequenceAndAcceptsAnEmptyOne) {
  Skeleton3DSequence seq = MakeSequence(3, 10.0);
  seq.frames[2].t_s = 0.0;
  EXPECT_THROW((void)ResampleSkeleton3D(seq, {}), InputError);
  EXPECT_TRUE(ResampleSkeleton3D(Skeleton3DSequence{}, {}).frames.empty());
}

}  // namespace
}  // namespace bcm::evaluation
