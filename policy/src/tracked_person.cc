#include "bcm/policy/tracked_person.h"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "bcm/core/error.h"

namespace bcm::policy {
namespace {

[[noreturn]] void Fail(const std::string& where, int id, const std::string& what) {
  std::ostringstream os;
  os << where << ": person " << id << ": " << what;
  throw InputError(os.str());
}

}  // namespace

void ValidateTrackedPerson(const TrackedPerson& person, const std::string& where) {
  const int id = person.id;
  if (id < 0) Fail(where, id, "id " + std::to_string(id) + " must be >= 0");
  if (!std::isfinite(person.t_s)) Fail(where, id, "t_s is not finite");
  if (!person.p_map.allFinite()) {
    std::ostringstream os;
    os << "p_map (" << person.p_map.x() << ", " << person.p_map.y() << ") must be finite";
    Fail(where, id, os.str());
  }
  if (!person.v_map_mps.allFinite()) {
    std::ostringstream os;
    os << "v_map_mps (" << person.v_map_mps.x() << ", " << person.v_map_mps.y()
       << ") must be finite";
    Fail(where, id, os.str());
  }
  const Eigen::Matrix2d& S = person.covariance_map;
  if (!S.allFinite()) Fail(where, id, "covariance_map must be finite");
  const double scale = std::max(1.0, S.cwiseAbs().maxCoeff());
  if (std::abs(S(0, 1) - S(1, 0)) > 1e-9 * scale) {
    std::ostringstream os;
    os << "covariance_map must be symmetric (off-diagonal " << S(0, 1) << " vs " << S(1, 0) << ")";
    Fail(where, id, os.str());
  }
  const Eigen::Vector2d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(S).eigenvalues();
  if (eig.minCoeff() < -1e-12 * scale) {
    std::ostringstream os;
    os << "covariance_map must be positive semi-definite (eigenvalue " << eig.minCoeff() << ")";
    Fail(where, id, os.str());
  }
  double sum = 0.0;
  for (int b = 0; b < cognition::kNumBodyBehaviors; ++b) {
    const double p = person.body_probabilities[b];
    if (!(p >= 0.0 && p <= 1.0)) {
      std::ostringstream os;
      os << "body_probabilities[" << b << "] = " << p << " must be in [0, 1]";
      Fail(where, id, os.str());
    }
    sum += p;
  }
  if (std::abs(sum - 1.0) > 1e-6) {
    std::ostringstream os;
    os << "body_probabilities sum to " << sum << ", must sum to 1 (within 1e-6)";
    Fail(where, id, os.str());
  }
}

perception::BodyBehavior MostLikelyBehavior(const TrackedPerson& person) {
  int best = 0;
  for (int b = 1; b < cognition::kNumBodyBehaviors; ++b) {
    if (person.body_probabilities[b] > person.body_probabilities[best]) best = b;
  }
  return static_cast<perception::BodyBehavior>(best);
}

double MajorSigma(const TrackedPerson& person) {
  const Eigen::Vector2d eig =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(person.covariance_map).eigenvalues();
  return std::sqrt(std::max(0.0, eig.maxCoeff()));
}

}  // namespace bcm::policy
