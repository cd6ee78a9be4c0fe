#include "internal/marginalization.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "internal/normal_equations.h"

namespace bcm::estimation::internal {

namespace {

using RowMajorXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// V diag(f(lambda)) V^T over the eigenvalues above tolerance * lambda_max;
// returns the number of eigenvalues kept.
int EigenFilter(const Eigen::MatrixXd& symmetric,
                double tolerance,
                Eigen::VectorXd* kept_values,
                Eigen::MatrixXd* kept_vectors) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(symmetric);
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const double lambda_max = lambda.size() > 0 ? lambda.maxCoeff() : 0.0;
  if (!(lambda_max > 0.0)) {
    kept_values->resize(0);
    kept_vectors->resize(symmetric.rows(), 0);
    return 0;
  }
  int first = 0;
  while (first < lambda.size() && !(lambda[first] > tolerance * lambda_max)) ++first;
  const int kept = static_cast<int>(lambda.size()) - first;
  *kept_values = lambda.tail(kept);
  *kept_vectors = eig.eigenvectors().rightCols(kept);
  return kept;
}

}  // namespace

RowMajorXd PlusJacobian(const BlockRef& block) {
  if (block.manifold == nullptr) {
    return RowMajorXd::Identity(block.ambient_size, block.ambient_size);
  }
  RowMajorXd P(block.ambient_size, block.manifold->TangentSize());
  block.manifold->PlusJacobian(block.values, P.data());
  return P;
}

std::vector<double*> MarginalPrior::values() const {
  std::vector<double*> v;
  v.reserve(blocks.size());
  for (const BlockRef& b : blocks) v.push_back(b.values);
  return v;
}

namespace {

// A well-conditioned matrix (Cholesky's reciprocal condition estimate at
// least this, far above the eigenvalue cut) keeps every direction, and its
// Cholesky factor gives the same results as the eigen-decomposition at a
// fraction of the cost.
constexpr double kCholeskyRcond = 1e-8;

// The Gauss-Newton information H (n x n) and gradient g of the factors at
// their blocks' values, each block at its tangent offset; false with *why
// if a factor fails to evaluate or gives a non-finite residual or Jacobian.
bool Linearize(const std::vector<FactorRef>& factors,
               const std::unordered_map<const double*, int>& offset,
               int n,
               Eigen::MatrixXd* H_out,
               Eigen::VectorXd* g_out,
               std::string* why) {
  Eigen::MatrixXd& H = *H_out;
  Eigen::VectorXd& g = *g_out;
  H = Eigen::MatrixXd::Zero(n, n);
  g = Eigen::VectorXd::Zero(n);
  for (const FactorRef& f : factors) {
    const int m = f.cost->num_residuals();
    const std::vector<int32_t>& sizes = f.cost->parameter_block_sizes();
    std::vector<const double*> params;
    std::vector<RowMajorXd> J_ambient;
    std::vector<double*> J_ptrs;
    for (std::size_t k = 0; k < f.blocks.size(); ++k) {
      params.push_back(f.blocks[k].values);
      J_ambient.emplace_back(m, sizes[k]);
    }
    for (RowMajorXd& J : J_ambient) J_ptrs.push_back(J.data());
    Eigen::VectorXd r(m);
    if (!f.cost->Evaluate(params.data(), r.data(), J_ptrs.data()) || !r.allFinite()) {
      if (why != nullptr) *why = "a factor failed to evaluate or gave a non-finite residual";
      return false;
    }
    // Robust loss: the weight rho'(|r|^2) at the linearisation point.
    if (f.loss != nullptr) {
      double rho[3];
      f.loss->Evaluate(r.squaredNorm(), rho);
      const double w = std::sqrt(std::max(rho[1], 0.0));
      r *= w;
      for (RowMajorXd& J : J_ambient) J *= w;
    }
    std::vector<Eigen::MatrixXd> J_local;
    for (std::size_t k = 0; k < f.blocks.size(); ++k) {
      J_local.emplace_back(J_ambient[k] * PlusJacobian(f.blocks[k]));
      if (!J_local.back().allFinite()) {
        if (why != nullptr) *why = "a factor gave a non-finite Jacobian";
        return false;
      }
    }
    for (std::size_t a = 0; a < f.blocks.size(); ++a) {
      const int oa = offset.at(f.blocks[a].values);
      const int na = static_cast<int>(J_local[a].cols());
      g.segment(oa, na) += J_local[a].transpose() * r;
      for (std::size_t c = 0; c < f.blocks.size(); ++c) {
        const int oc = offset.at(f.blocks[c].values);
        const int nc = static_cast<int>(J_local[c].cols());
        H.block(oa, oc, na, nc) += J_local[a].transpose() * J_local[c];
      }
    }
  }
  H = 0.5 * (H + H.transpose());
  return true;
}

// The Schur complement of the leaving block (the first n_m tangent
// coordinates) with a pseudo-inverse of H_mm: H* and g* over the staying
// ones. A well-conditioned H_mm (kCholeskyRcond) keeps every direction
// through its Cholesky factor; otherwise the eigen-decomposition drops the
// null directions.
void SchurComplement(const Eigen::MatrixXd& H,
                     const Eigen::VectorXd& g,
                     int n_m,
                     const MarginalizationOptions& options,
                     Eigen::MatrixXd* H_star,
                     Eigen::VectorXd* g_star) {
  const int n_s = static_cast<int>(H.rows()) - n_m;
  if (n_m > 0) {
    const Eigen::LLT<Eigen::MatrixXd> llt_m(H.topLeftCorner(n_m, n_m));
    Eigen::MatrixXd K;
    Eigen::VectorXd k_g;
    if (llt_m.info() == Eigen::Success && llt_m.rcond() >= kCholeskyRcond) {
      // H_mm = L L^T: K = H_sm L^-T, k_g = L^-1 g_m.
      K = llt_m.matrixL().solve(H.bottomLeftCorner(n_s, n_m).transpose()).transpose();
      k_g = llt_m.matrixL().solve(g.head(n_m));
    } else {
      Eigen::VectorXd lambda_m;
      Eigen::MatrixXd V_m;
      EigenFilter(H.topLeftCorner(n_m, n_m), options.eigen_tolerance, &lambda_m, &V_m);
      // H_sm V_m Lambda^-1/2: H* = H_ss - K K^T (stays symmetric by construction).
      K = H.bottomLeftCorner(n_s, n_m) * V_m * lambda_m.cwiseSqrt().cwiseInverse().asDiagonal();
      k_g = lambda_m.cwiseSqrt().cwiseInverse().asDiagonal() * (V_m.transpose() * g.head(n_m));
    }
    *H_star = H.bottomRightCorner(n_s, n_s) - K * K.transpose();
    *g_star = g.tail(n_s) - K * k_g;
  } else {
    *H_star = H;
    *g_star = g;
  }
  *H_star = 0.5 * (*H_star + H_star->transpose());
}

// The prior's square root: H* = L L^T gives J = L^T, b = L^-1 g* when H*
// is well conditioned; else J = Lambda^1/2 V^T over the kept eigenvalues.
// False (the prior cleared) if no direction is kept.
bool SquareRoot(const Eigen::MatrixXd& H_star,
                const Eigen::VectorXd& g_star,
                const MarginalizationOptions& options,
                MarginalPrior* prior) {
  const int n_s = static_cast<int>(H_star.rows());
  const Eigen::LLT<Eigen::MatrixXd> llt_star(H_star);
  if (llt_star.info() == Eigen::Success && llt_star.rcond() >= kCholeskyRcond) {
    prior->J = llt_star.matrixU();
    prior->b = llt_star.matrixL().solve(g_star);
    prior->dropped_directions = 0;
    return true;
  }
  Eigen::VectorXd lambda;
  Eigen::MatrixXd V;
  const int rank = EigenFilter(H_star, options.eigen_tolerance, &lambda, &V);
  if (rank == 0) {
    *prior = MarginalPrior();
    return false;
  }
  const Eigen::VectorXd sqrt_lambda = lambda.cwiseSqrt();
  prior->J = sqrt_lambda.asDiagonal() * V.transpose();
  prior->b = sqrt_lambda.cwiseInverse().asDiagonal() * (V.transpose() * g_star);
  prior->dropped_directions = n_s - rank;
  return true;
}

}  // namespace

bool Marginalize(const std::vector<FactorRef>& factors,
                 const std::unordered_set<const double*>& leaving,
                 const MarginalizationOptions& options,
                 MarginalPrior* prior,
                 std::string* why) {
  *prior = MarginalPrior();
  // Index the blocks: leaving first, then staying, in order of appearance.
  std::vector<BlockRef> order_m, order_s;
  std::unordered_map<const double*, int> seen;
  for (const FactorRef& f : factors) {
    for (const BlockRef& b : f.blocks) {
      if (seen.count(b.values) != 0) continue;
      seen.emplace(b.values, 0);
      (leaving.count(b.values) != 0 ? order_m : order_s).push_back(b);
    }
  }
  if (order_s.empty()) return false;
  std::unordered_map<const double*, int> offset;
  int n_m = 0, n = 0;
  for (const BlockRef& b : order_m) {
    offset[b.values] = n;
    n += b.TangentSize();
  }
  n_m = n;
  for (const BlockRef& b : order_s) {
    offset[b.values] = n;
    n += b.TangentSize();
  }

  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  if (!Linearize(factors, offset, n, &H, &g, why)) return false;
  Eigen::MatrixXd H_star;
  Eigen::VectorXd g_star;
  SchurComplement(H, g, n_m, options, &H_star, &g_star);

  prior->blocks = order_s;
  for (const BlockRef& b : order_s) {
    prior->x0.emplace_back(Eigen::Map<const Eigen::VectorXd>(b.values, b.ambient_size));
  }
  if (!SquareRoot(H_star, g_star, options, prior)) return false;
  if (!prior->J.allFinite() || !prior->b.allFinite()) {
    *prior = MarginalPrior();
    if (why != nullptr) *why = "the marginal prior is not finite";
    return false;
  }
  return true;
}

// The information matrix and its factor, kept between calls.
struct CovarianceWorkspace {
  NormalEquations ne;
};

void CovarianceWorkspaceDeleter::operator()(CovarianceWorkspace* w) const { delete w; }

std::unique_ptr<CovarianceWorkspace, CovarianceWorkspaceDeleter> MakeCovarianceWorkspace() {
  return std::unique_ptr<CovarianceWorkspace, CovarianceWorkspaceDeleter>(new CovarianceWorkspace);
}

bool MarginalCovariances(const std::vector<FactorRef>& factors,
                         const std::vector<BlockRef>& wanted,
                         std::vector<Eigen::MatrixXd>* covariances,
                         std::string* why,
                         CovarianceWorkspace* workspace) {
  covariances->clear();
  if (wanted.empty()) return true;
  std::unique_ptr<CovarianceWorkspace, CovarianceWorkspaceDeleter> own;
  if (workspace == nullptr) {
    own = MakeCovarianceWorkspace();
    workspace = own.get();
  }
  NormalEquations& ne = workspace->ne;
  if (!ne.SetStructure(factors, wanted, why) || !ne.Linearize(why)) return false;
  if (!ne.Factorize(0.0)) {
    if (why != nullptr) {
      *why =
          "the information matrix is not positive definite (or rank-deficient: a Cholesky "
          "pivot below 1e-7 times the largest)";
    }
    return false;
  }
  return ne.TrailingCovariances(covariances, why);
}

LinearPriorFactor::LinearPriorFactor(MarginalPrior prior) : prior_(std::move(prior)) {
  set_num_residuals(static_cast<int>(prior_.J.rows()));
  int off = 0;
  for (std::size_t k = 0; k < prior_.blocks.size(); ++k) {
    const BlockRef& b = prior_.blocks[k];
    mutable_parameter_block_sizes()->push_back(b.ambient_size);
    offsets_.push_back(off);
    off += b.TangentSize();
    if (b.manifold == nullptr) {
      minus_J_.push_back(RowMajorXd::Identity(b.ambient_size, b.ambient_size));
    } else {
      RowMajorXd M(b.manifold->TangentSize(), b.ambient_size);
      b.manifold->MinusJacobian(prior_.x0[k].data(), M.data());
      minus_J_.push_back(std::move(M));
    }
  }
}

bool LinearPriorFactor::Evaluate(double const* const* parameters,
                                 double* residuals,
                                 double** jacobians) const {
  const int rank = static_cast<int>(prior_.J.rows());
  const int n = static_cast<int>(prior_.J.cols());
  Eigen::VectorXd d(n);
  for (std::size_t k = 0; k < prior_.blocks.size(); ++k) {
    const BlockRef& b = prior_.blocks[k];
    const int nk = b.TangentSize();
    if (b.manifold == nullptr) {
      d.segment(offsets_[k], nk) =
          Eigen::Map<const Eigen::VectorXd>(parameters[k], nk) - prior_.x0[k];
    } else {
      Eigen::VectorXd dk(nk);
      if (!b.manifold->Minus(parameters[k], prior_.x0[k].data(), dk.data())) return false;
      d.segment(offsets_[k], nk) = dk;
    }
  }
  Eigen::Map<Eigen::VectorXd> r(residuals, rank);
  r = prior_.J * d + prior_.b;
  if (jacobians == nullptr) return true;
  for (std::size_t k = 0; k < prior_.blocks.size(); ++k) {
    if (jacobians[k] == nullptr) continue;
    const BlockRef& b = prior_.blocks[k];
    Eigen::Map<RowMajorXd> J(jacobians[k], rank, b.ambient_size);
    J = prior_.J.middleCols(offsets_[k], b.TangentSize()) * minus_J_[k];
  }
  return true;
}

}  // namespace bcm::estimation::internal
