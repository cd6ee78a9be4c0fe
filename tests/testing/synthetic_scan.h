// Test helper: laser scans of a synthetic 2D world (wall segments and
// discs for people) by exact ray casting, for the scan-matching, SLAM and
// online-map tests.
//
//   const std::vector<Wall> room = Box(-4, -3, 4, 3);
//   LaserScan scan = CastScan(room, T_world_laser, 361, 0.01, 50.0);
#ifndef BCM_TESTS_TESTING_SYNTHETIC_SCAN_H_
#define BCM_TESTS_TESTING_SYNTHETIC_SCAN_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/pose2.h"

namespace bcm::testing {

struct Wall {
  Eigen::Vector2d a, b;
};
struct Disc {
  Eigen::Vector2d c;
  double r;
};

// The four walls of the axis-aligned rectangle [x0, x1] x [y0, y1].
inline std::vector<Wall> Box(double x0, double y0, double x1, double y1) {
  return {{{x0, y0}, {x1, y0}}, {{x1, y0}, {x1, y1}}, {{x1, y1}, {x0, y1}}, {{x0, y1}, {x0, y0}}};
}

// Distance along the ray o + t d (|d| = 1, t > 0) to the nearest wall or
// disc; +infinity when it hits nothing.
inline double RayHit(const Eigen::Vector2d& o,
                     const Eigen::Vector2d& d,
                     const std::vector<Wall>& walls,
                     const std::vector<Disc>& discs = {}) {
  double best = std::numeric_limits<double>::infinity();
  for (const Wall& s : walls) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
  }
  for (const Disc& c : discs) {
    const Eigen::Vector2d w = o - c.c;
    const double b = w.dot(d), cc = w.squaredNorm() - c.r * c.r;
    const double disc = b * b - cc;
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t > 0) best = std::min(best, t);
  }
  return best;
}

// A scan of `beams` beams evenly over fov_rad (180 degrees: -pi/2 .. pi/2)
// from T_world_laser at time t; a beam that hits nothing within range_max_m
// reads range_max_m.
inline estimation::LaserScan CastScan(const std::vector<Wall>& walls,
                                      const estimation::Pose2& T_world_laser,
                                      int beams,
                                      double range_min_m,
                                      double range_max_m,
                                      double t = 0.0,
                                      const std::vector<Disc>& discs = {},
                                      double fov_rad = M_PI) {
  estimation::LaserScan scan;
  scan.t = t;
  scan.angle_min_rad = -fov_rad / 2;
  scan.angle_increment_rad = fov_rad / (beams - 1);
  scan.range_min_m = range_min_m;
  scan.range_max_m = range_max_m;
  for (int i = 0; i < beams; ++i) {
    const double a = T_world_laser.theta() + scan.BeamAngle(i);
    const double r = RayHit(T_world_laser.translation(), {std::cos(a), std::sin(a)}, walls, discs);
    scan.ranges_m.push_back(std::min(r, range_max_m));
  }
  return scan;
}

}  // namespace bcm::testing

#endif  // BCM_TESTS_TESTING_SYNTHETIC_SCAN_H_
