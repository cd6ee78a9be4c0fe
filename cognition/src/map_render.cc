#include "bcm/cognition/map_render.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"

namespace bcm::cognition {
namespace {

constexpr int kLeft = 56;    // room for the y coordinates
constexpr int kTop = 28;     // title
constexpr int kBottom = 36;  // x coordinates
constexpr int kRight = 110;  // color bar
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kWhite{255, 255, 255};

std::string Format(double v, int decimals) { return FormatFixed(v, decimals); }

// Readable text color over a fill.
Rgb TextOver(Rgb fill) {
  const double luminance = 0.299 * fill.r + 0.587 * fill.g + 0.114 * fill.b;
  return luminance > 140 ? kBlack : kWhite;
}

}  // namespace

bool MapRenderer::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"MapRenderer::Options::", " = ", ": "});
  check.InRange("cell_px", cell_px, 4, 100, "[4, 100]");
  check.Rule(std::isfinite(tick_spacing_m) && tick_spacing_m > 0,
             "tick_spacing_m",
             Format(tick_spacing_m, 3),
             "must be finite and > 0");
  return check.ok();
}

void OccupancyBackground::Validate() const {
  if (!(std::isfinite(resolution_m) && resolution_m > 0)) {
    throw InputError("OccupancyBackground: resolution_m = " + Format(resolution_m, 6) +
                     " must be finite and > 0");
  }
  if (!(std::isfinite(origin_x_m) && std::isfinite(origin_y_m))) {
    throw InputError("OccupancyBackground: the origin must be finite");
  }
  if (width <= 0 || height <= 0 ||
      occupied.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw InputError("OccupancyBackground: " + std::to_string(occupied.size()) + " cells for a " +
                     std::to_string(width) + " x " + std::to_string(height) +
                     " grid (width and height must be > 0 and match)");
  }
}

MapRenderer::MapRenderer() : MapRenderer(Options()) {}

void MapRenderer::SetBackground(const OccupancyBackground& background) {
  background.Validate();
  background_ = background;
}

void MapRenderer::DrawBackground(Image& image, const CognitiveMap& map) const {
  if (!background_) return;
  const OccupancyBackground& g = *background_;
  const CognitiveMap::Options& o = map.options();
  const double px_per_m = options_.cell_px / o.cell_size_m;
  const double y_end = kTop + map.cells_y() * options_.cell_px;
  const double x_max = o.origin_x_m + map.cells_x() * o.cell_size_m;
  const double y_max = o.origin_y_m + map.cells_y() * o.cell_size_m;
  constexpr Rgb kWall{60, 60, 60};
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      if (!g.occupied[static_cast<std::size_t>(iy) * g.width + ix]) continue;
      const double x0 = g.origin_x_m + ix * g.resolution_m, y0 = g.origin_y_m + iy * g.resolution_m;
      const double x1 = x0 + g.resolution_m, y1 = y0 + g.resolution_m;
      // Only what lies over the map's grid.
      const double cx0 = std::max(x0, o.origin_x_m), cx1 = std::min(x1, x_max);
      const double cy0 = std::max(y0, o.origin_y_m), cy1 = std::min(y1, y_max);
      if (!(cx1 > cx0 && cy1 > cy0)) continue;
      const int px0 = static_cast<int>(std::floor(kLeft + (cx0 - o.origin_x_m) * px_per_m));
      const int px1 = static_cast<int>(std::ceil(kLeft + (cx1 - o.origin_x_m) * px_per_m)) - 1;
      const int py0 = static_cast<int>(std::floor(y_end - (cy1 - o.origin_y_m) * px_per_m));
      const int py1 = static_cast<int>(std::ceil(y_end - (cy0 - o.origin_y_m) * px_per_m)) - 1;
      image.FillRect(px0, py0, std::max(px0, px1), std::max(py0, py1), kWall);
    }
  }
}

MapRenderer::MapRenderer(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "");
}

Eigen::Vector2i MapRenderer::CellCorner(const CognitiveMap& map, const CellIndex& cell) const {
  return {kLeft + cell.ix * options_.cell_px,
          kTop + (map.cells_y() - 1 - cell.iy) * options_.cell_px};
}

Image MapRenderer::Frame(const CognitiveMap& map, const std::string& title) const {
  const int w = kLeft + map.cells_x() * options_.cell_px + kRight;
  const int h = kTop + map.cells_y() * options_.cell_px + kBottom;
  Image image(w, h, kWhite);
  image.DrawText({kLeft, 8}, title, kBlack, 1);
  const CognitiveMap::Options& o = map.options();
  const int x_end = kLeft + map.cells_x() * options_.cell_px;
  const int y_end = kTop + map.cells_y() * options_.cell_px;
  const double px_per_m = options_.cell_px / o.cell_size_m;
  // Ticks at multiples of tick_spacing_m in map coordinates.
  const double step = options_.tick_spacing_m;
  for (double x = std::ceil(o.origin_x_m / step) * step;
       x <= o.origin_x_m + map.cells_x() * o.cell_size_m + 1e-9;
       x += step) {
    const double px = kLeft + (x - o.origin_x_m) * px_per_m;
    image.DrawLine({px, static_cast<double>(y_end)}, {px, y_end + 4.0}, kBlack);
    const std::string label = Format(x, 1);
    image.DrawText({px - Image::TextWidth(label) / 2.0, y_end + 7.0}, label, kBlack);
  }
  for (double y = std::ceil(o.origin_y_m / step) * step;
       y <= o.origin_y_m + map.cells_y() * o.cell_size_m + 1e-9;
       y += step) {
    const double py = y_end - (y - o.origin_y_m) * px_per_m;
    image.DrawLine({kLeft - 4.0, py}, {static_cast<double>(kLeft), py}, kBlack);
    const std::string label = Format(y, 1);
    image.DrawText({kLeft - 7.0 - Image::TextWidth(label), py - 3.0}, label, kBlack);
  }
  image.DrawText({x_end - 60.0, y_end + 22.0}, "x (m)", kBlack);
  image.DrawText({4.0, kTop - 12.0}, "y (m)", kBlack);
  return image;
}

void MapRenderer::ColorBar(Image& image,
                           const CognitiveMap& map,
                           double max_value,
                           const std::string& unit) const {
  const int x0 = kLeft + map.cells_x() * options_.cell_px + 16;
  const int y0 = kTop, y1 = kTop + map.cells_y() * options_.cell_px - 1;
  for (int y = y0; y <= y1; ++y) {
    const double v = static_cast<double>(y1 - y) / std::max(1, y1 - y0);
    image.FillRect(x0, y, x0 + 14, y, ColorMap(v));
  }
  image.DrawRect(x0, y0, x0 + 14, y1, kBlack);
  image.DrawText({x0 + 18.0, y0 - 3.0}, Format(max_value, max_value < 10 ? 2 : 0), kBlack);
  image.DrawText({x0 + 18.0, y1 - 4.0}, "0", kBlack);
  image.DrawText({x0 + 18.0, (y0 + y1) / 2.0}, unit, kBlack);
  image.FillRect(x0, y1 + 12, x0 + 14, y1 + 22, kNeverSeen);
  image.DrawText({x0 + 18.0, y1 + 13.0}, "unseen", kBlack);
}

Image MapRenderer::RenderLayer(const CognitiveMap& map,
                               std::optional<perception::BodyBehavior> layer) const {
  const std::string name = layer ? std::string(perception::ToString(*layer)) : "total";
  std::vector<double> value(static_cast<std::size_t>(map.cells_x()) * map.cells_y(), 0.0);
  std::vector<bool> seen(value.size(), false);
  double max_value = 0.0;
  for (int iy = 0; iy < map.cells_y(); ++iy) {
    for (int ix = 0; ix < map.cells_x(); ++ix) {
      const auto q = map.Query({ix, iy});
      const double v = layer ? q.mass[static_cast<int>(*layer)] : q.mass[0] + q.mass[1] + q.mass[2];
      value[iy * map.cells_x() + ix] = v;
      seen[iy * map.cells_x() + ix] = q.seen;
      max_value = std::max(max_value, v);
    }
  }
  Image image = Frame(map, "behavior cognitive map: " + name + " (person evidence, s)");
  const int c = options_.cell_px;
  for (int iy = 0; iy < map.cells_y(); ++iy) {
    for (int ix = 0; ix < map.cells_x(); ++ix) {
      const std::size_t i = iy * map.cells_x() + ix;
      const Eigen::Vector2i corner = CellCorner(map, {ix, iy});
      const Rgb fill =
          !seen[i] ? kNeverSeen
                   : ColorMap(max_value > 0 ? std::clamp(value[i] / max_value, 0.0, 1.0) : 0.0);
      image.FillRect(corner.x(), corner.y(), corner.x() + c - 1, corner.y() + c - 1, fill);
      if (options_.print_counts && c >= 18 && value[i] >= 1.0) {
        const std::string text = Format(value[i], 0);
        if (Image::TextWidth(text) <= c - 2) {
          image.DrawText(
              {corner.x() + (c - Image::TextWidth(text)) / 2.0, corner.y() + c / 2.0 - 4},
              text,
              TextOver(fill));
        }
      }
    }
  }
  DrawBackground(image, map);
  image.DrawRect(kLeft - 1, kTop - 1, kLeft + map.cells_x() * c, kTop + map.cells_y() * c, kBlack);
  ColorBar(image, map, max_value, "s");
  return image;
}

Image MapRenderer::RenderNormality(const CognitiveMap& map, perception::BodyBehavior b) const {
  Image image = Frame(map, "normality of " + std::string(perception::ToString(b)) + " (score)");
  const int c = options_.cell_px;
  PersonInterval probe;
  probe.t_s = std::isfinite(map.time_s()) ? map.time_s() : 0.0;
  const double sigma = map.options().cell_size_m / 4.0;
  probe.covariance_map = sigma * sigma * Eigen::Matrix2d::Identity();
  probe.body_probabilities = {0.0, 0.0, 0.0};
  probe.body_probabilities[static_cast<int>(b)] = 1.0;
  for (int iy = 0; iy < map.cells_y(); ++iy) {
    for (int ix = 0; ix < map.cells_x(); ++ix) {
      probe.p_map_person = map.CellCenter({ix, iy});
      const auto n = map.Judge(probe);
      const Eigen::Vector2i corner = CellCorner(map, {ix, iy});
      const Rgb fill = n.decision == Decision::kUnseen ? kNeverSeen : ColorMap(n.score);
      image.FillRect(corner.x(), corner.y(), corner.x() + c - 1, corner.y() + c - 1, fill);
      if (n.decision == Decision::kAbnormal && c >= 8) {  // a cross marks "abnormal"
        image.DrawLine({corner.x() + 2.0, corner.y() + 2.0},
                       {corner.x() + c - 3.0, corner.y() + c - 3.0},
                       TextOver(fill));
      }
    }
  }
  DrawBackground(image, map);
  image.DrawRect(kLeft - 1, kTop - 1, kLeft + map.cells_x() * c, kTop + map.cells_y() * c, kBlack);
  ColorBar(image, map, 1.0, "score");
  return image;
}

std::vector<std::string> MapRenderer::WriteAll(const CognitiveMap& map,
                                               const std::string& directory) const {
  struct stat st {};
  if (stat(directory.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    throw InputError("MapRenderer::WriteAll: '" + directory + "' is not an existing directory");
  }
  std::vector<std::string> paths;
  auto write = [&](const Image& image, const std::string& name) {
    paths.push_back(directory + "/" + name + ".png");
    WritePng(image, paths.back());
  };
  for (int b = 0; b < kNumBodyBehaviors; ++b) {
    const auto behavior = static_cast<perception::BodyBehavior>(b);
    write(RenderLayer(map, behavior), std::string(perception::ToString(behavior)));
  }
  write(RenderLayer(map, std::nullopt), "total");
  for (int b = 0; b < kNumBodyBehaviors; ++b) {
    const auto behavior = static_cast<perception::BodyBehavior>(b);
    write(RenderNormality(map, behavior),
          "normality_" + std::string(perception::ToString(behavior)));
  }
  return paths;
}

}  // namespace bcm::cognition
