#include "bcm/perception/pose/paf_render.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/perception/pose/keypoint_layout.h"

namespace bcm::perception {
namespace {

const Limb& LimbOf(Coco18 from, Coco18 to) {
  for (const Limb& l : CocoLimbs()) {
    if (l.from == from && l.to == to) return l;
  }
  throw std::logic_error("no such limb");
}

// Image pixel of the centre of cell (x, y) at stride 8.
Eigen::Vector2d Cell(int x, int y) { return Eigen::Vector2d(x * 8.0 + 3.5, y * 8.0 + 3.5); }

TEST(PafRenderer, DefaultOptionsAreValidAndBadOnesRejected) {
  std::string why;
  EXPECT_TRUE(PafRenderer::Options{}.IsValid(&why)) << why;
  auto check = [](auto mutate, const std::string& field) {
    PafRenderer::Options o;
    mutate(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(PafRenderer{o}, std::invalid_argument);
  };
  check([](auto& o) { o.map_width = 0; }, "map_width");
  check([](auto& o) { o.map_height = 5000; }, "map_height");
  check([](auto& o) { o.stride_px = 0.0; }, "stride_px");
  check([](auto& o) { o.sigma_px = -1.0; }, "sigma_px");
  check([](auto& o) { o.limb_width_px = std::nan(""); }, "limb_width_px");
}

TEST(PafRenderer, ShapesAndChannelCounts) {
  const PoseMaps m = PafRenderer(PafRenderer::Options{}).Render({});
  EXPECT_EQ(m.heatmaps.size(), 19u);
  EXPECT_EQ(m.pafs.size(), 38u);
  EXPECT_EQ(m.width(), 54);
  EXPECT_EQ(m.height(), 46);
  EXPECT_TRUE((m.heatmaps[18] == 1.0f).all());  // all background
  PafRenderer::Options o;
  o.with_background = false;
  EXPECT_EQ(PafRenderer(o).Render({}).heatmaps.size(), 18u);
}

TEST(PafRenderer, ConfidenceMapIsTheGaussianOfEquation3) {
  Skeleton2D s;
  const Eigen::Vector2d p = Cell(10, 20);
  s.Set(Coco18::kLElbow, p, 0.7);
  PafRenderer::Options o;
  const PoseMaps m = PafRenderer(o).Render({s});
  const auto& S = m.heatmaps[static_cast<int>(Coco18::kLElbow)];
  EXPECT_FLOAT_EQ(S(20, 10), 1.0f);  // the peak is 1 whatever the confidence
  const double d2 = (Cell(12, 19) - p).squaredNorm();
  EXPECT_NEAR(S(19, 12), std::exp(-d2 / (o.sigma_px * o.sigma_px)), 1e-6);
  EXPECT_NEAR(m.heatmaps[18](20, 10), 0.0, 1e-6);
  EXPECT_TRUE((m.heatmaps[static_cast<int>(Coco18::kNose)] == 0.0f).all());
}

TEST(PafRenderer, ConfidenceMapsTakeTheMaxOverPeopleNotTheSum) {
  Skeleton2D a, b;
  a.Set(Coco18::kNose, Cell(10, 10), 1.0);
  b.Set(Coco18::kNose, Cell(11, 10), 1.0);
  const PoseMaps m = PafRenderer(PafRenderer::Options{}).Render({a, b});
  EXPECT_FLOAT_EQ(m.heatmaps[0](10, 10), 1.0f);
  EXPECT_FLOAT_EQ(m.heatmaps[0](10, 11), 1.0f);
  EXPECT_LE(m.heatmaps[0].maxCoeff(), 1.0f);
}

// Eqs. (4)-(6).
TEST(PafRenderer, PafIsTheUnitVectorOnTheLimbAndZeroOff) {
  Skeleton2D s;
  s.Set(Coco18::kRShoulder, Cell(10, 10), 1.0);
  s.Set(Coco18::kRElbow, Cell(20, 10) + Eigen::Vector2d(0.0, 0.0), 1.0);  // along +x
  PafRenderer::Options o;
  o.limb_width_px = 8.0;
  const PoseMaps m = PafRenderer(o).Render({s});
  const Limb& l = LimbOf(Coco18::kRShoulder, Coco18::kRElbow);
  const auto& lx = m.pafs[l.paf_x_channel];
  const auto& ly = m.pafs[l.paf_y_channel];
  EXPECT_FLOAT_EQ(lx(10, 15), 1.0f);
  EXPECT_FLOAT_EQ(ly(10, 15), 0.0f);
  EXPECT_FLOAT_EQ(lx(11, 15), 1.0f);  // 8 px off the axis: |v_perp . r| <= sigma_l
  EXPECT_FLOAT_EQ(lx(12, 15), 0.0f);  // 16 px off
  EXPECT_FLOAT_EQ(lx(10, 10), 1.0f);  // both ends included (Eq. 5)
  EXPECT_FLOAT_EQ(lx(10, 20), 1.0f);
  EXPECT_FLOAT_EQ(lx(10, 9), 0.0f);   // behind the shoulder
  EXPECT_FLOAT_EQ(lx(10, 21), 0.0f);  // past the elbow
  // Every other limb's field is empty (it lacks a keypoint).
  for (int c = 0; c < kNumCocoPafChannels; ++c) {
    if (c != l.paf_x_channel) {
      EXPECT_TRUE((m.pafs[c] == 0.0f).all()) << c;
    }
  }
}

TEST(PafRenderer, OverlappingLimbsAreAveraged) {
  Skeleton2D a, b;
  a.Set(Coco18::kRShoulder, Cell(10, 10), 1.0);
  a.Set(Coco18::kRElbow, Cell(20, 10), 1.0);  // +x
  b.Set(Coco18::kRShoulder, Cell(15, 5), 1.0);
  b.Set(Coco18::kRElbow, Cell(15, 15), 1.0);  // +y, crossing at (15, 10)
  const PoseMaps m = PafRenderer(PafRenderer::Options{}).Render({a, b});
  const Limb& l = LimbOf(Coco18::kRShoulder, Coco18::kRElbow);
  EXPECT_FLOAT_EQ(m.pafs[l.paf_x_channel](10, 15), 0.5f);
  EXPECT_FLOAT_EQ(m.pafs[l.paf_y_channel](10, 15), 0.5f);
  EXPECT_FLOAT_EQ(m.pafs[l.paf_x_channel](10, 12), 1.0f);  // a alone
  EXPECT_FLOAT_EQ(m.pafs[l.paf_y_channel](7, 15), 1.0f);   // b alone
}

TEST(PafRenderer, BadSkeletonIsAnInputErrorNamingThePerson) {
  Skeleton2D ok, bad;
  ok.Set(Coco18::kNose, {1, 2}, 0.5);
  bad.Set(Coco18::kLKnee, {std::nan(""), 2}, 0.5);
  try {
    (void)PafRenderer(PafRenderer::Options{}).Render({ok, bad});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("person 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("l_knee"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bcm::perception
