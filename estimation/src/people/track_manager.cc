#include "bcm/estimation/people/track_manager.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/people/assignment.h"

#include "internal/covariance_2d.h"

namespace bcm::estimation {

std::string_view ToString(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTentative:
      return "tentative";
    case TrackStatus::kConfirmed:
      return "confirmed";
    case TrackStatus::kCoasting:
      return "coasting";
    case TrackStatus::kDead:
      return "dead";
  }
  return "unknown";
}

TrackStatus TrackStatusFromString(std::string_view name) {
  for (TrackStatus s : {TrackStatus::kTentative,
                        TrackStatus::kConfirmed,
                        TrackStatus::kCoasting,
                        TrackStatus::kDead}) {
    if (ToString(s) == name) return s;
  }
  throw InputError("TrackStatusFromString: '" + std::string(name) +
                   "' is not a track status (tentative, confirmed, coasting, dead)");
}

namespace {

// Smallest eigenvalue of a symmetric 2x2 matrix.
double MinEigenvalue(const Eigen::Matrix2d& m) {
  const double mean = 0.5 * (m(0, 0) + m(1, 1));
  const double half_diff = 0.5 * (m(0, 0) - m(1, 1));
  const double off = 0.5 * (m(0, 1) + m(1, 0));
  return mean - std::hypot(half_diff, off);
}

std::string MatrixString(const Eigen::Matrix2d& m) {
  std::ostringstream out;
  out << "[" << m(0, 0) << ", " << m(0, 1) << "; " << m(1, 0) << ", " << m(1, 1) << "]";
  return out.str();
}

// Optimal assignment of a gated cost matrix (kForbidden outside the gates),
// solved separately on each connected component of the bipartite graph of
// allowed pairs: the optimum (most pairs, then least cost) decomposes over
// components, and the O(n^3) solver then only sees people that compete for
// the same detections.
//
// A finite miss_cost changes the objective to "least summed cost, a row
// left unassigned costing miss_cost": each component's matrix gets one
// dummy column per row at that cost, so that every row is assigned (to a
// detection or a dummy) and the solver's cardinality rule no longer forces
// pairs. A pair is then taken only where it lowers the total, so two
// near-gate matches do not outvote one close match (a swap between close
// people). kForbidden: most pairs first.
std::vector<int> AssignByComponents(const Eigen::MatrixXd& cost, double miss_cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  std::vector<int> parent(rows + cols);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  };
  bool any = false;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (std::isfinite(cost(r, c))) {
        any = true;
        const int a = find(r), b = find(rows + c);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  if (!any) return result;
  // Members of each component, in increasing order (deterministic).
  std::map<int, std::pair<std::vector<int>, std::vector<int>>> components;
  for (int r = 0; r < rows; ++r) components[find(r)].first.push_back(r);
  for (int c = 0; c < cols; ++c) components[find(rows + c)].second.push_back(c);
  for (const auto& [root, members] : components) {
    const auto& [rs, cs] = members;
    if (rs.empty() || cs.empty()) continue;
    const std::size_t dummies = std::isfinite(miss_cost) ? rs.size() : 0;
    Eigen::MatrixXd sub(rs.size(), cs.size() + dummies);
    for (std::size_t i = 0; i < rs.size(); ++i) {
      for (std::size_t j = 0; j < cs.size(); ++j) sub(i, j) = cost(rs[i], cs[j]);
    }
    if (dummies > 0) sub.rightCols(dummies).setConstant(miss_cost);
    const std::vector<int> col = SolveAssignment(sub);
    for (std::size_t i = 0; i < rs.size(); ++i) {
      if (col[i] >= 0 && col[i] < static_cast<int>(cs.size())) result[rs[i]] = cs[col[i]];
    }
  }
  return result;
}

}  // namespace

bool TrackManager::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Positive("gate_chi2", gate_chi2);
  check.Positive("max_gate_distance_m", max_gate_distance_m);
  check.AtLeast("confirm_hits", confirm_hits, 1);
  check.AtLeast("evidence_confirm_hits", evidence_confirm_hits, 1);
  check.NonNegative("confirm_window_s", confirm_window_s);
  check.NonNegative("tentative_max_coast_s", tentative_max_coast_s);
  check.Rule(
      confirmed_max_coast_s >= tentative_max_coast_s && std::isfinite(confirmed_max_coast_s),
      "confirmed_max_coast_s",
      confirmed_max_coast_s,
      "must be finite and >= tentative_max_coast_s (" + FormatNumber(tentative_max_coast_s) + ")");
  check.Positive("reacquire_min_s", reacquire_min_s);
  check.NonNegative("reacquire_gate_m", reacquire_gate_m);
  check.InRange("min_birth_confidence", min_birth_confidence, 0.0, 1.0, "[0, 1]");
  check.NonNegative("birth_exclusion_m", birth_exclusion_m);
  check.AtLeast("max_tracks", max_tracks, 1);
  check.Positive("max_detection_range_m", max_detection_range_m);
  check.NonNegative("max_detection_time_offset_s", max_detection_time_offset_s);
  return check.ok();
}

std::string TrackManager::Summary::BriefReport() const {
  std::ostringstream out;
  out << steps << " steps, " << detections << " detections: " << matches << " matches, " << births
      << " births, " << confirmations << " confirmations (" << evidence_confirmations
      << " on person evidence), deaths " << deaths << " confirmed + " << tentative_deaths
      << " tentative, " << coasting_steps << " coasting steps, " << reacquisitions
      << " reacquisitions; " << unmatched
      << " unmatched (births refused: " << refused_births_max_tracks << " max_tracks, "
      << refused_births_low_confidence << " low confidence, " << refused_births_camera
      << " camera, " << refused_births_exclusion << " exclusion); " << rejected_detections
      << " rejected";
  if (!rejections_by_reason.empty()) {
    out << " (";
    bool first = true;
    for (const auto& [reason, count] : rejections_by_reason) {
      out << (first ? "" : ", ") << reason << " " << count;
      first = false;
    }
    out << ")";
  }
  out << "; at most " << max_live_tracks << " live tracks";
  return out.str();
}

TrackManager::TrackManager() : TrackManager(Options()) {}

TrackManager::TrackManager(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "TrackManager::Options: ");
}

std::vector<TrackInfo> TrackManager::LiveTracks() const {
  std::vector<TrackInfo> out;
  out.reserve(live_.size());
  for (const Record& r : live_) out.push_back(r.info);
  return out;
}

void TrackManager::AddPersonEvidence(int id, double t) {
  if (!std::isfinite(t)) {
    throw InputError("TrackManager::AddPersonEvidence: t = " + std::to_string(t) +
                     " is not finite");
  }
  auto it = std::lower_bound(
      live_.begin(), live_.end(), id, [](const Record& r, int v) { return r.info.id < v; });
  if (it == live_.end() || it->info.id != id) {
    throw InputError("TrackManager::AddPersonEvidence: track id " + std::to_string(id) +
                     " is not a live track");
  }
  TrackInfo& info = it->info;
  info.person_evidence = true;
  if (info.status != TrackStatus::kTentative) return;
  const auto recent = std::count_if(it->hit_times.begin(), it->hit_times.end(), [&](double h) {
    return std::abs(t - h) <= options_.confirm_window_s;
  });
  if (recent >= options_.evidence_confirm_hits) {
    info.status = TrackStatus::kConfirmed;
    info.ever_confirmed = true;
    info.confirmed_t = t;
    ++summary_.confirmations;
    if (recent < options_.confirm_hits) ++summary_.evidence_confirmations;
  }
}

std::optional<TrackInfo> TrackManager::Track(int id) const {
  auto it = std::lower_bound(
      live_.begin(), live_.end(), id, [](const Record& r, int v) { return r.info.id < v; });
  if (it != live_.end() && it->info.id == id) return it->info;
  for (const TrackInfo& info : died_last_step_) {
    if (info.id == id) return info;
  }
  return std::nullopt;
}

std::vector<const TrackPrediction*> TrackManager::CheckPredictions(
    double t, const std::vector<TrackPrediction>& predictions) const {
  if (!std::isfinite(t)) {
    throw InputError("TrackManager::Step: t = " + std::to_string(t) + " is not finite");
  }
  if (last_t_ && t < *last_t_) {
    std::ostringstream out;
    out.precision(17);
    out << "TrackManager::Step: t = " << t << " is before the previous step's t = " << *last_t_
        << "; time must not go backwards";
    throw InputError(out.str());
  }
  const std::size_t n_live = live_.size();
  // prediction_of[k]: the prediction of live_[k].
  std::vector<const TrackPrediction*> prediction_of(n_live, nullptr);
  for (const TrackPrediction& p : predictions) {
    auto it = std::lower_bound(
        live_.begin(), live_.end(), p.id, [](const Record& r, int v) { return r.info.id < v; });
    if (it == live_.end() || it->info.id != p.id) {
      throw InputError("TrackManager::Step: prediction for track id " + std::to_string(p.id) +
                       ", which is not a live track");
    }
    const std::size_t k = static_cast<std::size_t>(it - live_.begin());
    if (prediction_of[k] != nullptr) {
      throw InputError("TrackManager::Step: two predictions for track id " + std::to_string(p.id) +
                       "; each live track needs exactly one");
    }
    if (!p.p_map.allFinite()) {
      std::ostringstream out;
      out << "TrackManager::Step: prediction for track id " << p.id << ": p_map = (" << p.p_map.x()
          << ", " << p.p_map.y() << ") is not finite";
      throw InputError(out.str());
    }
    if (!p.covariance_map.allFinite() || !internal::IsSymmetric2x2(p.covariance_map) ||
        MinEigenvalue(p.covariance_map) < -1e-12 * (1.0 + p.covariance_map.cwiseAbs().maxCoeff())) {
      throw InputError("TrackManager::Step: prediction for track id " + std::to_string(p.id) +
                       ": covariance_map = " + MatrixString(p.covariance_map) +
                       " is not finite, symmetric, positive semidefinite");
    }
    prediction_of[k] = &p;
  }
  for (std::size_t k = 0; k < n_live; ++k) {
    if (prediction_of[k] == nullptr) {
      throw InputError("TrackManager::Step: no prediction for live track id " +
                       std::to_string(live_[k].info.id) +
                       "; predictions must hold exactly the live tracks");
    }
  }
  return prediction_of;
}

std::vector<int> TrackManager::ValidDetections(
    double t,
    const std::vector<MapDetection>& detections,
    AssociationResult* result,
    std::vector<std::pair<int, std::string>>* rejected_reason_key) const {
  const Options& o = options_;
  const int n_det = static_cast<int>(detections.size());
  std::vector<int> valid;  // indices of valid detections
  for (int j = 0; j < n_det; ++j) {
    const MapDetection& d = detections[j];
    std::string why = ValidateDetection(d.detection);
    std::string key;
    if (!why.empty()) {
      key = "invalid_detection";
    } else if (!d.p_map.allFinite()) {
      key = "invalid_map_position";
      std::ostringstream out;
      out << "p_map = (" << d.p_map.x() << ", " << d.p_map.y() << ") is not finite";
      why = out.str();
    } else if (!d.covariance_map.allFinite() || !internal::IsSymmetric2x2(d.covariance_map) ||
               !(MinEigenvalue(d.covariance_map) > 0.0)) {
      key = "invalid_map_covariance";
      why = "covariance_map = " + MatrixString(d.covariance_map) +
            " is not symmetric positive definite";
    } else if (d.detection.p_base.norm() > o.max_detection_range_m) {
      key = "out_of_range";
      std::ostringstream out;
      out << "range " << d.detection.p_base.norm() << " m exceeds max_detection_range_m "
          << o.max_detection_range_m;
      why = out.str();
    } else if (std::abs(d.detection.t - t) > o.max_detection_time_offset_s) {
      key = "time_offset";
      std::ostringstream out;
      out.precision(17);
      out << "detection t = " << d.detection.t << " is more than max_detection_time_offset_s "
          << o.max_detection_time_offset_s << " from the step's t = " << t;
      why = out.str();
    }
    if (key.empty()) {
      valid.push_back(j);
    } else {
      result->rejected_detections.emplace_back(j, why);
      rejected_reason_key->emplace_back(j, key);
    }
  }
  return valid;
}

void TrackManager::GateCosts(const std::vector<MapDetection>& detections,
                             StepAssociation* a) const {
  const Options& o = options_;
  const std::size_t n_live = live_.size();
  const int n_valid = static_cast<int>(a->valid.size());
  a->cost = Eigen::MatrixXd::Constant(n_live, n_valid, kForbidden);
  for (std::size_t k = 0; k < n_live; ++k) {
    const TrackPrediction& p = *a->prediction_of[k];
    for (int v = 0; v < n_valid; ++v) {
      const MapDetection& d = detections[a->valid[v]];
      const Eigen::Vector2d e = d.p_map - p.p_map;
      if (!(e.norm() <= o.max_gate_distance_m)) continue;
      const Eigen::Matrix2d S = p.covariance_map + d.covariance_map;
      const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
      BCM_CHECK(det > 0.0,
                "S = P_pred + R_det of track " << p.id << " and detection " << a->valid[v]
                                               << " is not positive definite");
      // e^T S^-1 e with the 2x2 inverse written out.
      const double d2 = (S(1, 1) * e.x() * e.x() - (S(0, 1) + S(1, 0)) * e.x() * e.y() +
                         S(0, 0) * e.y() * e.y()) /
                        det;
      if (d2 <= o.gate_chi2) a->cost(k, v) = d2;
    }
  }
}

void TrackManager::AssignCascade(StepAssociation* a) const {
  const Options& o = options_;
  const std::size_t n_live = live_.size();
  const int n_valid = static_cast<int>(a->valid.size());
  a->match_of_track.assign(n_live, -1);
  a->detection_taken.assign(n_valid, 0);
  for (int stage = 0; stage < 2; ++stage) {
    std::vector<int> rows;
    for (std::size_t k = 0; k < n_live; ++k) {
      const bool tentative = live_[k].info.status == TrackStatus::kTentative;
      if (tentative == (stage == 1)) rows.push_back(static_cast<int>(k));
    }
    std::vector<int> cols;
    for (int v = 0; v < n_valid; ++v) {
      if (!a->detection_taken[v]) cols.push_back(v);
    }
    if (rows.empty() || cols.empty()) continue;
    Eigen::MatrixXd sub(rows.size(), cols.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (std::size_t j = 0; j < cols.size(); ++j) sub(i, j) = a->cost(rows[i], cols[j]);
    }
    const std::vector<int> col = AssignByComponents(
        sub, o.assignment == Options::Assignment::kGateCost ? o.gate_chi2 : kForbidden);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (col[i] < 0) continue;
      a->match_of_track[rows[i]] = cols[col[i]];
      a->detection_taken[cols[col[i]]] = 1;
    }
  }
}

void TrackManager::Reacquire(const std::vector<MapDetection>& detections,
                             StepAssociation* a) const {
  const Options& o = options_;
  const std::size_t n_live = live_.size();
  const int n_valid = static_cast<int>(a->valid.size());
  a->match_cost.assign(n_live, 0.0);
  for (std::size_t k = 0; k < n_live; ++k) {
    if (a->match_of_track[k] >= 0) a->match_cost[k] = a->cost(k, a->match_of_track[k]);
  }
  if (!(o.reacquire_gate_m > 0.0)) return;
  std::vector<int> rows, cols;
  for (std::size_t k = 0; k < n_live; ++k) {
    if (a->match_of_track[k] < 0 && live_[k].info.status == TrackStatus::kCoasting) {
      rows.push_back(static_cast<int>(k));
    }
  }
  for (int v = 0; v < n_valid; ++v) {
    if (!a->detection_taken[v]) cols.push_back(v);
  }
  if (rows.empty() || cols.empty()) return;
  Eigen::MatrixXd sub = Eigen::MatrixXd::Constant(rows.size(), cols.size(), kForbidden);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < cols.size(); ++j) {
      const double dist =
          (detections[a->valid[cols[j]]].p_map - a->prediction_of[rows[i]]->p_map).norm();
      if (dist <= o.reacquire_gate_m) sub(i, j) = dist * dist;
    }
  }
  const std::vector<int> col = AssignByComponents(sub, kForbidden);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (col[i] < 0) continue;
    const int k = rows[i], v = cols[col[i]];
    a->match_of_track[k] = v;
    a->detection_taken[v] = 1;
    const MapDetection& d = detections[a->valid[v]];
    const Eigen::Vector2d e = d.p_map - a->prediction_of[k]->p_map;
    const Eigen::Matrix2d S = a->prediction_of[k]->covariance_map + d.covariance_map;
    a->match_cost[k] = e.dot(S.ldlt().solve(e));
  }
}

void TrackManager::DecideLiveTracks(double t,
                                    const std::vector<MapDetection>& detections,
                                    const StepAssociation& a,
                                    Summary* summary,
                                    AssociationResult* result,
                                    std::vector<Record>* next_live,
                                    std::vector<TrackInfo>* died) const {
  const Options& o = options_;
  const std::size_t n_live = live_.size();
  for (std::size_t k = 0; k < n_live; ++k) {
    Record r = live_[k];
    TrackInfo& info = r.info;
    if (a.match_of_track[k] >= 0) {
      const int j = a.valid[a.match_of_track[k]];
      result->matches.emplace_back(info.id, j);
      result->match_d2.push_back(a.match_cost[k]);
      ++summary->matches;
      if (info.ever_confirmed && t - info.last_seen_t >= o.reacquire_min_s) {
        ++summary->reacquisitions;
      }
      info.last_seen_t = t;
      info.misses = 0;
      ++info.hits;
      if (detections[j].person_evidence) info.person_evidence = true;
      r.hit_times.push_back(t);
      r.hit_times.erase(std::remove_if(r.hit_times.begin(),
                                       r.hit_times.end(),
                                       [&](double h) { return t - h > o.confirm_window_s; }),
                        r.hit_times.end());
      if (info.status == TrackStatus::kTentative) {
        const int recent = static_cast<int>(r.hit_times.size());
        if (recent >= o.confirm_hits ||
            (info.person_evidence && recent >= o.evidence_confirm_hits)) {
          info.status = TrackStatus::kConfirmed;
          info.ever_confirmed = true;
          info.confirmed_t = t;
          ++summary->confirmations;
          if (recent < o.confirm_hits) ++summary->evidence_confirmations;
        }
      } else {
        info.status = TrackStatus::kConfirmed;
      }
      next_live->push_back(std::move(r));
      continue;
    }
    if (t > info.last_seen_t) ++info.misses;
    const double unseen_s = t - info.last_seen_t;
    if (info.status == TrackStatus::kTentative) {
      if (unseen_s > o.tentative_max_coast_s) {
        info.status = TrackStatus::kDead;
        ++summary->tentative_deaths;
        result->deaths.push_back(info.id);
        died->push_back(info);
        continue;
      }
    } else {
      // Person evidence speeds up the confirmation (reporting), not the
      // persistence: until a track has confirm_hits hits in all, it dies
      // unseen as soon as a tentative one would (a split or ghost detection
      // confirmed on evidence does not coast for seconds).
      const double max_coast_s =
          info.hits < o.confirm_hits ? o.tentative_max_coast_s : o.confirmed_max_coast_s;
      if (unseen_s > max_coast_s) {
        info.status = TrackStatus::kDead;
        ++summary->deaths;
        result->deaths.push_back(info.id);
        died->push_back(info);
        continue;
      }
      info.status = TrackStatus::kCoasting;
      ++summary->coasting_steps;
    }
    next_live->push_back(std::move(r));
  }
}

int TrackManager::BirthTracks(double t,
                              const std::vector<TrackPrediction>& predictions,
                              const std::vector<MapDetection>& detections,
                              const StepAssociation& a,
                              Summary* summary,
                              AssociationResult* result,
                              std::vector<Record>* next_live) const {
  const Options& o = options_;
  const int n_valid = static_cast<int>(a.valid.size());
  std::vector<int> unmatched;  // indices into `valid`
  for (int v = 0; v < n_valid; ++v) {
    if (!a.detection_taken[v]) unmatched.push_back(v);
  }
  std::stable_sort(unmatched.begin(), unmatched.end(), [&](int x, int y) {
    return detections[a.valid[x]].detection.confidence >
           detections[a.valid[y]].detection.confidence;
  });
  std::vector<Eigen::Vector2d> born_at;
  int next_id = next_id_;
  const double exclusion2 = o.birth_exclusion_m * o.birth_exclusion_m;
  for (int v : unmatched) {
    const int j = a.valid[v];
    const MapDetection& d = detections[j];
    bool refused = true;
    if (d.detection.confidence < o.min_birth_confidence) {
      ++summary->refused_births_low_confidence;
    } else if (d.detection.source == DetectionSource::kCamera && !o.allow_camera_births) {
      ++summary->refused_births_camera;
    } else if (std::any_of(predictions.begin(),
                           predictions.end(),
                           [&](const TrackPrediction& p) {
                             return (p.p_map - d.p_map).squaredNorm() < exclusion2;
                           }) ||
               std::any_of(born_at.begin(), born_at.end(), [&](const Eigen::Vector2d& b) {
                 return (b - d.p_map).squaredNorm() < exclusion2;
               })) {
      ++summary->refused_births_exclusion;
    } else if (static_cast<int>(next_live->size()) >= o.max_tracks) {
      ++summary->refused_births_max_tracks;
    } else {
      refused = false;
    }
    if (refused) {
      ++summary->unmatched;
      result->unmatched_detections.push_back(j);
      continue;
    }
    Record r;
    r.info.id = next_id++;
    r.info.status = TrackStatus::kTentative;
    r.info.born_t = t;
    r.info.last_seen_t = t;
    r.info.hits = 1;
    r.info.person_evidence = d.person_evidence;
    r.hit_times.push_back(t);
    if (o.confirm_hits <= 1 || (r.info.person_evidence && o.evidence_confirm_hits <= 1)) {
      r.info.status = TrackStatus::kConfirmed;
      r.info.ever_confirmed = true;
      r.info.confirmed_t = t;
      ++summary->confirmations;
      if (o.confirm_hits > 1) ++summary->evidence_confirmations;
    }
    ++summary->births;
    result->births.emplace_back(r.info.id, j);
    born_at.push_back(d.p_map);
    next_live->push_back(std::move(r));
  }
  return next_id;
}

AssociationResult TrackManager::Step(double t,
                                     const std::vector<TrackPrediction>& predictions,
                                     const std::vector<MapDetection>& detections) {
  // Input checks (throw before any change).
  StepAssociation a;
  a.prediction_of = CheckPredictions(t, predictions);

  AssociationResult result;
  // Detections: valid or rejected (counted).
  std::vector<std::pair<int, std::string>> rejected_reason_key;
  a.valid = ValidDetections(t, detections, &result, &rejected_reason_key);
  // Gated costs: squared Mahalanobis distance, S = P_pred + R_det.
  GateCosts(detections, &a);
  // Two-stage cascade: confirmed tracks first, then tentative ones.
  AssignCascade(&a);
  // Stage 3: coasting tracks against the detections left, Euclidean.
  Reacquire(detections, &a);

  // Decisions for the live tracks and births (computed on copies,
  // committed below).
  Summary summary = summary_;
  summary.steps += 1;
  summary.detections += detections.size();
  for (const auto& [index, key] : rejected_reason_key) {
    ++summary.rejected_detections;
    ++summary.rejections_by_reason[key];
  }
  std::vector<Record> next_live;
  next_live.reserve(live_.size() + 8);
  std::vector<TrackInfo> died;
  DecideLiveTracks(t, detections, a, &summary, &result, &next_live, &died);
  // Births from the unmatched valid detections, most confident first.
  const int next_id = BirthTracks(t, predictions, detections, a, &summary, &result, &next_live);
  std::sort(result.unmatched_detections.begin(), result.unmatched_detections.end());
  summary.max_live_tracks = std::max(summary.max_live_tracks, next_live.size());

  // Commit.
  live_ = std::move(next_live);
  died_last_step_ = std::move(died);
  summary_ = std::move(summary);
  next_id_ = next_id;
  last_t_ = t;
  return result;
}

MapDetection ToMapFrame(const PersonDetection& d,
                        const Pose2& T_map_base,
                        const Eigen::Matrix3d& robot_covariance) {
  if (!T_map_base.IsFinite()) {
    std::ostringstream out;
    out << "ToMapFrame: T_map_base = (" << T_map_base.x() << ", " << T_map_base.y() << ", "
        << T_map_base.theta() << ") is not finite";
    throw InputError(out.str());
  }
  const double scale = 1.0 + robot_covariance.cwiseAbs().maxCoeff();
  if (!robot_covariance.allFinite() ||
      (robot_covariance - robot_covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw InputError("ToMapFrame: robot_covariance is not finite and symmetric");
  }
  Eigen::Matrix3d sym = 0.5 * (robot_covariance + robot_covariance.transpose());
  const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sym, Eigen::EigenvaluesOnly)
                             .eigenvalues()
                             .minCoeff();
  if (min_eig < -1e-12 * scale) {
    std::ostringstream out;
    out << "ToMapFrame: robot_covariance has eigenvalue " << min_eig
        << "; it must be positive semidefinite";
    throw InputError(out.str());
  }
  const Eigen::Matrix2d R = T_map_base.rotation();
  MapDetection m;
  m.detection = d;
  m.p_map = T_map_base * d.p_base;
  Eigen::Matrix<double, 2, 3> J_pmap_pose;
  J_pmap_pose.leftCols<2>().setIdentity();
  J_pmap_pose.col(2) = R * Eigen::Vector2d(-d.p_base.y(), d.p_base.x());
  m.covariance_map =
      R * d.covariance_base * R.transpose() + J_pmap_pose * sym * J_pmap_pose.transpose();
  m.covariance_map = 0.5 * (m.covariance_map + m.covariance_map.transpose()).eval();
  return m;
}

}  // namespace bcm::estimation
