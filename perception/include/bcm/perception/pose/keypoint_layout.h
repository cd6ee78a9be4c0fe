// Keypoint layouts of 2D pose estimators and the conversion between them.
//
// The project's layout is COCO-18 (skeleton.h): the layout of OpenPose's
// COCO model and of the shared pose network. OpenPose's BODY_25 model (and
// most OpenPose JSON exports) adds a mid-hip point and six foot points; this
// header converts in both directions and holds the limb table that the part
// affinity fields (PAFs) of the COCO model are laid out by.
//
// Pipeline: pose network maps -> PafDecoder (uses CocoLimbs()) -> Skeleton2D;
// OpenPose JSON (18 or 25 keypoints) -> ToCoco18 -> Skeleton2D.
//
//   using namespace bcm::perception;
//   Body25Skeleton b25 = ToBody25(coco);       // mid-hip = mean of the hips
//   Skeleton2D back = ToCoco18(b25);           // feet and mid-hip dropped
//   for (const Limb& limb : CocoLimbs()) { ... limb.from, limb.to, limb.paf_x_channel ... }
#ifndef BCM_PERCEPTION_POSE_KEYPOINT_LAYOUT_H_
#define BCM_PERCEPTION_POSE_KEYPOINT_LAYOUT_H_

#include <array>
#include <string_view>

#include <Eigen/Core>

#include "bcm/perception/skeleton.h"

namespace bcm::perception {

// The layouts a keypoint list can come in.
enum class KeypointLayout : int { kCoco18 = 0, kBody25 = 1 };
// "coco18", "body25".
std::string_view ToString(KeypointLayout layout);
// Throws InputError for an unknown name, listing the known ones.
KeypointLayout KeypointLayoutFromString(std::string_view name);
// 18 or 25.
int NumKeypoints(KeypointLayout layout);

// OpenPose BODY_25 keypoints, in OpenPose's output order.
enum class Body25 : int {
  kNose = 0,
  kNeck = 1,
  kRShoulder = 2,
  kRElbow = 3,
  kRWrist = 4,
  kLShoulder = 5,
  kLElbow = 6,
  kLWrist = 7,
  kMidHip = 8,
  kRHip = 9,
  kRKnee = 10,
  kRAnkle = 11,
  kLHip = 12,
  kLKnee = 13,
  kLAnkle = 14,
  kREye = 15,
  kLEye = 16,
  kREar = 17,
  kLEar = 18,
  kLBigToe = 19,
  kLSmallToe = 20,
  kLHeel = 21,
  kRBigToe = 22,
  kRSmallToe = 23,
  kRHeel = 24,
};
inline constexpr int kNumBody25 = 25;

// "nose", "neck", ..., "mid_hip", ..., "r_heel" (snake_case, as Coco18).
std::string_view ToString(Body25 k);
// Throws InputError for an unknown name.
Body25 Body25FromString(std::string_view name);

// A skeleton in the BODY_25 layout (confidence 0 = missing, as Skeleton2D).
struct Body25Skeleton {
  std::array<Keypoint2D, kNumBody25> keypoints{};

  const Keypoint2D& operator[](Body25 k) const { return keypoints[static_cast<int>(k)]; }
  Keypoint2D& operator[](Body25 k) { return keypoints[static_cast<int>(k)]; }
  bool IsPresent(Body25 k) const { return (*this)[k].IsPresent(); }
  int NumPresent() const;
  bool operator==(const Body25Skeleton& o) const { return keypoints == o.keypoints; }
};

// The BODY_25 index of a COCO-18 keypoint (every COCO-18 point has one).
Body25 ToBody25(Coco18 k);
// COCO -> BODY_25: the 18 shared points are copied; the feet are missing
// (COCO has none); mid-hip is the mean of the two hips, with the smaller of
// their confidences, when both hips are present, else missing.
Body25Skeleton ToBody25(const Skeleton2D& coco);
// BODY_25 -> COCO: the 18 shared points are copied; mid-hip and the six
// foot points are dropped (COCO-18 has no place for them). The round trip
// ToCoco18(ToBody25(s)) == s holds for every s.
Skeleton2D ToCoco18(const Body25Skeleton& body25);

// A limb of the COCO model: a directed pair of keypoints and the two PAF
// channels (x then y component, counted from the first PAF channel, i.e.
// 0..37; add 19 for the index in the network's 57-channel output) that
// encode the unit vector from `from` to `to`.
struct Limb {
  Coco18 from;
  Coco18 to;
  int paf_x_channel;
  int paf_y_channel;
};
inline constexpr int kNumCocoLimbs = 19;
// Number of confidence maps of the COCO model: 18 keypoints + background.
inline constexpr int kNumCocoHeatmaps = 19;
inline constexpr int kNumCocoPafChannels = 2 * kNumCocoLimbs;

// The 19 limbs of OpenPose's COCO model in the order of the network's PAF
// channel pairs: limb c is PAF channels 2c (x) and 2c+1 (y). This is the
// standard mapping of OpenPose (POSE_COCO_MAP_IDX) and tf-pose-estimation
// (CocoPairsNetwork): neck-r_hip, r_hip-r_knee, r_knee-r_ankle, neck-l_hip,
// l_hip-l_knee, l_knee-l_ankle, neck-r_shoulder, r_shoulder-r_elbow,
// r_elbow-r_wrist, r_shoulder-r_ear, neck-l_shoulder, l_shoulder-l_elbow,
// l_elbow-l_wrist, l_shoulder-l_ear, neck-nose, nose-r_eye, nose-l_eye,
// r_eye-r_ear, l_eye-l_ear. The two shoulder-ear limbs are redundant
// (the head is already joined through the nose); decoders use them only to
// confirm, not to start people.
const std::array<Limb, kNumCocoLimbs>& CocoLimbs();
// True for the shoulder-ear limbs described above.
bool IsRedundantLimb(const Limb& limb);

// Helpers on Skeleton2D.
// The keypoint if present, else nullptr.
const Keypoint2D* FindKeypoint(const Skeleton2D& s, Coco18 k);
// Mean of the present keypoints (false if none is present).
bool Centroid(const Skeleton2D& s, Eigen::Vector2d* centroid);
// Axis-aligned box of the present keypoints: (min_x, min_y, max_x, max_y);
// false if none is present.
bool BoundingBox(const Skeleton2D& s, Eigen::Vector4d* box);
// The left/right mirror: every l_* keypoint swapped with its r_* partner.
Coco18 Mirror(Coco18 k);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_POSE_KEYPOINT_LAYOUT_H_
