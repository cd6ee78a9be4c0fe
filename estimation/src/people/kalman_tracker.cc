#include "bcm/estimation/people/kalman_tracker.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::estimation {

Eigen::Matrix4d ConstantVelocityTransition(double dt_s) {
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = dt_s;
  F(1, 3) = dt_s;
  return F;
}

Eigen::Matrix4d ConstantVelocityProcessNoise(double dt_s, double acceleration_sd_mps2) {
  const double q = acceleration_sd_mps2 * acceleration_sd_mps2;
  const double dt2 = dt_s * dt_s;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    Q(axis, axis) = q * dt2 * dt_s / 3.0;
    Q(axis, axis + 2) = q * dt2 / 2.0;
    Q(axis + 2, axis) = q * dt2 / 2.0;
    Q(axis + 2, axis + 2) = q * dt_s;
  }
  return Q;
}

bool KalmanPeopleTracker::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Nested(manager, "manager.");
  check.Positive("acceleration_sd_mps2", acceleration_sd_mps2);
  check.Positive("initial_velocity_sd_mps", initial_velocity_sd_mps);
  check.InRange(
      "report_coasting_max_s",
      report_coasting_max_s,
      0.0,
      manager.confirmed_max_coast_s,
      "[0, manager.confirmed_max_coast_s = " + FormatNumber(manager.confirmed_max_coast_s) + "]");
  return check.ok();
}

KalmanPeopleTracker::KalmanPeopleTracker() : KalmanPeopleTracker(Options()) {}

namespace {
const KalmanPeopleTracker::Options& Checked(const KalmanPeopleTracker::Options& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "KalmanPeopleTracker::Options: ");
  return options;
}
}  // namespace

KalmanPeopleTracker::KalmanPeopleTracker(const Options& options)
    : options_(Checked(options)), manager_(options.manager) {}

std::vector<KalmanPeopleTracker::TrackState> KalmanPeopleTracker::Step(
    double t, const std::vector<MapDetection>& detections) {
  if (!std::isfinite(t)) {
    throw InputError("KalmanPeopleTracker::Step: t = " + std::to_string(t) + " is not finite");
  }
  if (manager_.last_t() && t < *manager_.last_t()) {
    std::ostringstream out;
    out.precision(17);
    out << "KalmanPeopleTracker::Step: t = " << t
        << " is before the previous step's t = " << *manager_.last_t()
        << "; time must not go backwards";
    throw InputError(out.str());
  }
  // Predict every live track to t (on copies: nothing changes if the
  // manager throws).
  std::map<int, Filter> next;
  std::vector<TrackPrediction> predictions;
  predictions.reserve(filters_.size());
  for (const auto& [id, f] : filters_) {
    const double dt = t - f.t;
    const Eigen::Matrix4d F = ConstantVelocityTransition(dt);
    Filter p;
    p.t = t;
    p.x = F * f.x;
    p.P = F * f.P * F.transpose() + ConstantVelocityProcessNoise(dt, options_.acceleration_sd_mps2);
    p.P = 0.5 * (p.P + p.P.transpose()).eval();
    predictions.push_back({id, p.x.head<2>(), p.P.topLeftCorner<2, 2>()});
    next.emplace(id, std::move(p));
  }
  const AssociationResult r = manager_.Step(t, predictions, detections);

  // Update the matched tracks (Joseph form, which keeps P symmetric positive
  // definite under rounding).
  for (const auto& [id, j] : r.matches) {
    Filter& f = next.at(id);
    const MapDetection& d = detections[j];
    const Eigen::Matrix2d S = f.P.topLeftCorner<2, 2>() + d.covariance_map;
    const Eigen::Matrix<double, 4, 2> PHt = f.P.leftCols<2>();
    const Eigen::Matrix<double, 4, 2> K = S.llt().solve(PHt.transpose()).transpose();
    f.x += K * (d.p_map - f.x.head<2>());
    Eigen::Matrix4d I_KH = Eigen::Matrix4d::Identity();
    I_KH.leftCols<2>() -= K;
    f.P = I_KH * f.P * I_KH.transpose() + K * d.covariance_map * K.transpose();
    f.P = 0.5 * (f.P + f.P.transpose()).eval();
  }
  for (int id : r.deaths) next.erase(id);
  const double v_var = options_.initial_velocity_sd_mps * options_.initial_velocity_sd_mps;
  for (const auto& [id, j] : r.births) {
    const MapDetection& d = detections[j];
    Filter f;
    f.t = t;
    f.x << d.p_map, 0.0, 0.0;
    f.P.setZero();
    f.P.topLeftCorner<2, 2>() = d.covariance_map;
    f.P.bottomRightCorner<2, 2>() = v_var * Eigen::Matrix2d::Identity();
    next.emplace(id, std::move(f));
  }
  BCM_CHECK(next.size() == manager_.LiveTracks().size(),
            "filters (" << next.size() << ") and live tracks (" << manager_.LiveTracks().size()
                        << ") disagree");
  filters_ = std::move(next);

  std::vector<TrackState> out;
  for (const TrackInfo& info : manager_.LiveTracks()) {
    const bool seen = info.status == TrackStatus::kConfirmed;
    const bool coasting_short = info.status == TrackStatus::kCoasting &&
                                t - info.last_seen_t <= options_.report_coasting_max_s;
    if (!seen && !coasting_short) continue;
    const Filter& f = filters_.at(info.id);
    out.push_back({info.id, info.status, f.t, f.x, f.P});
  }
  return out;
}

std::vector<KalmanPeopleTracker::TrackState> KalmanPeopleTracker::LiveTracks() const {
  std::vector<TrackState> out;
  for (const TrackInfo& info : manager_.LiveTracks()) {
    const Filter& f = filters_.at(info.id);
    out.push_back({info.id, info.status, f.t, f.x, f.P});
  }
  return out;
}

}  // namespace bcm::estimation
