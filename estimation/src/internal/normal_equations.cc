#include "internal/normal_equations.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <camd.h>

namespace bcm::estimation::internal {
namespace {

using RowMajorXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using SparseInformation = Eigen::SparseMatrix<double, Eigen::ColMajor, Eigen::Index>;

bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

// The block graph: each block's neighbours through a factor, sorted.
std::vector<std::vector<int>> BlockGraph(const std::vector<std::vector<int>>& factor_blocks,
                                         int nb) {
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
  return neighbours;
}

// Elimination order: approximate minimum degree on the block graph,
// constrained (CAMD) to put the `last` blocks (is_last, in_last of them)
// after all others. (AMD on the other blocks alone, then the `last` ones,
// ignores the fill they bring: measured 8 % more entries in L and 30 % more
// factorisation time on a 20-people window, docs/slammot.md "Solver".)
// False with *why if CAMD fails.
bool EliminationOrder(const std::vector<std::vector<int>>& neighbours,
                      const std::vector<char>& is_last,
                      int in_last,
                      std::vector<int>* order,
                      std::string* why) {
  const int nb = static_cast<int>(neighbours.size());
  order->assign(nb, 0);
  if (nb == 0) return true;
  std::vector<int> Ap(nb + 1, 0), Ai, C(nb, 0);
  for (int b = 0; b < nb; ++b) {
    Ai.insert(Ai.end(), neighbours[b].begin(), neighbours[b].end());
    Ap[b + 1] = static_cast<int>(Ai.size());
    C[b] = is_last[b] != 0 ? 1 : 0;
  }
  if (Ai.empty()) Ai.push_back(0);  // CAMD refuses a null array (no edges)
  // CAMD's constraint sets must lie in 0..n-1 (a single block in set 1
  // is out of range): with every block in one set, no constraint.
  const bool constrained = in_last > 0 && in_last < nb;
  const int status = camd_order(
      nb, Ap.data(), Ai.data(), order->data(), nullptr, nullptr, constrained ? C.data() : nullptr);
  if (status != CAMD_OK && status != CAMD_OK_BUT_JUMBLED) {
    return Fail(why, "CAMD ordering failed with status " + std::to_string(status));
  }
  return true;
}

}  // namespace

struct NormalEquations::Impl {
  const std::vector<FactorRef>* factors = nullptr;
  // Per factor: its blocks' indices, and for each ordered pair (a, c) of its
  // blocks with position[a] <= position[c] the offset of block a's rows in
  // block column c (-1 for the other pairs), row-major nf x nf.
  std::vector<std::vector<int>> factor_blocks;
  std::vector<std::vector<int>> pair_base;
  std::vector<int> position, offset, tangent;
  std::vector<Eigen::Index> diagonal;  // index of H(j, j) in H's values
  int first_last = 0;                  // tangent offset of the first `last` block
  std::vector<int> last_index;         // the `last` blocks, in the order given
  SparseInformation H, H_damped;
  Eigen::SimplicialLLT<SparseInformation, Eigen::Upper, Eigen::NaturalOrdering<Eigen::Index>> llt;
  bool factored = false;
  std::vector<double> saved;
  // Evaluation buffers (kept: a window has about a thousand factors).
  std::vector<const double*> params;
  std::vector<RowMajorXd> J_ambient;
  std::vector<double*> J_ptrs;
  std::vector<Eigen::MatrixXd> J;
  std::vector<RowMajorXd> plus_jacobian;  // per block, at the values of Linearize
  Eigen::VectorXd r;
  Eigen::MatrixXd block;

  // The stages of SetStructure, in order. The blocks of `factors` indexed
  // in order of appearance (into *blocks), each factor's blocks, and the
  // `last` blocks (marked in *is_last); false with *why for a `last` block
  // in no factor or given twice.
  bool IndexBlocks(const std::vector<FactorRef>& factors,
                   const std::vector<BlockRef>& last,
                   std::vector<BlockRef>* blocks,
                   std::vector<char>* is_last,
                   std::string* why);
  // Each block's position, offset and tangent size in the elimination
  // order; returns the tangent size of all blocks.
  int PlaceBlocks(const std::vector<int>& order, const std::vector<BlockRef>& blocks);
  // The upper triangle of H (n x n) in compressed columns, zeroed, and the
  // index of each diagonal entry. Column block c holds the row blocks r
  // with position[r] <= position[c], sorted by position (the diagonal block
  // last, truncated to the upper triangle); (*base)[c][i] is the offset of
  // row block (*rows)[c][i] inside each scalar column of c.
  void BuildPattern(const std::vector<int>& order,
                    const std::vector<std::vector<int>>& neighbours,
                    int n,
                    std::vector<std::vector<int>>* rows,
                    std::vector<std::vector<int>>* base);
  // Each factor's block pairs: where block a's rows sit in block column c.
  void SetPairBases(const std::vector<std::vector<int>>& rows,
                    const std::vector<std::vector<int>>& base);
};

NormalEquations::NormalEquations() : impl_(std::make_unique<Impl>()) {}
NormalEquations::~NormalEquations() = default;

bool NormalEquations::Impl::IndexBlocks(const std::vector<FactorRef>& factors,
                                        const std::vector<BlockRef>& last,
                                        std::vector<BlockRef>* blocks,
                                        std::vector<char>* is_last,
                                        std::string* why) {
  std::unordered_map<const double*, int> index;
  factor_blocks.resize(factors.size());
  for (std::size_t f = 0; f < factors.size(); ++f) {
    factor_blocks[f].clear();
    for (const BlockRef& b : factors[f].blocks) {
      const auto [it, added] = index.emplace(b.values, static_cast<int>(blocks->size()));
      if (added) blocks->push_back(b);
      factor_blocks[f].push_back(it->second);
    }
  }
  is_last->assign(blocks->size(), 0);
  last_index.clear();
  for (const BlockRef& w : last) {
    const auto it = index.find(w.values);
    if (it == index.end()) return Fail(why, "a block whose covariance is wanted is in no factor");
    if ((*is_last)[it->second] != 0) return Fail(why, "a block is wanted twice");
    (*is_last)[it->second] = 1;
    last_index.push_back(it->second);
  }
  return true;
}

int NormalEquations::Impl::PlaceBlocks(const std::vector<int>& order,
                                       const std::vector<BlockRef>& blocks) {
  const int nb = static_cast<int>(blocks.size());
  position.assign(nb, 0);
  offset.assign(nb, 0);
  tangent.assign(nb, 0);
  int n = 0;
  for (int k = 0; k < nb; ++k) {
    const int b = order[k];
    position[b] = k;
    offset[b] = n;
    tangent[b] = blocks[b].TangentSize();
    n += tangent[b];
  }
  first_last = n;
  for (const int w : last_index) first_last = std::min(first_last, offset[w]);
  return n;
}

void NormalEquations::Impl::BuildPattern(const std::vector<int>& order,
                                         const std::vector<std::vector<int>>& neighbours,
                                         int n,
                                         std::vector<std::vector<int>>* rows,
                                         std::vector<std::vector<int>>* base) {
  const int nb = static_cast<int>(order.size());
  rows->assign(nb, {});
  base->assign(nb, {});
  H.resize(n, n);
  std::vector<Eigen::Index> outer(n + 1, 0);
  for (int k = 0; k < nb; ++k) {
    const int c = order[k];
    std::vector<int>& rc = (*rows)[c];
    for (const int r : neighbours[c]) {
      if (position[r] < position[c]) rc.push_back(r);
    }
    std::sort(rc.begin(), rc.end(), [this](int a, int b) { return position[a] < position[b]; });
    rc.push_back(c);
    int above = 0;
    for (const int r : rc) {
      (*base)[c].push_back(above);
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
      Eigen::Index p = outer[offset[c] + j];
      for (const int r : (*rows)[c]) {
        const int rn = r == c ? j + 1 : tangent[r];
        for (int i = 0; i < rn; ++i) inner[p++] = offset[r] + i;
      }
    }
  }
  std::fill(H.valuePtr(), H.valuePtr() + outer[n], 0.0);
  diagonal.resize(n);
  for (int j = 0; j < n; ++j) diagonal[j] = outer[j + 1] - 1;
}

void NormalEquations::Impl::SetPairBases(const std::vector<std::vector<int>>& rows,
                                         const std::vector<std::vector<int>>& base) {
  pair_base.resize(factor_blocks.size());
  for (std::size_t f = 0; f < factor_blocks.size(); ++f) {
    const std::vector<int>& fb = factor_blocks[f];
    const std::size_t nf = fb.size();
    std::vector<int>& pb = pair_base[f];
    pb.assign(nf * nf, -1);
    for (std::size_t a = 0; a < nf; ++a) {
      for (std::size_t c = 0; c < nf; ++c) {
        const int ba = fb[a], bc = fb[c];
        if (position[ba] > position[bc]) continue;
        const std::vector<int>& rc = rows[bc];
        const auto it = std::lower_bound(
            rc.begin(), rc.end(), ba, [this](int x, int y) { return position[x] < position[y]; });
        pb[a * nf + c] = base[bc][it - rc.begin()];
      }
    }
  }
}

bool NormalEquations::SetStructure(const std::vector<FactorRef>& factors,
                                   const std::vector<BlockRef>& last,
                                   std::string* why) {
  Impl& m = *impl_;
  m.factors = &factors;
  m.factored = false;
  factored_damping_ = -1.0;
  blocks_.clear();

  // The blocks, indexed in order of appearance, and each factor's blocks.
  std::vector<char> is_last;
  if (!m.IndexBlocks(factors, last, &blocks_, &is_last, why)) return false;
  const std::vector<std::vector<int>> neighbours = BlockGraph(m.factor_blocks, num_blocks());
  std::vector<int> order;
  if (!EliminationOrder(neighbours, is_last, static_cast<int>(m.last_index.size()), &order, why)) {
    return false;
  }
  n_ = m.PlaceBlocks(order, blocks_);
  std::vector<std::vector<int>> rows, base;
  m.BuildPattern(order, neighbours, n_, &rows, &base);
  m.SetPairBases(rows, base);

  m.H_damped = m.H;
  m.llt.analyzePattern(m.H);
  g_ = Eigen::VectorXd::Zero(n_);
  cost_ = 0.0;
  return true;
}

bool NormalEquations::Linearize(std::string* why) {
  Impl& m = *impl_;
  const std::vector<FactorRef>& factors = *m.factors;
  const Eigen::Index* outer = m.H.outerIndexPtr();
  double* values = m.H.valuePtr();
  std::fill(values, values + m.H.nonZeros(), 0.0);
  g_.setZero();
  double cost = 0.0;
  m.plus_jacobian.resize(blocks_.size());
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const BlockRef& block = blocks_[b];
    if (block.manifold == nullptr) continue;
    RowMajorXd& P = m.plus_jacobian[b];
    P.resize(block.ambient_size, block.manifold->TangentSize());
    if (!block.manifold->PlusJacobian(block.values, P.data()) || !P.allFinite()) {
      return Fail(why, "a manifold's PlusJacobian failed or is not finite");
    }
  }
  for (std::size_t f = 0; f < factors.size(); ++f) {
    const FactorRef& factor = factors[f];
    const std::vector<int>& fb = m.factor_blocks[f];
    const int rows = factor.cost->num_residuals();
    const std::vector<int32_t>& sizes = factor.cost->parameter_block_sizes();
    const std::size_t nf = factor.blocks.size();
    m.params.resize(nf);
    m.J_ambient.resize(nf);
    m.J_ptrs.resize(nf);
    m.J.resize(nf);
    for (std::size_t k = 0; k < nf; ++k) {
      m.params[k] = factor.blocks[k].values;
      m.J_ambient[k].resize(rows, sizes[k]);
      m.J_ptrs[k] = m.J_ambient[k].data();
    }
    m.r.resize(rows);
    if (!factor.cost->Evaluate(m.params.data(), m.r.data(), m.J_ptrs.data()) || !m.r.allFinite()) {
      return Fail(why, "a factor failed to evaluate or gave a non-finite residual");
    }
    for (std::size_t k = 0; k < nf; ++k) {
      // Euclidean: the tangent Jacobian is the ambient one.
      if (factor.blocks[k].manifold == nullptr) {
        m.J[k] = m.J_ambient[k];
      } else {
        m.J[k].noalias() = m.J_ambient[k] * m.plus_jacobian[fb[k]];
      }
    }
    const double sq_norm = m.r.squaredNorm();
    if (factor.loss != nullptr) {
      // Ceres' corrector (internal/ceres/corrector.cc): with s = |r|^2,
      // r <- sqrt(rho') / (1 - alpha) r and
      // J <- sqrt(rho') (J - alpha / s r r^T J), alpha = 1 - sqrt(1 + 2 s
      // rho'' / rho') where rho'' > 0, else alpha = 0; then J^T r is the
      // gradient rho' J^T r of 1/2 rho(|r|^2).
      double rho[3];
      factor.loss->Evaluate(sq_norm, rho);
      cost += 0.5 * rho[0];
      if (!(rho[1] > 0.0)) continue;  // no information at this point
      const double sqrt_rho1 = std::sqrt(rho[1]);
      double alpha = 0.0;
      if (sq_norm > 0.0 && rho[2] > 0.0) {
        const double D = 1.0 + 2.0 * sq_norm * rho[2] / rho[1];
        alpha = 1.0 - std::sqrt(D);
      }
      for (Eigen::MatrixXd& Jk : m.J) {
        if (alpha != 0.0) {
          const Eigen::RowVectorXd rJ = m.r.transpose() * Jk;
          Jk -= (alpha / sq_norm) * m.r * rJ;
        }
        Jk *= sqrt_rho1;
      }
      m.r *= sqrt_rho1 / (1.0 - alpha);
    } else {
      cost += 0.5 * sq_norm;
    }
    for (const Eigen::MatrixXd& Jk : m.J) {
      if (!Jk.allFinite()) return Fail(why, "a factor gave a non-finite Jacobian");
    }
    const std::vector<int>& pb = m.pair_base[f];
    for (std::size_t a = 0; a < nf; ++a) {
      const int ba = fb[a];
      g_.segment(m.offset[ba], m.tangent[ba]).noalias() += m.J[a].transpose() * m.r;
      for (std::size_t c = 0; c < nf; ++c) {
        const int row_base = pb[a * nf + c];
        if (row_base < 0) continue;
        const int bc = fb[c];
        m.block.noalias() = m.J[a].transpose() * m.J[c];
        for (int j = 0; j < m.tangent[bc]; ++j) {
          double* column = values + outer[m.offset[bc] + j] + row_base;
          const int rn = ba == bc ? j + 1 : m.tangent[ba];
          for (int i = 0; i < rn; ++i) column[i] += m.block(i, j);
        }
      }
    }
  }
  if (!std::isfinite(cost)) return Fail(why, "the cost is not finite");
  cost_ = cost;
  return true;
}

bool NormalEquations::EvaluateCost(double* cost) const {
  Impl& m = *impl_;
  double total = 0.0;
  for (const FactorRef& factor : *m.factors) {
    const std::size_t nf = factor.blocks.size();
    m.params.resize(nf);
    for (std::size_t k = 0; k < nf; ++k) m.params[k] = factor.blocks[k].values;
    m.r.resize(factor.cost->num_residuals());
    if (!factor.cost->Evaluate(m.params.data(), m.r.data(), nullptr)) return false;
    const double sq_norm = m.r.squaredNorm();
    if (factor.loss != nullptr) {
      double rho[3];
      factor.loss->Evaluate(sq_norm, rho);
      total += 0.5 * rho[0];
    } else {
      total += 0.5 * sq_norm;
    }
  }
  if (!std::isfinite(total)) return false;
  *cost = total;
  return true;
}

bool NormalEquations::Factorize(double damping) {
  Impl& m = *impl_;
  m.factored = false;
  const Eigen::Index nnz = m.H.nonZeros();
  std::copy(m.H.valuePtr(), m.H.valuePtr() + nnz, m.H_damped.valuePtr());
  if (damping > 0.0) {
    double* d = m.H_damped.valuePtr();
    for (int j = 0; j < n_; ++j) {
      const double h = m.H.valuePtr()[m.diagonal[j]];
      d[m.diagonal[j]] += damping * std::min(std::max(h, 1e-6), 1e32);
    }
  }
  m.llt.factorize(m.H_damped);
  if (m.llt.info() != Eigen::Success) return false;
  // The pivots of H = L L^T are L_jj^2 (the first entry of each column of
  // L): a ratio below 1e-14 is a rank deficiency (Cholesky of a singular
  // matrix leaves pivots of rounding size).
  const SparseInformation& L = m.llt.matrixL().nestedExpression();
  double pivot_min = std::numeric_limits<double>::infinity(), pivot_max = 0.0;
  for (int j = 0; j < n_; ++j) {
    const Eigen::Index p = L.outerIndexPtr()[j];
    const double v = L.innerIndexPtr()[p] == j ? L.valuePtr()[p] : 0.0;
    pivot_min = std::min(pivot_min, v);
    pivot_max = std::max(pivot_max, v);
  }
  if (n_ > 0 && !(pivot_min * pivot_min > 1e-14 * pivot_max * pivot_max)) return false;
  m.factored = true;
  factored_damping_ = damping;
  return true;
}

Eigen::VectorXd NormalEquations::Solve(const Eigen::VectorXd& rhs) const {
  return impl_->llt.solve(rhs);
}

double NormalEquations::ModelDecrease(const Eigen::VectorXd& dx) const {
  const Eigen::VectorXd Hdx = impl_->H.selfadjointView<Eigen::Upper>() * dx;
  return -(g_.dot(dx) + 0.5 * dx.dot(Hdx));
}

bool NormalEquations::Plus(const Eigen::VectorXd& dx) {
  Impl& m = *impl_;
  std::vector<double> x_plus;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const BlockRef& block = blocks_[b];
    const double* delta = dx.data() + m.offset[b];
    if (block.manifold == nullptr) {
      for (int i = 0; i < block.ambient_size; ++i) block.values[i] += delta[i];
    } else {
      x_plus.resize(block.ambient_size);
      if (!block.manifold->Plus(block.values, delta, x_plus.data())) {
        RestoreValues();
        return false;
      }
      std::copy(x_plus.begin(), x_plus.end(), block.values);
    }
    for (int i = 0; i < block.ambient_size; ++i) {
      if (!std::isfinite(block.values[i])) {
        RestoreValues();
        return false;
      }
    }
  }
  return true;
}

void NormalEquations::SaveValues() {
  Impl& m = *impl_;
  m.saved.clear();
  for (const BlockRef& b : blocks_)
    m.saved.insert(m.saved.end(), b.values, b.values + b.ambient_size);
}

void NormalEquations::RestoreValues() {
  Impl& m = *impl_;
  std::size_t k = 0;
  for (const BlockRef& b : blocks_) {
    if (k + b.ambient_size > m.saved.size()) return;
    std::copy(m.saved.begin() + k, m.saved.begin() + k + b.ambient_size, b.values);
    k += b.ambient_size;
  }
}

double NormalEquations::ValuesNorm() const {
  double s = 0.0;
  for (const BlockRef& b : blocks_) {
    for (int i = 0; i < b.ambient_size; ++i) s += b.values[i] * b.values[i];
  }
  return std::sqrt(s);
}

bool NormalEquations::TrailingCovariances(std::vector<Eigen::MatrixXd>* covariances,
                                          std::string* why) const {
  const Impl& m = *impl_;
  covariances->clear();
  if (!m.factored) return Fail(why, "no factorisation to take covariances from");
  const int first = m.first_last;
  const int n_wanted = n_ - first;
  const SparseInformation& L = m.llt.matrixL().nestedExpression();
  Eigen::MatrixXd L_ww = Eigen::MatrixXd::Zero(n_wanted, n_wanted);
  for (int j = first; j < n_; ++j) {
    for (SparseInformation::InnerIterator it(L, j); it; ++it) {
      L_ww(it.row() - first, j - first) = it.value();
    }
  }
  const Eigen::MatrixXd L_inv =
      L_ww.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n_wanted, n_wanted));
  for (const int w : m.last_index) {
    const int o = m.offset[w] - first, t = m.tangent[w];
    // Column block w of L_ww^-1 is zero above row o (lower triangular).
    const Eigen::MatrixXd column = L_inv.block(o, o, n_wanted - o, t);
    const Eigen::MatrixXd sigma_tangent = column.transpose() * column;
    const RowMajorXd P = PlusJacobian(blocks_[w]);
    covariances->push_back(P * sigma_tangent * P.transpose());
  }
  return true;
}

namespace {

// MinimizeLm's starting point: linearised, its cost recorded. False when
// the minimisation ends there (the evaluation failed, or the gradient is
// already within gradient_tolerance), with the result's message.
bool LinearizeStart(NormalEquations* ne, const LmOptions& options, LmResult* result) {
  std::string why;
  if (!ne->Linearize(&why)) {
    result->failed = true;
    result->message = "initial evaluation: " + why;
    return false;
  }
  result->initial_cost = result->final_cost = ne->cost();
  if (ne->tangent_size() == 0 ||
      ne->gradient().lpNorm<Eigen::Infinity>() <= options.gradient_tolerance) {
    result->converged = true;
    result->message = "gradient tolerance reached at the start";
    return false;
  }
  return true;
}

}  // namespace

void MinimizeLm(NormalEquations* ne, const LmOptions& options, LmResult* result) {
  *result = LmResult();
  if (!LinearizeStart(ne, options, result)) return;
  std::string why;
  double cost = ne->cost();
  double radius = options.initial_radius;
  double decrease_factor = 2.0;
  // Whether the last factorisation is of H at the current values.
  bool factor_current = false;
  const auto finish = [&](bool converged, const std::string& message) {
    result->converged = converged;
    result->factor_at_final_values = factor_current;
    result->final_cost = cost;
    result->message = message;
  };
  const auto shrink = [&]() {
    radius /= decrease_factor;
    decrease_factor *= 2.0;
    return radius >= options.min_radius;
  };
  while (result->iterations < options.max_iterations) {
    ++result->iterations;
    factor_current = false;
    if (!ne->Factorize(1.0 / radius)) {
      if (!shrink()) {
        result->failed = true;
        finish(false, "the damped normal equations stayed singular");
        return;
      }
      continue;
    }
    factor_current = true;
    const Eigen::VectorXd dx = ne->Solve(-ne->gradient());
    if (!dx.allFinite()) {
      if (!shrink()) {
        result->failed = true;
        finish(false, "the damped normal equations gave a non-finite step");
        return;
      }
      continue;
    }
    if (dx.norm() <=
        options.parameter_tolerance * (ne->ValuesNorm() + options.parameter_tolerance)) {
      finish(true, "parameter tolerance reached");
      return;
    }
    const double model_decrease = ne->ModelDecrease(dx);
    ne->SaveValues();
    double new_cost = 0.0;
    if (!ne->Plus(dx) || !ne->EvaluateCost(&new_cost)) {
      ne->RestoreValues();
      shrink();
      continue;
    }
    const double actual = cost - new_cost;
    if (std::abs(actual) <= options.function_tolerance * cost) {
      if (actual >= 0.0) {
        ++result->successful;
        cost = new_cost;
        factor_current = false;
      } else {
        ne->RestoreValues();
      }
      finish(true, "function tolerance reached");
      return;
    }
    const double rho = model_decrease > 0.0 ? actual / model_decrease : -1.0;
    if (rho <= options.min_relative_decrease) {
      ne->RestoreValues();
      shrink();
      continue;
    }
    ++result->successful;
    cost = new_cost;
    factor_current = false;
    radius = std::min(options.max_radius,
                      radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3)));
    decrease_factor = 2.0;
    if (result->iterations == options.max_iterations) break;
    if (!ne->Linearize(&why)) {
      result->failed = true;
      finish(false, "evaluation: " + why);
      return;
    }
    if (ne->gradient().lpNorm<Eigen::Infinity>() <= options.gradient_tolerance) {
      finish(true, "gradient tolerance reached");
      return;
    }
  }
  finish(false, "iteration cap reached");
}

}  // namespace bcm::estimation::internal
