#include "bcm/estimation/people/person_detection.h"

#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>

#include "internal/covariance_2d.h"

namespace bcm::estimation {

std::string_view ToString(DetectionSource source) {
  switch (source) {
    case DetectionSource::kLegPair:
      return "leg_pair";
    case DetectionSource::kSingleLeg:
      return "single_leg";
    case DetectionSource::kTorso:
      return "torso";
    case DetectionSource::kCamera:
      return "camera";
    case DetectionSource::kDynamic:
      return "dynamic";
  }
  return "unknown";
}

std::string ValidateDetection(const PersonDetection& d) {
  std::ostringstream why;
  if (!std::isfinite(d.t)) {
    why << "t = " << d.t << " is not finite";
  } else if (!d.p_base.allFinite()) {
    why << "p_base = (" << d.p_base.x() << ", " << d.p_base.y() << ") is not finite";
  } else if (!d.covariance_base.allFinite() || !internal::IsSymmetric2x2(d.covariance_base) ||
             d.covariance_base.llt().info() != Eigen::Success) {
    why << "covariance_base = [" << d.covariance_base(0, 0) << ", " << d.covariance_base(0, 1)
        << "; " << d.covariance_base(1, 0) << ", " << d.covariance_base(1, 1)
        << "] is not symmetric positive definite";
  } else if (!(d.confidence > 0.0 && d.confidence <= 1.0)) {
    why << "confidence = " << d.confidence << " is not in (0, 1]";
  } else if (d.body) {
    double sum = 0.0;
    for (int k = 0; k < perception::kNumBodyBehaviors; ++k) {
      const double p = (*d.body)[k];
      if (!(p >= 0.0 && p <= 1.0)) {
        why << "body[" << k << "] = " << p << " is not in [0, 1]";
        return why.str();
      }
      sum += p;
    }
    if (std::abs(sum - 1.0) > 1e-6) why << "body probabilities sum to " << sum << ", not 1";
  }
  return why.str();
}

}  // namespace bcm::estimation
