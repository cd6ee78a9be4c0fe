#include "bcm/perception/pose/skeleton_drawing.h"

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/perception/pose/keypoint_layout.h"

namespace bcm::perception {
namespace {

// One color per limb of CocoLimbs(), OpenPose-like hues: the person's right
// side red-orange-yellow, the left side green-cyan-blue, the head magenta.
constexpr std::array<Rgb, kNumCocoLimbs> kLimbColors = {{
    {255, 0, 0},      // neck - r_hip
    {255, 85, 0},     // r_hip - r_knee
    {255, 170, 0},    // r_knee - r_ankle
    {0, 255, 85},     // neck - l_hip
    {0, 255, 170},    // l_hip - l_knee
    {0, 255, 255},    // l_knee - l_ankle
    {255, 0, 85},     // neck - r_shoulder
    {255, 120, 0},    // r_shoulder - r_elbow
    {255, 210, 0},    // r_elbow - r_wrist
    {200, 200, 200},  // r_shoulder - r_ear (not drawn)
    {0, 170, 255},    // neck - l_shoulder
    {0, 85, 255},     // l_shoulder - l_elbow
    {0, 0, 255},      // l_elbow - l_wrist
    {200, 200, 200},  // l_shoulder - l_ear (not drawn)
    {255, 0, 170},    // neck - nose
    {255, 0, 255},    // nose - r_eye
    {170, 0, 255},    // nose - l_eye
    {255, 0, 255},    // r_eye - r_ear
    {170, 0, 255},    // l_eye - l_ear
}};

// Keypoint dot color: the color of the first drawn limb ending at it.
Rgb KeypointColor(int keypoint) {
  const auto& limbs = CocoLimbs();
  for (int c = 0; c < kNumCocoLimbs; ++c) {
    if (IsRedundantLimb(limbs[c])) continue;
    if (static_cast<int>(limbs[c].to) == keypoint) return kLimbColors[c];
  }
  return Rgb{255, 255, 255};  // the neck, root of every limb
}

}  // namespace

bool SkeletonStyle::IsValid(std::string* why) const {
  return OptionCheck(why)
      .InLeftOpenRange("line_width_px", line_width_px, 0.0, 100.0, "(0, 100]")
      .InRange("keypoint_radius_px", keypoint_radius_px, 0.0, 100.0, "[0, 100]")
      .InRange("text_scale", text_scale, 1, 16, "[1, 16]")
      .ok();
}

Rgb LimbColor(int limb_index) {
  if (limb_index < 0 || limb_index >= kNumCocoLimbs) {
    throw InputError("LimbColor: limb index " + std::to_string(limb_index) + " is outside [0, " +
                     std::to_string(kNumCocoLimbs) + ")");
  }
  return kLimbColors[limb_index];
}

void DrawSkeletons(const std::vector<Skeleton2D>& people,
                   const SkeletonStyle& style,
                   Image* image) {
  ThrowIfInvalid<std::invalid_argument>(style, "SkeletonStyle: ");
  if (image == nullptr || image->empty()) {
    throw InputError("DrawSkeletons: the image is null or empty");
  }
  for (size_t i = 0; i < people.size(); ++i) {
    ValidateSkeleton(people[i], "DrawSkeletons: person " + std::to_string(i));
  }
  const auto& limbs = CocoLimbs();
  for (const Skeleton2D& person : people) {
    for (int c = 0; c < kNumCocoLimbs; ++c) {
      if (IsRedundantLimb(limbs[c])) continue;
      const Keypoint2D& a = person[limbs[c].from];
      const Keypoint2D& b = person[limbs[c].to];
      if (a.IsPresent() && b.IsPresent()) {
        image->DrawLine(a.p, b.p, kLimbColors[c], style.line_width_px);
      }
    }
    if (style.keypoint_radius_px > 0.0) {
      for (int j = 0; j < kNumCoco18; ++j) {
        const Keypoint2D& k = person.keypoints[j];
        if (!k.IsPresent()) continue;
        image->FillCircle(k.p, style.keypoint_radius_px + 1.0, Rgb{0, 0, 0});
        image->FillCircle(k.p, style.keypoint_radius_px, KeypointColor(j));
      }
    }
  }
  if (!style.label_people) return;
  for (size_t i = 0; i < people.size(); ++i) {
    const Skeleton2D& person = people[i];
    const Keypoint2D* anchor = FindKeypoint(person, Coco18::kNeck);
    for (int j = 0; anchor == nullptr && j < kNumCoco18; ++j) {
      if (person.keypoints[j].IsPresent()) anchor = &person.keypoints[j];
    }
    if (anchor == nullptr) continue;  // nobody to label: no keypoint present
    const std::string text = std::to_string(i);
    const Eigen::Vector2d top_left =
        anchor->p + Eigen::Vector2d(style.keypoint_radius_px + 4.0, -8.0 * style.text_scale - 2.0);
    const int w = Image::TextWidth(text, style.text_scale);
    image->FillRect(static_cast<int>(std::floor(top_left.x())) - 2,
                    static_cast<int>(std::floor(top_left.y())) - 2,
                    static_cast<int>(std::floor(top_left.x())) + w + 1,
                    static_cast<int>(std::floor(top_left.y())) + 8 * style.text_scale + 1,
                    Rgb{0, 0, 0});
    image->DrawText(top_left, text, Rgb{255, 255, 255}, style.text_scale);
  }
}

}  // namespace bcm::perception
