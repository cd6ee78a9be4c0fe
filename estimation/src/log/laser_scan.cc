#include "bcm/estimation/log/laser_scan.h"

#include <cmath>
#include <sstream>

#include "bcm/core/error.h"

namespace bcm::estimation {

std::vector<Eigen::Vector2d> LaserScan::Points() const {
  std::vector<Eigen::Vector2d> points;
  points.reserve(ranges_m.size());
  for (int i = 0; i < static_cast<int>(ranges_m.size()); ++i) {
    if (!IsReturn(i)) continue;
    const double a = BeamAngle(i);
    points.emplace_back(ranges_m[i] * std::cos(a), ranges_m[i] * std::sin(a));
  }
  return points;
}

bool LaserScan::operator==(const LaserScan& o) const {
  return t == o.t && angle_min_rad == o.angle_min_rad &&
         angle_increment_rad == o.angle_increment_rad && range_min_m == o.range_min_m &&
         range_max_m == o.range_max_m && ranges_m == o.ranges_m;
}

void ValidateScan(const LaserScan& scan, const std::string& where) {
  auto fail = [&](const std::string& message) { throw InputError(where + ": " + message); };
  if (!std::isfinite(scan.t)) fail("scan time is not finite");
  if (!std::isfinite(scan.angle_min_rad)) fail("angle_min_rad is not finite");
  if (!(scan.angle_increment_rad > 0.0) || !std::isfinite(scan.angle_increment_rad)) {
    std::ostringstream out;
    out << "angle_increment_rad " << scan.angle_increment_rad << " must be finite and > 0";
    fail(out.str());
  }
  if (!(scan.range_min_m >= 0.0) || !std::isfinite(scan.range_max_m) ||
      !(scan.range_min_m < scan.range_max_m)) {
    std::ostringstream out;
    out << "range limits [" << scan.range_min_m << ", " << scan.range_max_m
        << "] must satisfy 0 <= range_min_m < range_max_m < inf";
    fail(out.str());
  }
  if (scan.ranges_m.empty()) fail("scan has no beams");
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r) || r < 0.0) {
      std::ostringstream out;
      out << "range " << i << " is " << r << ", expected a finite value >= 0";
      fail(out.str());
    }
  }
}

}  // namespace bcm::estimation
