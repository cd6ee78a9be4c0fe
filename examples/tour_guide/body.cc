#include "body.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/perception/body/body_trainer.h"
#include "bcm/perception/body/body_window.h"
#include "bcm/simulation/skeleton_dataset.h"

namespace bcm::tour_guide {

perception::BodyModel TrainSimulatedBodyModel(const simulation::CameraSensor& camera,
                                              double max_speed_mps,
                                              double max_turn_rad_s,
                                              double scale,
                                              std::uint64_t seed,
                                              BodyTrainingReport* report) {
  if (!(scale > 0.0 && scale <= 10.0)) {
    throw InputError("body training scale = " + std::to_string(scale) + " must be in (0, 10]");
  }
  const auto start = std::chrono::steady_clock::now();
  simulation::SkeletonDatasetOptions o;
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
  const simulation::SkeletonDataset data = simulation::MakeSkeletonDataset(o, seed);
  std::vector<perception::BodySample> samples;
  for (const simulation::SkeletonWindow& w : data.windows) {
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

TrackBodyClassifiers::TrackBodyClassifiers(const perception::BodyModel& model,
                                           double max_gap_s,
                                           int mean_windows,
                                           bool hand_features)
    : model_(model),
      max_gap_s_(max_gap_s),
      mean_windows_(mean_windows),
      hand_features_(hand_features) {
  if (mean_windows < 1) {
    throw InputError("body classifier mean_windows = " + std::to_string(mean_windows) +
                     " must be >= 1");
  }
  perception::ValidateBodyModel(model_);
  if (!(max_gap_s > 0.0)) {
    throw InputError("body classifier max_gap_s = " + std::to_string(max_gap_s) + " must be > 0");
  }
}

std::optional<perception::BodyProbabilities> TrackBodyClassifiers::Push(
    int track_id, const perception::Skeleton2D& skeleton, double t_s) {
  auto it = tracks_.find(track_id);
  if (it == tracks_.end()) {
    it = tracks_
             .emplace(track_id,
                      Track{perception::BodyBehaviorClassifier(model_), t_s, 0.0, {}, {}, {}})
             .first;
  } else if (t_s - it->second.last_t_s > max_gap_s_) {
    it->second.classifier.Reset();
    it->second.recent.clear();
  }
  Track& tr = it->second;
  if (hand_features_) {
    if (!tr.lma_frames.empty() && t_s <= tr.lma_frames.back().t_s) {
      tr.lma.Reset();  // a repeated or earlier frame time: a new stream
      tr.lma_frames.clear();
    }
    tr.lma_frames.push_back(tr.lma.Add(t_s, skeleton));
    if (tr.lma_frames.size() > 8) tr.lma_frames.pop_front();
  }
  it->second.last_t_s = t_s;
  if (it->second.classifier.Push(skeleton) != perception::BodyBehaviorClassifier::Status::kReady) {
    return std::nullopt;
  }
  Track& track = it->second;
  const Eigen::VectorXd& p = track.classifier.probabilities();
  perception::BodyProbabilities now{};
  for (int k = 0; k < perception::kNumBodyBehaviors; ++k) now[k] = p[k];
  // The interval's probabilities: the mean of its last windows.
  track.recent.push_back(now);
  if (static_cast<int>(track.recent.size()) > mean_windows_) track.recent.pop_front();
  perception::BodyProbabilities out{};
  for (const auto& q : track.recent) {
    for (int k = 0; k < perception::kNumBodyBehaviors; ++k) out[k] += q[k] / track.recent.size();
  }
  track.classified = true;
  track.classified_t_s = t_s;
  ++windows_;
  return out;
}

std::optional<perception::LmaInterval> TrackBodyClassifiers::HandInterval(int track_id,
                                                                          double t_s,
                                                                          double max_age_s) const {
  const auto it = tracks_.find(track_id);
  if (it == tracks_.end() || it->second.lma_frames.empty()) return std::nullopt;
  const double t_end = it->second.lma_frames.back().t_s;
  if (t_s - t_end > max_age_s) return std::nullopt;
  const std::vector<perception::LmaFrame> frames(it->second.lma_frames.begin(),
                                                 it->second.lma_frames.end());
  perception::IntervalResult r = recorder_.Record(frames, t_end);
  if (!r.interval || r.interval->NumPresent() == 0) return std::nullopt;
  return std::move(r.interval);
}

std::optional<double> TrackBodyClassifiers::LastSeen(int track_id) const {
  const auto it = tracks_.find(track_id);
  if (it == tracks_.end()) return std::nullopt;
  return it->second.last_t_s;
}

bool TrackBodyClassifiers::Classified(int track_id) const {
  const auto it = tracks_.find(track_id);
  return it != tracks_.end() && it->second.classified;
}

std::optional<double> TrackBodyClassifiers::LastClassified(int track_id) const {
  const auto it = tracks_.find(track_id);
  if (it == tracks_.end() || !it->second.classified) return std::nullopt;
  return it->second.classified_t_s;
}

int TrackBodyClassifiers::tracks_classified() const {
  int n = 0;
  for (const auto& [id, track] : tracks_) n += track.classified ? 1 : 0;
  return n;
}

}  // namespace bcm::tour_guide
