// The SLAM back end: a 2D pose graph (robot keyframe poses joined by
// odometry, scan-match and loop-closure constraints, and priors) solved as
// sparse nonlinear least squares in one Ceres problem (SPARSE_NORMAL_CHOLESKY
// on SuiteSparse). It sits after the front end (scan matcher, keyframes,
// loop closure search) and before the map builder, which renders the
// occupancy grid from the optimised poses. It is the static half of the
// paper's SLAMMOT posterior (Eq. 14, p(z^m | R, M) p(R, M | Z^m, U)); the
// people join the same graph as further variables in a later stage.
//
//   bcm::estimation::PoseGraph graph;  // Huber loss on loop closures
//   graph.AddPose(0, Pose2());
//   graph.AddPrior(0, Pose2(), 1e6 * Eigen::Matrix3d::Identity());  // the gauge
//   graph.AddPose(1, T_world_0 * T_0_1_odometry);
//   graph.AddBetween(0, 1, T_0_1_odometry, information, ConstraintKind::kOdometry);
//   graph.AddBetween(7, 1, T_7_1_matched, information, ConstraintKind::kLoopClosure);
//   PoseGraph::Summary s = graph.Solve();
//   Pose2 T_world_7 = graph.pose(7);
//   PoseCovariance c = graph.Covariance(7);  // c.ok false if rank-deficient
//
// Residuals (written out in estimation/src/internal/se2_ceres.h): a between
// constraint with measurement Z = T_i_j and information Omega contributes
// |S Log(Z^-1 T_world_i^-1 T_world_j)|^2 with S^T S = Omega, Log the
// (x, y, theta) chart; a prior on T_world_i contributes |S Log(P^-1 T_world_i)|^2.
// Loop closures pass through the robust loss of Options (scale in units of
// the whitened residual, i.e. standard deviations).
//
// A graph without a prior has a free gauge (any rigid motion of all poses
// costs nothing): Solve still converges (Ceres' LM damps the null space)
// but Covariance reports rank deficiency.
#ifndef BCM_ESTIMATION_SLAM_POSE_GRAPH_H_
#define BCM_ESTIMATION_SLAM_POSE_GRAPH_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/pose2.h"

namespace bcm::estimation {

enum class ConstraintKind {
  kOdometry,     // consecutive keyframes, from wheel odometry
  kScanMatch,    // consecutive keyframes, from the scan matcher
  kLoopClosure,  // non-consecutive keyframes; passes through the robust loss
};
const char* ToString(ConstraintKind kind);
// Throws InputError for an unknown name ("odometry", "scan_match", "loop_closure").
ConstraintKind ConstraintKindFromString(const std::string& name);

enum class RobustLoss {
  kNone,    // plain least squares
  kHuber,   // quadratic within scale, linear beyond
  kCauchy,  // log(1 + (r/scale)^2): strongly down-weights gross outliers
};
const char* ToString(RobustLoss loss);
// Throws InputError for an unknown name ("none", "huber", "cauchy").
RobustLoss RobustLossFromString(const std::string& name);

enum class SolveTermination {
  kConverged,      // a Ceres convergence tolerance was met
  kNoConvergence,  // the iteration or time budget ran out first
  kFailure,        // Ceres failed (numerical failure, bad problem)
  kEmpty,          // nothing to optimise (no pose, or every pose fixed)
};
const char* ToString(SolveTermination termination);

// The marginal covariance of one pose.
struct PoseCovariance {
  bool ok = false;  // false: not computable (rank-deficient graph, free gauge)
  // Covariance of the ambient (x, y, theta) of T_world_body (m^2, m rad,
  // rad^2), world frame. Zero when !ok.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  std::string message;  // why !ok, e.g. "rank-deficient: add a prior ..."
};

class PoseGraph {
 public:
  struct Options {
    // Robust loss applied to kLoopClosure constraints only.
    RobustLoss loop_closure_loss = RobustLoss::kHuber;
    // Scale of the robust loss in whitened units (standard deviations). > 0.
    double loop_closure_loss_scale = 1.0;
    // Levenberg-Marquardt iterations per Solve. >= 1.
    int max_iterations = 100;
    // Wall-time budget per Solve (s). > 0.
    double max_solver_time_s = 1e6;
    // Ceres function tolerance (relative cost decrease to stop). > 0.
    double function_tolerance = 1e-9;
    // Threads for Jacobian evaluation. >= 1.
    int num_threads = 1;

    bool IsValid(std::string* why) const;
  };

  struct Summary {
    SolveTermination termination = SolveTermination::kEmpty;
    int iterations = 0;
    double initial_cost = 0.0;  // 0.5 * sum of squared (robustified) residuals
    double final_cost = 0.0;
    std::size_t poses = 0;
    std::size_t constraints = 0;  // between constraints + priors
    double solve_time_s = 0.0;
    std::string message;       // Ceres' message
    std::string ceres_report;  // Ceres' BriefReport
    bool usable() const {
      return termination == SolveTermination::kConverged ||
             termination == SolveTermination::kNoConvergence;
    }
    // One line: "converged after 7 iterations, cost 1.2e3 -> 4.5, 40 poses, 41 constraints".
    std::string BriefReport() const;
  };

  PoseGraph();
  // Throws std::invalid_argument if the options are invalid.
  explicit PoseGraph(Options options);
  ~PoseGraph();
  PoseGraph(PoseGraph&&) noexcept;
  PoseGraph& operator=(PoseGraph&&) noexcept;
  PoseGraph(const PoseGraph&) = delete;
  PoseGraph& operator=(const PoseGraph&) = delete;

  // Adds a pose variable with its initial estimate. Throws InputError for a
  // duplicate id or a non-finite pose.
  void AddPose(std::int64_t id, const Pose2& T_world_body_initial);
  // Adds a relative constraint Z = T_i_j (pose j in the frame of pose i) with
  // its 3x3 information in the (x, y, theta) chart ((m, m, rad)^-2).
  // Throws InputError for an unknown id, id_i == id_j, a non-finite Z or an
  // information that is not symmetric positive definite.
  void AddBetween(std::int64_t id_i,
                  std::int64_t id_j,
                  const Pose2& T_i_j,
                  const Eigen::Matrix3d& information,
                  ConstraintKind kind);
  // Adds a prior T_world_body = P with information. Throws as AddBetween.
  void AddPrior(std::int64_t id, const Pose2& T_world_body, const Eigen::Matrix3d& information);
  // Holds a pose constant (or releases it). Throws InputError for an unknown id.
  void SetPoseConstant(std::int64_t id, bool constant);

  // Optimises all poses; the poses hold the result even when it did not
  // converge (see Summary::termination).
  [[nodiscard]] Summary Solve();
  // The same within a budget instead of the Options' (an online solve,
  // warm-started from the previous one). Throws std::invalid_argument for a
  // budget that is not valid (each field > 0), naming the field.
  struct SolveBudget {
    double max_solver_time_s = 1e6;    // wall time (s)
    int max_iterations = 100;          // Levenberg-Marquardt iterations
    double function_tolerance = 1e-9;  // relative cost decrease to stop
  };
  [[nodiscard]] Summary Solve(const SolveBudget& budget);

  // The marginal covariance of a pose at the current estimate; a clear
  // !ok result, never a crash, when the problem is rank-deficient. Throws
  // InputError for an unknown id.
  PoseCovariance Covariance(std::int64_t id) const;

  bool HasPose(std::int64_t id) const;
  // Throws InputError for an unknown id.
  Pose2 pose(std::int64_t id) const;
  // All poses by id.
  std::map<std::int64_t, Pose2> poses() const;
  std::size_t num_poses() const;
  std::size_t num_constraints(ConstraintKind kind) const;
  std::size_t num_priors() const;
  const Options& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_POSE_GRAPH_H_
