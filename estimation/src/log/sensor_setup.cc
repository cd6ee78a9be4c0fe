#include "bcm/estimation/log/sensor_setup.h"

namespace bcm::estimation {

bool LaserSetup::operator==(const LaserSetup& o) const {
  return angle_min_rad == o.angle_min_rad && angle_increment_rad == o.angle_increment_rad &&
         num_beams == o.num_beams && range_min_m == o.range_min_m && range_max_m == o.range_max_m &&
         range_noise_sd_m == o.range_noise_sd_m && rate_hz == o.rate_hz &&
         T_base_laser == o.T_base_laser && height_m == o.height_m;
}

bool CameraSetup::operator==(const CameraSetup& o) const {
  return width_px == o.width_px && height_px == o.height_px && fx_px == o.fx_px &&
         fy_px == o.fy_px && cx_px == o.cx_px && cy_px == o.cy_px && rate_hz == o.rate_hz &&
         T_base_camera == o.T_base_camera && height_m == o.height_m;
}

}  // namespace bcm::estimation
