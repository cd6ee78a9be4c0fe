#include "bcm/simulation/render.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::simulation {
namespace {

constexpr int kTitleHeightPx = 28;

Rgb KindFill(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kPoster:
      return {240, 150, 40};
    case ObjectKind::kTable:
      return {150, 100, 60};
    case ObjectKind::kBench:
      return {70, 120, 200};
    case ObjectKind::kExhibit:
      return {150, 80, 170};
    case ObjectKind::kObstacle:
      return {130, 130, 130};
  }
  return {0, 0, 0};
}

Rgb Darker(Rgb c) {
  return {static_cast<std::uint8_t>(c.r * 0.6),
          static_cast<std::uint8_t>(c.g * 0.6),
          static_cast<std::uint8_t>(c.b * 0.6)};
}

}  // namespace

bool RenderOptions::IsValid(std::string* why) const {
  return OptionCheck(why, {"", " = "})
      .InRange("pixels_per_m", pixels_per_m, 10.0, 500.0, "[10, 500]")
      .InRange("margin_px", margin_px, 0, 500, "[0, 500]")
      .ok();
}

Rgb PersonColor(int id) {
  static const Rgb kPalette[] = {{31, 119, 180},
                                 {127, 127, 0},
                                 {44, 160, 44},
                                 {148, 103, 189},
                                 {255, 127, 14},
                                 {23, 190, 207},
                                 {227, 119, 194},
                                 {140, 86, 75},
                                 {188, 189, 34},
                                 {0, 80, 160},
                                 {160, 0, 80},
                                 {0, 130, 90}};
  constexpr int n = sizeof(kPalette) / sizeof(kPalette[0]);
  return kPalette[((id % n) + n) % n];
}

Image RenderWorld(const World& world,
                  const std::map<int, std::vector<Eigen::Vector2d>>& person_paths,
                  const std::vector<Eigen::Vector2d>& robot_path,
                  const RenderOptions& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "RenderOptions: ");
  auto finite = [](const Eigen::Vector2d& p) {
    return std::isfinite(p.x()) && std::isfinite(p.y());
  };
  for (const auto& [id, path] : person_paths) {
    for (const auto& p : path) {
      if (!finite(p))
        throw InputError("RenderWorld: person " + std::to_string(id) +
                         "'s path has a non-finite point");
    }
  }
  for (const auto& p : robot_path) {
    if (!finite(p)) throw InputError("RenderWorld: the robot path has a non-finite point");
  }
  const double ppm = options.pixels_per_m;
  const Eigen::Vector2d size = world.extent_max - world.extent_min;
  const int top = options.margin_px + (options.title.empty() ? 0 : kTitleHeightPx);
  const int width = static_cast<int>(std::ceil(size.x() * ppm)) + 2 * options.margin_px;
  const int height = static_cast<int>(std::ceil(size.y() * ppm)) + top + options.margin_px + 30;
  Image image(width, height, Rgb{255, 255, 255});
  auto px = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(options.margin_px + (p.x() - world.extent_min.x()) * ppm,
                           top + (world.extent_max.y() - p.y()) * ppm);
  };
  auto px_all = [&](const std::vector<Eigen::Vector2d>& points) {
    std::vector<Eigen::Vector2d> out;
    for (const auto& p : points) out.push_back(px(p));
    return out;
  };

  // A light 1 m grid.
  for (double x = std::ceil(world.extent_min.x()); x <= world.extent_max.x(); x += 1.0) {
    image.DrawLine(
        px({x, world.extent_min.y()}), px({x, world.extent_max.y()}), Rgb{235, 235, 235});
  }
  for (double y = std::ceil(world.extent_min.y()); y <= world.extent_max.y(); y += 1.0) {
    image.DrawLine(
        px({world.extent_min.x(), y}), px({world.extent_max.x(), y}), Rgb{235, 235, 235});
  }

  // Activity zones, objects, walls.
  for (const WorldObject& object : world.objects) {
    if (!object.has_zone) continue;
    const Eigen::Vector2d c = px(object.zone.p_map);
    image.DrawCircle(c, std::max(3.0, object.zone.radius_m * ppm), Rgb{200, 200, 200}, 1.0);
  }
  for (const WorldObject& object : world.objects) {
    const Rgb fill = KindFill(object.kind);
    image.FillPolygon(px_all(object.polygon), fill);
    if (object.kind == ObjectKind::kPoster) {  // boards are thin: draw them thick
      image.DrawPolyline(px_all(object.polygon), fill, 7.0, true);
    } else {
      image.DrawPolyline(px_all(object.polygon), Darker(fill), 2.0, true);
    }
  }
  for (const auto& wall : world.walls) image.DrawPolyline(px_all(wall), Rgb{20, 20, 20}, 4.0);

  // The tour path, dashed.
  const Rgb tour_color{0, 150, 70};
  for (std::size_t i = 0; i + 1 < world.tour_path.size(); ++i) {
    const Eigen::Vector2d a = world.tour_path[i], b = world.tour_path[i + 1];
    const double length = (b - a).norm();
    for (double s = 0.0; s < length; s += 0.3) {
      const double e = std::min(length, s + 0.18);
      image.DrawLine(
          px(a + (b - a) * (s / length)), px(a + (b - a) * (e / length)), tour_color, 3.0);
    }
  }

  // People's paths.
  for (const auto& [id, path] : person_paths) {
    if (path.empty()) continue;
    const Rgb color = PersonColor(id);
    image.DrawPolyline(px_all(path), color, 1.5);
    image.FillCircle(px(path.front()), 3.5, color);
    image.DrawCircle(px(path.back()), 5.0, color, 1.5);
  }
  // The robot.
  if (!robot_path.empty()) image.DrawPolyline(px_all(robot_path), Rgb{220, 0, 0}, 2.5);
  {
    const estimation::Pose2& post = world.robot_post;
    const Eigen::Vector2d c = px(post.translation());
    const Eigen::Vector2d tip = px(post * Eigen::Vector2d(0.3, 0.0));
    image.DrawCircle(c, 0.25 * ppm, Rgb{220, 0, 0}, 2.0);
    image.DrawLine(c, tip, Rgb{220, 0, 0}, 2.0);
  }

  // Labels (after the paths, so they stay legible).
  auto label = [&](const Eigen::Vector2d& at, const std::string& text, Rgb color) {
    const double w = Image::TextWidth(text, 2);
    const Eigen::Vector2d corner = at - Eigen::Vector2d(w / 2.0, 8.0);
    image.FillRect(static_cast<int>(corner.x()) - 2,
                   static_cast<int>(corner.y()) - 2,
                   static_cast<int>(corner.x() + w),
                   static_cast<int>(corner.y()) + 15,
                   Rgb{255, 255, 255});
    image.DrawText(corner, text, color, 2);
  };
  for (const WorldObject& object : world.objects) {
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& p : object.polygon) centroid += p;
    centroid /= static_cast<double>(object.polygon.size());
    // Below the activity zone's circle (posters are too thin to hold a
    // label); objects without a zone get it at their centre.
    const Eigen::Vector2d at =
        object.has_zone
            ? Eigen::Vector2d(
                  px(object.zone.p_map) +
                  Eigen::Vector2d(0.0, std::max(3.0, object.zone.radius_m * ppm) + 12.0))
            : px(centroid);
    label(at, object.name, Darker(KindFill(object.kind)));
  }
  label(px(world.door_inside) + Eigen::Vector2d(0, 14), "door", Rgb{20, 20, 20});
  label(px(world.robot_post.translation()) + Eigen::Vector2d(0, -0.25 * ppm - 8),
        "post",
        Rgb{220, 0, 0});

  // Scale bar and legend along the bottom.
  const int y = height - 22;
  const Eigen::Vector2d bar0(options.margin_px, y);
  const Eigen::Vector2d bar1(options.margin_px + 2.0 * ppm, y);
  image.DrawLine(bar0, bar1, Rgb{0, 0, 0}, 3.0);
  for (double k = 0; k <= 2.0; k += 1.0) {
    const Eigen::Vector2d tick(options.margin_px + k * ppm, y);
    image.DrawLine(tick - Eigen::Vector2d(0, 5), tick + Eigen::Vector2d(0, 5), Rgb{0, 0, 0}, 2.0);
  }
  image.DrawText(bar1 + Eigen::Vector2d(8, -7), "2 m", Rgb{0, 0, 0}, 2);
  int x = static_cast<int>(bar1.x()) + 60;
  auto legend = [&](Rgb color, const std::string& text) {
    image.FillRect(x, y - 4, x + 14, y + 4, color);
    image.DrawText(Eigen::Vector2d(x + 18, y - 4), text, Rgb{0, 0, 0}, 1);
    x += 18 + Image::TextWidth(text) + 16;
  };
  legend(tour_color, "tour path");
  legend(Rgb{220, 0, 0}, "robot");
  legend(PersonColor(1), "people (own colors)");
  for (ObjectKind kind :
       {ObjectKind::kPoster, ObjectKind::kTable, ObjectKind::kBench, ObjectKind::kExhibit}) {
    legend(KindFill(kind), std::string(ToString(kind)));
  }
  if (!options.title.empty()) {
    image.DrawText(Eigen::Vector2d(options.margin_px, 8), options.title, Rgb{0, 0, 0}, 2);
  }
  return image;
}

}  // namespace bcm::simulation
