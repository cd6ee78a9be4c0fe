#include "bcm/perception/pose/paf_decoder.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/perception/pose/keypoint_layout.h"
#include "bcm/perception/pose/paf_render.h"

namespace bcm::perception {
namespace {

// A standing person facing the camera, neck at (x, y), height h pixels.
Skeleton2D Standing(double x, double y, double h) {
  const double t[kNumCoco18][2] = {{0.0, -0.10},
                                   {0.0, 0.0},
                                   {-0.11, 0.01},
                                   {-0.15, 0.17},
                                   {-0.16, 0.32},
                                   {0.11, 0.01},
                                   {0.15, 0.17},
                                   {0.16, 0.32},
                                   {-0.07, 0.33},
                                   {-0.08, 0.57},
                                   {-0.08, 0.80},
                                   {0.07, 0.33},
                                   {0.08, 0.57},
                                   {0.08, 0.80},
                                   {-0.03, -0.12},
                                   {0.03, -0.12},
                                   {-0.07, -0.11},
                                   {0.07, -0.11}};
  Skeleton2D s;
  for (int j = 0; j < kNumCoco18; ++j) {
    s.keypoints[j] = Keypoint2D{Eigen::Vector2d(x + h * t[j][0], y + h * t[j][1]), 1.0};
  }
  return s;
}

PoseMaps Render(const std::vector<Skeleton2D>& people) {
  return PafRenderer(PafRenderer::Options{}).Render(people);
}

TEST(PafDecoder, DefaultOptionsAreValid) {
  std::string why;
  EXPECT_TRUE(PafDecoder::Options{}.IsValid(&why)) << why;
}

TEST(PafDecoder, EachBadOptionIsRejectedByName) {
  auto check = [](auto mutate, const std::string& field) {
    PafDecoder::Options o;
    mutate(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(PafDecoder{o}, std::invalid_argument) << field;
  };
  check([](auto& o) { o.upsample_factor = 0; }, "upsample_factor");
  check([](auto& o) { o.upsample_factor = 17; }, "upsample_factor");
  check([](auto& o) { o.peak_threshold = 0.0; }, "peak_threshold");
  check([](auto& o) { o.peak_threshold = std::nan(""); }, "peak_threshold");
  check([](auto& o) { o.num_samples = 1; }, "num_samples");
  check([](auto& o) { o.paf_sample_threshold = 1.0; }, "paf_sample_threshold");
  check([](auto& o) { o.min_positive_fraction = 0.0; }, "min_positive_fraction");
  check([](auto& o) { o.min_positive_fraction = 1.1; }, "min_positive_fraction");
  check([](auto& o) { o.max_limb_fraction = 0.0; }, "max_limb_fraction");
  check([](auto& o) { o.min_parts = 0; }, "min_parts");
  check([](auto& o) { o.min_parts = 19; }, "min_parts");
  check([](auto& o) { o.min_mean_score = -0.1; }, "min_mean_score");
}

TEST(PafDecoder, OnePersonIsRecoveredToSubPixelPrecision) {
  const Skeleton2D truth = Standing(211.3, 97.6, 240.0);
  const PafDecoder decoder{PafDecoder::Options{}};
  const PafDecoder::Result r = decoder.Decode(Render({truth}));
  ASSERT_EQ(r.people.size(), 1u) << r.BriefReport();
  EXPECT_EQ(r.num_people_removed, 0);
  EXPECT_EQ(r.num_peaks, 18);
  EXPECT_EQ(r.num_limbs, 19);
  for (int j = 0; j < kNumCoco18; ++j) {
    ASSERT_TRUE(r.people[0].keypoints[j].IsPresent()) << j;
    // The log-parabola fit is exact for an isolated Gaussian; neighbours of
    // other keypoints (eyes next to the nose) bias it slightly.
    EXPECT_LT((r.people[0].keypoints[j].p - truth.keypoints[j].p).norm(), 1.0)
        << ToString(static_cast<Coco18>(j)) << " at " << r.people[0].keypoints[j].p.transpose()
        << ", truth " << truth.keypoints[j].p.transpose();
    EXPECT_GT(r.people[0].keypoints[j].confidence, 0.5);
    EXPECT_LE(r.people[0].keypoints[j].confidence, 1.0);
  }
  // Without refinement, only to the nearest cell centre (half a stride).
  PafDecoder::Options coarse;
  coarse.refine_peaks = false;
  const PafDecoder::Result rc = PafDecoder(coarse).Decode(Render({truth}));
  ASSERT_EQ(rc.people.size(), 1u);
  double max_error = 0.0;
  for (int j = 0; j < kNumCoco18; ++j) {
    max_error = std::max(max_error, (rc.people[0].keypoints[j].p - truth.keypoints[j].p).norm());
  }
  EXPECT_LE(max_error, 4.0 * std::sqrt(2.0) + 1e-9);
  EXPECT_GT(max_error, 1.0);  // refinement does matter
}

TEST(PafDecoder, IsolatedPeakIsExactWithRefinement) {
  // A lone Gaussian (Eq. 3) off the cell grid: the log-parabola vertex is it.
  Skeleton2D s;
  s.Set(Coco18::kRKnee, {123.37, 201.81}, 1.0);
  s.Set(Coco18::kRHip, {110.0, 120.0}, 1.0);
  s.Set(Coco18::kRAnkle, {130.0, 290.0}, 1.0);
  s.Set(Coco18::kNeck, {100.0, 40.0}, 1.0);
  PafDecoder::Options o;
  o.min_parts = 4;
  const PafDecoder::Result r = PafDecoder(o).Decode(Render({s}));
  ASSERT_EQ(r.people.size(), 1u) << r.BriefReport();
  EXPECT_LT((r.people[0][Coco18::kRKnee].p - s[Coco18::kRKnee].p).norm(), 1e-3);
}

TEST(PafDecoder, TwoPeopleSideBySideAreNotMixed) {
  const Skeleton2D a = Standing(120.0, 90.0, 230.0);
  const Skeleton2D b = Standing(180.0, 110.0, 200.0);  // arms overlap a's
  const PafDecoder::Result r = PafDecoder(PafDecoder::Options{}).Decode(Render({a, b}));
  ASSERT_EQ(r.people.size(), 2u) << r.BriefReport();
  for (const Skeleton2D& d : r.people) {
    const Skeleton2D& t = (d[Coco18::kNeck].p - a[Coco18::kNeck].p).norm() < 5.0 ? a : b;
    for (int j = 0; j < kNumCoco18; ++j) {
      ASSERT_TRUE(d.keypoints[j].IsPresent());
      EXPECT_LT((d.keypoints[j].p - t.keypoints[j].p).norm(), 2.0) << j;
    }
  }
}

TEST(PafDecoder, RemovesPeopleWithTooFewParts) {
  Skeleton2D s;
  s.Set(Coco18::kNeck, {200.0, 100.0}, 1.0);
  s.Set(Coco18::kRShoulder, {170.0, 102.0}, 1.0);
  s.Set(Coco18::kRElbow, {160.0, 140.0}, 1.0);
  PafDecoder::Options o;
  o.min_parts = 4;
  const PafDecoder::Result r = PafDecoder(o).Decode(Render({s}));
  EXPECT_TRUE(r.people.empty());
  EXPECT_EQ(r.num_people_removed, 1);
  o.min_parts = 3;
  EXPECT_EQ(PafDecoder(o).Decode(Render({s})).people.size(), 1u);
}

TEST(PafDecoder, RemovesPeopleWithTooLowAScore) {
  Skeleton2D s = Standing(200.0, 80.0, 220.0);
  for (auto& k : s.keypoints) k.confidence = 1.0;
  PoseMaps maps = Render({s});
  for (auto& m : maps.heatmaps) m *= 0.3f;  // weak peaks, same PAFs
  PafDecoder::Options o;
  o.peak_threshold = 0.1;
  o.min_mean_score = 1.2;  // peaks 0.3 + limbs ~1 per keypoint < 1.2
  const PafDecoder::Result r = PafDecoder(o).Decode(maps);
  EXPECT_TRUE(r.people.empty());
  EXPECT_EQ(r.num_people_removed, 1);
  o.min_mean_score = 0.4;
  EXPECT_EQ(PafDecoder(o).Decode(maps).people.size(), 1u);
}

TEST(PafDecoder, LimbWithoutPafSupportIsNotJoined) {
  const Skeleton2D s = Standing(200.0, 80.0, 220.0);
  PoseMaps maps = Render({s});
  const Limb& neck_nose = CocoLimbs()[14];
  ASSERT_EQ(neck_nose.to, Coco18::kNose);
  maps.pafs[neck_nose.paf_x_channel].setZero();
  maps.pafs[neck_nose.paf_y_channel].setZero();
  // The head is still joined, through the shoulder-ear limbs.
  PafDecoder::Result r = PafDecoder(PafDecoder::Options{}).Decode(maps);
  ASSERT_EQ(r.people.size(), 1u) << r.BriefReport();
  EXPECT_EQ(r.people[0].NumPresent(), 18);
  // Without those too, nothing links head and body: two people.
  for (int c : {9, 13}) {
    ASSERT_TRUE(IsRedundantLimb(CocoLimbs()[c]));
    maps.pafs[CocoLimbs()[c].paf_x_channel].setZero();
    maps.pafs[CocoLimbs()[c].paf_y_channel].setZero();
  }
  r = PafDecoder(PafDecoder::Options{}).Decode(maps);
  ASSERT_EQ(r.people.size(), 2u) << r.BriefReport();
  const Skeleton2D& head = r.people[0].IsPresent(Coco18::kNose) ? r.people[0] : r.people[1];
  const Skeleton2D& body = r.people[0].IsPresent(Coco18::kNose) ? r.people[1] : r.people[0];
  EXPECT_EQ(head.NumPresent(), 5);
  EXPECT_EQ(body.NumPresent(), 13);
  EXPECT_FALSE(body.IsPresent(Coco18::kNose));
}

TEST(PafDecoder, EmptyMapsGiveNobody) {
  const PafDecoder::Result r = PafDecoder(PafDecoder::Options{}).Decode(Render({}));
  EXPECT_TRUE(r.people.empty());
  EXPECT_EQ(r.num_peaks, 0);
}

TEST(PafDecoder, StrideMapsCellsToPixels) {
  PafRenderer::Options ro;
  ro.stride_px = 4.0;
  ro.map_width = 108;
  ro.map_height = 92;
  const Skeleton2D truth = Standing(200.0, 90.0, 230.0);
  const PafDecoder::Result r =
      PafDecoder(PafDecoder::Options{}).Decode(PafRenderer(ro).Render({truth}));
  ASSERT_EQ(r.people.size(), 1u);
  EXPECT_LT((r.people[0][Coco18::kLAnkle].p - truth[Coco18::kLAnkle].p).norm(), 1.0);
}

// Regression: bicubic upsampling by 8 next to the image border made a second
// neck peak within one map cell, and the head was decoded as its own person.
TEST(PafDecoder, UpsampledBorderPersonIsOnePerson) {
  const double kp[kNumCoco18][3] = {{7.7, 212.0, 0.56},
                                    {6.8, 230.9, 0.66},
                                    {-15.7, 231.8, 0.73},
                                    {-26.7, 260.8, 0.82},
                                    {0.0, 0.0, 0.0},
                                    {27.0, 239.6, 0.53},
                                    {31.6, 266.6, 0.85},
                                    {22.7, 292.8, 0.77},
                                    {-12.7, 281.7, 0.57},
                                    {-24.3, 302.6, 0.58},
                                    {-32.0, 343.5, 0.64},
                                    {4.6, 295.5, 0.51},
                                    {7.9, 319.2, 0.81},
                                    {0.2, 360.1, 0.69},
                                    {8.4, 204.3, 0.57},
                                    {13.3, 206.6, 0.81},
                                    {7.3, 208.9, 0.75},
                                    {24.2, 212.8, 0.82}};
  Skeleton2D s;
  for (int j = 0; j < kNumCoco18; ++j) {
    s.keypoints[j] = Keypoint2D{Eigen::Vector2d(kp[j][0], kp[j][1]), kp[j][2]};
  }
  PafDecoder::Options o;
  o.upsample_factor = 8;
  const PafDecoder::Result r = PafDecoder(o).Decode(Render({s}));
  ASSERT_EQ(r.people.size(), 1u) << r.BriefReport();
  EXPECT_TRUE(r.people[0].IsPresent(Coco18::kNose));
  EXPECT_TRUE(r.people[0].IsPresent(Coco18::kNeck));
  EXPECT_TRUE(r.people[0].IsPresent(Coco18::kLWrist));
}

PoseMaps GoodMaps() { return Render({Standing(200.0, 80.0, 220.0)}); }

std::string DecodeError(const PoseMaps& maps) {
  try {
    (void)PafDecoder(PafDecoder::Options{}).Decode(maps);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no throw";
}

TEST(PafDecoder, BadMapsAreInputErrors) {
  PoseMaps m = GoodMaps();
  m.heatmaps.pop_back();
  m.heatmaps.pop_back();  // 17
  EXPECT_NE(DecodeError(m).find("17 heatmaps"), std::string::npos) << DecodeError(m);

  m = GoodMaps();
  m.pafs.pop_back();
  EXPECT_NE(DecodeError(m).find("37 PAF channels"), std::string::npos) << DecodeError(m);

  m = GoodMaps();
  m.pafs[5] = MapChannel::Zero(46, 53);
  EXPECT_NE(DecodeError(m).find("PAF channel 5 is 53 x 46"), std::string::npos) << DecodeError(m);

  m = GoodMaps();
  m.heatmaps[3](10, 20) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(
      DecodeError(m).find("heatmap channel 3 has the non-finite value nan at row 10, column 20"),
      std::string::npos)
      << DecodeError(m);

  m = GoodMaps();
  m.pafs[37](0, 0) = std::numeric_limits<float>::infinity();
  EXPECT_NE(DecodeError(m).find("PAF channel 37"), std::string::npos) << DecodeError(m);

  m = GoodMaps();
  m.stride_px = 0.0;
  EXPECT_NE(DecodeError(m).find("stride_px"), std::string::npos);

  m = PoseMaps{};
  for (int j = 0; j < kNumCocoHeatmaps; ++j) m.heatmaps.emplace_back(0, 0);
  for (int c = 0; c < kNumCocoPafChannels; ++c) m.pafs.emplace_back(0, 0);
  EXPECT_NE(DecodeError(m).find("empty"), std::string::npos);
}

TEST(PafDecoder, EighteenHeatmapsWithoutBackgroundAreAccepted) {
  PoseMaps m = GoodMaps();
  m.heatmaps.pop_back();
  EXPECT_EQ(PafDecoder(PafDecoder::Options{}).Decode(m).people.size(), 1u);
}

TEST(PafDecoder, MapsFromANetworkBlob) {
  const PoseMaps good = GoodMaps();
  std::vector<float> blob;
  for (const auto& m : good.heatmaps) blob.insert(blob.end(), m.data(), m.data() + m.size());
  for (const auto& m : good.pafs) blob.insert(blob.end(), m.data(), m.data() + m.size());
  const PoseMaps m = PoseMapsFromChannels(blob.data(), 57, 46, 54, 8.0);
  ASSERT_EQ(m.heatmaps.size(), 19u);
  ASSERT_EQ(m.pafs.size(), 38u);
  EXPECT_TRUE((m.pafs[7] == good.pafs[7]).all());
  EXPECT_TRUE((m.heatmaps[18] == good.heatmaps[18]).all());
  EXPECT_THROW((void)PoseMapsFromChannels(blob.data(), 78, 46, 54, 8.0), InputError);
  EXPECT_THROW((void)PoseMapsFromChannels(blob.data(), 57, 0, 54, 8.0), InputError);
}

}  // namespace
}  // namespace bcm::perception
