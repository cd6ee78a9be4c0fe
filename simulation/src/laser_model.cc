#include "bcm/simulation/laser_model.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::simulation {

LaserModel::Options LaserModel::Options::FromSetup(const estimation::LaserSetup& setup) {
  Options o;
  o.angle_min_rad = setup.angle_min_rad;
  o.angle_increment_rad = setup.angle_increment_rad;
  o.num_beams = setup.num_beams;
  o.range_min_m = setup.range_min_m;
  o.range_max_m = setup.range_max_m;
  o.range_noise_sd_m = setup.range_noise_sd_m;
  return o;
}

bool LaserModel::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.Rule(std::isfinite(angle_min_rad) && angle_min_rad >= -M_PI && angle_min_rad <= M_PI,
             "angle_min_rad",
             angle_min_rad,
             "must be finite and in [-pi, pi]");
  check.Positive("angle_increment_rad", angle_increment_rad);
  check.AtLeast("num_beams", num_beams, 1);
  check.Rule(!((num_beams - 1) * angle_increment_rad > 2.0 * M_PI + 1e-9),
             "num_beams",
             num_beams,
             "times angle_increment_rad spans more than 2 pi (beams would repeat)");
  check.NonNegative("range_min_m", range_min_m);
  check.Rule(std::isfinite(range_max_m) && range_max_m > range_min_m,
             "range_max_m",
             range_max_m,
             "must be finite and > range_min_m");
  check.NonNegative("range_noise_sd_m", range_noise_sd_m);
  check.InRightOpenRange(
      "spurious_max_range_probability", spurious_max_range_probability, 0.0, 1.0, "[0, 1)");
  return check.ok();
}

LaserModel::LaserModel() : LaserModel(Options()) {}

LaserModel::LaserModel(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "LaserModel::Options: ");
}

estimation::LaserScan LaserModel::Scan(double t,
                                       const estimation::Pose2& T_map_laser,
                                       const Scene& scene,
                                       std::mt19937_64& rng) const {
  if (!std::isfinite(t)) throw InputError("LaserModel::Scan: t must be finite");
  if (!T_map_laser.IsFinite()) throw InputError("LaserModel::Scan: T_map_laser must be finite");
  const Options& o = options_;
  estimation::LaserScan scan;
  scan.t = t;
  scan.angle_min_rad = o.angle_min_rad;
  scan.angle_increment_rad = o.angle_increment_rad;
  scan.range_min_m = o.range_min_m;
  scan.range_max_m = o.range_max_m;
  scan.ranges_m.resize(o.num_beams);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector2d origin = T_map_laser.translation();
  for (int i = 0; i < o.num_beams; ++i) {
    const double angle = T_map_laser.theta() + o.angle_min_rad + i * o.angle_increment_rad;
    const RayHit hit = scene.CastRay(origin, {std::cos(angle), std::sin(angle)}, o.range_max_m);
    // Always draw the same numbers per beam, so one beam's outcome does
    // not shift the random stream of the others.
    const bool spurious = uniform(rng) < o.spurious_max_range_probability;
    double range = o.range_max_m;
    if (hit.hit && !spurious) {
      if (hit.range_m < o.range_min_m) {
        range = 0.0;  // too near: the scanner's invalid reading
        noise(rng);
      } else {
        // Gaussian noise truncated at zero (redrawn, a bounded number of times).
        double r = -1.0;
        for (int k = 0; k < 16 && r < 0.0; ++k) r = hit.range_m + o.range_noise_sd_m * noise(rng);
        range = r < 0.0 ? 0.0 : std::min(r, o.range_max_m);
      }
    } else {
      noise(rng);
    }
    scan.ranges_m[i] = range;
  }
  return scan;
}

}  // namespace bcm::simulation
