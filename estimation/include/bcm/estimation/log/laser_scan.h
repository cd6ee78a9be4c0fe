// One planar laser scan in the sensor's polar frame.
//
// Beam i points at angle angle_min_rad + i * angle_increment_rad in the laser
// frame (x forward, y left, counter-clockwise positive). A reading at or
// above range_max_m is "no return" (the CARMEN convention: max-range
// readings are printed as the sensor's maximum); readings below range_min_m
// are invalid. Ranges are finite; the readers refuse NaN and turn a text
// "inf" into range_max_m only where the format defines it as no return, and
// count it.
#ifndef BCM_ESTIMATION_LOG_LASER_SCAN_H_
#define BCM_ESTIMATION_LOG_LASER_SCAN_H_

#include <string>
#include <vector>

#include <Eigen/Core>

namespace bcm::estimation {

struct LaserScan {
  double t = 0.0;  // seconds
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  std::vector<double> ranges_m;

  double BeamAngle(int i) const { return angle_min_rad + i * angle_increment_rad; }
  bool IsReturn(int i) const { return ranges_m[i] >= range_min_m && ranges_m[i] < range_max_m; }
  // The returns as points in the laser frame.
  std::vector<Eigen::Vector2d> Points() const;
  bool operator==(const LaserScan& o) const;
};

// Throws InputError naming `where` if the geometry is invalid (increment not
// positive, range_min >= range_max, non-finite values) or a range is NaN,
// negative or infinite.
void ValidateScan(const LaserScan& scan, const std::string& where);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_LOG_LASER_SCAN_H_
