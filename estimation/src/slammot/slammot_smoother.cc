#include "bcm/estimation/slammot/slammot_smoother.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>
#include <ceres/version.h>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

#include "internal/marginalization.h"
#include "internal/normal_equations.h"
#include "internal/se2_ceres.h"
#include "internal/slammot_factors.h"

namespace bcm::estimation {

const char* ToString(PersonMotionMode mode) {
  switch (mode) {
    case PersonMotionMode::kWalking:
      return "walking";
    case PersonMotionMode::kStationary:
      return "stationary";
  }
  return "unknown";
}

PersonMotionMode PersonMotionModeFromString(const std::string& name) {
  for (PersonMotionMode m : {PersonMotionMode::kWalking, PersonMotionMode::kStationary}) {
    if (name == ToString(m)) return m;
  }
  throw InputError("PersonMotionModeFromString: unknown motion mode '" + name +
                   "' (expected walking or stationary)");
}

bool SlammotSmoother::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Rule(window_s > 0.0, "window_s", window_s, "must be > 0 (+infinity for batch)");
  check.Positive("walking_accel_sd", walking_accel_sd);
  check.Positive("stationary_accel_sd", stationary_accel_sd);
  check.Positive("stationary_speed_sd", stationary_speed_sd);
  check.Rule(person_obs_huber_m > 0.0,
             "person_obs_huber_m",
             person_obs_huber_m,
             "must be > 0 (+infinity: no loss)");
  check.AtLeast("max_iterations", max_iterations, 1);
  check.Positive("function_tolerance", function_tolerance);
  check.Rule(solver == Solver::kBuiltin || solver == Solver::kCeres,
             "solver",
             static_cast<int>(solver),
             "is not a Solver (kBuiltin, kCeres)");
  check.AtLeast("num_threads", num_threads, 1);
  check.Positive("prior_p_sd_m", prior_p_sd_m);
  check.Positive("prior_v_sd", prior_v_sd);
  check.InLeftOpenRange(
      "marginal_eigen_tolerance", marginal_eigen_tolerance, 0.0, 1e-3, "(0, 1e-3]");
  return check.ok();
}

std::string SlammotSmoother::Summary::BriefReport() const {
  std::ostringstream out;
  out << steps << " steps (" << marginalized_steps << " marginalized), " << person_states
      << " person states, " << observations << " observations, " << tracks_created
      << " tracks created, " << tracks_removed << " removed, " << solves << " solves, "
      << iterations << " iterations, last solve " << last_solve_ms << " ms, " << state_blocks
      << " state blocks (max " << max_state_blocks_in_window << "), " << residual_blocks
      << " residual blocks";
  if (failed_solves > 0) out << ", " << failed_solves << " failed solves";
  return out.str();
}

namespace {

using Array3 = std::array<double, 3>;
using Array4 = std::array<double, 4>;

struct PersonSlot {
  std::unique_ptr<Array4> x;
  std::int64_t motion_factor = -1;         // into this state; -1 for a new track or once in a prior
  std::int64_t zero_velocity_factor = -1;  // stationary mode only
  int prev_step = -1;
};

struct Step {
  int index = 0;
  double t = 0.0;
  std::unique_ptr<Array3> pose;
  std::map<int, PersonSlot> people;
  std::vector<std::pair<int, perception::BodyProbabilities>> body;
};

struct Track {
  int last_step = 0;
  PersonMotionMode mode = PersonMotionMode::kWalking;
  bool ended = false;
};

struct Factor {
  std::unique_ptr<ceres::CostFunction> cost;
  std::unique_ptr<ceres::LossFunction> loss;
  std::vector<double*> blocks;
  ceres::ResidualBlockId id = nullptr;
};

std::string Where(const char* function) { return std::string("SlammotSmoother::") + function; }

// Levenberg-Marquardt starts near Gauss-Newton (damping 1 / radius):
// warm-started from the previous solution, 1.9 instead of 3.4 iterations
// per Update (measured, docs/slammot.md).
constexpr double kInitialTrustRadius = 1e8;
// The largest relative damping of a final factorisation whose trailing
// block still serves as the gating covariance.
constexpr double kMaxReusedDamping = 1e-6;

void CheckFiniteTime(double t, const char* where) {
  if (!std::isfinite(t)) {
    std::ostringstream out;
    out << Where(where) << ": t " << t << " is not finite";
    throw InputError(out.str());
  }
}

void CheckFinitePose(const Pose2& T, const char* where, const char* what) {
  if (!T.IsFinite()) {
    std::ostringstream out;
    out << Where(where) << ": " << what << " (" << T.x() << ", " << T.y() << ", " << T.theta()
        << ") is not finite";
    throw InputError(out.str());
  }
}

// The lower Cholesky factor of an SPD covariance, or throws naming it.
template <int N>
Eigen::Matrix<double, N, N> CheckedCholesky(const Eigen::Matrix<double, N, N>& covariance,
                                            const char* where,
                                            const char* what) {
  bool ok = covariance.allFinite();
  Eigen::Matrix<double, N, N> L = Eigen::Matrix<double, N, N>::Zero();
  if (ok) {
    const double scale = covariance.cwiseAbs().maxCoeff();
    ok = scale > 0.0 && (covariance - covariance.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale;
    if (ok) {
      const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(0.5 *
                                                        (covariance + covariance.transpose()));
      ok = llt.info() == Eigen::Success;
      if (ok) {
        L = llt.matrixL();
        ok = L.diagonal().minCoeff() > 0.0;
      }
    }
  }
  if (!ok) {
    std::ostringstream out;
    out << Where(where) << ": " << what
        << " must be finite, symmetric and positive definite, got [";
    for (int r = 0; r < N; ++r) out << (r > 0 ? "; " : "") << covariance.row(r);
    out << "]";
    throw InputError(out.str());
  }
  return L;
}

// S with S^T S = covariance^-1 (upper triangular) for a 3x3 SPD covariance.
Eigen::Matrix3d SqrtInformationFromCovariance(const Eigen::Matrix3d& covariance,
                                              const char* where) {
  const Eigen::Matrix3d L = CheckedCholesky<3>(covariance, where, "covariance");
  // covariance^-1 = L^-T L^-1 = S^T S with S = L^-1.
  const Eigen::Matrix3d S = L.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity());
  return S;
}

}  // namespace

struct SlammotSmoother::Impl {
  Options options;
  // Manifolds outlive the problem (declared first) and every prior.
  internal::Se2Manifold se2_manifold;
  ceres::SubsetManifold fixed_heading_manifold{3, {2}};
  const ceres::Manifold* pose_manifold = nullptr;
  // The Ceres problem mirrors the factors only with Solver::kCeres.
  std::unique_ptr<ceres::Problem> problem;

  std::deque<Step> steps;
  std::map<int, Track> tracks;
  std::unordered_map<std::int64_t, Factor> factors;
  std::int64_t next_factor = 0;
  std::unordered_map<const double*, std::vector<std::int64_t>> block_factors;
  std::unordered_map<const double*, internal::BlockRef> block_info;
  std::vector<StepEstimate> finalized;
  Summary summary;

  // Marginal covariances at the current estimate, by block, computed on
  // request for the current robot pose and every track's latest state.
  mutable bool cov_valid = false;
  mutable bool cov_ok = false;
  mutable std::unordered_map<const double*, Eigen::MatrixXd> cov;
  mutable std::unique_ptr<internal::CovarianceWorkspace, internal::CovarianceWorkspaceDeleter>
      cov_workspace = internal::MakeCovarianceWorkspace();
  mutable std::vector<internal::FactorRef> cov_factors;
  // The built-in solver's normal equations and factor list (storage kept).
  internal::NormalEquations solve_equations;
  std::vector<internal::FactorRef> solve_factors;

  explicit Impl(const Options& o) : options(o) {
    pose_manifold = options.fix_robot_heading
                        ? static_cast<const ceres::Manifold*>(&fixed_heading_manifold)
                        : static_cast<const ceres::Manifold*>(&se2_manifold);
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.enable_fast_removal = true;
    if (options.solver == Options::Solver::kCeres) problem = std::make_unique<ceres::Problem>(po);
  }

  void Touch() { cov_valid = false; }

  void RequireInitialized(const char* where) const {
    if (steps.empty()) {
      throw InputError(Where(where) + ": not initialised (call Initialize first)");
    }
  }

  Step& StepAt(int index) { return steps[index - steps.front().index]; }
  const Step& StepAt(int index) const { return steps[index - steps.front().index]; }

  double Q(PersonMotionMode mode) const {
    const double sd =
        mode == PersonMotionMode::kWalking ? options.walking_accel_sd : options.stationary_accel_sd;
    return sd * sd;
  }

  void AddPoseBlock(Array3* pose) {
    if (problem) {
      problem->AddParameterBlock(pose->data(), 3, const_cast<ceres::Manifold*>(pose_manifold));
    }
    block_info[pose->data()] = {pose->data(), 3, pose_manifold};
  }
  void AddPersonBlock(Array4* x) {
    if (problem) problem->AddParameterBlock(x->data(), 4);
    block_info[x->data()] = {x->data(), 4, nullptr};
  }
  void RemoveBlock(double* values) {
    if (problem) problem->RemoveParameterBlock(values);
    block_info.erase(values);
    block_factors.erase(values);
  }

  std::int64_t AddFactor(std::unique_ptr<ceres::CostFunction> cost,
                         std::unique_ptr<ceres::LossFunction> loss,
                         std::vector<double*> blocks) {
    Factor f;
    if (problem) f.id = problem->AddResidualBlock(cost.get(), loss.get(), blocks);
    f.cost = std::move(cost);
    f.loss = std::move(loss);
    f.blocks = std::move(blocks);
    const std::int64_t id = next_factor++;
    for (double* b : f.blocks) block_factors[b].push_back(id);
    factors.emplace(id, std::move(f));
    return id;
  }

  void RemoveFactor(std::int64_t id) {
    auto it = factors.find(id);
    BCM_CHECK(it != factors.end(), "unknown factor " << id);
    if (problem) problem->RemoveResidualBlock(it->second.id);
    for (double* b : it->second.blocks) {
      auto bf = block_factors.find(b);
      if (bf == block_factors.end()) continue;
      auto& v = bf->second;
      v.erase(std::remove(v.begin(), v.end(), id), v.end());
    }
    factors.erase(it);
  }

  std::int64_t AddMotionFactor(double* x_prev, double* x_curr, double dt, PersonMotionMode mode) {
    return AddFactor(
        std::make_unique<internal::PersonMotionFactor>(dt, Q(mode)), nullptr, {x_prev, x_curr});
  }

  // Adds or removes the zero-velocity factor of a state to match `mode`.
  void SetZeroVelocity(PersonSlot* slot, PersonMotionMode mode) {
    const bool want = mode == PersonMotionMode::kStationary;
    if (want && slot->zero_velocity_factor < 0) {
      slot->zero_velocity_factor = AddFactor(
          std::make_unique<internal::PersonZeroVelocityFactor>(options.stationary_speed_sd),
          nullptr,
          {slot->x->data()});
    } else if (!want && slot->zero_velocity_factor >= 0) {
      RemoveFactor(slot->zero_velocity_factor);
      slot->zero_velocity_factor = -1;
    }
  }

  // The state of track `id` at the current step, created if needed (see
  // AddPersonObservation); `z_base` initialises a new track.
  PersonSlot& EnsureState(int id, const Eigen::Vector2d* z_base) {
    Step& cur = steps.back();
    auto found = cur.people.find(id);
    if (found != cur.people.end()) return found->second;
    PersonSlot slot;
    slot.x = std::make_unique<Array4>();
    auto track = tracks.find(id);
    if (track != tracks.end()) {
      const Step& prev = StepAt(track->second.last_step);
      const PersonSlot& prev_slot = prev.people.at(id);
      const double dt = cur.t - prev.t;
      const Eigen::Vector4d x_pred = internal::ConstantVelocityTransition(dt) *
                                     Eigen::Map<const Eigen::Vector4d>(prev_slot.x->data());
      Eigen::Map<Eigen::Vector4d>(slot.x->data()) = x_pred;
      AddPersonBlock(slot.x.get());
      slot.prev_step = prev.index;
      slot.motion_factor =
          AddMotionFactor(prev_slot.x->data(), slot.x->data(), dt, track->second.mode);
      track->second.last_step = cur.index;
      SetZeroVelocity(&slot, track->second.mode);
    } else {
      const double* pose = cur.pose->data();
      const Pose2 T_map_base(pose[0], pose[1], pose[2]);
      const Eigen::Vector2d p_map = T_map_base * *z_base;
      const Eigen::Vector4d x0(p_map.x(), p_map.y(), 0.0, 0.0);
      Eigen::Map<Eigen::Vector4d>(slot.x->data()) = x0;
      AddPersonBlock(slot.x.get());
      Eigen::Matrix4d S = Eigen::Matrix4d::Zero();
      S(0, 0) = S(1, 1) = 1.0 / options.prior_p_sd_m;
      S(2, 2) = S(3, 3) = 1.0 / options.prior_v_sd;
      AddFactor(std::make_unique<internal::PersonPriorFactor>(x0, S), nullptr, {slot.x->data()});
      Track t;
      t.last_step = cur.index;
      tracks.emplace(id, t);
      ++summary.tracks_created;
    }
    ++summary.person_states;
    return cur.people.emplace(id, std::move(slot)).first->second;
  }

  Track& LiveTrack(int id, const char* where) {
    auto it = tracks.find(id);
    if (it == tracks.end()) {
      std::ostringstream out;
      out << Where(where) << ": unknown track id " << id
          << " (never observed, or its states have left the window)";
      throw InputError(out.str());
    }
    if (it->second.ended) {
      std::ostringstream out;
      out << Where(where) << ": track id " << id << " was ended by EndPerson";
      throw InputError(out.str());
    }
    return it->second;
  }

  PersonEstimate Estimate(int id, const Step& step) const {
    const Array4& x = *step.people.at(id).x;
    PersonEstimate e;
    e.id = id;
    e.t = step.t;
    e.p_map = {x[0], x[1]};
    e.v_map = {x[2], x[3]};
    return e;
  }

  StepEstimate EstimateOf(const Step& step) const {
    StepEstimate s;
    s.index = step.index;
    s.t = step.t;
    const Array3& p = *step.pose;
    s.T_map_base = Pose2(p[0], p[1], p[2]);
    for (const auto& [id, slot] : step.people) s.people.push_back(Estimate(id, step));
    s.body = step.body;
    return s;
  }

  void UpdateBlockCounts() {
    summary.state_blocks = block_info.size();
    summary.residual_blocks = factors.size();
    summary.max_state_blocks_in_window =
        std::max(summary.max_state_blocks_in_window, summary.state_blocks);
  }

  // Eliminates the oldest step: its robot pose and person states.
  void MarginalizeOldest() {
    Step& old = steps.front();
    std::unordered_set<const double*> leaving;
    leaving.insert(old.pose->data());
    for (const auto& [id, slot] : old.people) leaving.insert(slot.x->data());
    std::vector<std::int64_t> ids;
    for (const double* b : leaving) {
      auto bf = block_factors.find(b);
      if (bf != block_factors.end()) ids.insert(ids.end(), bf->second.begin(), bf->second.end());
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<internal::FactorRef> refs;
    for (std::int64_t id : ids) {
      const Factor& f = factors.at(id);
      internal::FactorRef r;
      r.cost = f.cost.get();
      r.loss = f.loss.get();
      for (double* b : f.blocks) r.blocks.push_back(block_info.at(b));
      refs.push_back(std::move(r));
    }
    internal::MarginalizationOptions mo;
    mo.eigen_tolerance = options.marginal_eigen_tolerance;
    internal::MarginalPrior prior;
    std::string why;
    const bool has_prior = internal::Marginalize(refs, leaving, mo, &prior, &why);
    BCM_CHECK(has_prior || why.empty(), "marginalisation of step " << old.index << ": " << why);

    finalized.push_back(EstimateOf(old));
    for (std::int64_t id : ids) RemoveFactor(id);
    // A motion factor from a leaving state into a later one is in the
    // marginal prior now: the later slot no longer owns it (a change of
    // the track's mode cannot replace it).
    for (Step& later : steps) {
      for (auto& [id, slot] : later.people) {
        if (std::binary_search(ids.begin(), ids.end(), slot.motion_factor)) slot.motion_factor = -1;
      }
    }
    for (const auto& [id, slot] : old.people) {
      auto track = tracks.find(id);
      if (track != tracks.end() && track->second.last_step == old.index) {
        tracks.erase(track);
        ++summary.tracks_removed;
      }
      RemoveBlock(slot.x->data());
    }
    RemoveBlock(old.pose->data());
    if (has_prior) {
      summary.dropped_prior_directions += static_cast<std::size_t>(prior.dropped_directions);
      std::vector<double*> blocks = prior.values();
      AddFactor(std::make_unique<internal::LinearPriorFactor>(std::move(prior)),
                nullptr,
                std::move(blocks));
    }
    steps.pop_front();
    ++summary.marginalized_steps;
  }

  // The blocks whose covariance the gating asks for: the current robot
  // pose and every track's latest state (ended tracks' too if with_ended).
  std::vector<internal::BlockRef> WantedBlocks(bool with_ended) const {
    std::vector<internal::BlockRef> wanted;
    wanted.push_back(block_info.at(steps.back().pose->data()));
    for (const auto& [id, track] : tracks) {
      if (track.ended && !with_ended) continue;
      wanted.push_back(block_info.at(StepAt(track.last_step).people.at(id).x->data()));
    }
    return wanted;
  }

  // All factors as references, rebuilt in place (the vectors keep their
  // storage).
  void FactorRefs(std::vector<internal::FactorRef>* refs) const {
    refs->resize(factors.size());
    std::size_t k = 0;
    for (const auto& [fid, f] : factors) {
      internal::FactorRef& r = (*refs)[k++];
      r.cost = f.cost.get();
      r.loss = f.loss.get();
      r.blocks.clear();
      for (double* b : f.blocks) r.blocks.push_back(block_info.at(b));
    }
  }

  // The marginal covariances of the current robot pose and of every
  // track's latest state, from the window's information at the current
  // estimate (all factors, the marginalisation prior included): one sparse
  // Cholesky with these blocks ordered last (internal::MarginalCovariances;
  // equal to ceres::Covariance on the window problem, tested). Cached until
  // the next change (Touch). Tracks ended by EndPerson are left out (their
  // latest states lie back in the window, and ordering them last would add
  // fill) unless `needed`, the block the caller asks for, is one of theirs.
  void ComputeCovariances(const double* needed) const {
    if (cov_valid && (!cov_ok || cov.count(needed) != 0)) return;
    const bool with_ended = cov_valid;
    cov.clear();
    cov_valid = true;
    cov_ok = false;
    const std::vector<internal::BlockRef> wanted = WantedBlocks(with_ended);
    std::vector<internal::FactorRef>& refs = cov_factors;
    FactorRefs(&refs);
    std::vector<Eigen::MatrixXd> covariances;
    if (!internal::MarginalCovariances(refs, wanted, &covariances, nullptr, cov_workspace.get())) {
      return;
    }
    for (std::size_t w = 0; w < wanted.size(); ++w) {
      if (!covariances[w].allFinite()) {
        cov.clear();
        return;
      }
      cov[wanted[w].values] = covariances[w];
    }
    cov_ok = true;
  }

  // The stopping rules of both solvers. The parameter and gradient
  // tolerances follow the function tolerance, so that a tight
  // function_tolerance converges tightly (Ceres' parameter tolerance 1e-8
  // is relative to the whole state vector's norm).
  internal::LmOptions StopRules() const {
    internal::LmOptions lo;
    lo.max_iterations = options.max_iterations;
    lo.function_tolerance = options.function_tolerance;
    lo.parameter_tolerance = std::min(1e-8, options.function_tolerance);
    lo.gradient_tolerance = std::min(1e-10, 1e-4 * options.function_tolerance);
    lo.initial_radius = kInitialTrustRadius;
    return lo;
  }

  void SolveWithCeres() {
    const internal::LmOptions rules = StopRules();
    ceres::Solver::Options so;
    // Sparse normal equations with a simplicial Cholesky: on these
    // window-sized problems CXSparse measured about 10 % faster than Eigen's
    // and 2-3x faster than SuiteSparse's supernodal one (docs/slammot.md).
    // CXSparse left Ceres in 2.2: Eigen's is the fallback.
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
#if CERES_VERSION_MAJOR == 2 && CERES_VERSION_MINOR < 2 && !defined(CERES_NO_CXSPARSE)
    so.sparse_linear_algebra_library_type = ceres::CX_SPARSE;
#else
    so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
#endif
    so.initial_trust_region_radius = rules.initial_radius;
    so.max_num_iterations = rules.max_iterations;
    so.function_tolerance = rules.function_tolerance;
    so.parameter_tolerance = rules.parameter_tolerance;
    so.gradient_tolerance = rules.gradient_tolerance;
    so.num_threads = options.num_threads;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary cs;
    ceres::Solve(so, problem.get(), &cs);
    ++summary.solves;
    summary.iterations += cs.iterations.empty() ? 0 : cs.iterations.size() - 1;
    summary.last_message = cs.message;
    if (cs.termination_type == ceres::FAILURE) ++summary.failed_solves;
  }
};

SlammotSmoother::SlammotSmoother() : SlammotSmoother(Options()) {}

SlammotSmoother::SlammotSmoother(const Options& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "SlammotSmoother::Options: ");
  impl_ = std::make_unique<Impl>(options);
}

SlammotSmoother::~SlammotSmoother() = default;
SlammotSmoother::SlammotSmoother(SlammotSmoother&&) noexcept = default;
SlammotSmoother& SlammotSmoother::operator=(SlammotSmoother&&) noexcept = default;

void SlammotSmoother::Initialize(double t,
                                 const Pose2& T_map_base,
                                 const Eigen::Matrix3d& covariance) {
  if (!impl_->steps.empty()) throw InputError(Where("Initialize") + ": already initialised");
  CheckFiniteTime(t, "Initialize");
  CheckFinitePose(T_map_base, "Initialize", "T_map_base");
  const Eigen::Matrix3d S = SqrtInformationFromCovariance(covariance, "Initialize");
  Step step;
  step.index = 0;
  step.t = t;
  step.pose = std::make_unique<Array3>(Array3{T_map_base.x(), T_map_base.y(), T_map_base.theta()});
  impl_->AddPoseBlock(step.pose.get());
  impl_->AddFactor(
      std::make_unique<internal::Se2PriorFactor>(T_map_base, S), nullptr, {step.pose->data()});
  impl_->steps.push_back(std::move(step));
  ++impl_->summary.steps;
  impl_->UpdateBlockCounts();
  impl_->Touch();
}

int SlammotSmoother::AddRobotStep(double t,
                                  const Pose2& T_prev_curr,
                                  const Eigen::Matrix3d& covariance) {
  impl_->RequireInitialized("AddRobotStep");
  CheckFiniteTime(t, "AddRobotStep");
  const Step& prev = impl_->steps.back();
  if (!(t > prev.t)) {
    std::ostringstream out;
    out << Where("AddRobotStep") << ": t " << t << " must be greater than the previous step's t "
        << prev.t;
    throw InputError(out.str());
  }
  CheckFinitePose(T_prev_curr, "AddRobotStep", "T_prev_curr");
  const Eigen::Matrix3d S = SqrtInformationFromCovariance(covariance, "AddRobotStep");
  const Array3& pp = *prev.pose;
  const Pose2 T_map_curr = Pose2(pp[0], pp[1], pp[2]) * T_prev_curr;
  Step step;
  step.index = prev.index + 1;
  step.t = t;
  step.pose = std::make_unique<Array3>(Array3{T_map_curr.x(), T_map_curr.y(), T_map_curr.theta()});
  double* prev_pose = prev.pose->data();
  impl_->AddPoseBlock(step.pose.get());
  impl_->AddFactor(std::make_unique<internal::Se2BetweenFactor>(T_prev_curr, S),
                   nullptr,
                   {prev_pose, step.pose->data()});
  impl_->steps.push_back(std::move(step));
  ++impl_->summary.steps;
  impl_->UpdateBlockCounts();
  impl_->Touch();
  return impl_->steps.back().index;
}

void SlammotSmoother::AddRobotPoseObservation(const Pose2& T_map_base,
                                              const Eigen::Matrix3d& covariance) {
  impl_->RequireInitialized("AddRobotPoseObservation");
  CheckFinitePose(T_map_base, "AddRobotPoseObservation", "T_map_base");
  const Eigen::Matrix3d S = SqrtInformationFromCovariance(covariance, "AddRobotPoseObservation");
  impl_->AddFactor(std::make_unique<internal::Se2PriorFactor>(T_map_base, S),
                   nullptr,
                   {impl_->steps.back().pose->data()});
  ++impl_->summary.robot_pose_observations;
  impl_->UpdateBlockCounts();
  impl_->Touch();
}

void SlammotSmoother::AddPersonObservation(int id,
                                           const Eigen::Vector2d& p_base,
                                           const Eigen::Matrix2d& covariance_base) {
  impl_->RequireInitialized("AddPersonObservation");
  if (!p_base.allFinite()) {
    std::ostringstream out;
    out << Where("AddPersonObservation") << ": p_base (" << p_base.x() << ", " << p_base.y()
        << ") of track " << id << " is not finite";
    throw InputError(out.str());
  }
  const Eigen::Matrix2d L =
      CheckedCholesky<2>(covariance_base, "AddPersonObservation", "covariance_base");
  auto track = impl_->tracks.find(id);
  if (track != impl_->tracks.end() && track->second.ended) {
    std::ostringstream out;
    out << Where("AddPersonObservation") << ": track id " << id
        << " was ended by EndPerson and still has states in the window";
    throw InputError(out.str());
  }
  const Eigen::Matrix2d W = L.triangularView<Eigen::Lower>().solve(Eigen::Matrix2d::Identity());
  std::unique_ptr<ceres::LossFunction> loss;
  if (std::isfinite(impl_->options.person_obs_huber_m)) {
    const double lambda_max =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance_base).eigenvalues().maxCoeff();
    loss = std::make_unique<ceres::HuberLoss>(impl_->options.person_obs_huber_m /
                                              std::sqrt(lambda_max));
  }
  PersonSlot& slot = impl_->EnsureState(id, &p_base);
  impl_->AddFactor(std::make_unique<internal::PersonObservationFactor>(p_base, W),
                   std::move(loss),
                   {impl_->steps.back().pose->data(), slot.x->data()});
  ++impl_->summary.observations;
  impl_->UpdateBlockCounts();
  impl_->Touch();
}

void SlammotSmoother::ContinuePerson(int id) {
  impl_->RequireInitialized("ContinuePerson");
  impl_->LiveTrack(id, "ContinuePerson");
  if (impl_->steps.back().people.count(id) != 0) {
    std::ostringstream out;
    out << Where("ContinuePerson") << ": track id " << id << " already has a state at step "
        << impl_->steps.back().index;
    throw InputError(out.str());
  }
  impl_->EnsureState(id, nullptr);
  impl_->UpdateBlockCounts();
  impl_->Touch();
}

void SlammotSmoother::SetPersonMode(int id, PersonMotionMode mode) {
  impl_->RequireInitialized("SetPersonMode");
  Track& track = impl_->LiveTrack(id, "SetPersonMode");
  if (mode != PersonMotionMode::kWalking && mode != PersonMotionMode::kStationary) {
    throw InputError(Where("SetPersonMode") + ": unknown motion mode");
  }
  // The factors of the current state follow the track's mode already.
  if (mode == track.mode) return;
  track.mode = mode;
  Step& cur = impl_->steps.back();
  auto found = cur.people.find(id);
  if (found != cur.people.end() && found->second.motion_factor >= 0) {
    PersonSlot& slot = found->second;
    const Step& prev = impl_->StepAt(slot.prev_step);
    impl_->RemoveFactor(slot.motion_factor);
    slot.motion_factor =
        impl_->AddMotionFactor(prev.people.at(id).x->data(), slot.x->data(), cur.t - prev.t, mode);
  }
  if (found != cur.people.end()) impl_->SetZeroVelocity(&found->second, mode);
  impl_->UpdateBlockCounts();
  impl_->Touch();
}

void SlammotSmoother::AttachBodyObservation(int id, const perception::BodyProbabilities& p) {
  impl_->RequireInitialized("AttachBodyObservation");
  if (impl_->tracks.count(id) == 0) {
    std::ostringstream out;
    out << Where("AttachBodyObservation") << ": unknown track id " << id;
    throw InputError(out.str());
  }
  Step& cur = impl_->steps.back();
  if (cur.people.count(id) == 0) {
    std::ostringstream out;
    out << Where("AttachBodyObservation") << ": track id " << id
        << " has no state at the current step " << cur.index
        << " (add an observation or ContinuePerson first)";
    throw InputError(out.str());
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!(p[k] >= 0.0 && p[k] <= 1.0)) {
      std::ostringstream out;
      out << Where("AttachBodyObservation") << ": body[" << k << "] = " << p[k] << " of track "
          << id << " is not in [0, 1]";
      throw InputError(out.str());
    }
    sum += p[k];
  }
  if (std::abs(sum - 1.0) > 1e-6) {
    std::ostringstream out;
    out << Where("AttachBodyObservation") << ": body probabilities of track " << id << " sum to "
        << sum << ", not 1 (tolerance 1e-6)";
    throw InputError(out.str());
  }
  cur.body.emplace_back(id, p);
}

void SlammotSmoother::EndPerson(int id) {
  impl_->RequireInitialized("EndPerson");
  // The window's information is unchanged: cached covariances stay valid
  // (an ended track's covariance is computed anew only if asked for).
  impl_->LiveTrack(id, "EndPerson").ended = true;
}

void SlammotSmoother::Update() {
  impl_->RequireInitialized("Update");
  Impl& m = *impl_;
  const auto solve_start = std::chrono::steady_clock::now();
  // The built-in solver's covariances of the wanted blocks, when its final
  // factorisation gives them (see below).
  std::vector<internal::BlockRef> wanted;
  std::vector<Eigen::MatrixXd> solve_covariances;
  if (m.options.solver == Options::Solver::kCeres) {
    m.SolveWithCeres();
  } else {
    m.FactorRefs(&m.solve_factors);
    wanted = m.WantedBlocks(false);
    std::string why;
    BCM_CHECK(m.solve_equations.SetStructure(m.solve_factors, wanted, &why),
              "window structure: " << why);
    internal::LmResult result;
    internal::MinimizeLm(&m.solve_equations, m.StopRules(), &result);
    ++m.summary.solves;
    m.summary.iterations += static_cast<std::size_t>(result.iterations);
    m.summary.last_message = result.message;
    if (result.failed) ++m.summary.failed_solves;
    // The final factorisation serves the gating when it is of H at the
    // final values, or (converged by a tolerance) at the values one small
    // accepted step earlier with the damping of a near-Gauss-Newton step:
    // the covariances then differ from the exact ones at second order in
    // that step and by the relative damping (<= 1e-6; docs/slammot.md).
    const double damping = m.solve_equations.factored_damping();
    const bool reuse = !result.failed && damping >= 0.0 && damping <= kMaxReusedDamping &&
                       (result.factor_at_final_values || result.converged);
    if (!reuse || !m.solve_equations.TrailingCovariances(&solve_covariances, nullptr)) {
      solve_covariances.clear();
    }
  }
  m.summary.last_solve_ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
  for (Step& s : m.steps) (*s.pose)[2] = WrapAngle((*s.pose)[2]);
  m.UpdateBlockCounts();

  const auto start = std::chrono::steady_clock::now();
  while (m.steps.size() > 1 && m.steps.back().t - m.steps.front().t > m.options.window_s) {
    m.MarginalizeOldest();
  }
  m.summary.last_marginalization_ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  m.UpdateBlockCounts();
  m.Touch();
  // Marginalisation at the solution leaves the remaining blocks' marginals
  // as they were (the prior is the Schur complement of the linearisation
  // there): the solve's covariances of the blocks still in the window are
  // the window's now.
  bool all_finite = !solve_covariances.empty();
  for (const Eigen::MatrixXd& c : solve_covariances) all_finite = all_finite && c.allFinite();
  if (all_finite) {
    m.cov.clear();
    for (std::size_t w = 0; w < wanted.size(); ++w) {
      if (m.block_info.count(wanted[w].values) != 0) m.cov[wanted[w].values] = solve_covariances[w];
    }
    m.cov_valid = true;
    m.cov_ok = true;
  }
}

Pose2 SlammotSmoother::RobotPose() const {
  impl_->RequireInitialized("RobotPose");
  const Array3& p = *impl_->steps.back().pose;
  return Pose2(p[0], p[1], p[2]);
}

Eigen::Matrix3d SlammotSmoother::RobotCovariance() const {
  impl_->RequireInitialized("RobotCovariance");
  impl_->ComputeCovariances(impl_->steps.back().pose->data());
  BCM_CHECK(impl_->cov_ok,
            "the robot covariance is not computable: the window problem is rank-deficient");
  return impl_->cov.at(impl_->steps.back().pose->data());
}

std::optional<PersonEstimate> SlammotSmoother::Person(int id, bool with_covariance) const {
  auto track = impl_->tracks.find(id);
  if (track == impl_->tracks.end()) return std::nullopt;
  const Step& step = impl_->StepAt(track->second.last_step);
  PersonEstimate e = impl_->Estimate(id, step);
  if (with_covariance) {
    impl_->ComputeCovariances(step.people.at(id).x->data());
    if (impl_->cov_ok) {
      e.covariance_map = impl_->cov.at(step.people.at(id).x->data()).topLeftCorner<2, 2>();
      e.has_covariance = true;
    }
  }
  return e;
}

std::optional<std::pair<Eigen::Vector2d, Eigen::Matrix2d>> SlammotSmoother::PredictPerson(
    int id, double t) const {
  auto track = impl_->tracks.find(id);
  if (track == impl_->tracks.end()) return std::nullopt;
  const Step& step = impl_->StepAt(track->second.last_step);
  if (!std::isfinite(t) || t < step.t) {
    std::ostringstream out;
    out << Where("PredictPerson") << ": t " << t << " of track " << id
        << " must be finite and >= the time of its latest state " << step.t;
    throw InputError(out.str());
  }
  impl_->ComputeCovariances(step.people.at(id).x->data());
  BCM_CHECK(impl_->cov_ok,
            "the person covariance is not computable: the window problem is rank-deficient");
  const double* x = step.people.at(id).x->data();
  const double dt = t - step.t;
  const Eigen::Matrix4d F = internal::ConstantVelocityTransition(dt);
  const Eigen::Vector4d x_pred = F * Eigen::Map<const Eigen::Vector4d>(x);
  Eigen::Matrix4d P = F * impl_->cov.at(x) * F.transpose();
  if (dt > 0.0) P += internal::WhiteNoiseAccelerationCovariance(dt, impl_->Q(track->second.mode));
  return std::make_pair(Eigen::Vector2d(x_pred.head<2>()),
                        Eigen::Matrix2d(P.topLeftCorner<2, 2>()));
}

std::vector<int> SlammotSmoother::Tracks() const {
  std::vector<int> ids;
  for (const auto& [id, track] : impl_->tracks) {
    if (!track.ended) ids.push_back(id);
  }
  return ids;
}

std::vector<SlammotSmoother::StepEstimate> SlammotSmoother::TakeFinalized() {
  std::vector<StepEstimate> out;
  out.swap(impl_->finalized);
  return out;
}

std::vector<SlammotSmoother::StepEstimate> SlammotSmoother::Window() const {
  std::vector<StepEstimate> out;
  for (const Step& s : impl_->steps) out.push_back(impl_->EstimateOf(s));
  return out;
}

const SlammotSmoother::Summary& SlammotSmoother::summary() const { return impl_->summary; }
const SlammotSmoother::Options& SlammotSmoother::options() const { return impl_->options; }

}  // namespace bcm::estimation
