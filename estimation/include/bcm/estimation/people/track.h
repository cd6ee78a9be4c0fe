// One person's estimated state at one time: the estimator's live output
// (Slammot::tracks(), Slammot::CurrentPeople()) and one row of the full
// tracks CSV that `bcm smooth` writes (bcm/evaluation/mot/track_csv.h).
//
//   for (const bcm::estimation::TrackState& s : slammot.CurrentPeople())
//     std::cout << s.id << " at " << s.p_map.transpose() << "\n";
#ifndef BCM_ESTIMATION_PEOPLE_TRACK_H_
#define BCM_ESTIMATION_PEOPLE_TRACK_H_

#include <Eigen/Core>

#include "bcm/perception/behavior.h"

namespace bcm::estimation {

// One person's state at time t.
struct TrackState {
  double t = 0.0;                                                // s
  int id = 0;                                                    // track id
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();               // position, map frame (m)
  Eigen::Vector2d v_map = Eigen::Vector2d::Zero();               // velocity, map frame (m/s)
  Eigen::Matrix2d covariance_map = Eigen::Matrix2d::Identity();  // position covariance (m^2)
  // P(stand), P(sit), P(pick up): each in [0, 1], summing to 1 within 1e-3.
  perception::BodyProbabilities body_probabilities{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_PEOPLE_TRACK_H_
