#include "bcm/pipeline/track_behavior.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"

namespace bcm::pipeline {
namespace {

constexpr int kK = perception::kNumBodyBehaviors;

std::string Join(const std::vector<std::string>& names) {
  std::ostringstream os;
  for (std::size_t i = 0; i < names.size(); ++i) os << (i ? ", " : "") << names[i];
  return os.str();
}

}  // namespace

void CheckBodyModelClasses(const perception::BodyModel& model, const std::string& where) {
  std::vector<std::string> layers;
  for (int k = 0; k < kK; ++k)
    layers.emplace_back(perception::ToString(static_cast<perception::BodyBehavior>(k)));
  if (model.class_names != layers) {
    throw InputError(where + ": body model classes {" + Join(model.class_names) +
                     "} are not the cognitive map's layers {" + Join(layers) +
                     "} (a model of other classes, e.g. UTKinect's transitions, cannot feed "
                     "the map: train one with `bcm body train` on stand / sit / pick_up)");
  }
}

bool TrackBehaviors::Options::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(std::isfinite(max_gap_s) && max_gap_s > 0))
    return fail("max_gap_s = " + std::to_string(max_gap_s) + " must be finite and > 0");
  if (!(std::isfinite(switch_rate_hz) && switch_rate_hz >= 0))
    return fail("switch_rate_hz = " + std::to_string(switch_rate_hz) + " must be finite and >= 0");
  if (!(evidence_exponent > 0 && evidence_exponent <= 1))
    return fail("evidence_exponent = " + std::to_string(evidence_exponent) + " must be in (0, 1]");
  std::string w;
  if (!hand_interval.IsValid(&w)) return fail("hand_interval: " + w);
  return true;
}

TrackBehaviors::TrackBehaviors(const perception::BodyModel& model, const Options& options)
    : model_(model), options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("TrackBehaviors::Options: " + why);
  perception::ValidateBodyModel(model_);
  CheckBodyModelClasses(model_, "TrackBehaviors");
  recorder_ = perception::IntervalRecorder(options.hand_interval);
}

perception::BodyProbabilities FilterBodyBelief(const perception::BodyProbabilities& belief,
                                               const Eigen::VectorXd& q,
                                               double dt_s,
                                               double switch_rate_hz,
                                               double evidence_exponent) {
  if (!(std::isfinite(dt_s) && dt_s >= 0))
    throw InputError("FilterBodyBelief: dt_s = " + std::to_string(dt_s) + " must be finite, >= 0");
  if (q.size() != kK)
    throw InputError("FilterBodyBelief: " + std::to_string(q.size()) + " outputs, expected " +
                     std::to_string(kK));
  if (!q.allFinite() || (q.array() < 0).any() || !(q.sum() > 0))
    throw InputError("FilterBodyBelief: outputs must be finite, >= 0 and not all 0");
  const double e = std::exp(-switch_rate_hz * dt_s);
  perception::BodyProbabilities b{};
  double sum = 0.0;
  for (int k = 0; k < kK; ++k) {
    // Predicted: stay with e, else jump to any behavior uniformly.
    const double predicted = e * belief[k] + (1.0 - e) / kK;
    b[k] = predicted * std::pow(std::max(q[k], 1e-12), evidence_exponent);
    sum += b[k];
  }
  for (int k = 0; k < kK; ++k) b[k] /= sum;
  return b;
}

std::optional<perception::BodyProbabilities> TrackBehaviors::Push(
    int track_id, const perception::Skeleton2D& skeleton, double t_s) {
  if (!std::isfinite(t_s))
    throw InputError("TrackBehaviors::Push: track " + std::to_string(track_id) +
                     ": frame time is not finite");
  auto it = tracks_.find(track_id);
  if (it != tracks_.end() && t_s <= it->second.public_part.last_seen_s) {
    std::ostringstream os;
    os.precision(17);
    os << "TrackBehaviors::Push: track " << track_id << ": frame time " << t_s
       << " s is not after the track's previous frame at " << it->second.public_part.last_seen_s
       << " s";
    throw InputError(os.str());
  }
  if (it == tracks_.end()) {
    it = tracks_
             .emplace(track_id,
                      State{Track{}, perception::BodyBehaviorClassifier(model_), {}, {}, false})
             .first;
  } else if (t_s - it->second.public_part.last_seen_s > options_.max_gap_s) {
    it->second.classifier.Reset();
    it->second.public_part = Track{};
    it->second.lma.Reset();
    it->second.lma_frames.clear();
  }
  State& s = it->second;
  if (options_.hand_features) {
    s.lma_frames.push_back(s.lma.Add(t_s, skeleton));
    // Enough frames to cover an interval at a little above its sample rate.
    const std::size_t keep = 2 * static_cast<std::size_t>(options_.hand_interval.num_samples) + 2;
    while (s.lma_frames.size() > keep) s.lma_frames.pop_front();
  }
  s.public_part.last_seen_s = t_s;
  if (s.classifier.Push(skeleton) != perception::BodyBehaviorClassifier::Status::kReady)
    return std::nullopt;
  if (!s.ever_classified) {
    s.ever_classified = true;
    ++tracks_classified_;
  }
  Track& tr = s.public_part;
  tr.belief = FilterBodyBelief(tr.belief,
                               s.classifier.probabilities(),
                               tr.classified_s ? t_s - *tr.classified_s : 0.0,
                               options_.switch_rate_hz,
                               options_.evidence_exponent);
  tr.classified_s = t_s;
  ++tr.windows;
  ++windows_;
  return s.public_part.belief;
}

const TrackBehaviors::Track* TrackBehaviors::Find(int track_id) const {
  const auto it = tracks_.find(track_id);
  return it == tracks_.end() ? nullptr : &it->second.public_part;
}

std::optional<perception::LmaInterval> TrackBehaviors::HandInterval(int track_id,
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

void TrackBehaviors::Forget(double t_s, double keep_s) {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (it->second.public_part.last_seen_s < t_s - keep_s)
      it = tracks_.erase(it);
    else
      ++it;
  }
}

}  // namespace bcm::pipeline
