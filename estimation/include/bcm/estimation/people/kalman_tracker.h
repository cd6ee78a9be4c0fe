// The baseline people tracker the SLAMMOT smoother is compared against:
// one constant-velocity Kalman filter per person in the map
// plane and global nearest-neighbour association, as SORT does (Bewley et
// al. 2016) but in the ground plane instead of the image. The association,
// gating and track life cycle are TrackManager's (track_manager.h); this
// class owns only the filters. It takes detections already in the map frame
// (ToMapFrame) and does not touch the robot pose.
//
//   KalmanPeopleTracker tracker;
//   for (each laser time t) {
//     std::vector<MapDetection> detections = ...;  // ToMapFrame(d, T_map_base, cov)
//     for (const auto& s : tracker.Step(t, detections)) {
//       // s.id, s.x = (x, y, vx, vy) in the map frame, s.P its covariance
//     }
//   }
//   tracker.manager().summary().BriefReport();
//
// Model (per axis, state (p, v)): continuous white-noise acceleration with
// power spectral density q = acceleration_sd_mps2^2 * (1 s) (m^2/s^3):
//   F(dt) = [1 dt; 0 1],  Q(dt) = q [dt^3/3 dt^2/2; dt^2/2 dt]
// (Bar-Shalom, Li, Kirubarajan 2001, sec. 6.2.2); the velocity's standard
// deviation grows by acceleration_sd_mps2 per sqrt(s). Measurement: the
// detection's map position, z = H x + r, H = [I_2 0], r ~ N(0, covariance_map);
// update in Joseph form. A track is born at its detection with zero velocity
// and velocity standard deviation initial_velocity_sd_mps.
#ifndef BCM_ESTIMATION_PEOPLE_KALMAN_TRACKER_H_
#define BCM_ESTIMATION_PEOPLE_KALMAN_TRACKER_H_

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/people/track_manager.h"

namespace bcm::estimation {

// F(dt) of the state (x, y, vx, vy). dt_s >= 0.
Eigen::Matrix4d ConstantVelocityTransition(double dt_s);
// Q(dt) of the state (x, y, vx, vy) for white-noise acceleration with
// q = acceleration_sd_mps2^2 (m^2/s^3) on each axis, independent axes.
Eigen::Matrix4d ConstantVelocityProcessNoise(double dt_s, double acceleration_sd_mps2);

class KalmanPeopleTracker {
 public:
  struct Options {
    // Association and life cycle.
    TrackManager::Options manager;
    // White-noise acceleration (see above), m/s^2 per sqrt(Hz). > 0.
    double acceleration_sd_mps2 = 0.5;
    // Velocity standard deviation of a newborn track (m/s). > 0.
    double initial_velocity_sd_mps = 1.0;
    // Step returns the tracks seen at the step (kConfirmed) and the
    // confirmed tracks coasting for at most this long (s); 0 returns only
    // the tracks seen at the step. In [0, manager.confirmed_max_coast_s].
    double report_coasting_max_s = 0.3;

    bool IsValid(std::string* why) const;
  };

  struct TrackState {
    int id = -1;
    TrackStatus status = TrackStatus::kTentative;
    double t = 0.0;                               // s
    Eigen::Vector4d x = Eigen::Vector4d::Zero();  // (x, y, vx, vy), map frame, m and m/s
    Eigen::Matrix4d P = Eigen::Matrix4d::Zero();  // covariance of x
  };

  KalmanPeopleTracker();
  // Throws std::invalid_argument if the options are invalid.
  explicit KalmanPeopleTracker(const Options& options);

  // Predicts all tracks to t, associates (TrackManager::Step), updates the
  // matched tracks, starts the born ones, drops the dead ones. Returns the
  // confirmed tracks' states at t (kConfirmed, and kCoasting unseen for at
  // most report_coasting_max_s), by increasing id. Throws InputError for a
  // non-finite t or a t before the previous step's, before any change;
  // invalid detections are rejected and counted by the manager.
  std::vector<TrackState> Step(double t, const std::vector<MapDetection>& detections);

  // Every live track (tentative ones included) at the last step's time, by
  // increasing id.
  std::vector<TrackState> LiveTracks() const;
  const TrackManager& manager() const { return manager_; }
  const Options& options() const { return options_; }

 private:
  struct Filter {
    double t = 0.0;
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  };

  Options options_;
  TrackManager manager_;
  std::map<int, Filter> filters_;  // by track id, exactly the manager's live tracks
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_PEOPLE_KALMAN_TRACKER_H_
