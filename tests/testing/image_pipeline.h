// Test helper for the image path of the pipeline (Pipeline::AddImage), for
// the tests and benchmarks that link bcm::pipeline: a sensor set-up with a
// camera of a given image size, options for a robot standing in an 8 m x
// 6 m room, and the odometry + scan of that room at a time.
#ifndef BCM_TESTS_TESTING_IMAGE_PIPELINE_H_
#define BCM_TESTS_TESTING_IMAGE_PIPELINE_H_

#include <optional>
#include <string>
#include <utility>

#include "bcm/estimation/log/log.h"
#include "bcm/pipeline/pipeline.h"

#include "testing/synthetic_scan.h"
#include "testing/test_data.h"

namespace bcm::testing {

// The shared pose network (tf-pose-estimation's MobileNetV2-small).
inline std::string PoseModelPath() {
  return SharedDir() + "/models/pose/mobilenet_v2_small_graph_opt_opencv_368x432.pb";
}

// A laser (the set-up's defaults) and a camera of width x height pixels,
// the principal point in the middle.
inline estimation::LogHeader HeaderWithCamera(int width_px, int height_px) {
  estimation::LogHeader h;
  h.laser = estimation::LaserSetup{};
  estimation::CameraSetup cam;
  cam.width_px = width_px;
  cam.height_px = height_px;
  cam.cx_px = 0.5 * (width_px - 1);
  cam.cy_px = 0.5 * (height_px - 1);
  h.camera = cam;
  return h;
}

// The room's area as the map's, a tour across it, and `image` as the
// image options.
inline pipeline::Pipeline::Options RoomOptions(
    std::optional<pipeline::ImageSkeletons::Options> image) {
  pipeline::Pipeline::Options o;
  o.map.origin_x_m = -5.0;
  o.map.origin_y_m = -4.0;
  o.map.width_m = 10.0;
  o.map.height_m = 8.0;
  o.tour_path_m = {{-2.0, 0.0}, {2.0, 0.0}};
  o.image = std::move(image);
  return o;
}

// The image options on the shared network, one OpenCV thread.
inline pipeline::ImageSkeletons::Options SharedImageOptions(double max_rate_hz) {
  pipeline::ImageSkeletons::Options o;
  o.network.model_path = PoseModelPath();
  o.network.num_threads = 1;
  o.max_rate_hz = max_rate_hz;
  return o;
}

// Odometry (the robot at the origin) and a scan of the room at t_s; the
// results of the two Add calls.
inline std::pair<pipeline::Pipeline::AddResult, pipeline::Pipeline::AddResult> AddRoomSensors(
    pipeline::Pipeline* p, double t_s) {
  estimation::OdometryRecord odom;
  odom.t = t_s;
  const pipeline::Pipeline::AddResult a = p->AddOdometry(odom);
  const estimation::LaserSetup laser;
  estimation::LaserScan scan = CastScan(
      Box(-4, -3, 4, 3), estimation::Pose2(), laser.num_beams, laser.range_min_m, 8.0, t_s);
  scan.angle_min_rad = laser.angle_min_rad;
  scan.angle_increment_rad = laser.angle_increment_rad;
  return {a, p->AddScan(scan)};
}

}  // namespace bcm::testing

#endif  // BCM_TESTS_TESTING_IMAGE_PIPELINE_H_
