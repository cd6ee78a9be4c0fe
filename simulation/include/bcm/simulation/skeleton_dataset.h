// A labelled data set of simulated body behavior windows (the paper's
// three classes, Sec. 4.1, Table 2): short episodes of one person
// standing, sitting or picking something up, each seen by the robot's
// camera from its own viewpoint, rendered at the camera rate into COCO-18
// 2D skeletons by CameraModel (pixel noise, distance-dependent confidence,
// missed keypoints, the far side of the face hidden, the image border) and
// cut into sliding windows of `window_frames` frames shifted by one frame.
//
// Pipeline: BodyShape / BodyState (body_model.h) -> PoseBody -> CameraModel
// ::Render -> SkeletonWindow (here) -> perception::EncodeBodyWindow ->
// TrainBodyNetwork (bcm_body_experiment --simulated, docs/body-behavior.md).
//
// People. `people` simulated subjects, each with its own build: a height
// drawn in [min_height_m, max_height_m] and every BodyShape ratio scaled by
// its own factor in [1 - shape_jitter, 1 + shape_jitter].
//
// Episodes. Each class's episodes go round the people in turn (the k-th
// episode of a class is person k % people's), so every person shows every
// class once the counts allow. Each episode draws a fresh viewpoint: the
// person at a floor distance in [min_distance_m, max_distance_m] from the
// camera, at a bearing within +-max_bearing_rad of the optical axis,
// facing a uniform direction (front, side and back views). The first frame is at a uniform offset
// in [0, 1 / rate) s after the episode start (the camera is not synchronised with the person). The
// class counts are filled in turn (stand, sit, pick up, stand,
// ...) until each reaches its target; the last episode of a class is cut
// short so the counts are exact.
//   stand:   standing still (postural sway, the head looking around) for
//            a duration in [min_episode_s, max_episode_s], with a hand
//            behavior (wave, throw, eat, punch, phone, clap) with
//            probability hand_behavior_probability;
//   sit:     seated on a seat of height in [min_seat_m, max_seat_m], same
//            duration and hand behaviors;
//   pick up: one bend down and up (kPickUpCycleS = 2.5 s, the simulator's
//            pick_up step), reaching to a height in [min_pick_m,
//            max_pick_m] (0 = the floor, 0.75 = a table).
// The label of a window is its episode's behavior; every frame of a window
// lies inside its episode (the labelled interval), as when windows are cut
// from annotated intervals. A frame in which the camera does not report the
// person (fewer than CameraModel::Options::min_keypoints visible) makes the
// windows that contain it incomplete: they are dropped and counted.
//
// Camera motion (max_camera_speed_mps, max_camera_turn_rad_s): drawn from
// a stream of its own, so a static camera gives the data of a static camera.
//
// Deterministic: one seed fixes every draw (std::mt19937_64).
//
//   bcm::simulation::SkeletonDatasetOptions options;  // Table 2 counts
//   bcm::simulation::SkeletonDataset data = bcm::simulation::MakeSkeletonDataset(options, 1);
//   for (const auto& w : data.windows) { ... w.frames, w.body, w.person ... }
#ifndef BCM_SIMULATION_SKELETON_DATASET_H_
#define BCM_SIMULATION_SKELETON_DATASET_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "bcm/estimation/log/log.h"
#include "bcm/perception/behavior.h"
#include "bcm/perception/skeleton.h"
#include "bcm/simulation/camera_model.h"

namespace bcm::simulation {

struct SkeletonDatasetOptions {
  // Windows per class (perception::BodyBehavior order: stand, sit, pick up);
  // each >= 0, their sum >= 1. Defaults: the paper's Table 2.
  std::array<int, perception::kNumBodyBehaviors> windows_per_class = {3514, 3111, 3997};
  int window_frames = 5;  // frames per window, [1, 100]
  int people = 30;        // simulated subjects, [1, 100000]
  // The camera: intrinsics, rate (frames per second) and height above the
  // floor (T_base_camera is not used: the camera is the origin).
  estimation::CameraSetup camera;
  CameraModel::Options camera_model;  // noise, misses, confidence (no occluders here)
  double min_height_m = 1.50;         // person heights, (0.5, max_height_m]
  double max_height_m = 1.95;         // [min_height_m, 2.5]
  double shape_jitter = 0.04;         // relative, per ratio and person, [0, 0.2]
  double min_distance_m = 2.0;   // camera to person on the floor, >= camera_model.min_distance_m
  double max_distance_m = 6.0;   // [min_distance_m, camera_model.max_distance_m]
  double max_bearing_rad = 0.4;  // off the optical axis, [0, pi / 2)
  double min_episode_s = 2.0;    // stand and sit durations, >= (window_frames - 1) / rate
  double max_episode_s = 6.0;    // >= min_episode_s, <= 600
  double hand_behavior_probability = 0.3;  // stand and sit episodes, [0, 1]
  double min_seat_m = 0.40;                // seat heights, [0.2, max_seat_m]
  double max_seat_m = 0.50;                // [min_seat_m, 1.0]
  double min_pick_m = 0.0;                 // pick-up reach heights, [0, max_pick_m]
  double max_pick_m = 0.9;                 // [min_pick_m, 1.2]
  // The camera's own motion (a robot driving and turning while it looks):
  // per episode a forward speed in [0, max_camera_speed_mps] and a turn
  // rate in [-max_camera_turn_rad_s, max_camera_turn_rad_s], constant, the
  // camera at the drawn viewpoint at the episode's middle. Within a window
  // the person then moves in the image as the robot moves, and the label
  // stays the person's. 0 and 0 (the defaults): a static camera, and the
  // same data as without these options.
  double max_camera_speed_mps = 0.0;   // [0, 5]
  double max_camera_turn_rad_s = 0.0;  // [0, 3]
  // Names the field, its value and the rule when invalid (also the camera
  // set-up and camera model options).
  bool IsValid(std::string* why) const;
};

// One labelled window of one person.
struct SkeletonWindow {
  std::vector<perception::Skeleton2D> frames;  // oldest first, window_frames of them
  perception::BodyBehavior body = perception::BodyBehavior::kStand;
  perception::HandBehavior hand = perception::HandBehavior::kNone;
  int person = 0;           // in [0, people)
  int episode = 0;          // the episode it was cut from (a labelled interval)
  double t_s = 0.0;         // time of its first frame since the episode start
  double distance_m = 0.0;  // camera to person on the floor
  // Direction the person faces relative to the camera: 0 = facing it,
  // +-pi = its back to it; in (-pi, pi].
  double view_rad = 0.0;
};

struct SkeletonDatasetSummary {
  int episodes = 0;
  std::array<int, perception::kNumBodyBehaviors> episodes_per_class{};
  std::array<int, perception::kNumBodyBehaviors> windows_per_class{};
  int frames = 0;                   // rendered
  int frames_unreported = 0;        // the camera did not report the person
  int windows_incomplete = 0;       // dropped: a frame without the person
  long long keypoints = 0;          // in reported frames (18 each)
  long long keypoints_missing = 0;  // of those: missed, out of the image or hidden
  std::string BriefReport() const;
};

struct SkeletonDataset {
  SkeletonDatasetOptions options;
  std::vector<SkeletonWindow> windows;  // in episode order
  SkeletonDatasetSummary summary;
};

// Generates the data set. Throws std::invalid_argument for invalid options
// or max_episodes < 1, and InputError when `max_episodes` episodes were
// not enough to reach the counts (the camera hardly ever reports the
// people, e.g. with a miss probability near 1 and a high min_keypoints).
SkeletonDataset MakeSkeletonDataset(const SkeletonDatasetOptions& options,
                                    std::uint64_t seed,
                                    int max_episodes = 1000000);

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_SKELETON_DATASET_H_
