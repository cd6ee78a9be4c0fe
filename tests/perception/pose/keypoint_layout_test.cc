#include "bcm/perception/pose/keypoint_layout.h"

#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

Skeleton2D FullSkeleton() {
  Skeleton2D s;
  for (int j = 0; j < kNumCoco18; ++j) {
    s.keypoints[j] = Keypoint2D{Eigen::Vector2d(10.0 + j, 100.0 - 2.0 * j), 0.5 + 0.02 * j};
  }
  return s;
}

TEST(KeypointLayout, NamesRoundTrip) {
  for (int i = 0; i < kNumBody25; ++i) {
    const Body25 k = static_cast<Body25>(i);
    EXPECT_EQ(Body25FromString(ToString(k)), k);
  }
  EXPECT_EQ(ToString(Body25::kMidHip), "mid_hip");
  EXPECT_EQ(ToString(Body25::kRHeel), "r_heel");
  for (KeypointLayout l : {KeypointLayout::kCoco18, KeypointLayout::kBody25}) {
    EXPECT_EQ(KeypointLayoutFromString(ToString(l)), l);
  }
  EXPECT_EQ(NumKeypoints(KeypointLayout::kCoco18), 18);
  EXPECT_EQ(NumKeypoints(KeypointLayout::kBody25), 25);
}

TEST(KeypointLayout, UnknownNamesAreInputErrors) {
  try {
    (void)Body25FromString("left_toe");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("left_toe"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("l_big_toe"), std::string::npos);
  }
  EXPECT_THROW((void)KeypointLayoutFromString("body_25"), InputError);
}

TEST(KeypointLayout, CocoToBody25IndicesSkipMidHip) {
  EXPECT_EQ(ToBody25(Coco18::kNose), Body25::kNose);
  EXPECT_EQ(ToBody25(Coco18::kLWrist), Body25::kLWrist);
  EXPECT_EQ(ToBody25(Coco18::kRHip), Body25::kRHip);  // 8 -> 9
  EXPECT_EQ(ToBody25(Coco18::kLAnkle), Body25::kLAnkle);
  EXPECT_EQ(ToBody25(Coco18::kLEar), Body25::kLEar);  // 17 -> 18
  std::set<int> used;
  for (int j = 0; j < kNumCoco18; ++j) {
    const Coco18 k = static_cast<Coco18>(j);
    EXPECT_EQ(ToString(k), ToString(ToBody25(k))) << j;  // same part, same name
    used.insert(static_cast<int>(ToBody25(k)));
  }
  EXPECT_EQ(used.size(), 18u);
}

TEST(KeypointLayout, ToBody25SetsMidHipFromBothHipsAndFeetMissing) {
  const Skeleton2D s = FullSkeleton();
  const Body25Skeleton b = ToBody25(s);
  EXPECT_TRUE(b.IsPresent(Body25::kMidHip));
  EXPECT_EQ(b[Body25::kMidHip].p, 0.5 * (s[Coco18::kRHip].p + s[Coco18::kLHip].p));
  EXPECT_DOUBLE_EQ(b[Body25::kMidHip].confidence,
                   std::min(s[Coco18::kRHip].confidence, s[Coco18::kLHip].confidence));
  for (Body25 foot : {Body25::kLBigToe,
                      Body25::kLSmallToe,
                      Body25::kLHeel,
                      Body25::kRBigToe,
                      Body25::kRSmallToe,
                      Body25::kRHeel}) {
    EXPECT_FALSE(b.IsPresent(foot));
  }
  EXPECT_EQ(b.NumPresent(), 19);
  EXPECT_EQ(b[Body25::kLHip], s[Coco18::kLHip]);
}

TEST(KeypointLayout, MidHipMissingUnlessBothHipsPresent) {
  Skeleton2D s = FullSkeleton();
  s.SetMissing(Coco18::kLHip);
  EXPECT_FALSE(ToBody25(s).IsPresent(Body25::kMidHip));
  EXPECT_TRUE(ToBody25(s).IsPresent(Body25::kRHip));
}

TEST(KeypointLayout, CocoBody25CocoRoundTripIsIdentity) {
  Skeleton2D s = FullSkeleton();
  s.SetMissing(Coco18::kREar);
  s.SetMissing(Coco18::kLHip);
  EXPECT_EQ(ToCoco18(ToBody25(s)), s);
  EXPECT_EQ(ToCoco18(ToBody25(FullSkeleton())), FullSkeleton());
}

TEST(KeypointLayout, ToCoco18DropsMidHipAndFeet) {
  Body25Skeleton b;
  b[Body25::kMidHip] = Keypoint2D{Eigen::Vector2d(5, 5), 0.9};
  b[Body25::kLHeel] = Keypoint2D{Eigen::Vector2d(6, 6), 0.9};
  b[Body25::kRKnee] = Keypoint2D{Eigen::Vector2d(7, 8), 0.7};
  const Skeleton2D s = ToCoco18(b);
  EXPECT_EQ(s.NumPresent(), 1);
  EXPECT_EQ(s[Coco18::kRKnee].p, Eigen::Vector2d(7, 8));
}

TEST(KeypointLayout, LimbTableFollowsTheNetworkChannelOrder) {
  const auto& limbs = CocoLimbs();
  // tf-pose-estimation's CocoPairs with their CocoPairsNetwork channels.
  const std::pair<std::pair<int, int>, int> expected[] = {{{1, 2}, 12},
                                                          {{1, 5}, 20},
                                                          {{2, 3}, 14},
                                                          {{3, 4}, 16},
                                                          {{5, 6}, 22},
                                                          {{6, 7}, 24},
                                                          {{1, 8}, 0},
                                                          {{8, 9}, 2},
                                                          {{9, 10}, 4},
                                                          {{1, 11}, 6},
                                                          {{11, 12}, 8},
                                                          {{12, 13}, 10},
                                                          {{1, 0}, 28},
                                                          {{0, 14}, 30},
                                                          {{14, 16}, 34},
                                                          {{0, 15}, 32},
                                                          {{15, 17}, 36},
                                                          {{2, 16}, 18},
                                                          {{5, 17}, 26}};
  for (const auto& [pair, x_channel] : expected) {
    int found = 0;
    for (const Limb& l : limbs) {
      if (static_cast<int>(l.from) == pair.first && static_cast<int>(l.to) == pair.second) {
        ++found;
        EXPECT_EQ(l.paf_x_channel, x_channel) << pair.first << "-" << pair.second;
        EXPECT_EQ(l.paf_y_channel, x_channel + 1);
      }
    }
    EXPECT_EQ(found, 1) << pair.first << "-" << pair.second;
  }
  for (int c = 0; c < kNumCocoLimbs; ++c) EXPECT_EQ(limbs[c].paf_x_channel, 2 * c);
  int redundant = 0;
  for (const Limb& l : limbs) redundant += IsRedundantLimb(l) ? 1 : 0;
  EXPECT_EQ(redundant, 2);
}

TEST(KeypointLayout, MirrorSwapsSidesAndIsAnInvolution) {
  EXPECT_EQ(Mirror(Coco18::kRWrist), Coco18::kLWrist);
  EXPECT_EQ(Mirror(Coco18::kLEar), Coco18::kREar);
  EXPECT_EQ(Mirror(Coco18::kNose), Coco18::kNose);
  EXPECT_EQ(Mirror(Coco18::kNeck), Coco18::kNeck);
  for (int j = 0; j < kNumCoco18; ++j) {
    const Coco18 k = static_cast<Coco18>(j);
    EXPECT_EQ(Mirror(Mirror(k)), k);
    const std::string_view name = ToString(k);
    if (name[0] == 'l' || name[0] == 'r') {
      EXPECT_EQ(ToString(Mirror(k)).substr(1), name.substr(1));
      EXPECT_NE(Mirror(k), k);
    }
  }
}

TEST(KeypointLayout, HelpersUsePresentKeypointsOnly) {
  Skeleton2D s;
  Eigen::Vector2d c;
  Eigen::Vector4d box;
  EXPECT_FALSE(Centroid(s, &c));
  EXPECT_FALSE(BoundingBox(s, &box));
  EXPECT_EQ(FindKeypoint(s, Coco18::kNose), nullptr);
  s.Set(Coco18::kNose, {10, 20}, 0.5);
  s.Set(Coco18::kLAnkle, {30, 60}, 0.5);
  s.keypoints[static_cast<int>(Coco18::kRAnkle)].p = {1000, 1000};  // missing: ignored
  ASSERT_TRUE(Centroid(s, &c));
  EXPECT_EQ(c, Eigen::Vector2d(20, 40));
  ASSERT_TRUE(BoundingBox(s, &box));
  EXPECT_EQ(box, Eigen::Vector4d(10, 20, 30, 60));
  ASSERT_NE(FindKeypoint(s, Coco18::kNose), nullptr);
  EXPECT_EQ(FindKeypoint(s, Coco18::kNose)->p, Eigen::Vector2d(10, 20));
}

}  // namespace
}  // namespace bcm::perception
