#include "bcm/estimation/slam/pose_graph.h"

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <ceres/ceres.h>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

#include "internal/se2_ceres.h"

namespace bcm::estimation {

const char* ToString(ConstraintKind kind) {
  switch (kind) {
    case ConstraintKind::kOdometry:
      return "odometry";
    case ConstraintKind::kScanMatch:
      return "scan_match";
    case ConstraintKind::kLoopClosure:
      return "loop_closure";
  }
  return "unknown";
}

ConstraintKind ConstraintKindFromString(const std::string& name) {
  for (ConstraintKind k :
       {ConstraintKind::kOdometry, ConstraintKind::kScanMatch, ConstraintKind::kLoopClosure}) {
    if (name == ToString(k)) return k;
  }
  throw InputError("ConstraintKindFromString: unknown constraint kind '" + name +
                   "' (expected odometry, scan_match or loop_closure)");
}

const char* ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "unknown";
}

RobustLoss RobustLossFromString(const std::string& name) {
  for (RobustLoss l : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    if (name == ToString(l)) return l;
  }
  throw InputError("RobustLossFromString: unknown robust loss '" + name +
                   "' (expected none, huber or cauchy)");
}

const char* ToString(SolveTermination termination) {
  switch (termination) {
    case SolveTermination::kConverged:
      return "converged";
    case SolveTermination::kNoConvergence:
      return "no_convergence";
    case SolveTermination::kFailure:
      return "failure";
    case SolveTermination::kEmpty:
      return "empty";
  }
  return "unknown";
}

bool PoseGraph::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Positive("loop_closure_loss_scale", loop_closure_loss_scale);
  check.AtLeast("max_iterations", max_iterations, 1);
  check.Rule(max_solver_time_s > 0.0, "max_solver_time_s", max_solver_time_s, "must be > 0");
  check.Positive("function_tolerance", function_tolerance);
  check.AtLeast("num_threads", num_threads, 1);
  return check.ok();
}

std::string PoseGraph::Summary::BriefReport() const {
  std::ostringstream out;
  out << ToString(termination) << " after " << iterations << " iterations, cost " << initial_cost
      << " -> " << final_cost << ", " << poses << " poses, " << constraints << " constraints";
  return out.str();
}

struct PoseGraph::Impl {
  Options options;
  // Owned here and shared by every block (the problem does not own them);
  // declared before the problem so that they outlive it.
  internal::Se2Manifold manifold;
  std::unique_ptr<ceres::LossFunction> loop_loss;
  // std::map nodes do not move: the problem keeps pointers into them.
  std::map<std::int64_t, std::array<double, 3>> poses;
  std::unique_ptr<ceres::Problem> problem;
  std::array<std::size_t, 3> constraints{};
  std::size_t priors = 0;

  explicit Impl(Options o) : options(std::move(o)) {
    switch (options.loop_closure_loss) {
      case RobustLoss::kNone:
        break;
      case RobustLoss::kHuber:
        loop_loss = std::make_unique<ceres::HuberLoss>(options.loop_closure_loss_scale);
        break;
      case RobustLoss::kCauchy:
        loop_loss = std::make_unique<ceres::CauchyLoss>(options.loop_closure_loss_scale);
        break;
    }
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(po);
  }

  double* Block(std::int64_t id, const char* where) {
    auto it = poses.find(id);
    if (it == poses.end()) {
      std::ostringstream out;
      out << "PoseGraph::" << where << ": unknown pose id " << id << " (add it with AddPose first)";
      throw InputError(out.str());
    }
    return it->second.data();
  }
};

namespace {

Eigen::Matrix3d CheckedSqrtInformation(const Eigen::Matrix3d& information, const char* where) {
  Eigen::Matrix3d sqrt_information;
  if (!internal::SqrtInformation(information, &sqrt_information)) {
    std::ostringstream out;
    out << "PoseGraph::" << where
        << ": information must be finite, symmetric and positive definite, got ["
        << information.row(0) << "; " << information.row(1) << "; " << information.row(2) << "]";
    throw InputError(out.str());
  }
  return sqrt_information;
}

void CheckFinite(const Pose2& pose, const char* where, const char* what) {
  if (!pose.IsFinite()) {
    std::ostringstream out;
    out << "PoseGraph::" << where << ": " << what << " (" << pose.x() << ", " << pose.y() << ", "
        << pose.theta() << ") is not finite";
    throw InputError(out.str());
  }
}

}  // namespace

PoseGraph::PoseGraph() : PoseGraph(Options()) {}

PoseGraph::PoseGraph(Options options) {
  ThrowIfInvalid<std::invalid_argument>(options, "PoseGraph::Options: ");
  impl_ = std::make_unique<Impl>(std::move(options));
}

PoseGraph::~PoseGraph() = default;
PoseGraph::PoseGraph(PoseGraph&&) noexcept = default;
PoseGraph& PoseGraph::operator=(PoseGraph&&) noexcept = default;

void PoseGraph::AddPose(std::int64_t id, const Pose2& T_world_body_initial) {
  CheckFinite(T_world_body_initial, "AddPose", "initial pose");
  if (impl_->poses.count(id) != 0) {
    std::ostringstream out;
    out << "PoseGraph::AddPose: pose id " << id << " already exists";
    throw InputError(out.str());
  }
  auto& block = impl_->poses[id];
  block = {T_world_body_initial.x(), T_world_body_initial.y(), T_world_body_initial.theta()};
  impl_->problem->AddParameterBlock(block.data(), 3, &impl_->manifold);
}

void PoseGraph::AddBetween(std::int64_t id_i,
                           std::int64_t id_j,
                           const Pose2& T_i_j,
                           const Eigen::Matrix3d& information,
                           ConstraintKind kind) {
  double* block_i = impl_->Block(id_i, "AddBetween");
  double* block_j = impl_->Block(id_j, "AddBetween");
  if (id_i == id_j) {
    std::ostringstream out;
    out << "PoseGraph::AddBetween: a constraint needs two different poses, got id " << id_i
        << " twice";
    throw InputError(out.str());
  }
  CheckFinite(T_i_j, "AddBetween", "measurement T_i_j");
  const Eigen::Matrix3d sqrt_information = CheckedSqrtInformation(information, "AddBetween");
  ceres::LossFunction* loss =
      kind == ConstraintKind::kLoopClosure ? impl_->loop_loss.get() : nullptr;
  impl_->problem->AddResidualBlock(
      new internal::Se2BetweenFactor(T_i_j, sqrt_information), loss, block_i, block_j);
  ++impl_->constraints[static_cast<int>(kind)];
}

void PoseGraph::AddPrior(std::int64_t id,
                         const Pose2& T_world_body,
                         const Eigen::Matrix3d& information) {
  double* block = impl_->Block(id, "AddPrior");
  CheckFinite(T_world_body, "AddPrior", "prior pose");
  const Eigen::Matrix3d sqrt_information = CheckedSqrtInformation(information, "AddPrior");
  impl_->problem->AddResidualBlock(
      new internal::Se2PriorFactor(T_world_body, sqrt_information), nullptr, block);
  ++impl_->priors;
}

void PoseGraph::SetPoseConstant(std::int64_t id, bool constant) {
  double* block = impl_->Block(id, "SetPoseConstant");
  if (constant) {
    impl_->problem->SetParameterBlockConstant(block);
  } else {
    impl_->problem->SetParameterBlockVariable(block);
  }
}

PoseGraph::Summary PoseGraph::Solve() {
  SolveBudget budget;
  budget.max_solver_time_s = impl_->options.max_solver_time_s;
  budget.max_iterations = impl_->options.max_iterations;
  budget.function_tolerance = impl_->options.function_tolerance;
  return Solve(budget);
}

PoseGraph::Summary PoseGraph::Solve(const SolveBudget& budget) {
  {
    std::ostringstream out;
    if (!(budget.max_solver_time_s > 0.0)) {
      out << "max_solver_time_s " << budget.max_solver_time_s << " must be > 0";
    } else if (budget.max_iterations < 1) {
      out << "max_iterations " << budget.max_iterations << " must be >= 1";
    } else if (!(budget.function_tolerance > 0.0) || !std::isfinite(budget.function_tolerance)) {
      out << "function_tolerance " << budget.function_tolerance << " must be finite and > 0";
    }
    if (!out.str().empty()) throw std::invalid_argument("PoseGraph::Solve: budget " + out.str());
  }
  Summary summary;
  summary.poses = impl_->poses.size();
  summary.constraints = impl_->problem->NumResidualBlocks();
  if (impl_->poses.empty() || impl_->problem->NumResidualBlocks() == 0) {
    summary.termination = SolveTermination::kEmpty;
    summary.message = impl_->poses.empty() ? "no poses" : "no constraints";
    return summary;
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  so.max_num_iterations = budget.max_iterations;
  so.max_solver_time_in_seconds = budget.max_solver_time_s;
  so.function_tolerance = budget.function_tolerance;
  so.num_threads = impl_->options.num_threads;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary cs;
  ceres::Solve(so, impl_->problem.get(), &cs);
  summary.iterations = static_cast<int>(cs.iterations.size()) - 1;
  if (summary.iterations < 0) summary.iterations = 0;
  summary.initial_cost = cs.initial_cost;
  summary.final_cost = cs.final_cost;
  summary.solve_time_s = cs.total_time_in_seconds;
  summary.message = cs.message;
  summary.ceres_report = cs.BriefReport();
  switch (cs.termination_type) {
    case ceres::CONVERGENCE:
      summary.termination = SolveTermination::kConverged;
      break;
    case ceres::NO_CONVERGENCE:
      summary.termination = SolveTermination::kNoConvergence;
      break;
    default:
      // USER_SUCCESS / USER_FAILURE cannot happen (no callbacks); FAILURE:
      // e.g. every parameter block constant, or a numerical failure.
      summary.termination =
          cs.num_effective_parameters == 0 ? SolveTermination::kEmpty : SolveTermination::kFailure;
      break;
  }
  for (auto& [id, block] : impl_->poses) block[2] = WrapAngle(block[2]);
  return summary;
}

PoseCovariance PoseGraph::Covariance(std::int64_t id) const {
  double* block = impl_->Block(id, "Covariance");
  PoseCovariance result;
  if (impl_->problem->IsParameterBlockConstant(block)) {
    result.ok = true;
    result.message = "pose is held constant: zero covariance";
    return result;
  }
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  co.num_threads = impl_->options.num_threads;
  ceres::Covariance covariance(co);
  const std::vector<std::pair<const double*, const double*>> blocks = {{block, block}};
  if (!covariance.Compute(blocks, impl_->problem.get())) {
    std::ostringstream out;
    out << "covariance of pose " << id
        << " not computable: the problem is rank-deficient (a free gauge: add a prior on one "
           "pose, or a pose not tied to the others by constraints)";
    result.message = out.str();
    return result;
  }
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> c;
  if (!covariance.GetCovarianceBlock(block, block, c.data()) || !c.allFinite()) {
    result.message = "covariance of pose " + std::to_string(id) + " not finite";
    return result;
  }
  result.ok = true;
  result.covariance = c;
  return result;
}

bool PoseGraph::HasPose(std::int64_t id) const { return impl_->poses.count(id) != 0; }

Pose2 PoseGraph::pose(std::int64_t id) const {
  const double* b = impl_->Block(id, "pose");
  return Pose2(b[0], b[1], b[2]);
}

std::map<std::int64_t, Pose2> PoseGraph::poses() const {
  std::map<std::int64_t, Pose2> out;
  for (const auto& [id, b] : impl_->poses) out.emplace(id, Pose2(b[0], b[1], b[2]));
  return out;
}

std::size_t PoseGraph::num_poses() const { return impl_->poses.size(); }
std::size_t PoseGraph::num_constraints(ConstraintKind kind) const {
  return impl_->constraints[static_cast<int>(kind)];
}
std::size_t PoseGraph::num_priors() const { return impl_->priors; }
const PoseGraph::Options& PoseGraph::options() const { return impl_->options; }

}  // namespace bcm::estimation
