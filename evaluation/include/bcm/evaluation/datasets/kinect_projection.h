// 3D Kinect skeletons seen through a pinhole camera, as COCO-18 2D
// skeletons: the bridge that lets the real 3D data sets (UTKinect, MSR
// Action3D) feed the project's 2D body and hand behavior recognisers.
//
// Pipeline: Skeleton3DSequence (skeleton3d.h, from a reader) ->
// ResampleSkeleton3D (to 5 fps) -> KinectProjector (here) ->
// StampedSkeleton2D sequence -> body / hand behavior.
//
// The camera. The data are in the sensor's own frame and the recorded
// people face the sensor, so the camera sits at the Kinect's origin and
// looks along its axis. Kinect skeleton space (x to the sensor's left, y
// up, z forward) maps to the camera's optical frame (x right, y down, z
// forward) by a rotation of pi about the optical axis:
//     p_camera = R_camera_kinect * p_kinect,  R_camera_kinect = diag(-1, -1, 1)
// and then u = cx + fx * x / z, v = cy + fy * y / z (pixels, y down). So the
// head lands above the hips (smaller v) and a person facing the camera has
// the left shoulder on the image's right. With `person_distance_m` > 0 a
// sequence is first translated, once for the whole sequence, so that its
// mean hip centre is on the optical axis (x = 0) at that depth; its height
// is kept (the camera stays at the sensor's height). Motion is unchanged.
//
// COCO-18 from the 20 Kinect joints: neck = shoulder_center, shoulders,
// elbows, wrists (not hands), hips = hip_l / hip_r, knees, ankles (not
// feet); nose = the head joint (the Kinect head joint is the centre of the
// head, a few cm above the nose: at 2.5 m and f = 525 px that is about 10
// px; no offset is invented). Eyes and ears have no Kinect joint: they are
// always missing (confidence 0). A keypoint whose joint is invalid, behind
// the camera (z <= 0) or outside the image is missing too; a present
// keypoint has confidence 1 (the data sets carry no per-joint image
// confidence; MSR's tracker score stays in the 3D data).
//
//   bcm::evaluation::KinectProjector projector({});  // 640x480, f = 525, 5 fps
//   bcm::evaluation::KinectProjector::Summary summary;
//   auto frames = projector.ProjectSequence(sequence.skeletons, &summary);
//   for (const auto& f : frames) { f.t_s; f.skeleton[perception::Coco18::kNeck]; }
#ifndef BCM_EVALUATION_DATASETS_KINECT_PROJECTION_H_
#define BCM_EVALUATION_DATASETS_KINECT_PROJECTION_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/evaluation/datasets/skeleton3d.h"
#include "bcm/perception/skeleton.h"

namespace bcm::evaluation {

// A pinhole camera without distortion; defaults are a Kinect v1 RGB camera.
struct PinholeCamera {
  int width_px = 640;    // > 0
  int height_px = 480;   // > 0
  double fx_px = 525.0;  // focal lengths, pixels, > 0
  double fy_px = 525.0;
  double cx_px = 319.5;  // principal point, pixels, finite
  double cy_px = 239.5;
  bool IsValid(std::string* why) const;
  // Pixel of a point in the optical frame (x right, y down, z forward, m).
  // Returns false (uv untouched) when z <= 0 or the pixel is outside
  // [0, width) x [0, height).
  bool Project(const Eigen::Vector3d& p_camera, Eigen::Vector2d* uv) const;
};

// R_camera_kinect * p_kinect: diag(-1, -1, 1).
Eigen::Vector3d KinectToCamera(const Eigen::Vector3d& p_kinect);

// The Kinect joint a COCO-18 keypoint is taken from; nullopt for the eyes
// and ears, which the Kinect does not track.
std::optional<KinectJoint> KinectJointForCoco18(perception::Coco18 k);

struct StampedSkeleton2D {
  double t_s = 0.0;
  perception::Skeleton2D skeleton;
};

class KinectProjector {
 public:
  struct Options {
    PinholeCamera camera;
    // > 0: translate each sequence so its mean hip centre is on the
    // optical axis at this depth, m; 0 = keep the recorded viewpoint.
    double person_distance_m = 0.0;
    // ProjectSequence resamples to resample.rate_hz first (5 fps default).
    ResampleOptions resample;
    bool IsValid(std::string* why) const;
  };

  struct Summary {
    int frames = 0;                   // output 2D frames
    int keypoints_present = 0;        // over all frames
    int keypoints_untracked = 0;      // eyes and ears: 4 per frame
    int keypoints_invalid_joint = 0;  // the 3D joint was invalid
    int keypoints_behind_camera = 0;
    int keypoints_outside_image = 0;
    ResampleSummary resample;
    std::string BriefReport() const;
  };

  // Throws std::invalid_argument naming the field for invalid options.
  explicit KinectProjector(const Options& options);

  const Options& options() const { return options_; }

  // One frame, seen from the recorded viewpoint shifted by `t_camera`
  // (m, optical frame, added after the rotation). Counts are added to
  // `counts` when given. Throws InputError for a valid non-finite joint.
  perception::Skeleton2D Project(const Skeleton3D& skeleton,
                                 const Eigen::Vector3d& t_camera = Eigen::Vector3d::Zero(),
                                 Summary* counts = nullptr) const;

  // The translation ProjectSequence applies to `sequence` (zero when
  // person_distance_m is 0). Throws InputError when person_distance_m > 0
  // and no frame has a valid hip centre.
  Eigen::Vector3d RecentringTranslation(const Skeleton3DSequence& sequence) const;

  // Resamples, recentres (if asked) and projects every frame. Throws
  // InputError for an invalid sequence (see ValidateSkeleton3DSequence).
  [[nodiscard]] std::vector<StampedSkeleton2D> ProjectSequence(const Skeleton3DSequence& sequence,
                                                               Summary* summary = nullptr) const;

 private:
  Options options_;
};

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_DATASETS_KINECT_PROJECTION_H_
