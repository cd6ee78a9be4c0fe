// The simulated 2D laser range finder: casts every beam of a scan into the
// world's Scene (walls, furniture, people's leg circles) and reports the
// ranges with Gaussian range noise and occasional spurious max-range
// returns (a missed echo off a dark or glancing surface), as a SICK
// LMS-291 mounted at shin height would. Pipeline: sim-world places the
// robot and the people's LegCircles() in a Scene -> LaserModel::Scan() ->
// ScanRecord in the log -> laser SLAM / people tracking.
//
//   bcm::simulation::LaserModel laser(
//       bcm::simulation::LaserModel::Options::FromSetup(header.laser.value()));
//   std::mt19937_64 rng(seed);
//   bcm::estimation::LaserScan scan =
//       laser.Scan(t, T_map_base * setup.T_base_laser, scene, rng);
#ifndef BCM_SIMULATION_LASER_MODEL_H_
#define BCM_SIMULATION_LASER_MODEL_H_

#include <cmath>
#include <random>
#include <string>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/log/log.h"
#include "bcm/estimation/pose2.h"
#include "bcm/simulation/geometry.h"

namespace bcm::simulation {

class LaserModel {
 public:
  struct Options {
    // Beam i points at angle_min_rad + i * angle_increment_rad in the laser
    // frame (x forward, y left). Default: 180 degrees in 0.5 degree steps.
    double angle_min_rad = -M_PI / 2;         // finite, in [-pi, pi]
    double angle_increment_rad = M_PI / 360;  // > 0; the fan spans at most 2 pi
    int num_beams = 361;                      // >= 1
    double range_min_m = 0.02;                // >= 0; nearer hits read as 0 (invalid)
    double range_max_m = 8.0;                 // > range_min_m; "no return" reads this
    double range_noise_sd_m = 0.01;           // Gaussian range noise, >= 0
    // Probability that a beam reports range_max_m whatever it hit, [0, 1).
    double spurious_max_range_probability = 0.005;

    // The geometry and noise of a logged laser set-up (the spurious
    // probability keeps its default).
    static Options FromSetup(const estimation::LaserSetup& setup);
    // Names the field, its value and the rule when invalid.
    bool IsValid(std::string* why) const;
  };

  // The default SICK LMS-291-like scanner.
  LaserModel();
  // Throws std::invalid_argument for invalid options.
  explicit LaserModel(const Options& options);

  // One scan at time t from the laser pose T_map_laser. A beam reads the
  // distance to the first shape it meets plus noise; a beam that meets
  // nothing within range_max_m, whose noisy range reaches range_max_m, or
  // that draws a spurious return reads range_max_m. A hit nearer than
  // range_min_m reads 0 (an invalid reading, as a real scanner's error
  // code). Ranges are never negative (noise is a Gaussian truncated at 0).
  // Throws InputError for a non-finite t or pose.
  estimation::LaserScan Scan(double t,
                             const estimation::Pose2& T_map_laser,
                             const Scene& scene,
                             std::mt19937_64& rng) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_LASER_MODEL_H_
