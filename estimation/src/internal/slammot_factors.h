// The people factors of the SLAMMOT graph (private to estimation), with
// analytic Jacobians. The robot factors (between, prior) are the ones of
// se2_ceres.h; SlammotSmoother (slammot_smoother.h) builds one Ceres problem
// from both, and marginalization.h adds the linear prior that replaces the
// states leaving the window.
//
// Blocks: a robot pose is the ambient (x, y, theta) of T_map_base (m, m, rad),
// a person state is (p_x, p_y, v_x, v_y) in the map frame (m, m/s).
//
//   double x_i[4], x_j[4], pose[3];
//   problem.AddResidualBlock(new PersonMotionFactor(dt, q), nullptr, x_i, x_j);
//   problem.AddResidualBlock(new PersonObservationFactor(z_base, sqrt_info), huber, pose, x_j);
//
// Paper Eq. 14: the motion factor is -log p(o_t | o_{t-1}) (the people's part
// of the prediction p(o_t | Z^o_{t-1}, U_t)), the observation factor is
// -log p(z^o_t | R_t, o_t), both up to a constant under Gaussians.
#ifndef BCM_ESTIMATION_INTERNAL_SLAMMOT_FACTORS_H_
#define BCM_ESTIMATION_INTERNAL_SLAMMOT_FACTORS_H_

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <ceres/sized_cost_function.h>

namespace bcm::estimation::internal {

using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

// The constant-velocity transition over dt: x_j = F x_i for x = (p, v),
//   F = [I  dt I; 0  I].
inline Eigen::Matrix4d ConstantVelocityTransition(double dt_s) {
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = dt_s;
  F(1, 3) = dt_s;
  return F;
}

// The process noise of white-noise acceleration with spectral density q
// (m^2 s^-3) per axis, integrated over dt:
//   Q(dt) = q [dt^3/3 I  dt^2/2 I; dt^2/2 I  dt I].
inline Eigen::Matrix4d WhiteNoiseAccelerationCovariance(double dt_s, double q) {
  const double dt2 = dt_s * dt_s, dt3 = dt2 * dt_s;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(0, 0) = Q(1, 1) = q * dt3 / 3.0;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q * dt2 / 2.0;
  Q(2, 2) = Q(3, 3) = q * dt_s;
  return Q;
}

// The whitening W = L^-1 of Q(dt) = L L^T (Cholesky), so that
// W^T W = Q^-1, in closed form per axis: the 2x2 block [a b; b c] of axis k
// (a = q dt^3/3, b = q dt^2/2, c = q dt) has l11 = sqrt(a), l21 = b / l11,
// l22 = sqrt(c - l21^2) = sqrt(q dt / 4); W is lower triangular.
inline Eigen::Matrix4d WhiteNoiseAccelerationWhitening(double dt_s, double q) {
  const double a = q * dt_s * dt_s * dt_s / 3.0, b = q * dt_s * dt_s / 2.0, c = q * dt_s;
  const double l11 = std::sqrt(a), l21 = b / l11, l22 = std::sqrt(c - l21 * l21);
  // L^-1 = [1/l11 0; -l21/(l11 l22) 1/l22] on (p_k, v_k) of each axis k.
  Eigen::Matrix4d S = Eigen::Matrix4d::Zero();
  for (int k = 0; k < 2; ++k) {
    S(k, k) = 1.0 / l11;
    S(2 + k, k) = -l21 / (l11 * l22);
    S(2 + k, 2 + k) = 1.0 / l22;
  }
  return S;
}

// Constant-velocity motion with white-noise acceleration between two
// consecutive states x_i (time t_i) and x_j (t_j = t_i + dt) of one person.
//
// Model: x_j = F(dt) x_i + w, w ~ N(0, Q(dt)) (see above; q is chosen by the
// person's motion mode: walking, or standing/sitting with a lower q).
// Error e = x_j - F x_i (map frame; m, m, m/s, m/s). Residual r = W e with
// W = L^-1, L L^T = Q, so |r|^2 = e^T Q^-1 e (dimensionless).
// Jacobians (exact, the factor is linear):
//   dr/dx_i = -W F          dr/dx_j = W.
class PersonMotionFactor final : public ceres::SizedCostFunction<4, 4, 4> {
 public:
  // dt_s > 0 and q > 0 (checked by the caller).
  PersonMotionFactor(double dt_s, double q)
      : F_(ConstantVelocityTransition(dt_s)), W_(WhiteNoiseAccelerationWhitening(dt_s, q)) {}

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector4d> x_i(parameters[0]);
    const Eigen::Map<const Eigen::Vector4d> x_j(parameters[1]);
    Eigen::Map<Eigen::Vector4d> r(residuals);
    r = W_ * (x_j - F_ * x_i);
    if (jacobians == nullptr) return true;
    if (jacobians[0] != nullptr) RowMajor4::Map(jacobians[0]) = -W_ * F_;
    if (jacobians[1] != nullptr) RowMajor4::Map(jacobians[1]) = W_;
    return true;
  }

  const Eigen::Matrix4d& whitening() const { return W_; }

 private:
  Eigen::Matrix4d F_;
  Eigen::Matrix4d W_;
};

// A person observed from the robot: position z of the person in the robot
// base frame (laser legs, camera bearing + range), covariance C = L L^T.
//
// Prediction: h(T_map_base, p_map_person) = R(theta)^T (p - t), the person's
// map position brought into the base frame. Error e = h - z (m, base frame),
// residual r = L^-1 e (dimensionless; the caller adds a Huber loss, so that
// a wrong association pulls on the robot and the person only linearly).
// Jacobians with respect to the ambient pose (t, theta) and the person state
// (p, v):
//   dr/dt = -L^-1 R^T     dr/dtheta = L^-1 dR^T/dtheta (p - t)
//   dr/dp =  L^-1 R^T     dr/dv = 0
// with dR^T/dtheta = [-s c; -c -s].
class PersonObservationFactor final : public ceres::SizedCostFunction<2, 3, 4> {
 public:
  // whitening = L^-1 for the observation covariance C = L L^T.
  PersonObservationFactor(const Eigen::Vector2d& z_base, const Eigen::Matrix2d& whitening)
      : z_(z_base), W_(whitening) {}

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const double* pose = parameters[0];
    const double* x = parameters[1];
    const double c = std::cos(pose[2]), s = std::sin(pose[2]);
    const Eigen::Matrix2d R_t = (Eigen::Matrix2d() << c, s, -s, c).finished();
    const Eigen::Vector2d d(x[0] - pose[0], x[1] - pose[1]);
    Eigen::Map<Eigen::Vector2d> r(residuals);
    r = W_ * (R_t * d - z_);
    if (jacobians == nullptr) return true;
    const Eigen::Matrix2d WR = W_ * R_t;
    if (jacobians[0] != nullptr) {
      const Eigen::Matrix2d dR_t = (Eigen::Matrix2d() << -s, c, -c, -s).finished();
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[0]);
      J.leftCols<2>() = -WR;
      J.col(2) = W_ * dR_t * d;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> J(jacobians[1]);
      J.leftCols<2>() = WR;
      J.rightCols<2>().setZero();
    }
    return true;
  }

 private:
  Eigen::Vector2d z_;
  Eigen::Matrix2d W_;
};

// Gaussian prior on a person state (a new track): r = S (x - x0), S^T S the
// information (diagonal here: position and velocity standard deviations).
// Jacobian dr/dx = S.
class PersonPriorFactor final : public ceres::SizedCostFunction<4, 4> {
 public:
  PersonPriorFactor(const Eigen::Vector4d& x0, const Eigen::Matrix4d& sqrt_information)
      : x0_(x0), S_(sqrt_information) {}

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector4d> x(parameters[0]);
    Eigen::Map<Eigen::Vector4d> r(residuals);
    r = S_ * (x - x0_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      RowMajor4::Map(jacobians[0]) = S_;
    }
    return true;
  }

 private:
  Eigen::Vector4d x0_;
  Eigen::Matrix4d S_;
};

// A standing or sitting person does not move: the stationary mode adds this
// zero-velocity factor to the state (beside the motion factor with the low
// stationary q). Without it a common constant velocity of every person is
// indistinguishable from a linear drift of the robot, and stationary people
// could not anchor the robot.
// Residual r = v / sd (dimensionless) on the state's velocity; Jacobian
// dr/dp = 0, dr/dv = I / sd.
class PersonZeroVelocityFactor final : public ceres::SizedCostFunction<2, 4> {
 public:
  explicit PersonZeroVelocityFactor(double speed_sd) : inv_sd_(1.0 / speed_sd) {}

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    residuals[0] = inv_sd_ * parameters[0][2];
    residuals[1] = inv_sd_ * parameters[0][3];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> J(jacobians[0]);
      J.setZero();
      J(0, 2) = J(1, 3) = inv_sd_;
    }
    return true;
  }

 private:
  double inv_sd_;
};

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_INTERNAL_SLAMMOT_FACTORS_H_
