#include "bcm/evaluation/datasets/kinect_projection.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::evaluation {
namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

bool PinholeCamera::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.Rule(width_px > 0, "width_px", width_px, "must be > 0");
  check.Rule(height_px > 0, "height_px", height_px, "must be > 0");
  check.Positive("fx_px", fx_px).Positive("fy_px", fy_px);
  check.Finite("cx_px", cx_px).Finite("cy_px", cy_px);
  return check.ok();
}

bool PinholeCamera::Project(const Eigen::Vector3d& p_camera, Eigen::Vector2d* uv) const {
  if (!(p_camera.z() > 0.0)) return false;
  const double u = cx_px + fx_px * p_camera.x() / p_camera.z();
  const double v = cy_px + fy_px * p_camera.y() / p_camera.z();
  if (!(u >= 0.0 && u < width_px && v >= 0.0 && v < height_px)) return false;
  *uv = Eigen::Vector2d(u, v);
  return true;
}

Eigen::Vector3d KinectToCamera(const Eigen::Vector3d& p_kinect) {
  return Eigen::Vector3d(-p_kinect.x(), -p_kinect.y(), p_kinect.z());
}

std::optional<KinectJoint> KinectJointForCoco18(perception::Coco18 k) {
  using K = KinectJoint;
  switch (k) {
    case perception::Coco18::kNose:
      return K::kHead;
    case perception::Coco18::kNeck:
      return K::kShoulderCenter;
    case perception::Coco18::kRShoulder:
      return K::kShoulderR;
    case perception::Coco18::kRElbow:
      return K::kElbowR;
    case perception::Coco18::kRWrist:
      return K::kWristR;
    case perception::Coco18::kLShoulder:
      return K::kShoulderL;
    case perception::Coco18::kLElbow:
      return K::kElbowL;
    case perception::Coco18::kLWrist:
      return K::kWristL;
    case perception::Coco18::kRHip:
      return K::kHipR;
    case perception::Coco18::kRKnee:
      return K::kKneeR;
    case perception::Coco18::kRAnkle:
      return K::kAnkleR;
    case perception::Coco18::kLHip:
      return K::kHipL;
    case perception::Coco18::kLKnee:
      return K::kKneeL;
    case perception::Coco18::kLAnkle:
      return K::kAnkleL;
    case perception::Coco18::kREye:
    case perception::Coco18::kLEye:
    case perception::Coco18::kREar:
    case perception::Coco18::kLEar:
      return std::nullopt;
  }
  BCM_CHECK(false, "Coco18 value " << static_cast<int>(k));
  return std::nullopt;
}

bool KinectProjector::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.Nested(camera, "camera.");
  check.Rule(Finite(person_distance_m) && person_distance_m >= 0.0,
             "person_distance_m",
             person_distance_m,
             "must be finite and >= 0 (0 = keep)");
  check.Nested(resample, "resample.");
  return check.ok();
}

std::string KinectProjector::Summary::BriefReport() const {
  std::ostringstream out;
  out << frames << " frames, " << keypoints_present << " keypoints present, " << keypoints_untracked
      << " untracked (eyes, ears), " << keypoints_invalid_joint << " invalid joints, "
      << keypoints_behind_camera << " behind the camera, " << keypoints_outside_image
      << " outside the image; " << resample.BriefReport();
  return out.str();
}

KinectProjector::KinectProjector(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "KinectProjector: invalid options: ");
}

perception::Skeleton2D KinectProjector::Project(const Skeleton3D& skeleton,
                                                const Eigen::Vector3d& t_camera,
                                                Summary* counts) const {
  if (!t_camera.allFinite()) {
    std::ostringstream out;
    out << "KinectProjector::Project: translation (" << t_camera.transpose() << ") is not finite";
    throw InputError(out.str());
  }
  for (int j = 0; j < kNumKinectJoints; ++j) {
    if (skeleton.joints[j].valid && !skeleton.joints[j].p_kinect.allFinite()) {
      std::ostringstream out;
      out << "KinectProjector::Project: frame " << skeleton.frame << " joint "
          << ToString(static_cast<KinectJoint>(j)) << " is valid but not finite ("
          << skeleton.joints[j].p_kinect.transpose() << ")";
      throw InputError(out.str());
    }
  }
  Summary local;
  perception::Skeleton2D out;
  for (int k = 0; k < perception::kNumCoco18; ++k) {
    const perception::Coco18 key = static_cast<perception::Coco18>(k);
    const std::optional<KinectJoint> joint = KinectJointForCoco18(key);
    if (!joint) {
      ++local.keypoints_untracked;
      continue;
    }
    const Joint3D& j = skeleton[*joint];
    if (!j.valid) {
      ++local.keypoints_invalid_joint;
      continue;
    }
    const Eigen::Vector3d p_camera = KinectToCamera(j.p_kinect) + t_camera;
    if (!(p_camera.z() > 0.0)) {
      ++local.keypoints_behind_camera;
      continue;
    }
    Eigen::Vector2d uv;
    if (!options_.camera.Project(p_camera, &uv)) {
      ++local.keypoints_outside_image;
      continue;
    }
    out.Set(key, uv, 1.0);
    ++local.keypoints_present;
  }
  if (counts != nullptr) {
    counts->keypoints_present += local.keypoints_present;
    counts->keypoints_untracked += local.keypoints_untracked;
    counts->keypoints_invalid_joint += local.keypoints_invalid_joint;
    counts->keypoints_behind_camera += local.keypoints_behind_camera;
    counts->keypoints_outside_image += local.keypoints_outside_image;
  }
  return out;
}

Eigen::Vector3d KinectProjector::RecentringTranslation(const Skeleton3DSequence& sequence) const {
  if (options_.person_distance_m == 0.0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const Skeleton3D& f : sequence.frames) {
    const Joint3D& hip = f[KinectJoint::kHipCenter];
    if (!hip.valid) continue;
    sum += KinectToCamera(hip.p_kinect);
    ++n;
  }
  if (n == 0) {
    throw InputError("KinectProjector: sequence '" + sequence.source +
                     "' has no valid hip_center joint to recentre on (person_distance_m > 0)");
  }
  const Eigen::Vector3d mean = sum / n;
  return Eigen::Vector3d(-mean.x(), 0.0, options_.person_distance_m - mean.z());
}

std::vector<StampedSkeleton2D> KinectProjector::ProjectSequence(const Skeleton3DSequence& sequence,
                                                                Summary* summary) const {
  Summary local;
  const Skeleton3DSequence resampled =
      ResampleSkeleton3D(sequence, options_.resample, &local.resample);
  const Eigen::Vector3d t_camera = RecentringTranslation(resampled);
  std::vector<StampedSkeleton2D> out;
  out.reserve(resampled.frames.size());
  for (const Skeleton3D& f : resampled.frames) {
    out.push_back(StampedSkeleton2D{f.t_s, Project(f, t_camera, &local)});
  }
  local.frames = static_cast<int>(out.size());
  if (summary != nullptr) *summary = local;
  return out;
}

}  // namespace bcm::evaluation
