// The Gauss-Newton normal equations of a set of factors, and a
// Levenberg-Marquardt minimiser on them (private to estimation).
//
// The fixed-lag smoother's window changes at every step (a new step, the
// oldest one marginalised), so a general solver redoes its preprocessing
// (block ordering, symbolic analysis) at every call, and the gating then
// needs one more factorisation for the current states' covariances. Here
// the structure is built once per call and shared by every iteration, and
// the blocks whose covariance is wanted are ordered last, so that the
// solver's final factorisation also gives their joint marginal:
//
//   NormalEquations ne;
//   ne.SetStructure(factors, wanted, &why);      // ordering, pattern, symbolic
//   LmResult result;
//   MinimizeLm(&ne, LmOptions(), &result);        // updates the blocks' values
//   ne.TrailingCovariances(&covariances, &why);   // from the last factor
//
// Conventions are Ceres': cost = 1/2 sum_f rho_f(|r_f|^2), tangent
// coordinates of each block's manifold (J_f = J_ambient PlusJacobian), a
// robust loss through Ceres' corrector, and Ceres' trust-region rule for the
// Levenberg-Marquardt damping (docs/slammot.md, "Solver").
#ifndef BCM_ESTIMATION_INTERNAL_NORMAL_EQUATIONS_H_
#define BCM_ESTIMATION_INTERNAL_NORMAL_EQUATIONS_H_

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "internal/marginalization.h"

namespace bcm::estimation::internal {

class NormalEquations {
 public:
  NormalEquations();
  ~NormalEquations();
  NormalEquations(const NormalEquations&) = delete;
  NormalEquations& operator=(const NormalEquations&) = delete;

  // Indexes the blocks of `factors` (which, with their blocks, must outlive
  // every later call), orders them for elimination (constrained
  // approximate minimum degree on the block graph: the blocks of `last`
  // after all others) and builds H's pattern and its symbolic
  // factorisation. Returns false with *why if a block of `last` is in no
  // factor or is given twice. Storage is kept between calls.
  bool SetStructure(const std::vector<FactorRef>& factors,
                    const std::vector<BlockRef>& last,
                    std::string* why);

  // Evaluates every factor at its blocks' current values: the cost, H (upper
  // triangle) and the gradient g = sum J^T r. Returns false with *why when a
  // factor fails to evaluate or gives a non-finite residual or Jacobian.
  bool Linearize(std::string* why);
  // The cost at the blocks' current values (no Jacobians); false when a
  // factor fails or the cost is not finite.
  bool EvaluateCost(double* cost) const;

  // Factors H + damping * D = L L^T, D = diag(H) clamped to [1e-6, 1e32]
  // (Ceres' Levenberg-Marquardt diagonal); damping 0 factors H itself.
  // Returns false when the matrix is not numerically positive definite (a
  // Cholesky pivot L_jj^2 at most 1e-14 times the largest counts as zero).
  bool Factorize(double damping);
  // Solves (H + damping D) x = rhs with the last factorisation.
  Eigen::VectorXd Solve(const Eigen::VectorXd& rhs) const;

  // -(g^T dx + 1/2 dx^T H dx): the decrease of the quadratic model.
  double ModelDecrease(const Eigen::VectorXd& dx) const;
  // x <- x [+] dx block by block (the manifolds' Plus); false if a Plus
  // fails or gives a non-finite value (the values are then restored).
  bool Plus(const Eigen::VectorXd& dx);
  void SaveValues();
  void RestoreValues();
  // |x| over all blocks' ambient values.
  double ValuesNorm() const;

  // The marginal covariances of the `last` blocks, ambient
  // (PlusJacobian Sigma PlusJacobian^T at the current values), from the
  // trailing block of the last factorisation (Sigma_WW = L_WW^-T L_WW^-1).
  // Exact when the last factorisation was of H at the current values with
  // damping 0. False with *why before any factorisation.
  bool TrailingCovariances(std::vector<Eigen::MatrixXd>* covariances, std::string* why) const;

  double cost() const { return cost_; }
  const Eigen::VectorXd& gradient() const { return g_; }
  int tangent_size() const { return n_; }
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  // The damping of the last successful factorisation (-1 before any).
  double factored_damping() const { return factored_damping_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<BlockRef> blocks_;
  int n_ = 0;
  double cost_ = 0.0;
  Eigen::VectorXd g_;
  double factored_damping_ = -1.0;
};

struct LmOptions {
  int max_iterations = 4;             // steps tried (successful or not)
  double function_tolerance = 1e-6;   // |cost change| <= tol * cost: converged
  double parameter_tolerance = 1e-8;  // |dx| <= tol * (|x| + tol): converged
  double gradient_tolerance = 1e-10;  // max |g_i| <= tol: converged
  double initial_radius = 1e8;        // damping = 1 / radius (Ceres' rule)
  double max_radius = 1e16;
  double min_radius = 1e-32;  // below it the solve fails
  double min_relative_decrease = 1e-3;
};

struct LmResult {
  int iterations = 0;  // steps tried
  int successful = 0;  // steps accepted
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool converged = false;  // a tolerance was reached (else the iteration cap)
  bool failed = false;     // an evaluation failed (values: the last accepted point)
  // Whether the last factorisation is of H at the final values (with the
  // damping NormalEquations::factored_damping()); if not, it is of H one
  // accepted step earlier (or there was none).
  bool factor_at_final_values = false;
  std::string message;
};

// Minimises the cost of `ne`'s factors over their blocks' values from the
// current values (left at the minimum found). `ne` must have its structure.
void MinimizeLm(NormalEquations* ne, const LmOptions& options, LmResult* result);

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_INTERNAL_NORMAL_EQUATIONS_H_
