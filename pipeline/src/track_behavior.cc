#include "bcm/pipeline/track_behavior.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/format.h"

namespace bcm::pipeline {
namespace {

constexpr int kK = perception::kNumBodyBehaviors;

std::string Join(const std::vector<std::string>& names) {
  std::ostringstream os;
  for (std::size_t i = 0; i < names.size(); ++i) os << (i ? ", " : "") << names[i];
  return os.str();
}

// A window's evidence for behavior k (see the header comment).
double Evidence(double q_k, double evidence_exponent) {
  return std::pow(std::max(q_k, 1e-12), evidence_exponent);
}

// "(a, b, c)" with every digit.
std::string Triple(const perception::BodyProbabilities& v) {
  return "(" + FormatNumber(v[0], 17) + ", " + FormatNumber(v[1], 17) + ", " +
         FormatNumber(v[2], 17) + ")";
}

// Throws InputError naming windows[i] and its bad field.
void CheckWindow(const BodyWindow& w, std::size_t i) {
  const std::string where = "SmoothBodyBeliefs: windows[" + std::to_string(i) + "]";
  if (!std::isfinite(w.t_s))
    throw InputError(where + ".t_s = " + FormatNumber(w.t_s, 17) + " must be finite");
  if (!(std::isfinite(w.dt_s) && w.dt_s >= 0))
    throw InputError(where + ".dt_s = " + FormatNumber(w.dt_s, 17) + " must be finite and >= 0");
  double sum = 0.0;
  bool ok = true;
  for (double v : w.q) {
    ok = ok && std::isfinite(v) && v >= 0;
    sum += v;
  }
  if (!ok || !(sum > 0))
    throw InputError(where + ".q = " + Triple(w.q) + " must be finite, >= 0 and not all 0");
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
    b[k] = predicted * Evidence(q[k], evidence_exponent);
    sum += b[k];
  }
  for (int k = 0; k < kK; ++k) b[k] /= sum;
  return b;
}

std::vector<BodyBeliefStep> SmoothBodyBeliefs(const std::vector<BodyWindow>& windows,
                                              double switch_rate_hz,
                                              double evidence_exponent) {
  TrackBehaviors::Options o;
  o.switch_rate_hz = switch_rate_hz;
  o.evidence_exponent = evidence_exponent;
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("SmoothBodyBeliefs: " + why);
  for (std::size_t i = 0; i < windows.size(); ++i) CheckWindow(windows[i], i);
  const std::size_t n = windows.size();
  std::vector<BodyBeliefStep> out(n);
  // Forward: the filter, restarting at each segment's first window.
  const perception::BodyProbabilities uniform{1.0 / kK, 1.0 / kK, 1.0 / kK};
  for (std::size_t t = 0; t < n; ++t) {
    const BodyWindow& w = windows[t];
    const bool restart = t == 0 || w.restart;
    Eigen::VectorXd q(kK);
    for (int k = 0; k < kK; ++k) q[k] = w.q[k];
    out[t].t_s = w.t_s;
    out[t].filtered = FilterBodyBelief(restart ? uniform : out[t - 1].filtered,
                                       q,
                                       restart ? 0.0 : w.dt_s,
                                       switch_rate_hz,
                                       evidence_exponent);
  }
  // Backward: beta of the window after t (normalised), within the segment.
  perception::BodyProbabilities beta{1.0, 1.0, 1.0};
  for (std::size_t t = n; t-- > 0;) {
    const bool segment_end = t + 1 == n || windows[t + 1].restart;
    if (segment_end) {
      beta = {1.0, 1.0, 1.0};
    } else {
      const BodyWindow& next = windows[t + 1];
      const double e = std::exp(-switch_rate_hz * next.dt_s);
      // m_j = L_t+1(j) beta_t+1(j); beta_t(i) = e m_i + (1 - e) / K sum_j m_j.
      perception::BodyProbabilities m{};
      double m_sum = 0.0;
      for (int j = 0; j < kK; ++j) {
        m[j] = Evidence(next.q[j], evidence_exponent) * beta[j];
        m_sum += m[j];
      }
      double beta_sum = 0.0;
      for (int i = 0; i < kK; ++i) {
        beta[i] = e * m[i] + (1.0 - e) / kK * m_sum;
        beta_sum += beta[i];
      }
      for (double& b : beta) b /= beta_sum;
    }
    double sum = 0.0;
    for (int k = 0; k < kK; ++k) {
      out[t].smoothed[k] = out[t].filtered[k] * beta[k];
      sum += out[t].smoothed[k];
    }
    for (double& s : out[t].smoothed) s /= sum;
  }
  return out;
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
  const Eigen::VectorXd& q = s.classifier.probabilities();
  const double dt_s = tr.classified_s ? t_s - *tr.classified_s : 0.0;
  tr.belief =
      FilterBodyBelief(tr.belief, q, dt_s, options_.switch_rate_hz, options_.evidence_exponent);
  if (options_.keep_history) {
    BodyWindow w;
    w.t_s = t_s;
    w.dt_s = dt_s;
    w.restart = !tr.classified_s.has_value();
    for (int k = 0; k < kK; ++k) w.q[k] = q[k];
    w.filtered = tr.belief;
    history_[track_id].push_back(w);
  }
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

const std::map<int, std::vector<BodyWindow>>& TrackBehaviors::history() const {
  if (!options_.keep_history)
    throw InputError("TrackBehaviors::history: Options::keep_history is false (no window kept)");
  return history_;
}

std::vector<BodyBeliefStep> TrackBehaviors::Smoothed(int track_id) const {
  const auto it = history().find(track_id);
  if (it == history_.end())
    throw InputError("TrackBehaviors::Smoothed: track " + std::to_string(track_id) +
                     " has no window classified");
  return SmoothBodyBeliefs(it->second, options_.switch_rate_hz, options_.evidence_exponent);
}

std::map<int, std::vector<BodyBeliefStep>> TrackBehaviors::Smoothed() const {
  std::map<int, std::vector<BodyBeliefStep>> out;
  for (const auto& [id, windows] : history())
    out.emplace(id,
                SmoothBodyBeliefs(windows, options_.switch_rate_hz, options_.evidence_exponent));
  return out;
}

}  // namespace bcm::pipeline
