// A person candidate from one sensor at one time, in the robot base frame:
// the currency between people detection (people_detector.h: laser legs and
// torsos, camera skeletons), data association and the SLAMMOT smoother.
// Positions are in the robot frame on purpose: the smoother relates them to
// the robot pose it estimates, so people also constrain the robot.
#ifndef BCM_ESTIMATION_PEOPLE_PERSON_DETECTION_H_
#define BCM_ESTIMATION_PEOPLE_PERSON_DETECTION_H_

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "bcm/perception/behavior.h"

namespace bcm::estimation {

enum class DetectionSource : int {
  kLegPair = 0,    // two leg-sized clusters at a step's distance
  kSingleLeg = 1,  // one leg-sized cluster (the other leg hidden)
  kTorso = 2,      // one wider cluster (a seated person, a person close by)
  kCamera = 3,     // a skeleton's bearing with a range (laser or size)
  kDynamic = 4,    // a person-sized group of returns off the static map (slammot.h)
};
std::string_view ToString(DetectionSource source);

// Body behavior class probabilities (stand, sit, pick up), summing to 1.

struct PersonDetection {
  double t = 0.0;                                                        // s
  Eigen::Vector2d p_base = Eigen::Vector2d::Zero();                      // m, robot base frame
  Eigen::Matrix2d covariance_base = 0.01 * Eigen::Matrix2d::Identity();  // m^2, SPD
  double confidence = 1.0;                                               // in (0, 1]
  DetectionSource source = DetectionSource::kLegPair;
  // Behavior evidence carried by a camera detection (the body classifier's
  // window output), attached to the track it is associated with.
  std::optional<perception::BodyProbabilities> body;
};

// Empty if `d` is valid; otherwise the rule it breaks, naming field and
// value: finite t and position, symmetric positive definite covariance,
// confidence in (0, 1], body probabilities in [0, 1] summing to 1 (1e-6).
std::string ValidateDetection(const PersonDetection& d);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_PEOPLE_PERSON_DETECTION_H_
