// A tracked person as the policy sees it: one person at one time, in the map
// frame, with the body-behavior probabilities of its latest interval. A plain
// struct, so the policy is testable without the tracker; the caller converts
// the SLAMMOT tracks (estimation) and perception's body behavior into it.
//
// Pipeline: SLAMMOT track + body behavior (GRU-DHN) -> TrackedPerson ->
// PolicyGeometry (geometry.h) and Policy (policy.h).
//
//   bcm::policy::TrackedPerson person;
//   person.id = 7;
//   person.t_s = 12.0;
//   person.p_map = {4.0, 3.0};
//   person.body_probabilities = {0.9, 0.05, 0.05};  // stand, sit, pick up
//   bcm::policy::ValidateTrackedPerson(person, "Policy::Tick people[0]");
#ifndef BCM_POLICY_TRACKED_PERSON_H_
#define BCM_POLICY_TRACKED_PERSON_H_

#include <string>

#include <Eigen/Core>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/perception/behavior.h"

namespace bcm::policy {

struct TrackedPerson {
  int id = 0;                                       // track id; >= 0, unique per tick
  double t_s = 0.0;                                 // time of the estimate; finite
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();  // position (m); finite
  Eigen::Matrix2d covariance_map = 0.01 * Eigen::Matrix2d::Identity();  // symmetric PSD, finite
  Eigen::Vector2d v_map_mps = Eigen::Vector2d::Zero();                  // velocity (m/s); finite
  perception::BodyProbabilities body_probabilities{1.0, 0.0, 0.0};  // stand, sit, pick up; sum 1
  // The camera has seen a person at this track (a skeleton was associated
  // with it). A laser-only track may be a ghost of the static map: the
  // policy approaches it but speaks only once the camera has seen someone
  // there (Policy::Options::confirm_timeout_s).
  bool seen_by_camera = true;
};

// Throws InputError naming `where`, the field, the value and the rule for a
// negative id, a non-finite time, position or velocity, a covariance that is
// not finite, symmetric (1e-9 relative) and positive semi-definite, or
// probabilities outside [0, 1] or not summing to 1 within 1e-6.
void ValidateTrackedPerson(const TrackedPerson& person, const std::string& where);

// The behavior with the largest probability (the first one on ties).
perception::BodyBehavior MostLikelyBehavior(const TrackedPerson& person);

// The standard deviation along the covariance's major axis (m).
double MajorSigma(const TrackedPerson& person);

}  // namespace bcm::policy

#endif  // BCM_POLICY_TRACKED_PERSON_H_
