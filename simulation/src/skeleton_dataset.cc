#include "bcm/simulation/skeleton_dataset.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/pose2.h"
#include "bcm/simulation/body_model.h"
#include "bcm/simulation/geometry.h"

namespace bcm::simulation {
namespace {

using perception::BodyBehavior;
using perception::HandBehavior;

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// The hand behaviors a standing or sitting person may show.
constexpr HandBehavior kHandBehaviors[] = {HandBehavior::kWave,
                                           HandBehavior::kThrow,
                                           HandBehavior::kEat,
                                           HandBehavior::kPunch,
                                           HandBehavior::kPhone,
                                           HandBehavior::kClap};

BodyShape DrawShape(const SkeletonDatasetOptions& o, std::mt19937_64& rng) {
  BodyShape s;
  s.height_m = Uniform(rng, o.min_height_m, o.max_height_m);
  const auto jitter = [&](double* ratio) {
    *ratio *= Uniform(rng, 1.0 - o.shape_jitter, 1.0 + o.shape_jitter);
  };
  jitter(&s.ankle_height_ratio);
  jitter(&s.shank_ratio);
  jitter(&s.thigh_ratio);
  jitter(&s.trunk_ratio);
  jitter(&s.head_ratio);
  jitter(&s.shoulder_width_ratio);
  jitter(&s.hip_width_ratio);
  jitter(&s.upper_arm_ratio);
  jitter(&s.forearm_ratio);
  return s;
}

}  // namespace

bool SkeletonDatasetOptions::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  int total = 0;
  for (int c = 0; c < perception::kNumBodyBehaviors; ++c) {
    check.AtLeast("windows_per_class[" + std::to_string(c) + "]", windows_per_class[c], 0);
    total += windows_per_class[c];
  }
  check.AtLeast("windows_per_class (sum)", total, 1);
  check.InRange("window_frames", window_frames, 1, 100, "[1, 100]");
  check.InRange("people", people, 1, 100000, "[1, 100000]");
  if (check.ok()) {
    try {
      estimation::CameraSetup setup = camera;
      setup.T_base_camera = estimation::Pose2();
      const CameraModel model(setup, camera_model);  // validates both
    } catch (const std::invalid_argument& e) {
      check.Require(false, std::string("camera: ") + e.what());
    }
  }
  check.InLeftOpenRange("camera.rate_hz", camera.rate_hz, 0.0, 1000.0, "(0, 1000]");
  check.InLeftOpenRange("min_height_m", min_height_m, 0.5, max_height_m, "(0.5, max_height_m]");
  check.Rule(max_height_m <= 2.5, "max_height_m", max_height_m, "must be <= 2.5");
  // 0.06 keeps ankle + shank + thigh + trunk + head ratios below 1.
  check.InRange("shape_jitter", shape_jitter, 0.0, 0.06, "[0, 0.06]");
  // The bounds below are other fields, so the finite test is explicit.
  check.Rule(InRange(min_distance_m, camera_model.min_distance_m, max_distance_m),
             "min_distance_m",
             min_distance_m,
             "must be in [camera_model.min_distance_m, max_distance_m]");
  check.Rule(InRange(max_distance_m, min_distance_m, camera_model.max_distance_m),
             "max_distance_m",
             max_distance_m,
             "must be in [min_distance_m, camera_model.max_distance_m]");
  check.InRightOpenRange("max_bearing_rad", max_bearing_rad, 0.0, M_PI / 2, "[0, pi / 2)");
  const double window_s = (window_frames - 1) / camera.rate_hz;
  check.Rule(std::isfinite(max_episode_s) && !(max_episode_s > 600.0),
             "max_episode_s",
             max_episode_s,
             "must be finite and <= 600");
  check.Rule(InRange(min_episode_s, window_s, max_episode_s),
             "min_episode_s",
             min_episode_s,
             "must be in [(window_frames - 1) / camera.rate_hz = " + std::to_string(window_s) +
                 ", max_episode_s]");
  check.Rule(!(window_s > kPickUpCycleS),
             "window_frames",
             window_frames,
             "must span at most one pick-up (kPickUpCycleS = 2.5 s) at camera.rate_hz");
  check.InRange("hand_behavior_probability", hand_behavior_probability, 0.0, 1.0, "[0, 1]");
  check.Rule(InRange(min_seat_m, 0.2, max_seat_m),
             "min_seat_m",
             min_seat_m,
             "must be in [0.2, max_seat_m]");
  check.Rule(
      InRange(max_seat_m, min_seat_m, 1.0), "max_seat_m", max_seat_m, "must be in [min_seat_m, 1]");
  check.Rule(
      InRange(min_pick_m, 0.0, max_pick_m), "min_pick_m", min_pick_m, "must be in [0, max_pick_m]");
  check.Rule(InRange(max_pick_m, min_pick_m, 1.2),
             "max_pick_m",
             max_pick_m,
             "must be in [min_pick_m, 1.2]");
  check.InRange("max_camera_speed_mps", max_camera_speed_mps, 0.0, 5.0, "[0, 5]");
  check.InRange("max_camera_turn_rad_s", max_camera_turn_rad_s, 0.0, 3.0, "[0, 3]");
  return check.ok();
}

std::string SkeletonDatasetSummary::BriefReport() const {
  std::ostringstream s;
  s << episodes << " episodes (stand " << episodes_per_class[0] << ", sit " << episodes_per_class[1]
    << ", pick up " << episodes_per_class[2] << "), windows stand " << windows_per_class[0]
    << ", sit " << windows_per_class[1] << ", pick up " << windows_per_class[2] << "; " << frames
    << " frames, " << frames_unreported << " without the person, " << windows_incomplete
    << " incomplete windows dropped; " << keypoints_missing << " of " << keypoints
    << " keypoints missing ("
    << (keypoints > 0 ? 100.0 * static_cast<double>(keypoints_missing) / keypoints : 0.0) << " %)";
  return s.str();
}

SkeletonDataset MakeSkeletonDataset(const SkeletonDatasetOptions& options,
                                    std::uint64_t seed,
                                    int max_episodes) {
  ThrowIfInvalid<std::invalid_argument>(options, "MakeSkeletonDataset: SkeletonDatasetOptions.");
  if (max_episodes < 1) {
    throw std::invalid_argument(
        "MakeSkeletonDataset: max_episodes = " + std::to_string(max_episodes) + " must be >= 1");
  }
  const SkeletonDatasetOptions& o = options;
  estimation::CameraSetup setup = o.camera;
  setup.T_base_camera = estimation::Pose2();  // the camera is the map origin, x forward
  const CameraModel camera(setup, o.camera_model);
  const Scene no_occluders;

  std::mt19937_64 rng(seed);
  // Separate streams: people's builds, episode draws, camera noise, so that
  // changing a count does not change the people.
  std::mt19937_64 shape_rng(rng()), episode_rng(rng()), camera_rng(rng()), motion_rng(rng());
  const bool moving = o.max_camera_speed_mps > 0.0 || o.max_camera_turn_rad_s > 0.0;
  std::vector<BodyShape> shapes;
  shapes.reserve(o.people);
  for (int p = 0; p < o.people; ++p) shapes.push_back(DrawShape(o, shape_rng));

  SkeletonDataset out;
  out.options = o;
  SkeletonDatasetSummary& sum = out.summary;
  const double frame_dt = 1.0 / o.camera.rate_hz;
  const int W = o.window_frames;

  std::array<int, perception::kNumBodyBehaviors> remaining = o.windows_per_class;
  int next_class = 0;
  const auto any_remaining = [&] {
    return std::any_of(remaining.begin(), remaining.end(), [](int r) { return r > 0; });
  };
  int episode = 0;
  while (any_remaining()) {
    if (episode >= max_episodes) {
      throw InputError("MakeSkeletonDataset: " + std::to_string(max_episodes) +
                       " episodes did not reach the window counts (" + sum.BriefReport() +
                       "); are the people inside the camera's range and image?");
    }
    while (remaining[next_class] <= 0)
      next_class = (next_class + 1) % perception::kNumBodyBehaviors;
    const int c = next_class;
    next_class = (next_class + 1) % perception::kNumBodyBehaviors;
    const BodyBehavior body = static_cast<BodyBehavior>(c);
    // Each class's episodes go round the people, so every person shows every class.
    const int person = sum.episodes_per_class[c] % o.people;

    // The episode's draws, always the same number whatever the class.
    std::mt19937_64& r = episode_rng;
    const double distance = Uniform(r, o.min_distance_m, o.max_distance_m);
    const double bearing = Uniform(r, -o.max_bearing_rad, o.max_bearing_rad);
    const double view = Uniform(r, -M_PI, M_PI);
    const double first_frame_s = Uniform(r, 0.0, frame_dt);
    const double duration_draw = Uniform(r, o.min_episode_s, o.max_episode_s);
    const double phase_offset = Uniform(r, 0.0, 100.0);
    const double hand_draw = Uniform(r, 0.0, 1.0);
    const int hand_index = static_cast<int>(r() % std::size(kHandBehaviors));
    const double seat = Uniform(r, o.min_seat_m, o.max_seat_m);
    const double pick = Uniform(r, o.min_pick_m, o.max_pick_m);

    BodyShape shape = shapes[person];
    BodyState state;
    state.body = body;
    double duration = duration_draw;
    if (body == BodyBehavior::kPickUp) {
      duration = kPickUpCycleS;  // one bend down and up, starting upright
      state.pick_height_m = pick;
    } else {
      shape.phase_offset_s = phase_offset;  // sway and head at a random phase
      if (hand_draw < o.hand_behavior_probability) state.hand = kHandBehaviors[hand_index];
      if (body == BodyBehavior::kSit) state.seat_height_m = seat;
    }
    const Eigen::Vector2d p_map(distance * std::cos(bearing), distance * std::sin(bearing));
    // Facing the camera is the heading from the person to the origin.
    const double facing = std::atan2(-p_map.y(), -p_map.x());
    PersonInView in_view;
    in_view.id = 0;
    in_view.T_map_person = estimation::Pose2(p_map, facing + view);

    // The camera's motion: a unicycle at constant speed and turn rate, at
    // the origin (the drawn viewpoint) at the episode's middle.
    double speed = 0.0, turn = 0.0;
    if (moving) {
      speed = Uniform(motion_rng, 0.0, o.max_camera_speed_mps);
      turn = Uniform(motion_rng, -o.max_camera_turn_rad_s, o.max_camera_turn_rad_s);
    }
    const double t_mid = 0.5 * duration;
    const auto camera_pose = [&](double t) {
      const double tau = t - t_mid;
      const double theta = turn * tau;
      if (std::abs(turn) < 1e-9) return estimation::Pose2(speed * tau, 0.0, 0.0);
      return estimation::Pose2(
          speed / turn * std::sin(theta), speed / turn * (1.0 - std::cos(theta)), theta);
    };

    // Render the episode's frames; unreported ones stay empty.
    std::vector<perception::Skeleton2D> frames;
    std::vector<bool> reported;
    std::vector<double> times;
    for (double t = first_frame_s; t <= duration + 1e-9; t += frame_dt) {
      state.phase_s = t;
      in_view.joints_person = PoseBody(shape, state);
      std::vector<int> ids;
      const estimation::CameraRecord record =
          camera.Render(t, camera_pose(t), {in_view}, no_occluders, camera_rng, &ids);
      ++sum.frames;
      times.push_back(t);
      if (record.people.empty()) {
        ++sum.frames_unreported;
        frames.emplace_back();
        reported.push_back(false);
      } else {
        frames.push_back(record.people.front());
        reported.push_back(true);
        sum.keypoints += perception::kNumCoco18;
        sum.keypoints_missing += perception::kNumCoco18 - record.people.front().NumPresent();
      }
    }

    for (int start = 0; start + W <= static_cast<int>(frames.size()) && remaining[c] > 0; ++start) {
      if (!std::all_of(
              reported.begin() + start, reported.begin() + start + W, [](bool b) { return b; })) {
        ++sum.windows_incomplete;
        continue;
      }
      SkeletonWindow w;
      w.frames.assign(frames.begin() + start, frames.begin() + start + W);
      w.body = body;
      w.hand = state.hand;
      w.person = person;
      w.episode = episode;
      w.t_s = times[start];
      w.distance_m = distance;
      w.view_rad = estimation::WrapAngle(view);
      out.windows.push_back(std::move(w));
      --remaining[c];
      ++sum.windows_per_class[c];
    }
    ++sum.episodes;
    ++sum.episodes_per_class[c];
    ++episode;
  }
  return out;
}

}  // namespace bcm::simulation
