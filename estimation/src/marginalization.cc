#include "marginalization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace bcm::estimation::internal {

namespace {

using RowMajorXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The tangent-space Jacobian of Plus at x (ambient x tangent).
RowMajorXd PlusJacobian(const BlockRef& block) {
  if (block.manifold == nullptr) {
    return RowMajorXd::Identity(block.ambient_size, block.ambient_size);
  }
  RowMajorXd P(block.ambient_size, block.manifold->TangentSize());
  block.manifold->PlusJacobian(block.values, P.data());
  return P;
}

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

std::vector<double*> MarginalPrior::values() const {
  std::vector<double*> v;
  v.reserve(blocks.size());
  for (const BlockRef& b : blocks) v.push_back(b.values);
  return v;
}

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
  const int n_s = n - n_m;

  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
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
      const int oa = offset[f.blocks[a].values];
      const int na = static_cast<int>(J_local[a].cols());
      g.segment(oa, na) += J_local[a].transpose() * r;
      for (std::size_t c = 0; c < f.blocks.size(); ++c) {
        const int oc = offset[f.blocks[c].values];
        const int nc = static_cast<int>(J_local[c].cols());
        H.block(oa, oc, na, nc) += J_local[a].transpose() * J_local[c];
      }
    }
  }
  H = 0.5 * (H + H.transpose());

  // Schur complement with a pseudo-inverse of H_mm.
  Eigen::MatrixXd H_star;
  Eigen::VectorXd g_star;
  if (n_m > 0) {
    Eigen::VectorXd lambda_m;
    Eigen::MatrixXd V_m;
    EigenFilter(H.topLeftCorner(n_m, n_m), options.eigen_tolerance, &lambda_m, &V_m);
    // H_sm V_m Lambda^-1/2: H* = H_ss - K K^T (stays symmetric by construction).
    const Eigen::MatrixXd K =
        H.bottomLeftCorner(n_s, n_m) * V_m * lambda_m.cwiseSqrt().cwiseInverse().asDiagonal();
    const Eigen::VectorXd k_g =
        lambda_m.cwiseSqrt().cwiseInverse().asDiagonal() * (V_m.transpose() * g.head(n_m));
    H_star = H.bottomRightCorner(n_s, n_s) - K * K.transpose();
    g_star = g.tail(n_s) - K * k_g;
  } else {
    H_star = H;
    g_star = g;
  }
  H_star = 0.5 * (H_star + H_star.transpose());

  Eigen::VectorXd lambda;
  Eigen::MatrixXd V;
  const int rank = EigenFilter(H_star, options.eigen_tolerance, &lambda, &V);
  if (rank == 0) return false;
  const Eigen::VectorXd sqrt_lambda = lambda.cwiseSqrt();
  prior->blocks = order_s;
  for (const BlockRef& b : order_s) {
    prior->x0.emplace_back(Eigen::Map<const Eigen::VectorXd>(b.values, b.ambient_size));
  }
  prior->J = sqrt_lambda.asDiagonal() * V.transpose();
  prior->b = sqrt_lambda.cwiseInverse().asDiagonal() * (V.transpose() * g_star);
  prior->dropped_directions = n_s - rank;
  if (!prior->J.allFinite() || !prior->b.allFinite()) {
    *prior = MarginalPrior();
    if (why != nullptr) *why = "the marginal prior is not finite";
    return false;
  }
  return true;
}

using SparseInformation = Eigen::SparseMatrix<double, Eigen::ColMajor, Eigen::Index>;

// Upper triangle in, natural ordering (the order is ours): Eigen factors the
// input in place of a copy.
struct CovarianceWorkspace {
  SparseInformation H;
  Eigen::SimplicialLLT<SparseInformation, Eigen::Upper, Eigen::NaturalOrdering<Eigen::Index>> llt;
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
  std::unique_ptr<CovarianceWorkspace, CovarianceWorkspaceDeleter> own;
  if (workspace == nullptr) {
    own = MakeCovarianceWorkspace();
    workspace = own.get();
  }
  const auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (wanted.empty()) return true;

  // The blocks, indexed in order of appearance, and each factor's blocks.
  std::unordered_map<const double*, int> index;
  std::vector<BlockRef> blocks;
  std::vector<std::vector<int>> factor_blocks(factors.size());
  for (std::size_t f = 0; f < factors.size(); ++f) {
    for (const BlockRef& b : factors[f].blocks) {
      const auto [it, added] = index.emplace(b.values, static_cast<int>(blocks.size()));
      if (added) blocks.push_back(b);
      factor_blocks[f].push_back(it->second);
    }
  }
  const int nb = static_cast<int>(blocks.size());
  std::vector<char> is_wanted(nb, 0);
  std::vector<int> wanted_index;
  for (const BlockRef& w : wanted) {
    const auto it = index.find(w.values);
    if (it == index.end()) return fail("a block whose covariance is wanted is in no factor");
    if (is_wanted[it->second] != 0) return fail("a block is wanted twice");
    is_wanted[it->second] = 1;
    wanted_index.push_back(it->second);
  }

  // The block graph (neighbours through a factor).
  std::vector<std::vector<int>> neighbours(nb);
  for (const std::vector<int>& fb : factor_blocks) {
    for (const int a : fb) {
      for (const int c : fb) {
        if (a != c) neighbours[a].push_back(c);
      }
    }
  }
  for (std::vector<int>& v : neighbours) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }

  // Elimination order: the other blocks by AMD on their block graph, then
  // the wanted blocks (in the order asked).
  std::vector<int> order;
  order.reserve(nb);
  {
    std::vector<int> others;
    std::vector<int> local(nb, -1);
    for (int b = 0; b < nb; ++b) {
      if (is_wanted[b] == 0) {
        local[b] = static_cast<int>(others.size());
        others.push_back(b);
      }
    }
    if (!others.empty()) {
      std::vector<Eigen::Triplet<double, int>> pattern_entries;
      for (const int b : others) {
        pattern_entries.emplace_back(local[b], local[b], 1.0);
        for (const int c : neighbours[b]) {
          if (local[c] >= 0) pattern_entries.emplace_back(local[b], local[c], 1.0);
        }
      }
      const int no = static_cast<int>(others.size());
      Eigen::SparseMatrix<double, Eigen::ColMajor, int> pattern(no, no);
      pattern.setFromTriplets(pattern_entries.begin(), pattern_entries.end());
      Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm;
      Eigen::AMDOrdering<int>()(pattern, perm);
      // perm maps the elimination position to the block (Eigen's orderings
      // return the inverse permutation).
      for (int k = 0; k < no; ++k) order.push_back(others[perm.indices()[k]]);
    }
    order.insert(order.end(), wanted_index.begin(), wanted_index.end());
  }
  std::vector<int> position(nb), offset(nb), tangent(nb);
  int n = 0;
  for (int k = 0; k < nb; ++k) {
    const int b = order[k];
    position[b] = k;
    offset[b] = n;
    tangent[b] = blocks[b].TangentSize();
    n += tangent[b];
  }
  const int n_wanted = n - offset[wanted_index.front()];

  // The upper triangle of H in compressed columns. Column block c holds the
  // row blocks r with position[r] <= position[c], sorted by position (the
  // diagonal block last, truncated to the upper triangle); base[c][i] is the
  // offset of row block rows[c][i] inside each scalar column of c.
  std::vector<std::vector<int>> rows(nb), base(nb);
  SparseInformation& H = workspace->H;
  H.resize(n, n);
  {
    std::vector<Eigen::Index> outer(n + 1, 0);
    for (int k = 0; k < nb; ++k) {
      const int c = order[k];
      for (const int r : neighbours[c]) {
        if (position[r] < position[c]) rows[c].push_back(r);
      }
      std::sort(rows[c].begin(), rows[c].end(), [&position](int a, int b) {
        return position[a] < position[b];
      });
      rows[c].push_back(c);
      int above = 0;
      for (const int r : rows[c]) {
        base[c].push_back(above);
        above += tangent[r];
      }
      above -= tangent[c];
      for (int j = 0; j < tangent[c]; ++j) {
        outer[offset[c] + j + 1] = outer[offset[c] + j] + above + j + 1;
      }
    }
    H.resizeNonZeros(outer[n]);
    std::copy(outer.begin(), outer.end(), H.outerIndexPtr());
    Eigen::Index* inner = H.innerIndexPtr();
    for (int k = 0; k < nb; ++k) {
      const int c = order[k];
      for (int j = 0; j < tangent[c]; ++j) {
        int p = outer[offset[c] + j];
        for (const int r : rows[c]) {
          const int rn = r == c ? j + 1 : tangent[r];
          for (int i = 0; i < rn; ++i) inner[p++] = offset[r] + i;
        }
      }
    }
    std::fill(H.valuePtr(), H.valuePtr() + outer[n], 0.0);
  }
  const Eigen::Index* outer = H.outerIndexPtr();
  double* values = H.valuePtr();
  const auto base_of = [&rows, &base, &position](int r, int c) {
    const std::vector<int>& rc = rows[c];
    const auto it = std::lower_bound(
        rc.begin(), rc.end(), r, [&position](int a, int b) { return position[a] < position[b]; });
    return base[c][it - rc.begin()];
  };

  // Accumulate J^T J factor by factor (the buffers live across factors: a
  // window has about a thousand of them per call).
  std::vector<const double*> params;
  std::vector<RowMajorXd> J_ambient;
  std::vector<double*> J_ptrs;
  std::vector<Eigen::MatrixXd> J;
  Eigen::VectorXd r;
  Eigen::MatrixXd block;
  for (std::size_t f = 0; f < factors.size(); ++f) {
    const FactorRef& factor = factors[f];
    const int m = factor.cost->num_residuals();
    const std::vector<int32_t>& sizes = factor.cost->parameter_block_sizes();
    const std::size_t nf = factor.blocks.size();
    params.resize(nf);
    J_ambient.resize(nf);
    J_ptrs.resize(nf);
    J.resize(nf);
    for (std::size_t k = 0; k < nf; ++k) {
      params[k] = factor.blocks[k].values;
      J_ambient[k].resize(m, sizes[k]);
      J_ptrs[k] = J_ambient[k].data();
    }
    r.resize(m);
    if (!factor.cost->Evaluate(params.data(), r.data(), J_ptrs.data()) || !r.allFinite()) {
      return fail("a factor failed to evaluate or gave a non-finite residual");
    }
    for (std::size_t k = 0; k < nf; ++k) {
      // Euclidean: the tangent Jacobian is the ambient one.
      if (factor.blocks[k].manifold == nullptr) {
        J[k] = J_ambient[k];
      } else {
        J[k] = J_ambient[k] * PlusJacobian(factor.blocks[k]);
      }
    }
    if (factor.loss != nullptr) {
      // Ceres' corrector (internal/ceres/corrector.cc): with s = |r|^2 and
      // rho'' > 0, J <- sqrt(rho') (J - alpha / s r r^T J),
      // alpha = 1 - sqrt(1 + 2 s rho'' / rho'); else J <- sqrt(rho') J.
      const double sq_norm = r.squaredNorm();
      double rho[3];
      factor.loss->Evaluate(sq_norm, rho);
      const double sqrt_rho1 = std::sqrt(rho[1]);
      double alpha_sq_norm = 0.0;
      if (sq_norm > 0.0 && rho[2] > 0.0) {
        const double D = 1.0 + 2.0 * sq_norm * rho[2] / rho[1];
        alpha_sq_norm = (1.0 - std::sqrt(D)) / sq_norm;
      }
      for (Eigen::MatrixXd& Jk : J) {
        if (alpha_sq_norm != 0.0) {
          const Eigen::RowVectorXd rJ = r.transpose() * Jk;
          Jk -= alpha_sq_norm * r * rJ;
        }
        Jk *= sqrt_rho1;
      }
    }
    for (const Eigen::MatrixXd& Jk : J) {
      if (!Jk.allFinite()) return fail("a factor gave a non-finite Jacobian");
    }
    for (std::size_t a = 0; a < nf; ++a) {
      for (std::size_t c = 0; c < nf; ++c) {
        const int ba = factor_blocks[f][a], bc = factor_blocks[f][c];
        if (position[ba] > position[bc]) continue;
        block.noalias() = J[a].transpose() * J[c];
        const int row_base = base_of(ba, bc);
        for (int j = 0; j < tangent[bc]; ++j) {
          double* column = values + outer[offset[bc] + j] + row_base;
          const int rn = ba == bc ? j + 1 : tangent[ba];
          for (int i = 0; i < rn; ++i) column[i] += block(i, j);
        }
      }
    }
  }

  // H = L L^T in this order; the wanted blocks' marginal from L's trailing block.
  auto& llt = workspace->llt;
  llt.compute(H);
  if (llt.info() != Eigen::Success) return fail("the information matrix is not positive definite");
  const SparseInformation& L = llt.matrixL().nestedExpression();
  double pivot_min = std::numeric_limits<double>::infinity(), pivot_max = 0.0;
  const int first = n - n_wanted;
  Eigen::MatrixXd L_ww = Eigen::MatrixXd::Zero(n_wanted, n_wanted);
  for (int j = 0; j < n; ++j) {
    for (SparseInformation::InnerIterator it(L, j); it; ++it) {
      if (it.row() == j) {
        pivot_min = std::min(pivot_min, it.value());
        pivot_max = std::max(pivot_max, it.value());
      }
      if (j >= first) L_ww(it.row() - first, j - first) = it.value();
    }
  }
  // The pivots of H = L L^T are L_jj^2: a ratio below 1e-14 is a rank
  // deficiency (Cholesky of a singular H leaves pivots of rounding size).
  if (!(pivot_min * pivot_min > 1e-14 * pivot_max * pivot_max)) {
    return fail("the information matrix is rank-deficient (Cholesky pivots " +
                std::to_string(pivot_min) + " and " + std::to_string(pivot_max) + ")");
  }
  const Eigen::MatrixXd L_inv =
      L_ww.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n_wanted, n_wanted));
  for (const int w : wanted_index) {
    const int o = offset[w] - first, t = tangent[w];
    // Column block w of L_ww^-1 is zero above row o (lower triangular).
    const Eigen::MatrixXd column = L_inv.block(o, o, n_wanted - o, t);
    const Eigen::MatrixXd sigma_tangent = column.transpose() * column;
    const RowMajorXd P = PlusJacobian(blocks[w]);
    covariances->push_back(P * sigma_tangent * P.transpose());
  }
  return true;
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
