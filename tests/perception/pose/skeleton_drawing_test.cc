// DrawSkeletons: limbs in their colors where both keypoints are present,
// the redundant shoulder-ear limbs and half-missing limbs left out, and bad
// input rejected before the image is touched.
#include "bcm/perception/pose/skeleton_drawing.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/perception/pose/keypoint_layout.h"

namespace bcm::perception {
namespace {

const Rgb kGrey{128, 128, 128};

int LimbIndex(Coco18 from, Coco18 to) {
  const auto& limbs = CocoLimbs();
  for (int c = 0; c < kNumCocoLimbs; ++c) {
    if (limbs[c].from == from && limbs[c].to == to) return c;
  }
  ADD_FAILURE() << "no limb " << ToString(from) << " - " << ToString(to);
  return 0;
}

SkeletonStyle NoDotsNoLabels() {
  SkeletonStyle style;
  style.keypoint_radius_px = 0.0;
  style.label_people = false;
  return style;
}

TEST(SkeletonStyle, DefaultsAreValidAndBadFieldsAreRejectedByName) {
  std::string why;
  EXPECT_TRUE(SkeletonStyle{}.IsValid(&why)) << why;
  auto check = [](auto mutate, const std::string& field) {
    SkeletonStyle style;
    mutate(style);
    std::string why;
    EXPECT_FALSE(style.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    Image image(10, 10, kGrey);
    EXPECT_THROW(DrawSkeletons({}, style, &image), std::invalid_argument) << field;
  };
  check([](auto& s) { s.line_width_px = 0.0; }, "line_width_px");
  check([](auto& s) { s.line_width_px = std::nan(""); }, "line_width_px");
  check([](auto& s) { s.keypoint_radius_px = -1.0; }, "keypoint_radius_px");
  check([](auto& s) { s.text_scale = 0; }, "text_scale");
}

TEST(DrawSkeletons, DrawsLimbsWithBothEndsInTheirColors) {
  Skeleton2D s;
  s.Set(Coco18::kNeck, {50, 20}, 0.9);
  s.Set(Coco18::kRHip, {50, 80}, 0.8);
  s.Set(Coco18::kLHip, {90, 80}, 0.8);
  s.Set(Coco18::kRKnee, {20, 95}, 0.7);  // its limb from r_hip is drawn too
  Image image(120, 120, kGrey);
  DrawSkeletons({s}, NoDotsNoLabels(), &image);
  EXPECT_EQ(image.At(50, 50), LimbColor(LimbIndex(Coco18::kNeck, Coco18::kRHip)));
  EXPECT_EQ(image.At(70, 50), LimbColor(LimbIndex(Coco18::kNeck, Coco18::kLHip)));
  EXPECT_EQ(image.At(100, 20), kGrey);  // far from every limb
  EXPECT_EQ(image.At(10, 10), kGrey);
}

TEST(DrawSkeletons, SkipsHalfMissingAndRedundantLimbs) {
  Skeleton2D s;
  s.Set(Coco18::kNeck, {20, 20}, 0.9);
  s.Set(Coco18::kRShoulder, {20, 60}, 0.9);
  s.Set(Coco18::kREar, {100, 60}, 0.9);    // r_shoulder - r_ear: redundant
  s.Set(Coco18::kRElbow, {20, 100}, 0.0);  // missing: no r_shoulder - r_elbow
  Image image(120, 120, kGrey);
  DrawSkeletons({s}, NoDotsNoLabels(), &image);
  EXPECT_EQ(image.At(20, 40), LimbColor(LimbIndex(Coco18::kNeck, Coco18::kRShoulder)));
  EXPECT_EQ(image.At(60, 60), kGrey);
  EXPECT_EQ(image.At(20, 85), kGrey);
}

TEST(DrawSkeletons, DotsAndLabelsMarkKeypointsAndPeople) {
  Skeleton2D s;
  s.Set(Coco18::kNose, {30, 60}, 0.9);
  Image plain(100, 100, kGrey);
  DrawSkeletons({s}, NoDotsNoLabels(), &plain);
  EXPECT_EQ(plain, Image(100, 100, kGrey));  // a lone keypoint has no limb

  Image dotted(100, 100, kGrey);
  SkeletonStyle style;
  style.label_people = false;
  DrawSkeletons({s}, style, &dotted);
  EXPECT_NE(dotted.At(30, 60), kGrey);
  EXPECT_EQ(dotted.At(30, 75), kGrey);

  Image labelled(100, 100, kGrey);
  DrawSkeletons({s}, SkeletonStyle{}, &labelled);
  int changed_above_right = 0;  // the label "0" sits up and right of the anchor
  for (int y = 35; y < 58; ++y) {
    for (int x = 36; x < 60; ++x) changed_above_right += labelled.At(x, y) != dotted.At(x, y);
  }
  EXPECT_GT(changed_above_right, 20);
}

TEST(DrawSkeletons, LeftAndRightSidesHaveDifferentHues) {
  const Rgb right = LimbColor(LimbIndex(Coco18::kRShoulder, Coco18::kRElbow));
  const Rgb left = LimbColor(LimbIndex(Coco18::kLShoulder, Coco18::kLElbow));
  EXPECT_GT(right.r, right.b);
  EXPECT_GT(left.b, left.r);
  EXPECT_THROW(LimbColor(kNumCocoLimbs), InputError);
  EXPECT_THROW(LimbColor(-1), InputError);
}

TEST(DrawSkeletons, BadInputThrowsBeforeDrawing) {
  Skeleton2D good;
  good.Set(Coco18::kNeck, {20, 20}, 0.9);
  good.Set(Coco18::kRHip, {20, 80}, 0.9);
  Skeleton2D bad = good;
  bad.Set(Coco18::kLHip, {std::numeric_limits<double>::quiet_NaN(), 5.0}, 0.5);
  Image image(50, 100, kGrey);
  try {
    DrawSkeletons({good, bad}, SkeletonStyle{}, &image);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("person 1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(image, Image(50, 100, kGrey));  // the good person was not drawn either

  Skeleton2D overconfident = good;
  overconfident.Set(Coco18::kNose, {20, 10}, 1.5);
  EXPECT_THROW(DrawSkeletons({overconfident}, SkeletonStyle{}, &image), InputError);
  EXPECT_EQ(image, Image(50, 100, kGrey));

  Image empty;
  EXPECT_THROW(DrawSkeletons({good}, SkeletonStyle{}, &empty), InputError);
  EXPECT_THROW(DrawSkeletons({good}, SkeletonStyle{}, nullptr), InputError);
}

}  // namespace
}  // namespace bcm::perception
