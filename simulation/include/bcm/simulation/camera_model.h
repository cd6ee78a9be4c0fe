// The simulated camera: renders the people in front of the robot as the
// COCO-18 2D skeletons a pose network would report, by projecting each
// person's 3D body-model joints through the pinhole camera of an
// estimation::CameraSetup, with pixel noise, distance-dependent confidence,
// randomly missed keypoints, face keypoints hidden when turned away, and
// occlusion by walls, objects and nearer people. Pipeline: PoseBody() ->
// PersonInView -> CameraModel::Render() -> CameraRecord in the log ->
// perception (body and hand behavior).
//
// Camera frame: x right, y down, z forward; the optical axis is horizontal
// at setup.height_m above the floor, yawed by setup.T_base_camera.theta()
// from the robot's x axis.
//
//   bcm::simulation::CameraModel camera(header.camera.value());
//   std::vector<bcm::simulation::PersonInView> people = {
//       {7, T_map_person, bcm::simulation::PoseBody(shape, state)}};
//   std::vector<int> ids;
//   bcm::estimation::CameraRecord record =
//       camera.Render(t, T_map_base, people, walls_and_objects, rng, &ids);
#ifndef BCM_SIMULATION_CAMERA_MODEL_H_
#define BCM_SIMULATION_CAMERA_MODEL_H_

#include <array>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/log.h"
#include "bcm/estimation/pose2.h"
#include "bcm/perception/skeleton.h"
#include "bcm/simulation/geometry.h"

namespace bcm::simulation {

// One person the camera may see: its ground-truth id, pose on the floor
// (x forward) and its 3D joints in the person frame (PoseBody()).
struct PersonInView {
  // >= 0. Also the id of the person's own shapes in the occluders' Scene
  // (ignored for its line of sight), so it must differ from the ids of
  // walls and objects there: a person whose id equals a wall's id would
  // see through that wall.
  int id = 0;
  estimation::Pose2 T_map_person;
  std::array<Eigen::Vector3d, perception::kNumCoco18> joints_person{};
};

class CameraModel {
 public:
  struct Options {
    double pixel_noise_sd_px = 2.0;  // Gaussian noise per image coordinate, >= 0
    double miss_probability = 0.05;  // per keypoint, [0, 1)
    // People whose distance to the camera (on the floor) is outside
    // [min_distance_m, max_distance_m] are not reported.
    double min_distance_m = 0.5;  // >= 0
    double max_distance_m = 8.0;  // > min_distance_m
    // Confidence falls linearly from confidence_near at min_distance_m to
    // confidence_far at max_distance_m, jittered by Gaussian confidence_sd
    // and kept in [0.05, 1].
    double confidence_near = 0.95;  // (0, 1]
    double confidence_far = 0.35;   // (0, 1]
    double confidence_sd = 0.05;    // >= 0
    bool occlusion = true;          // walls, objects and nearer people hide keypoints
    bool self_occlusion = true;     // the face's far side (nose, eyes, an ear) is hidden
    double person_radius_m = 0.22;  // a person's footprint as an occluder, > 0
    int min_keypoints = 4;          // fewer visible keypoints: not reported, [1, 18]

    // Names the field, its value and the rule when invalid.
    bool IsValid(std::string* why) const;
  };

  // Throws std::invalid_argument for invalid options or an invalid setup
  // (non-positive size or focal length, non-finite values).
  explicit CameraModel(const estimation::CameraSetup& setup);
  CameraModel(const estimation::CameraSetup& setup, const Options& options);

  // The skeletons one frame at time t shows, with the robot at T_map_base.
  // People are reported in the order given; `ids` (optional) receives the id
  // of each reported skeleton. Occlusion tests the line of sight on the
  // floor plane from the camera to each joint against `occluders` (shapes
  // with the person's own id ignored) and against the other people's
  // footprints (circles of person_radius_m) nearer to the camera. Throws
  // InputError for a non-finite t, pose or joint, or a negative id.
  estimation::CameraRecord Render(double t,
                                  const estimation::Pose2& T_map_base,
                                  const std::vector<PersonInView>& people,
                                  const Scene& occluders,
                                  std::mt19937_64& rng,
                                  std::vector<int>* ids = nullptr) const;

  // A map-frame 3D point in the camera frame (x right, y down, z forward)
  // with the robot at T_map_base.
  Eigen::Vector3d MapToCamera(const estimation::Pose2& T_map_base,
                              const Eigen::Vector3d& p_map) const;
  // The noiseless pixel of a camera-frame point; false if it is not in
  // front of the camera (z <= 1 cm) or falls outside the image.
  bool Project(const Eigen::Vector3d& p_camera, Eigen::Vector2d* pixel) const;

  const estimation::CameraSetup& setup() const { return setup_; }
  const Options& options() const { return options_; }

 private:
  estimation::CameraSetup setup_;
  Options options_;
};

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_CAMERA_MODEL_H_
