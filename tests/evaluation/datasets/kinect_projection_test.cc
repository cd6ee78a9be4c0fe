#include "bcm/evaluation/datasets/kinect_projection.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/evaluation/datasets/msr_action3d_reader.h"
#include "bcm/evaluation/datasets/utkinect_reader.h"

#include "testing/test_data.h"

namespace bcm::evaluation {
namespace {

// A standing person 2.5 m in front of the sensor, in Kinect skeleton space
// (x to the sensor's left, y up): the person's left is at -x.
Skeleton3D StandingPerson() {
  Skeleton3D s;
  auto set = [&](KinectJoint j, double x, double y) {
    s[j].p_kinect = Eigen::Vector3d(x, y, 2.5);
    s[j].valid = true;
    s[j].confidence = 1.0;
  };
  set(KinectJoint::kHead, 0.0, 0.6);
  set(KinectJoint::kShoulderCenter, 0.0, 0.4);
  set(KinectJoint::kSpine, 0.0, 0.1);
  set(KinectJoint::kHipCenter, 0.0, 0.0);
  for (int side : {-1, 1}) {  // -1: left (at -x), +1: right
    const bool left = side < 0;
    set(left ? KinectJoint::kShoulderL : KinectJoint::kShoulderR, 0.20 * side, 0.38);
    set(left ? KinectJoint::kElbowL : KinectJoint::kElbowR, 0.25 * side, 0.12);
    set(left ? KinectJoint::kWristL : KinectJoint::kWristR, 0.27 * side, -0.10);
    set(left ? KinectJoint::kHandL : KinectJoint::kHandR, 0.28 * side, -0.18);
    set(left ? KinectJoint::kHipL : KinectJoint::kHipR, 0.10 * side, -0.02);
    set(left ? KinectJoint::kKneeL : KinectJoint::kKneeR, 0.11 * side, -0.45);
    set(left ? KinectJoint::kAnkleL : KinectJoint::kAnkleR, 0.12 * side, -0.85);
    set(left ? KinectJoint::kFootL : KinectJoint::kFootR, 0.13 * side, -0.90);
  }
  return s;
}

TEST(PinholeCamera, ProjectsWithThePinholeFormula) {
  PinholeCamera camera;
  camera.fx_px = 500.0;
  camera.fy_px = 510.0;
  camera.cx_px = 300.0;
  camera.cy_px = 200.0;
  Eigen::Vector2d uv;
  ASSERT_TRUE(camera.Project(Eigen::Vector3d(0.4, -0.3, 2.0), &uv));
  EXPECT_DOUBLE_EQ(uv.x(), 300.0 + 500.0 * 0.4 / 2.0);
  EXPECT_DOUBLE_EQ(uv.y(), 200.0 + 510.0 * -0.3 / 2.0);
  const Eigen::Vector2d before = uv;
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(0.4, -0.3, -2.0), &uv));  // behind
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(0.4, -0.3, 0.0), &uv));
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(3.0, 0.0, 2.0), &uv));   // u = 1050 >= 640
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(0.0, -1.0, 2.0), &uv));  // v < 0
  EXPECT_EQ(uv, before);
}

TEST(PinholeCamera, DefaultsAreAKinectV1AndBadFieldsAreRejected) {
  std::string why;
  const PinholeCamera camera;
  EXPECT_TRUE(camera.IsValid(&why)) << why;
  EXPECT_EQ(camera.width_px, 640);
  EXPECT_EQ(camera.height_px, 480);
  EXPECT_EQ(camera.fx_px, 525.0);
  PinholeCamera bad;
  bad.fx_px = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("fx_px"), std::string::npos);
  bad = PinholeCamera{};
  bad.height_px = -1;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("height_px"), std::string::npos);
  bad = PinholeCamera{};
  bad.cy_px = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("cy_px"), std::string::npos);
}

TEST(KinectProjector, OptionsDefaultsValidAndBadFieldsRejected) {
  std::string why;
  KinectProjector::Options options;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  EXPECT_EQ(options.resample.rate_hz, 5.0);
  options.person_distance_m = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("person_distance_m"), std::string::npos);
  EXPECT_THROW(KinectProjector{options}, std::invalid_argument);
  options = KinectProjector::Options{};
  options.camera.width_px = 0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("camera.width_px"), std::string::npos) << why;
  options = KinectProjector::Options{};
  options.resample.rate_hz = -5.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("resample.rate_hz"), std::string::npos) << why;
}

TEST(KinectProjector, ProjectsAKnownPointWithThePinholeFormula) {
  const KinectProjector projector({});
  Skeleton3D s;
  s[KinectJoint::kHead].p_kinect = Eigen::Vector3d(0.3, 0.2, 2.5);
  s[KinectJoint::kHead].valid = true;
  KinectProjector::Summary counts;
  const perception::Skeleton2D out = projector.Project(s, Eigen::Vector3d::Zero(), &counts);
  // Camera frame (-0.3, -0.2, 2.5): u = 319.5 - 525 * 0.3 / 2.5, v = 239.5 - 525 * 0.2 / 2.5.
  ASSERT_TRUE(out.IsPresent(perception::Coco18::kNose));
  EXPECT_DOUBLE_EQ(out[perception::Coco18::kNose].p.x(), 319.5 - 63.0);
  EXPECT_DOUBLE_EQ(out[perception::Coco18::kNose].p.y(), 239.5 - 42.0);
  EXPECT_EQ(out[perception::Coco18::kNose].confidence, 1.0);
  EXPECT_EQ(out.NumPresent(), 1);
  EXPECT_EQ(counts.keypoints_present, 1);
  EXPECT_EQ(counts.keypoints_untracked, 4);
  EXPECT_EQ(counts.keypoints_invalid_joint, 13);
  // A translation is added in the camera frame after the rotation.
  const perception::Skeleton2D moved = projector.Project(s, Eigen::Vector3d(0.3, 0.0, 0.5));
  EXPECT_DOUBLE_EQ(moved[perception::Coco18::kNose].p.x(), 319.5);
  EXPECT_DOUBLE_EQ(moved[perception::Coco18::kNose].p.y(), 239.5 - 525.0 * 0.2 / 3.0);
}

TEST(KinectProjector, MapsKinectJointsToCoco18AndNeverInventsEyesOrEars) {
  const KinectProjector projector({});
  const Skeleton3D person = StandingPerson();
  const perception::Skeleton2D out = projector.Project(person);
  EXPECT_EQ(out.NumPresent(), 14);
  for (perception::Coco18 k : {perception::Coco18::kREye,
                               perception::Coco18::kLEye,
                               perception::Coco18::kREar,
                               perception::Coco18::kLEar}) {
    EXPECT_FALSE(out.IsPresent(k)) << ToString(k);
    EXPECT_FALSE(KinectJointForCoco18(k).has_value());
  }
  EXPECT_EQ(KinectJointForCoco18(perception::Coco18::kNeck), KinectJoint::kShoulderCenter);
  EXPECT_EQ(KinectJointForCoco18(perception::Coco18::kNose), KinectJoint::kHead);
  EXPECT_EQ(KinectJointForCoco18(perception::Coco18::kLWrist), KinectJoint::kWristL);
  EXPECT_EQ(KinectJointForCoco18(perception::Coco18::kRHip), KinectJoint::kHipR);
  EXPECT_EQ(KinectJointForCoco18(perception::Coco18::kLAnkle), KinectJoint::kAnkleL);
  // Each present keypoint is the projection of its joint.
  for (int i = 0; i < perception::kNumCoco18; ++i) {
    const perception::Coco18 k = static_cast<perception::Coco18>(i);
    const auto joint = KinectJointForCoco18(k);
    if (!joint) continue;
    Eigen::Vector2d uv;
    ASSERT_TRUE(projector.options().camera.Project(KinectToCamera(person[*joint].p_kinect), &uv));
    EXPECT_EQ(out[k].p, uv) << ToString(k);
  }
  // A person facing the camera: head above hips, left shoulder on the right.
  EXPECT_LT(out[perception::Coco18::kNose].p.y(), out[perception::Coco18::kLHip].p.y());
  EXPECT_LT(out[perception::Coco18::kNeck].p.y(), out[perception::Coco18::kRHip].p.y());
  EXPECT_GT(out[perception::Coco18::kLShoulder].p.x(), out[perception::Coco18::kRShoulder].p.x());
  EXPECT_GT(out[perception::Coco18::kLWrist].p.x(), out[perception::Coco18::kRWrist].p.x());
  EXPECT_NO_THROW(ValidateSkeleton(out, "projection"));
}

TEST(KinectProjector, InvalidBehindOrOutsideJointsAreMissingAndCounted) {
  const KinectProjector projector({});
  Skeleton3D person = StandingPerson();
  person[KinectJoint::kWristL].valid = false;
  person[KinectJoint::kWristR].p_kinect.z() = -0.5;  // behind the camera
  person[KinectJoint::kAnkleL].p_kinect.x() = -5.0;  // far to the image's right
  person[KinectJoint::kHandL].p_kinect.z() = -1.0;   // not used by COCO-18
  KinectProjector::Summary counts;
  const perception::Skeleton2D out = projector.Project(person, Eigen::Vector3d::Zero(), &counts);
  EXPECT_FALSE(out.IsPresent(perception::Coco18::kLWrist));
  EXPECT_FALSE(out.IsPresent(perception::Coco18::kRWrist));
  EXPECT_FALSE(out.IsPresent(perception::Coco18::kLAnkle));
  EXPECT_EQ(out[perception::Coco18::kRWrist], perception::Keypoint2D{});
  EXPECT_EQ(out.NumPresent(), 11);
  EXPECT_EQ(counts.keypoints_invalid_joint, 1);
  EXPECT_EQ(counts.keypoints_behind_camera, 1);
  EXPECT_EQ(counts.keypoints_outside_image, 1);
  EXPECT_EQ(counts.keypoints_present, 11);
}

TEST(KinectProjector, RejectsNonFiniteValidJoints) {
  const KinectProjector projector({});
  Skeleton3D person = StandingPerson();
  person[KinectJoint::kKneeR].p_kinect.x() = std::numeric_limits<double>::quiet_NaN();
  try {
    (void)projector.Project(person);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("knee_r"), std::string::npos) << e.what();
  }
  person[KinectJoint::kKneeR].valid = false;
  EXPECT_EQ(projector.Project(person).NumPresent(), 13);
  EXPECT_THROW((void)projector.Project(StandingPerson(), Eigen::Vector3d(0, 0, NAN)), InputError);
}

TEST(KinectProjector, RecentresTheSequenceAtTheChosenDistance) {
  KinectProjector::Options options;
  options.person_distance_m = 4.0;
  const KinectProjector projector(options);
  Skeleton3DSequence seq;
  seq.source = "synthetic";
  for (int f = 0; f < 3; ++f) {
    Skeleton3D s = StandingPerson();
    for (Joint3D& j : s.joints) j.p_kinect += Eigen::Vector3d(0.5 + 0.1 * f, 0.0, -0.5);
    s.t_s = 0.2 * f;
    seq.frames.push_back(s);
  }
  // Mean hip centre in the camera frame: (-0.6, 0, 2.0) -> moved to (0, 0, 4).
  const Eigen::Vector3d t = projector.RecentringTranslation(seq);
  EXPECT_NEAR(t.x(), 0.6, 1e-12);
  EXPECT_NEAR(t.y(), 0.0, 1e-12);
  EXPECT_NEAR(t.z(), 2.0, 1e-12);
  const auto frames = projector.ProjectSequence(seq);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_NEAR(
      frames[1].skeleton[perception::Coco18::kNeck].p.x(), 319.5, 1e-9);  // the middle frame
  EXPECT_NEAR(frames[1].skeleton[perception::Coco18::kNeck].p.y(), 239.5 - 525.0 * 0.4 / 4.0, 1e-9);
  for (Skeleton3D& s : seq.frames) s[KinectJoint::kHipCenter].valid = false;
  EXPECT_THROW((void)projector.RecentringTranslation(seq), InputError);
  EXPECT_EQ(KinectProjector({}).RecentringTranslation(seq), Eigen::Vector3d::Zero());
}

TEST(KinectProjector, RealUtkinectPeopleLookUprightAndFaceTheCamera) {
  const UtkinectDataset data = LoadUtkinect(bcm::testing::SharedData("skeletons/utkinect"));
  const KinectProjector projector({});
  int frames = 0, upright = 0, facing = 0, complete = 0, head_hips = 0, gaps = 0, outside = 0,
      shoulders = 0;
  for (const UtkinectSequence& seq : data.sequences) {
    KinectProjector::Summary summary;
    const auto out = projector.ProjectSequence(seq.skeletons, &summary);
    // 30 fps frame ids -> 5 fps from the first frame to the last.
    const double t0 = seq.skeletons.frames.front().t_s;
    const double t1 = seq.skeletons.frames.back().t_s;
    ASSERT_EQ(out.size(), static_cast<std::size_t>(std::floor((t1 - t0) * 5.0 + 1e-9)) + 1)
        << seq.name();
    EXPECT_NEAR(out.front().t_s, t0, 1e-12);
    EXPECT_NEAR(out[1].t_s - out[0].t_s, 0.2, 1e-12);
    EXPECT_EQ(summary.frames, static_cast<int>(out.size()));
    EXPECT_EQ(summary.keypoints_behind_camera, 0);
    gaps += summary.resample.frames_in_gaps;
    outside += summary.keypoints_outside_image;
    for (const StampedSkeleton2D& f : out) {
      ValidateSkeleton(f.skeleton, seq.name());
      const perception::Skeleton2D& s = f.skeleton;
      ++frames;
      complete += s.NumPresent() == 14 ? 1 : 0;
      if (s.IsPresent(perception::Coco18::kNose) && s.IsPresent(perception::Coco18::kLHip) &&
          s.IsPresent(perception::Coco18::kRHip)) {
        ++head_hips;
        upright += s[perception::Coco18::kNose].p.y() <
                   std::min(s[perception::Coco18::kLHip].p.y(), s[perception::Coco18::kRHip].p.y());
      }
      if (s.IsPresent(perception::Coco18::kLShoulder) &&
          s.IsPresent(perception::Coco18::kRShoulder)) {
        ++shoulders;
        facing += s[perception::Coco18::kLShoulder].p.x() > s[perception::Coco18::kRShoulder].p.x();
      }
    }
  }
  std::printf(
      "UTKinect at 5 fps: %d frames (%d in gaps), %d with all 14 keypoints, %d keypoints outside "
      "the image; %d with head and hips, %d upright; %d with shoulders, %d facing\n",
      frames,
      gaps,
      complete,
      outside,
      head_hips,
      upright,
      shoulders,
      facing);
  EXPECT_GT(frames, 1000);
  EXPECT_GT(complete, 0.8 * frames);
  EXPECT_EQ(upright, head_hips);  // the head is above the hips in every frame
  EXPECT_GT(facing, 0.95 * shoulders);
}

TEST(KinectProjector, RealMsrPeopleLookUprightAndFaceTheCamera) {
  MsrAction3dOptions options;
  options.actions = MsrActionSetActions(MsrActionSet::kHand5);
  const MsrAction3dDataset data =
      LoadMsrAction3d(bcm::testing::SharedData("skeletons/msr_action3d"), options);
  const KinectProjector projector({});
  int frames = 0, upright = 0, facing = 0, both = 0;
  for (const MsrAction3dSequence& seq : data.sequences) {
    for (const StampedSkeleton2D& f : projector.ProjectSequence(seq.skeletons)) {
      const perception::Skeleton2D& s = f.skeleton;
      ++frames;
      if (!s.IsPresent(perception::Coco18::kNose) || !s.IsPresent(perception::Coco18::kLHip) ||
          !s.IsPresent(perception::Coco18::kLShoulder) ||
          !s.IsPresent(perception::Coco18::kRShoulder)) {
        continue;
      }
      ++both;
      upright += s[perception::Coco18::kNose].p.y() < s[perception::Coco18::kLHip].p.y();
      facing += s[perception::Coco18::kLShoulder].p.x() > s[perception::Coco18::kRShoulder].p.x();
    }
  }
  std::printf(
      "MSR hand-5 at 5 fps: %d frames, %d with head, hip, shoulders; %d upright, %d facing\n",
      frames,
      both,
      upright,
      facing);
  EXPECT_GT(both, 500);
  EXPECT_EQ(upright, both);
  EXPECT_GT(facing, 0.95 * both);
}

}  // namespace
}  // namespace bcm::evaluation
