#include "bcm/estimation/people/dynamic_people_detector.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::estimation {

namespace {

bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }
bool FinitePositive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

bool DynamicPeopleOptions::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Positive("link_distance_m", link_distance_m);
  check.AtLeast("min_points", min_points, 1);
  check.Positive("max_extent_m", max_extent_m);
  check.Positive("max_range_m", max_range_m);
  check.NonNegative("range_edge_margin_m", range_edge_margin_m);
  check.NonNegative("surface_offset_m", surface_offset_m);
  check.Rule(FinitePositive(sigma_floor_m) && FiniteNonNegative(sigma_per_extent),
             "sigma_floor_m",
             sigma_floor_m,
             "must be > 0 and sigma_per_extent " + FormatNumber(sigma_per_extent) + " >= 0");
  check.InLeftOpenRange("confidence", confidence, 0.0, 1.0, "(0, 1]");
  check.Rule(attached_beams >= 0 && FiniteNonNegative(attached_range_m),
             "attached_beams",
             attached_beams,
             "and attached_range_m " + FormatNumber(attached_range_m) + " must be >= 0");
  check.AtLeast("max_dynamic_points", max_dynamic_points, 1);
  return check.ok();
}

std::optional<std::vector<PersonDetection>> DetectDynamicPeople(
    const LaserScan& scan,
    const std::vector<char>& is_static,
    const Pose2& T_base_laser,
    const DynamicPeopleOptions& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "DynamicPeopleOptions: ");
  if (is_static.size() != scan.ranges_m.size()) {
    throw InputError("DetectDynamicPeople: is_static has " + std::to_string(is_static.size()) +
                     " entries, the scan " + std::to_string(scan.ranges_m.size()) + " beams");
  }
  std::vector<Eigen::Vector2d> points;  // base frame, in beam order
  const int beams = static_cast<int>(scan.ranges_m.size());
  // A dynamic return next to a static one on the same surface (range within
  // attached_range_m, at most attached_beams beams away) continues the map
  // (a wall seen a little farther than before), not a person.
  const auto attached = [&](int i) {
    for (int k = 1; k <= options.attached_beams; ++k) {
      for (const int j : {i - k, i + k}) {
        if (j < 0 || j >= beams || is_static[j] == 0 || !scan.IsReturn(j)) continue;
        if (std::abs(scan.ranges_m[j] - scan.ranges_m[i]) <= options.attached_range_m) return true;
      }
    }
    return false;
  };
  for (int i = 0; i < beams; ++i) {
    if (is_static[i] != 0 || !scan.IsReturn(i) || scan.ranges_m[i] > options.max_range_m ||
        scan.ranges_m[i] > scan.range_max_m - options.range_edge_margin_m) {
      continue;
    }
    if (attached(i)) continue;
    const double a = scan.BeamAngle(i);
    points.push_back(T_base_laser * Eigen::Vector2d(scan.ranges_m[i] * std::cos(a),
                                                    scan.ranges_m[i] * std::sin(a)));
  }
  if (points.size() > static_cast<std::size_t>(options.max_dynamic_points)) return std::nullopt;
  // Single-linkage groups (union-find over all pairs: a few hundred points).
  const int n = static_cast<int>(points.size());
  std::vector<int> parent(n);
  for (int i = 0; i < n; ++i) parent[i] = i;
  const std::function<int(int)> find = [&](int i) {
    return parent[i] == i ? i : parent[i] = find(parent[i]);
  };
  const double link2 = options.link_distance_m * options.link_distance_m;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if ((points[i] - points[j]).squaredNorm() <= link2) parent[find(i)] = find(j);
    }
  }
  std::map<int, std::vector<Eigen::Vector2d>> groups;
  for (int i = 0; i < n; ++i) groups[find(i)].push_back(points[i]);
  const Eigen::Vector2d laser_base = T_base_laser.translation();
  std::vector<PersonDetection> out;
  const auto emit = [&](const std::vector<Eigen::Vector2d>& g) {
    if (static_cast<int>(g.size()) < options.min_points) return;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : g) mean += p;
    mean /= static_cast<double>(g.size());
    double extent = 0.0;
    for (const auto& p : g) extent = std::max(extent, 2.0 * (p - mean).norm());
    const Eigen::Vector2d ray = mean - laser_base;
    const double r = ray.norm();
    PersonDetection d;
    d.t = scan.t;
    d.p_base = r > 1e-9 ? Eigen::Vector2d(mean + options.surface_offset_m * ray / r) : mean;
    const double sd = options.sigma_floor_m + options.sigma_per_extent * extent;
    d.covariance_base = sd * sd * Eigen::Matrix2d::Identity();
    d.confidence = options.confidence;
    d.source = DetectionSource::kDynamic;
    out.push_back(d);
  };
  for (const auto& [root, g] : groups) {
    double extent = 0.0;
    int a = 0, b = 0;
    for (int i = 0; i < static_cast<int>(g.size()); ++i) {
      for (int j = i + 1; j < static_cast<int>(g.size()); ++j) {
        const double d = (g[i] - g[j]).norm();
        if (d > extent) {
          extent = d;
          a = i;
          b = j;
        }
      }
    }
    if (extent <= options.max_extent_m) {
      emit(g);
    } else if (extent <= 2.0 * options.max_extent_m) {
      // Two people side by side: each return to the nearer extreme.
      std::vector<Eigen::Vector2d> ga, gb;
      for (const auto& p : g) ((p - g[a]).norm() <= (p - g[b]).norm() ? ga : gb).push_back(p);
      emit(ga);
      emit(gb);
    }
  }
  return out;
}

}  // namespace bcm::estimation
