#include "bcm/cognition/map_render.h"

#include <cstdlib>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::cognition {
namespace {

using perception::BodyBehavior;

PersonInterval At(double t, double x, double y, perception::BodyProbabilities p) {
  PersonInterval in;
  in.t_s = t;
  in.p_map_person = {x, y};
  in.covariance_map = 0.01 * Eigen::Matrix2d::Identity();
  in.body_probabilities = p;
  return in;
}

// Sitting at the bench (1.65, 5.55), standing at the posters (5.55, 4.95), the
// path row y in [3.0, 3.3) seen empty; the lower right corner never seen.
CognitiveMap Small() {
  CognitiveMap map;
  for (int t = 0; t < 300; ++t) {
    (void)map.Record({At(t, 1.65, 5.55, {0.0, 1.0, 0.0}), At(t, 5.55, 4.95, {1.0, 0.0, 0.0})});
    std::vector<CellIndex> path;
    for (int ix = 0; ix < 12; ++ix) path.push_back({ix, 10});
    (void)map.RecordEmpty(path, t);
  }
  return map;
}

Eigen::Vector2i Inside(const MapRenderer& r, const CognitiveMap& m, CellIndex c) {
  return r.CellCorner(m, c) + Eigen::Vector2i(1, 1);
}

TEST(MapRenderer, OptionsRejected) {
  MapRenderer::Options o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.cell_px = 2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("cell_px"), std::string::npos);
  EXPECT_THROW(MapRenderer{o}, std::invalid_argument);
}

TEST(MapRenderer, LayerHeatMapColorsCellsByEvidence) {
  const CognitiveMap map = Small();
  const MapRenderer renderer;
  const Image sit = renderer.RenderLayer(map, BodyBehavior::kSit);
  EXPECT_EQ(sit.width(), 56 + 24 * 20 + 110);
  EXPECT_EQ(sit.height(), 28 + 24 * 20 + 36);
  // The bench cell holds the most sitting: the top of the color scale.
  CellIndex best{0, 0};
  double best_mass = -1;
  for (int iy = 0; iy < map.cells_y(); ++iy) {
    for (int ix = 0; ix < map.cells_x(); ++ix) {
      const double m = map.Query({ix, iy}).mass[1];
      if (m > best_mass) best_mass = m, best = {ix, iy};
    }
  }
  EXPECT_EQ(best, *map.CellAt({1.65, 5.55}));
  Eigen::Vector2i p = Inside(renderer, map, best);
  EXPECT_EQ(sit.At(p.x(), p.y()), ColorMap(1.0));
  // The path is seen with nobody there: the bottom of the scale; a corner
  // never seen is grey.
  p = Inside(renderer, map, {3, 10});
  EXPECT_EQ(sit.At(p.x(), p.y()), ColorMap(0.0));
  p = Inside(renderer, map, {23, 0});
  EXPECT_EQ(sit.At(p.x(), p.y()), MapRenderer::kNeverSeen);
  // The stand layer's maximum is at the posters instead.
  const Image stand = renderer.RenderLayer(map, BodyBehavior::kStand);
  p = Inside(renderer, map, *map.CellAt({5.55, 4.95}));
  EXPECT_EQ(stand.At(p.x(), p.y()), ColorMap(1.0));
  EXPECT_NE(stand, sit);
}

TEST(MapRenderer, NormalityMapShowsTheJudgeScore) {
  const CognitiveMap map = Small();
  const MapRenderer renderer;
  const Image image = renderer.RenderNormality(map, BodyBehavior::kSit);
  const CellIndex bench = *map.CellAt({1.65, 5.55});
  PersonInterval probe =
      At(map.time_s(), map.CellCenter(bench).x(), map.CellCenter(bench).y(), {0.0, 1.0, 0.0});
  probe.covariance_map = (0.3 / 4) * (0.3 / 4) * Eigen::Matrix2d::Identity();
  const auto n = map.Judge(probe);
  ASSERT_EQ(n.decision, Decision::kNormal);
  const Eigen::Vector2i p = Inside(renderer, map, bench);
  // (1, 1) inside the corner is off the cross drawn on abnormal cells.
  EXPECT_EQ(image.At(p.x() + 1, p.y()), ColorMap(n.score));
}

TEST(MapRenderer, WritesAllFiguresAsPng) {
  const CognitiveMap map = Small();
  const MapRenderer renderer;
  const std::string dir = testing::TempDir();
  const auto paths = renderer.WriteAll(map, dir);
  ASSERT_EQ(paths.size(), 7u);
  EXPECT_EQ(ReadPng(dir + "/total.png"), renderer.RenderLayer(map, std::nullopt));
  EXPECT_EQ(ReadPng(dir + "/normality_stand.png"),
            renderer.RenderNormality(map, BodyBehavior::kStand));
  EXPECT_THROW(renderer.WriteAll(map, dir + "/missing"), InputError);
  // For looking at the figures: BCM_RENDER_DIR=/some/dir keeps a copy.
  if (const char* keep = std::getenv("BCM_RENDER_DIR")) (void)renderer.WriteAll(map, keep);
}

TEST(MapRenderer, OccupancyBackgroundDrawsOccupiedCellsOverTheLayers) {
  const CognitiveMap map = Small();
  // A 0.1 m occupancy grid over the map with one occupied cell at
  // [1.6, 1.7] x [5.5, 5.6], inside the map cell (5, 18) of the bench layer.
  OccupancyBackground g;
  g.resolution_m = 0.1;
  g.width = 70;
  g.height = 70;
  g.occupied.assign(70 * 70, false);
  g.occupied[55 * 70 + 16] = true;
  MapRenderer plain, with_walls;
  with_walls.SetBackground(g);
  const Image a = plain.RenderLayer(map, BodyBehavior::kSit);
  const Image b = with_walls.RenderLayer(map, BodyBehavior::kSit);
  // Its centre (1.65, 5.55) in pixels: 20 px per 0.3 m cell, the grid's
  // top-left corner at (56, 28), y down.
  const double px_per_m = 20 / 0.3;
  const int x = static_cast<int>(56 + 1.65 * px_per_m);
  const int y = static_cast<int>(28 + (map.cells_y() * 0.3 - 5.55) * px_per_m);
  EXPECT_EQ(b.At(x, y), (Rgb{60, 60, 60}));
  EXPECT_NE(a.At(x, y), b.At(x, y));
  // Elsewhere the two images agree.
  const Eigen::Vector2i far = Inside(plain, map, {20, 2});
  EXPECT_EQ(a.At(far.x(), far.y()), b.At(far.x(), far.y()));

  OccupancyBackground bad = g;
  bad.occupied.pop_back();
  EXPECT_THROW(with_walls.SetBackground(bad), InputError);
  bad = g;
  bad.resolution_m = 0.0;
  EXPECT_THROW(with_walls.SetBackground(bad), InputError);
  // The rejected backgrounds left the accepted one in place.
  EXPECT_EQ(with_walls.RenderLayer(map, BodyBehavior::kSit), b);
}

}  // namespace
}  // namespace bcm::cognition
