#include "bcm/simulation/body_training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/perception/body/body_trainer.h"
#include "bcm/perception/body/body_window.h"
#include "bcm/simulation/skeleton_dataset.h"

namespace bcm::simulation {

perception::BodyModel TrainSimulatedBodyModel(const CameraSensor& camera,
                                              double max_speed_mps,
                                              double max_turn_rad_s,
                                              double scale,
                                              std::uint64_t seed,
                                              BodyTrainingReport* report) {
  if (!(scale > 0.0 && scale <= 10.0)) {
    throw InputError("body training scale = " + std::to_string(scale) + " must be in (0, 10]");
  }
  const auto start = std::chrono::steady_clock::now();
  SkeletonDatasetOptions o;
  for (int& n : o.windows_per_class) n = static_cast<int>(std::lround(n * scale));
  o.camera = camera.setup;
  o.camera_model = camera.model;
  // People as the robot meets them: anywhere in the camera's range and
  // field of view (the data set's defaults are 2-6 m, 0.4 rad).
  o.min_distance_m = std::max(o.min_distance_m * 0.5, camera.model.min_distance_m);
  o.max_distance_m = camera.model.max_distance_m;
  o.max_bearing_rad = std::min(1.5, std::atan2(0.5 * camera.setup.width_px, camera.setup.fx_px));
  // Seen from a robot on its tour: driving up to `max_speed_mps` and turning
  // up to `max_turn_rad_s` while the camera looks (a static camera's
  // windows make every ego-motion look like a pick-up).
  o.max_camera_speed_mps = max_speed_mps;
  o.max_camera_turn_rad_s = max_turn_rad_s;
  const SkeletonDataset data = MakeSkeletonDataset(o, seed);
  std::vector<perception::BodySample> samples;
  for (const SkeletonWindow& w : data.windows) {
    perception::BodySample s;
    if (!perception::EncodeBodyWindow(w.frames, &s.window)) continue;
    s.label = static_cast<int>(w.body);
    s.group = w.episode;
    samples.push_back(std::move(s));
  }
  perception::BodyNetworkConfig config;
  config.kind = perception::BodyNetworkKind::kGruDhn;
  config.width = 32;
  config.layers = 2;
  config.growing_units = {8, 8};
  config.num_classes = perception::kNumBodyBehaviors;
  perception::BodyModel model;
  model.network = perception::BodyNetwork(config);
  model.network.InitializeRandom(seed);
  perception::BodyTrainerOptions t;
  t.max_epochs = 30;
  t.patience = 8;
  t.seed = seed;
  t.growth.max_units = 32;
  const perception::BodyTrainingSummary summary =
      perception::TrainBodyNetwork(t, samples, &model.network);
  if (report) {
    report->windows = summary.train_samples;
    report->validation_windows = summary.validation_samples;
    report->epochs = static_cast<int>(summary.epochs.size());
    report->validation_accuracy =
        summary.best_epoch > 0 ? summary.epochs[summary.best_epoch - 1].validation_accuracy : 0.0;
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  perception::ValidateBodyModel(model);
  return model;
}

}  // namespace bcm::simulation
