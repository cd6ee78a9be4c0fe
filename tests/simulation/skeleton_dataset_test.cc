#include "bcm/simulation/skeleton_dataset.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/perception/body/body_trainer.h"
#include "bcm/perception/body/body_window.h"
#include "bcm/simulation/body_model.h"

namespace bcm::simulation {
namespace {

using perception::BodyBehavior;
using perception::Coco18;

SkeletonDatasetOptions Small(int per_class) {
  SkeletonDatasetOptions o;
  o.windows_per_class = {per_class, per_class, per_class};
  o.people = 6;
  return o;
}

TEST(SkeletonDatasetOptions, DefaultsAreValidAndThePaperCounts) {
  SkeletonDatasetOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  EXPECT_EQ(o.windows_per_class[0], 3514);
  EXPECT_EQ(o.windows_per_class[1], 3111);
  EXPECT_EQ(o.windows_per_class[2], 3997);
}

TEST(SkeletonDatasetOptions, RejectsEachBadField) {
  struct Case {
    const char* field;
    void (*set)(SkeletonDatasetOptions*);
  };
  const Case cases[] = {
      {"windows_per_class[1]", [](SkeletonDatasetOptions* o) { o->windows_per_class[1] = -1; }},
      {"windows_per_class (sum)",
       [](SkeletonDatasetOptions* o) {
         o->windows_per_class = {0, 0, 0};
       }},
      {"window_frames", [](SkeletonDatasetOptions* o) { o->window_frames = 0; }},
      {"window_frames",
       [](SkeletonDatasetOptions* o) {
         o->window_frames = 20;  // 3.8 s: longer than one pick-up
         o->min_episode_s = 4.0;
       }},
      {"people", [](SkeletonDatasetOptions* o) { o->people = 0; }},
      {"camera", [](SkeletonDatasetOptions* o) { o->camera.fx_px = -1.0; }},
      {"camera", [](SkeletonDatasetOptions* o) { o->camera_model.miss_probability = 1.0; }},
      {"camera.rate_hz", [](SkeletonDatasetOptions* o) { o->camera.rate_hz = 0.0; }},
      {"min_height_m", [](SkeletonDatasetOptions* o) { o->min_height_m = 2.0; }},
      {"max_height_m", [](SkeletonDatasetOptions* o) { o->max_height_m = 3.0; }},
      {"shape_jitter", [](SkeletonDatasetOptions* o) { o->shape_jitter = 0.1; }},
      {"min_distance_m", [](SkeletonDatasetOptions* o) { o->min_distance_m = 0.2; }},
      {"max_distance_m", [](SkeletonDatasetOptions* o) { o->max_distance_m = 9.0; }},
      {"max_bearing_rad", [](SkeletonDatasetOptions* o) { o->max_bearing_rad = 2.0; }},
      {"min_episode_s", [](SkeletonDatasetOptions* o) { o->min_episode_s = 0.5; }},
      {"max_episode_s", [](SkeletonDatasetOptions* o) { o->max_episode_s = NAN; }},
      {"hand_behavior_probability",
       [](SkeletonDatasetOptions* o) { o->hand_behavior_probability = 1.5; }},
      {"min_seat_m", [](SkeletonDatasetOptions* o) { o->min_seat_m = 0.1; }},
      {"max_seat_m", [](SkeletonDatasetOptions* o) { o->max_seat_m = 1.1; }},
      {"min_pick_m", [](SkeletonDatasetOptions* o) { o->min_pick_m = -0.1; }},
      {"max_pick_m", [](SkeletonDatasetOptions* o) { o->max_pick_m = 1.3; }},
      {"max_camera_speed_mps", [](SkeletonDatasetOptions* o) { o->max_camera_speed_mps = -0.1; }},
      {"max_camera_turn_rad_s", [](SkeletonDatasetOptions* o) { o->max_camera_turn_rad_s = 4.0; }},
  };
  for (const Case& c : cases) {
    SkeletonDatasetOptions o = Small(10);
    c.set(&o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << c.field;
    EXPECT_EQ(why.rfind(c.field, 0), 0u) << "expected '" << c.field << "' first in: " << why;
    EXPECT_THROW(MakeSkeletonDataset(o, 1), std::invalid_argument) << c.field;
  }
  EXPECT_THROW(MakeSkeletonDataset(Small(10), 1, 0), std::invalid_argument);
}

TEST(SkeletonDataset, ExactCountsWindowsInsideTheirEpisodes) {
  SkeletonDatasetOptions o = Small(40);
  o.windows_per_class = {40, 25, 33};
  const SkeletonDataset data = MakeSkeletonDataset(o, 3);
  std::array<int, 3> counts{};
  for (const SkeletonWindow& w : data.windows) {
    const int c = static_cast<int>(w.body);
    ++counts[c];
    ASSERT_EQ(w.frames.size(), 5u);
    EXPECT_GE(w.person, 0);
    EXPECT_LT(w.person, o.people);
    EXPECT_GE(w.t_s, 0.0);
    const double last_s = w.t_s + 4.0 / o.camera.rate_hz;
    if (w.body == BodyBehavior::kPickUp) {
      EXPECT_LE(last_s, kPickUpCycleS + 1e-9);
      EXPECT_EQ(w.hand, perception::HandBehavior::kNone);
    } else {
      EXPECT_LE(last_s, o.max_episode_s + 1e-9);
    }
    EXPECT_GE(w.distance_m, o.min_distance_m);
    EXPECT_LE(w.distance_m, o.max_distance_m);
    EXPECT_GT(w.view_rad, -M_PI - 1e-12);
    EXPECT_LE(w.view_rad, M_PI + 1e-12);
    for (const auto& f : w.frames) EXPECT_GE(f.NumPresent(), o.camera_model.min_keypoints);
  }
  EXPECT_EQ(counts, (std::array<int, 3>{40, 25, 33}));
  // Every class's episodes go round the people: no class belongs to a
  // subset of them (a split by person keeps every class on both sides).
  std::set<std::pair<int, int>> person_class;
  for (const SkeletonWindow& w : data.windows)
    person_class.insert({w.person, static_cast<int>(w.body)});
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(person_class.count({0, c}) && person_class.count({1, c}))
        << "class " << c << " missing for person 0 or 1";
  }
  EXPECT_EQ(data.summary.windows_per_class, counts);
  EXPECT_EQ(static_cast<int>(data.windows.size()), 98);
  EXPECT_GE(data.summary.episodes, 3);
  // Pick-up episodes are one 2.5 s bend: 12 or 13 frames, 8 or 9 windows.
  EXPECT_GE(data.summary.episodes_per_class[2], 33 / 9);
  EXPECT_FALSE(data.summary.BriefReport().empty());
}

TEST(SkeletonDataset, SameSeedSameDataOtherSeedOther) {
  const SkeletonDataset a = MakeSkeletonDataset(Small(20), 5);
  const SkeletonDataset b = MakeSkeletonDataset(Small(20), 5);
  const SkeletonDataset c = MakeSkeletonDataset(Small(20), 6);
  ASSERT_EQ(a.windows.size(), b.windows.size());
  for (std::size_t i = 0; i < a.windows.size(); ++i) {
    EXPECT_EQ(a.windows[i].frames, b.windows[i].frames);
    EXPECT_EQ(a.windows[i].body, b.windows[i].body);
  }
  ASSERT_FALSE(c.windows.empty());
  EXPECT_NE(a.windows.front().frames, c.windows.front().frames);
}

// A moving camera moves the person in the image within a window: the
// neck's horizontal travel over a standing window is far larger with a
// turning camera than with a static one (0.5 rad/s at 5 fps moves the image
// by about 50 px a frame); a static camera's data is unchanged by the new
// options' stream.
TEST(SkeletonDataset, CameraMotionMovesThePersonInTheImage) {
  SkeletonDatasetOptions o = Small(30);
  o.camera_model.pixel_noise_sd_px = 0.0;
  o.camera_model.miss_probability = 0.0;
  const auto mean_travel = [](const SkeletonDataset& d) {
    double sum = 0.0;
    int n = 0;
    for (const SkeletonWindow& w : d.windows) {
      if (w.body != BodyBehavior::kStand) continue;
      const auto& a = w.frames.front()[Coco18::kNeck];
      const auto& b = w.frames.back()[Coco18::kNeck];
      if (!a.IsPresent() || !b.IsPresent()) continue;
      sum += std::abs(b.p.x() - a.p.x());
      ++n;
    }
    return n > 0 ? sum / n : 0.0;
  };
  const SkeletonDataset still = MakeSkeletonDataset(o, 3);
  SkeletonDatasetOptions m = o;
  m.max_camera_turn_rad_s = 0.6;
  m.max_camera_speed_mps = 0.5;
  const SkeletonDataset moving = MakeSkeletonDataset(m, 3);
  EXPECT_EQ(moving.summary.windows_per_class, still.summary.windows_per_class);
  EXPECT_LT(mean_travel(still), 15.0);  // sway and the head: a few pixels
  EXPECT_GT(mean_travel(moving), 3.0 * mean_travel(still));
  // Zero motion: the static camera's data exactly.
  SkeletonDatasetOptions zero = o;
  zero.max_camera_turn_rad_s = 0.0;
  zero.max_camera_speed_mps = 0.0;
  const SkeletonDataset same = MakeSkeletonDataset(zero, 3);
  ASSERT_EQ(same.windows.size(), still.windows.size());
  for (std::size_t i = 0; i < same.windows.size(); ++i)
    EXPECT_EQ(same.windows[i].frames, still.windows[i].frames);
}

TEST(SkeletonDataset, NoiselessCloseFramesHaveEveryKeypoint) {
  SkeletonDatasetOptions o = Small(15);
  o.camera_model.pixel_noise_sd_px = 0.0;
  o.camera_model.miss_probability = 0.0;
  o.camera_model.self_occlusion = false;
  o.min_distance_m = 3.5;  // the whole body inside the 640 x 480 image
  o.max_distance_m = 5.0;
  const SkeletonDataset data = MakeSkeletonDataset(o, 2);
  EXPECT_EQ(data.summary.keypoints_missing, 0);
  EXPECT_EQ(data.summary.frames_unreported, 0);
  for (const SkeletonWindow& w : data.windows) {
    for (const auto& f : w.frames) EXPECT_EQ(f.NumPresent(), perception::kNumCoco18);
  }
  // With misses the summary counts them: about the miss probability.
  o.camera_model.miss_probability = 0.3;
  const SkeletonDataset missed = MakeSkeletonDataset(o, 2);
  const double fraction = static_cast<double>(missed.summary.keypoints_missing) /
                          static_cast<double>(missed.summary.keypoints);
  EXPECT_GT(fraction, 0.25);
  EXPECT_LT(fraction, 0.35);
}

// The classes differ the way the body model poses them: a pick up moves
// the neck down and up within a window, a seated person's knees are about
// level with the hips (short vertical hip-to-knee extent relative to the
// torso), a standing one's are far below.
TEST(SkeletonDataset, ClassesShowTheirPoses) {
  SkeletonDatasetOptions o = Small(60);
  o.camera_model.miss_probability = 0.0;
  o.min_distance_m = 3.5;
  o.max_distance_m = 5.0;
  o.hand_behavior_probability = 0.0;
  const SkeletonDataset data = MakeSkeletonDataset(o, 4);
  std::array<std::vector<double>, 3> neck_travel, knee_drop;
  for (const SkeletonWindow& w : data.windows) {
    double lo = 1e9, hi = -1e9, drop = 0.0, torso = 0.0;
    for (const auto& f : w.frames) {
      const double neck_y = f[Coco18::kNeck].p.y();
      lo = std::min(lo, neck_y);
      hi = std::max(hi, neck_y);
      const double hip_y = 0.5 * (f[Coco18::kRHip].p.y() + f[Coco18::kLHip].p.y());
      const double knee_y = 0.5 * (f[Coco18::kRKnee].p.y() + f[Coco18::kLKnee].p.y());
      drop += knee_y - hip_y;
      torso += hip_y - neck_y;
    }
    const int c = static_cast<int>(w.body);
    neck_travel[c].push_back((hi - lo) / (torso / 5.0));
    knee_drop[c].push_back(drop / torso);
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  EXPECT_GT(median(neck_travel[2]), 3.0 * median(neck_travel[0]));
  EXPECT_LT(median(knee_drop[1]), 0.5 * median(knee_drop[0]));
}

TEST(SkeletonDataset, UnreachableCountsThrowInputError) {
  SkeletonDatasetOptions o = Small(10);
  o.camera_model.min_keypoints = 18;      // every frame needs all keypoints...
  o.camera_model.miss_probability = 0.9;  // ...and nearly all are missed
  EXPECT_THROW(MakeSkeletonDataset(o, 1, 30), InputError);
}

// A small simulated set, split by person: the GRU-DHN learns it.
TEST(SkeletonDataset, SmallSetTrainsToHighAccuracyOnUnseenPeople) {
  SkeletonDatasetOptions o = Small(240);
  o.people = 9;
  const SkeletonDataset data = MakeSkeletonDataset(o, 11);
  std::vector<perception::BodySample> train, test;
  for (const SkeletonWindow& w : data.windows) {
    perception::BodySample s;
    if (!perception::EncodeBodyWindow(w.frames, &s.window)) continue;
    s.label = static_cast<int>(w.body);
    s.group = w.episode;
    (w.person % 3 == 0 ? test : train).push_back(std::move(s));
  }
  ASSERT_GT(test.size(), 150u);
  perception::BodyNetworkConfig config;
  config.width = 16;
  config.layers = 1;
  config.growing_units = {8};
  perception::BodyNetwork net(config);
  net.InitializeRandom(1);
  perception::BodyTrainerOptions options;
  options.max_epochs = 25;
  options.patience = 25;
  options.growth.enabled = false;
  const auto summary = perception::TrainBodyNetwork(options, train, &net);
  const auto predicted = perception::PredictBodyClasses(net, test);
  int correct = 0;
  for (std::size_t i = 0; i < test.size(); ++i) correct += predicted[i] == test[i].label;
  const double accuracy = static_cast<double>(correct) / test.size();
  EXPECT_GE(accuracy, 0.95) << summary.BriefReport();
}

}  // namespace
}  // namespace bcm::simulation
