// Draws COCO-18 skeletons onto a bcm::Image: the limbs of CocoLimbs() (the
// redundant shoulder-ear limbs left out) as colored lines, keypoints as
// dots, and optionally each person's index next to the neck (or the first
// present keypoint). Colors follow OpenPose's convention of one color per
// limb, the person's right side warm, the left side cool, so a left/right
// swap is visible at a glance.
//
// Pipeline: PoseNetwork / ReadOpenPoseFolder -> people -> DrawSkeletons ->
// WritePng (what `bcm pose --draw` writes).
//
//   bcm::Image image = bcm::perception::PoseNetwork::ReadImage("p3.jpg");
//   bcm::perception::DrawSkeletons(result.people, {}, &image);
//   bcm::WritePng(image, "p3_pose.png");
#ifndef BCM_PERCEPTION_POSE_SKELETON_DRAWING_H_
#define BCM_PERCEPTION_POSE_SKELETON_DRAWING_H_

#include <string>
#include <vector>

#include "bcm/core/image.h"
#include "bcm/perception/skeleton.h"

namespace bcm::perception {

struct SkeletonStyle {
  // Limb line width, image pixels. Range (0, 100].
  double line_width_px = 3.0;
  // Radius of the keypoint dots, image pixels. Range [0, 100] (0 = no dots).
  double keypoint_radius_px = 4.0;
  // Draw each person's index ("0", "1", ...) near the neck.
  bool label_people = true;
  // Scale of the label's 5x7 font (font pixel = text_scale image pixels).
  // Range [1, 16].
  int text_scale = 2;

  bool IsValid(std::string* why) const;
};

// The color of limb c of CocoLimbs() (c in [0, 19)); throws InputError
// for another index.
Rgb LimbColor(int limb_index);

// Draws `people` (image pixels, missing keypoints skipped; a limb is drawn
// only when both its keypoints are present) onto `*image`, clipped at the
// borders. Throws std::invalid_argument for an invalid style, InputError
// for an empty or null image or (ValidateSkeleton, naming the person) a
// non-finite keypoint or a confidence outside [0, 1]; the image is not
// touched then.
void DrawSkeletons(const std::vector<Skeleton2D>& people, const SkeletonStyle& style, Image* image);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_POSE_SKELETON_DRAWING_H_
