// The robot's sensors as mounted: the laser and the pinhole camera, with
// their poses on the robot base. A log's header carries them (log.h), the
// simulator's sensor models are built from them and SLAMMOT checks every
// scan and camera frame against them.
//
//   bcm::estimation::LaserSetup laser;        // 361 beams over 180 degrees, 8 m
//   laser.T_base_laser = bcm::estimation::Pose2(0.12, 0.0, 0.0);
#ifndef BCM_ESTIMATION_LOG_SENSOR_SETUP_H_
#define BCM_ESTIMATION_LOG_SENSOR_SETUP_H_

#include <cmath>

#include "bcm/estimation/pose2.h"

namespace bcm::estimation {

// The laser as mounted on the robot.
struct LaserSetup {
  double angle_min_rad = -M_PI / 2;
  double angle_increment_rad = M_PI / 360;  // 0.5 degree
  int num_beams = 361;
  double range_min_m = 0.02;
  double range_max_m = 8.0;
  double range_noise_sd_m = 0.01;  // as specified by the maker (informative)
  double rate_hz = 10.0;
  Pose2 T_base_laser;     // laser frame in the robot base frame
  double height_m = 0.3;  // scan plane above the floor
  bool operator==(const LaserSetup& o) const;
};

// A pinhole camera as mounted on the robot: x right, y down, z forward in
// the camera frame; the optical axis is horizontal, yawed by
// T_base_camera.theta() from the robot's x axis, at height_m.
struct CameraSetup {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 525.0;
  double fy_px = 525.0;
  double cx_px = 319.5;
  double cy_px = 239.5;
  double rate_hz = 5.0;
  Pose2 T_base_camera;  // camera position and yaw in the robot base frame
  double height_m = 0.8;
  bool operator==(const CameraSetup& o) const;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_LOG_SENSOR_SETUP_H_
