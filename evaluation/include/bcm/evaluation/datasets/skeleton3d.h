// 3D skeleton sequences of the real motion-capture data sets (UTKinect-
// Action3D, MSR Action3D): per frame a timestamp and the 20 joints of the
// Kinect v1 skeleton, each with a valid flag, and the resampling of a
// sequence to the camera rate of the pipeline (5 fps in the paper).
//
// Pipeline: utkinect_reader.h / msr_action3d_reader.h -> Skeleton3DSequence
// (here) -> ResampleSkeleton3D -> kinect_projection.h (pinhole camera,
// COCO-18) -> body and hand behavior.
//
// Coordinates: Kinect v1 skeleton space, in metres, as both data sets store
// them: origin at the sensor, y up, z along the optical axis towards the
// person, x to the sensor's left (a right-handed frame). The data confirm
// it: the head is above the hips (y larger) and a person facing the sensor
// has the left shoulder at smaller x than the right one.
//
// The canonical joint order is that of the Kinect SDK v1 (KinectJoint);
// readers of other layouts (MSR Action3D) reorder into it.
//
//   bcm::evaluation::Skeleton3DSequence seq = ...;  // from a reader
//   const auto& head = seq.frames[0][bcm::evaluation::KinectJoint::kHead];
//   if (head.valid) std::cout << head.p_kinect.transpose() << "\n";
//   bcm::evaluation::ResampleSummary summary;
//   auto at_5hz = bcm::perception::ResampleSkeleton3D(seq, {}, &summary);
#ifndef BCM_EVALUATION_DATASETS_SKELETON3D_H_
#define BCM_EVALUATION_DATASETS_SKELETON3D_H_

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace bcm::evaluation {

// The 20 joints of the Kinect SDK v1 skeleton, in its order. L/R are the
// person's own left and right.
enum class KinectJoint : int {
  kHipCenter = 0,
  kSpine = 1,
  kShoulderCenter = 2,
  kHead = 3,
  kShoulderL = 4,
  kElbowL = 5,
  kWristL = 6,
  kHandL = 7,
  kShoulderR = 8,
  kElbowR = 9,
  kWristR = 10,
  kHandR = 11,
  kHipL = 12,
  kKneeL = 13,
  kAnkleL = 14,
  kFootL = 15,
  kHipR = 16,
  kKneeR = 17,
  kAnkleR = 18,
  kFootR = 19,
};
inline constexpr int kNumKinectJoints = 20;

// "hip_center", "spine", "shoulder_center", "head", "shoulder_l", ...
std::string_view ToString(KinectJoint j);
// Throws InputError for an unknown name, listing the known ones.
KinectJoint KinectJointFromString(std::string_view name);

struct Joint3D {
  Eigen::Vector3d p_kinect = Eigen::Vector3d::Zero();  // m, Kinect skeleton space
  // False when the recording has no position for the joint (e.g. an
  // all-zero frame); p_kinect then carries no information.
  bool valid = false;
  // The tracker's own score where the file has one (MSR Action3D column
  // c, in [0, 1]), 1 otherwise. Not a validity flag: MSR gives 0 to joints
  // it inferred (neck, spine, hip centre, feet) whose positions are usable.
  double confidence = 0.0;
  bool operator==(const Joint3D& o) const {
    return p_kinect == o.p_kinect && valid == o.valid && confidence == o.confidence;
  }
};

struct Skeleton3D {
  double t_s = 0.0;     // time since the start of the recording
  long long frame = 0;  // the frame id or index in the file it came from
  std::array<Joint3D, kNumKinectJoints> joints{};

  const Joint3D& operator[](KinectJoint j) const { return joints[static_cast<int>(j)]; }
  Joint3D& operator[](KinectJoint j) { return joints[static_cast<int>(j)]; }
  int NumValid() const;
};

struct Skeleton3DSequence {
  std::string source;              // the file it was read from (for messages)
  double rate_hz = 0.0;            // nominal frame rate of the recording
  std::vector<Skeleton3D> frames;  // strictly increasing t_s
};

// Throws InputError naming `where`, the frame and the joint unless the
// times are finite and strictly increasing and every valid joint is finite.
void ValidateSkeleton3DSequence(const Skeleton3DSequence& sequence, const std::string& where);

struct ResampleOptions {
  // Output rate, Hz, > 0. The paper's camera runs at 5 fps.
  double rate_hz = 5.0;
  // Two recorded frames further apart than this (s, > 0) are a gap: an
  // output time inside it gets no valid joint (counted in the summary).
  double max_gap_s = 0.5;
  bool IsValid(std::string* why) const;
};

struct ResampleSummary {
  int input_frames = 0;
  int output_frames = 0;
  int frames_in_gaps = 0;  // output frames left without valid joints by a gap
  int joints_invalid = 0;  // output joints without a valid position (incl. gaps)
  std::string BriefReport() const;
};

// Samples `sequence` at t_k = t_0 + k / rate_hz for every t_k <= t_last by
// linear interpolation between the two recorded frames around t_k (a
// recorded frame at exactly t_k is copied). A joint is valid only if it is
// valid in both neighbours; its confidence is interpolated too. `frame` of
// an output sample is k. Throws InputError (via ValidateSkeleton3DSequence
// or for invalid options); an empty input gives an empty output.
[[nodiscard]] Skeleton3DSequence ResampleSkeleton3D(const Skeleton3DSequence& sequence,
                                                    const ResampleOptions& options,
                                                    ResampleSummary* summary = nullptr);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_DATASETS_SKELETON3D_H_
