// Marginalisation for the fixed-lag smoother (private to estimation): the
// factors touching the states that leave the window are linearised, the
// leaving states are eliminated by a Schur complement, and what they said
// about the states that stay becomes one linear prior factor.
//
//   std::vector<FactorRef> touching = ...;          // every factor on a leaving block
//   MarginalPrior prior;
//   Marginalize(touching, blocks, leaving, options, &prior);
//   problem.AddResidualBlock(new LinearPriorFactor(prior), nullptr, prior.values());
//
// The Gaussian approximation: with the factors f linearised at the current
// estimate x0 (tangent coordinates dx of each block's manifold),
//   sum_f |r_f(x0 [+] dx)|^2 ~ dx^T H dx + 2 g^T dx + c,
//   H = sum J_f^T J_f,  g = sum J_f^T r_f.
// Ordering the leaving blocks m first and the staying blocks s second,
// minimising over dx_m gives the Schur complement
//   H* = H_ss - H_sm H_mm^+ H_ms,   g* = g_s - H_sm H_mm^+ g_m,
// a quadratic in dx_s alone. It is written as a residual r = J dx_s + b with
// J = Lambda^1/2 V^T and b = Lambda^-1/2 V^T g* from the eigen-decomposition
// H* = V Lambda V^T, keeping only eigenvalues above tolerance * lambda_max
// (the null directions, e.g. an unobservable gauge, carry no information and
// would make b blow up): then J^T J = H* and J^T b = g* on the kept subspace.
// When H_mm or H* is well conditioned (Cholesky's reciprocal condition
// estimate >= 1e-8, so no eigenvalue is near the cut) its Cholesky factor
// H = L L^T replaces the eigen-decomposition (J = L^T, b = L^-1 g*): the
// same quadratic, several times faster on the window's 80-dimensional steps.
// Robust losses enter with their weight at x0 (r and J scaled by sqrt(rho')).
//
// The prior's own linearisation point x0 stays fixed for the prior's life
// (its Jacobian J is constant, its residual moves linearly with the tangent
// difference x [-] x0 of each block): see LinearPriorFactor and docs/slammot.md.
#ifndef BCM_ESTIMATION_INTERNAL_MARGINALIZATION_H_
#define BCM_ESTIMATION_INTERNAL_MARGINALIZATION_H_

#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

namespace bcm::estimation::internal {

// A parameter block as the problem holds it.
struct BlockRef {
  double* values = nullptr;
  int ambient_size = 0;
  // nullptr: Euclidean. Must be one whose Minus(y, x) is affine in y with
  // Jacobian MinusJacobian(x) up to angle wrapping (Euclidean, SubsetManifold,
  // Se2Manifold all are), and it must outlive every prior that uses it.
  const ceres::Manifold* manifold = nullptr;
  int TangentSize() const { return manifold == nullptr ? ambient_size : manifold->TangentSize(); }
};

// One factor of the problem: its cost, optional loss and blocks (in order).
struct FactorRef {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;
  std::vector<BlockRef> blocks;
};

// The Jacobian of the block's Plus at its current values (ambient x
// tangent; the identity for a Euclidean block), row-major as Ceres writes it.
Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> PlusJacobian(
    const BlockRef& block);

struct MarginalizationOptions {
  // Eigenvalues of H_mm and H* below tolerance * (largest eigenvalue) are
  // treated as zero (pseudo-inverse; the direction is dropped from the prior).
  double eigen_tolerance = 1e-12;
};

// The linear prior left by a marginalisation.
struct MarginalPrior {
  std::vector<BlockRef> blocks;         // the staying blocks it constrains
  std::vector<Eigen::VectorXd> x0;      // their ambient values at linearisation
  Eigen::MatrixXd J;                    // rank x (sum of tangent sizes)
  Eigen::VectorXd b;                    // rank
  int dropped_directions = 0;           // tangent dimensions with no information
  std::vector<double*> values() const;  // blocks[i].values, for AddResidualBlock
};

// Linearises `factors` at the current values, eliminates the blocks in
// `leaving` and writes the prior on the other blocks of those factors.
// Returns false (and leaves *prior empty, rank 0) when nothing is left to
// constrain: no staying block, or H* without a direction above tolerance.
// Returns false with *why set if a factor fails to evaluate or gives
// non-finite values.
bool Marginalize(const std::vector<FactorRef>& factors,
                 const std::unordered_set<const double*>& leaving,
                 const MarginalizationOptions& options,
                 MarginalPrior* prior,
                 std::string* why);

// Marginal covariances of the blocks `wanted` under the Gaussian
// approximation of `factors` at the current values of their blocks, the
// quantity ceres::Covariance computes on a problem holding these factors
// (and no others):
//   H = sum_f J_f^T J_f  (tangent coordinates, J_f = J_ambient PlusJacobian),
//   Sigma_ww = the block of H^-1 for block w, lifted to the ambient space as
//              PlusJacobian(w) Sigma_ww PlusJacobian(w)^T.
// A robust loss enters as Ceres' own corrector does (its ResidualBlock
// evaluation): r and J scaled by sqrt(rho'), plus the rank-one curvature
// term where rho'' > 0 (for Huber, rho'' <= 0 everywhere: only the scaling).
// H is factored once by a sparse Cholesky H = L L^T with the wanted blocks
// ordered last (the others by approximate minimum degree on the block
// graph), so their joint marginal is the inverse of the factor's trailing
// block: Sigma_WW = (L_WW L_WW^T)^-1 = L_WW^-T L_WW^-1, no other column of
// H^-1 is formed. Returns false with *why when a factor fails to evaluate or
// is not finite, a wanted block is in no factor, or H is not positive
// definite: a Cholesky pivot L_jj^2 at most 1e-14 times the largest is
// taken as rank deficiency (ceres::Covariance refuses such a window too).
// `covariances` gets one ambient matrix per wanted block, in order.
// `workspace` (optional) keeps the information matrix and the factor's
// storage between calls, so that a caller computing covariances at every
// step does not allocate (and fault in) them anew each time.
struct CovarianceWorkspace;
struct CovarianceWorkspaceDeleter {
  void operator()(CovarianceWorkspace* w) const;
};
std::unique_ptr<CovarianceWorkspace, CovarianceWorkspaceDeleter> MakeCovarianceWorkspace();
bool MarginalCovariances(const std::vector<FactorRef>& factors,
                         const std::vector<BlockRef>& wanted,
                         std::vector<Eigen::MatrixXd>* covariances,
                         std::string* why,
                         CovarianceWorkspace* workspace = nullptr);

// The prior r = J (x [-] x0) + b over the prior's blocks, where x [-] x0
// stacks each block's manifold Minus(x_k, x0_k) (x_k - x0_k when Euclidean;
// for an SE(2) pose the body-frame translation and the wrapped angle
// difference). J stays the one computed at x0 (first-estimate Jacobian of
// the prior); the Jacobian with respect to block k's ambient values is
// J_k MinusJacobian(x0_k), exact for the manifolds allowed in BlockRef.
class LinearPriorFactor final : public ceres::CostFunction {
 public:
  explicit LinearPriorFactor(MarginalPrior prior);

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

  const MarginalPrior& prior() const { return prior_; }

 private:
  MarginalPrior prior_;
  std::vector<int> offsets_;  // tangent offset of each block in J's columns
  // MinusJacobian(x0_k), row-major tangent x ambient, per block.
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> minus_J_;
};

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_INTERNAL_MARGINALIZATION_H_
