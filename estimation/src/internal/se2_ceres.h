// SE(2) on Ceres (private to estimation): the pose manifold and the pose
// graph factors with analytic Jacobians. The public PoseGraph (pose_graph.h)
// builds its ceres::Problem from these; nothing outside estimation/src sees
// Ceres.
//
//   double pose[3] = {x, y, theta};
//   problem.AddParameterBlock(pose, 3, new Se2Manifold);
//   problem.AddResidualBlock(new Se2BetweenFactor(T_i_j, sqrt_info), loss, pose_i, pose_j);
//
// A pose is stored as the ambient vector (x, y, theta) of T_world_body: the
// body's origin in the world frame (m) and its heading (rad, in (-pi, pi]).
//
// The chart used everywhere (manifold and residuals): for a pose T = (t, theta)
//   Log(T) = (t_x, t_y, theta)          Exp(d) = (d_x, d_y, wrap(d_theta))
// i.e. the R^2 x SO(2) chart of SE(2), not the exact SE(2) logarithm (that one
// multiplies t by V(theta)^-1). Both agree to first order at the identity,
// which is where every residual is evaluated at the optimum; the chart keeps
// the Jacobians short and is what Ceres' examples/slam/pose_graph_2d uses.
#ifndef BCM_ESTIMATION_INTERNAL_SE2_CERES_H_
#define BCM_ESTIMATION_INTERNAL_SE2_CERES_H_

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <ceres/manifold.h>
#include <ceres/sized_cost_function.h>

#include "bcm/estimation/pose2.h"

namespace bcm::estimation::internal {

// The SE(2) manifold for (x, y, theta) with a body-frame perturbation:
//   Plus(x, d)  = (t + R(theta) d_t, wrap(theta + d_theta))
//   Minus(y, x) = (R(theta_x)^T (t_y - t_x), wrap(theta_y - theta_x))
// so a tangent step (d_x, d_y) moves the pose along its own x (forward) and y
// (left) axes, and the steps are isotropic whatever the heading. Minus is the
// exact inverse of Plus for |d_theta| < pi. Jacobians at d = 0 (Plus) and at
// y = x (Minus):
//   dPlus/dd  = [R(theta) 0; 0 1]      dMinus/dy = [R(theta)^T 0; 0 1].
class Se2Manifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 3; }
  int TangentSize() const override { return 3; }

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    const double c = std::cos(x[2]), s = std::sin(x[2]);
    x_plus_delta[0] = x[0] + c * delta[0] - s * delta[1];
    x_plus_delta[1] = x[1] + s * delta[0] + c * delta[1];
    x_plus_delta[2] = WrapAngle(x[2] + delta[2]);
    return true;
  }
  // Row-major 3x3.
  bool PlusJacobian(const double* x, double* jacobian) const override {
    const double c = std::cos(x[2]), s = std::sin(x[2]);
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobian);
    J << c, -s, 0, s, c, 0, 0, 0, 1;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    const double c = std::cos(x[2]), s = std::sin(x[2]);
    const double dx = y[0] - x[0], dy = y[1] - x[1];
    y_minus_x[0] = c * dx + s * dy;
    y_minus_x[1] = -s * dx + c * dy;
    y_minus_x[2] = WrapAngle(y[2] - x[2]);
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    const double c = std::cos(x[2]), s = std::sin(x[2]);
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobian);
    J << c, s, 0, -s, c, 0, 0, 0, 1;
    return true;
  }
};

// Relative-pose factor between two poses: odometry, scan-match and loop
// closure constraints all use it (they differ in their information and loss).
//
// Measurement: Z = T_i_j measured, the pose of body j in the frame of body i
// (t in m, theta in rad). Error in the frame of the measurement:
//   e = Log(Z^-1 * T_world_i^-1 * T_world_j)
//     = ( R_z^T (R_i^T (t_j - t_i) - t_z),  wrap(theta_j - theta_i - theta_z) )
// Residual: r = S e with S the upper-triangular square root of the 3x3
// information (S^T S = Omega, so |r|^2 = e^T Omega e, a squared Mahalanobis
// distance; r is dimensionless).
// Paper Eq. 14: this is -log of one factor of p(R_t, M | Z^m_{t-1}, U_t)
// (odometry, from U) or of p(z^m_t | R_t, M) (scan match and loop closure,
// the laser measurement marginalised into a relative pose), up to a constant,
// under a Gaussian in the chart above.
// Jacobians with respect to the ambient (x, y, theta) of each pose (Ceres
// applies the manifold's PlusJacobian on top), d = t_j - t_i:
//   de_t/dt_i = -R_z^T R_i^T        de_t/dtheta_i = R_z^T dR_i^T/dtheta d
//   de_t/dt_j =  R_z^T R_i^T        de_theta/dtheta_i = -1, /dtheta_j = +1
// with dR^T/dtheta = [-s c; -c -s].
class Se2BetweenFactor final : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  Se2BetweenFactor(const Pose2& T_i_j_measured, const Eigen::Matrix3d& sqrt_information)
      : z_(T_i_j_measured), sqrt_information_(sqrt_information) {}

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const double* pi = parameters[0];
    const double* pj = parameters[1];
    const double ci = std::cos(pi[2]), si = std::sin(pi[2]);
    const double cz = std::cos(z_.theta()), sz = std::sin(z_.theta());
    const Eigen::Matrix2d Ri_t = (Eigen::Matrix2d() << ci, si, -si, ci).finished();
    const Eigen::Matrix2d Rz_t = (Eigen::Matrix2d() << cz, sz, -sz, cz).finished();
    const Eigen::Vector2d d(pj[0] - pi[0], pj[1] - pi[1]);
    Eigen::Vector3d e;
    e.head<2>() = Rz_t * (Ri_t * d - z_.translation());
    e[2] = WrapAngle(pj[2] - pi[2] - z_.theta());
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = sqrt_information_ * e;
    if (jacobians == nullptr) return true;
    const Eigen::Matrix2d dRi_t = (Eigen::Matrix2d() << -si, ci, -ci, -si).finished();
    const Eigen::Matrix2d Rzi = Rz_t * Ri_t;
    if (jacobians[0] != nullptr) {
      Eigen::Matrix3d J_e_i = Eigen::Matrix3d::Zero();
      J_e_i.block<2, 2>(0, 0) = -Rzi;
      J_e_i.block<2, 1>(0, 2) = Rz_t * dRi_t * d;
      J_e_i(2, 2) = -1.0;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
      J = sqrt_information_ * J_e_i;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Matrix3d J_e_j = Eigen::Matrix3d::Zero();
      J_e_j.block<2, 2>(0, 0) = Rzi;
      J_e_j(2, 2) = 1.0;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[1]);
      J = sqrt_information_ * J_e_j;
    }
    return true;
  }

 private:
  Pose2 z_;
  Eigen::Matrix3d sqrt_information_;
};

// Prior factor on one pose: fixes the gauge of the graph (the first pose) or
// adds an absolute measurement of T_world_body.
//
// Measurement: P = T_world_body measured. Error in the frame of P:
//   e = Log(P^-1 * T_world_body) = ( R_p^T (t - t_p), wrap(theta - theta_p) )
// Residual r = S e, S^T S = Omega (dimensionless, as above).
// Paper Eq. 14: the initial factor of p(R_t, M | Z^m_{t-1}, U_t), the
// belief about the first pose (the origin of the map).
// Jacobian with respect to the ambient (x, y, theta): S [R_p^T 0; 0 1].
class Se2PriorFactor final : public ceres::SizedCostFunction<3, 3> {
 public:
  Se2PriorFactor(const Pose2& T_world_body_measured, const Eigen::Matrix3d& sqrt_information)
      : p_(T_world_body_measured), sqrt_information_(sqrt_information) {}

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    const double cp = std::cos(p_.theta()), sp = std::sin(p_.theta());
    const Eigen::Matrix2d Rp_t = (Eigen::Matrix2d() << cp, sp, -sp, cp).finished();
    Eigen::Vector3d e;
    e.head<2>() = Rp_t * (Eigen::Vector2d(x[0], x[1]) - p_.translation());
    e[2] = WrapAngle(x[2] - p_.theta());
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = sqrt_information_ * e;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Matrix3d J_e_x = Eigen::Matrix3d::Identity();
      J_e_x.block<2, 2>(0, 0) = Rp_t;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
      J = sqrt_information_ * J_e_x;
    }
    return true;
  }

 private:
  Pose2 p_;
  Eigen::Matrix3d sqrt_information_;
};

// The upper-triangular S with S^T S = information, or false if the
// information is not symmetric positive definite (within a relative 1e-9).
inline bool SqrtInformation(const Eigen::Matrix3d& information, Eigen::Matrix3d* sqrt_information) {
  if (!information.allFinite()) return false;
  const double scale = information.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return false;
  if ((information - information.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  const Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (information + information.transpose()));
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix3d L = llt.matrixL();
  if (!(L.diagonal().minCoeff() > 0.0)) return false;
  *sqrt_information = L.transpose();
  return true;
}

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_INTERNAL_SE2_CERES_H_
