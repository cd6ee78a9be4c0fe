#include "bcm/perception/pose/keypoint_layout.h"

#include <algorithm>
#include <string>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

constexpr std::string_view kBody25Names[kNumBody25] = {
    "nose",    "neck",      "r_shoulder",  "r_elbow", "r_wrist", "l_shoulder", "l_elbow",
    "l_wrist", "mid_hip",   "r_hip",       "r_knee",  "r_ankle", "l_hip",      "l_knee",
    "l_ankle", "r_eye",     "l_eye",       "r_ear",   "l_ear",   "l_big_toe",  "l_small_toe",
    "l_heel",  "r_big_toe", "r_small_toe", "r_heel"};

// BODY_25 index of each COCO-18 keypoint.
constexpr int kCocoToBody25[kNumCoco18] = {
    0, 1, 2, 3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18};

constexpr std::array<Limb, kNumCocoLimbs> MakeLimbs() {
  using C = Coco18;
  constexpr C kPairs[kNumCocoLimbs][2] = {{C::kNeck, C::kRHip},
                                          {C::kRHip, C::kRKnee},
                                          {C::kRKnee, C::kRAnkle},
                                          {C::kNeck, C::kLHip},
                                          {C::kLHip, C::kLKnee},
                                          {C::kLKnee, C::kLAnkle},
                                          {C::kNeck, C::kRShoulder},
                                          {C::kRShoulder, C::kRElbow},
                                          {C::kRElbow, C::kRWrist},
                                          {C::kRShoulder, C::kREar},
                                          {C::kNeck, C::kLShoulder},
                                          {C::kLShoulder, C::kLElbow},
                                          {C::kLElbow, C::kLWrist},
                                          {C::kLShoulder, C::kLEar},
                                          {C::kNeck, C::kNose},
                                          {C::kNose, C::kREye},
                                          {C::kNose, C::kLEye},
                                          {C::kREye, C::kREar},
                                          {C::kLEye, C::kLEar}};
  std::array<Limb, kNumCocoLimbs> limbs{};
  for (int c = 0; c < kNumCocoLimbs; ++c) {
    limbs[c] = Limb{kPairs[c][0], kPairs[c][1], 2 * c, 2 * c + 1};
  }
  return limbs;
}

constexpr std::array<Limb, kNumCocoLimbs> kCocoLimbs = MakeLimbs();

}  // namespace

std::string_view ToString(KeypointLayout layout) {
  switch (layout) {
    case KeypointLayout::kCoco18:
      return "coco18";
    case KeypointLayout::kBody25:
      return "body25";
  }
  BCM_CHECK(false, "KeypointLayout value " << static_cast<int>(layout));
}

KeypointLayout KeypointLayoutFromString(std::string_view name) {
  if (name == "coco18") return KeypointLayout::kCoco18;
  if (name == "body25") return KeypointLayout::kBody25;
  throw InputError("unknown keypoint layout '" + std::string(name) + "' (known: coco18, body25)");
}

int NumKeypoints(KeypointLayout layout) {
  return layout == KeypointLayout::kCoco18 ? kNumCoco18 : kNumBody25;
}

std::string_view ToString(Body25 k) {
  const int i = static_cast<int>(k);
  BCM_CHECK(i >= 0 && i < kNumBody25, "Body25 value " << i);
  return kBody25Names[i];
}

Body25 Body25FromString(std::string_view name) {
  for (int i = 0; i < kNumBody25; ++i) {
    if (kBody25Names[i] == name) return static_cast<Body25>(i);
  }
  std::string known;
  for (int i = 0; i < kNumBody25; ++i) known += (i ? ", " : "") + std::string(kBody25Names[i]);
  throw InputError("unknown BODY_25 keypoint '" + std::string(name) + "' (known: " + known + ")");
}

int Body25Skeleton::NumPresent() const {
  int n = 0;
  for (const auto& k : keypoints) n += k.IsPresent() ? 1 : 0;
  return n;
}

Body25 ToBody25(Coco18 k) {
  const int i = static_cast<int>(k);
  BCM_CHECK(i >= 0 && i < kNumCoco18, "Coco18 value " << i);
  return static_cast<Body25>(kCocoToBody25[i]);
}

Body25Skeleton ToBody25(const Skeleton2D& coco) {
  Body25Skeleton out;
  for (int i = 0; i < kNumCoco18; ++i) out.keypoints[kCocoToBody25[i]] = coco.keypoints[i];
  const Keypoint2D& r = coco[Coco18::kRHip];
  const Keypoint2D& l = coco[Coco18::kLHip];
  if (r.IsPresent() && l.IsPresent()) {
    out[Body25::kMidHip] = Keypoint2D{0.5 * (r.p + l.p), std::min(r.confidence, l.confidence)};
  }
  return out;
}

Skeleton2D ToCoco18(const Body25Skeleton& body25) {
  Skeleton2D out;
  for (int i = 0; i < kNumCoco18; ++i) out.keypoints[i] = body25.keypoints[kCocoToBody25[i]];
  return out;
}

const std::array<Limb, kNumCocoLimbs>& CocoLimbs() { return kCocoLimbs; }

bool IsRedundantLimb(const Limb& limb) {
  return (limb.from == Coco18::kRShoulder && limb.to == Coco18::kREar) ||
         (limb.from == Coco18::kLShoulder && limb.to == Coco18::kLEar);
}

const Keypoint2D* FindKeypoint(const Skeleton2D& s, Coco18 k) {
  return s.IsPresent(k) ? &s[k] : nullptr;
}

bool Centroid(const Skeleton2D& s, Eigen::Vector2d* centroid) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& k : s.keypoints) {
    if (!k.IsPresent()) continue;
    sum += k.p;
    ++n;
  }
  if (n == 0) return false;
  *centroid = sum / n;
  return true;
}

bool BoundingBox(const Skeleton2D& s, Eigen::Vector4d* box) {
  bool any = false;
  Eigen::Vector4d b;
  for (const auto& k : s.keypoints) {
    if (!k.IsPresent()) continue;
    if (!any) {
      b << k.p.x(), k.p.y(), k.p.x(), k.p.y();
      any = true;
    } else {
      b[0] = std::min(b[0], k.p.x());
      b[1] = std::min(b[1], k.p.y());
      b[2] = std::max(b[2], k.p.x());
      b[3] = std::max(b[3], k.p.y());
    }
  }
  if (any) *box = b;
  return any;
}

Coco18 Mirror(Coco18 k) {
  using C = Coco18;
  switch (k) {
    case C::kRShoulder:
      return C::kLShoulder;
    case C::kRElbow:
      return C::kLElbow;
    case C::kRWrist:
      return C::kLWrist;
    case C::kLShoulder:
      return C::kRShoulder;
    case C::kLElbow:
      return C::kRElbow;
    case C::kLWrist:
      return C::kRWrist;
    case C::kRHip:
      return C::kLHip;
    case C::kRKnee:
      return C::kLKnee;
    case C::kRAnkle:
      return C::kLAnkle;
    case C::kLHip:
      return C::kRHip;
    case C::kLKnee:
      return C::kRKnee;
    case C::kLAnkle:
      return C::kRAnkle;
    case C::kREye:
      return C::kLEye;
    case C::kLEye:
      return C::kREye;
    case C::kREar:
      return C::kLEar;
    case C::kLEar:
      return C::kREar;
    default:
      return k;
  }
}

}  // namespace bcm::perception
