// The SLAMMOT smoother: robot poses and people states as variables of ONE
// Ceres factor graph (the moving half of paper Eq. 14 joined to the robot's
// motion), solved online as a fixed-lag smoother that marginalises the steps
// leaving the window into a linear prior, or offline as a batch smoother
// (window_s = +infinity: nothing is marginalised).
//
// It sits after people detection and data association (the TrackManager
// decides which track an observation belongs to) and before the behavior
// cognitive map, which receives each person's smoothed position, covariance
// and body-behavior evidence (TakeFinalized). People never enter the
// occupancy map; the robot's relative motions come from odometry or the scan
// matcher, absolute poses from scan matching against the static map.
//
//   SlammotSmoother smoother;                       // 3 s window
//   smoother.Initialize(t0, T_map_base0, cov0);
//   for (each laser time t) {
//     smoother.AddRobotStep(t, T_prev_curr, cov_odo);
//     auto gate = smoother.PredictPerson(7, t);     // for the TrackManager's gating
//     smoother.AddPersonObservation(7, p_base, cov_base);   // associated to track 7
//     smoother.ContinuePerson(9);                   // track 9 occluded: coasting
//     smoother.SetPersonMode(7, PersonMotionMode::kStationary);  // from body behavior
//     smoother.Update();
//     for (const auto& step : smoother.TakeFinalized()) { ... }  // to the map
//   }
//
// Variables: per step k, the robot pose T_map_base_k (x, y, theta) and the
// state (p, v) in the map frame of every person alive at k. Factors (written
// out in estimation/src/internal/slammot_factors.h, se2_ceres.h, marginalization.h):
// robot prior, robot between (relative motion), robot absolute pose, person
// constant-velocity motion with white-noise acceleration (q by motion mode),
// person observation R^T (p - t) - z in the base frame (Huber loss: people
// constrain the robot, robustly), new-track prior, and the linear
// marginalisation prior. See docs/slammot.md.
#ifndef BCM_ESTIMATION_SLAMMOT_SLAMMOT_SMOOTHER_H_
#define BCM_ESTIMATION_SLAMMOT_SLAMMOT_SMOOTHER_H_

#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/people/person_detection.h"
#include "bcm/estimation/pose2.h"

namespace bcm::estimation {

// The motion model of a person into a step.
enum class PersonMotionMode {
  kWalking,     // white-noise acceleration with walking_accel_sd
  kStationary,  // standing or sitting (from the body behavior): stationary_accel_sd
                // and the zero-velocity factor with stationary_speed_sd
};
const char* ToString(PersonMotionMode mode);
// Throws InputError for an unknown name ("walking", "stationary").
PersonMotionMode PersonMotionModeFromString(const std::string& name);

// One person state at one step.
struct PersonEstimate {
  int id = 0;
  double t = 0.0;                                            // s, the step's time
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();           // m
  Eigen::Vector2d v_map = Eigen::Vector2d::Zero();           // m/s
  Eigen::Matrix2d covariance_map = Eigen::Matrix2d::Zero();  // m^2, marginal of p_map
  bool has_covariance = false;  // false: not requested, or not computable
};

class SlammotSmoother {
 public:
  struct Options {
    // Fixed lag (s): steps older than the current time minus window_s are
    // marginalised at Update. > 0; +infinity = batch (nothing marginalised).
    double window_s = 3.0;
    // Square roots of the white-noise acceleration spectral densities q
    // (q = sd^2 in m^2 s^-3; sd in m s^-1.5) of walking and of stationary
    // (standing, sitting) people. Finite, > 0.
    double walking_accel_sd = 0.5;
    double stationary_accel_sd = 0.05;
    // Speed standard deviation of a stationary person (m/s): a stationary
    // state also gets the zero-velocity factor |v / sd|^2, so that people
    // standing still anchor the robot (a common constant velocity of all
    // people would otherwise look like robot drift). Finite, > 0.
    double stationary_speed_sd = 0.05;
    // Huber scale of the person observations, in metres along the least
    // certain axis of the observation covariance (converted per observation
    // to whitened units: huber_m / sqrt(lambda_max(C))). Finite, > 0;
    // +infinity = plain least squares.
    double person_obs_huber_m = 0.5;
    // Levenberg-Marquardt iterations per Update (warm-started: about 2 are
    // used on average; the cap bounds the worst case). >= 1.
    int max_iterations = 4;
    // Function tolerance (relative cost decrease to stop). > 0.
    double function_tolerance = 1e-6;
    // The window solver. kBuiltin: Levenberg-Marquardt on the window's
    // block-sparse normal equations (one ordering and symbolic analysis per
    // Update, the current states ordered last so that the final
    // factorisation also gives their covariances for the gating). kCeres:
    // ceres::Solve (SPARSE_NORMAL_CHOLESKY), the reference, with the gating
    // covariances from a separate factorisation. Both stop by the same rules
    // (max_iterations, function_tolerance); docs/slammot.md, "Solver".
    enum class Solver { kBuiltin, kCeres };
    Solver solver = Solver::kBuiltin;
    // Threads of the Ceres solve (kCeres). >= 1.
    int num_threads = 1;
    // Prior of a new track around its first observation: position standard
    // deviation (m) and velocity standard deviation around 0 (m/s). Finite, > 0.
    double prior_p_sd_m = 5.0;
    double prior_v_sd = 1.0;
    // True: robot headings are held at their initial values (the prior's and
    // the composed relative motions'), only x, y estimated: for a heading from
    // a gyro or compass, and to make the problem linear. Default false.
    bool fix_robot_heading = false;
    // Relative eigenvalue tolerance of the marginalisation (pseudo-inverse
    // of the eliminated block, square root of the prior). In (0, 1e-3].
    double marginal_eigen_tolerance = 1e-12;

    bool IsValid(std::string* why) const;
  };

  struct Summary {
    std::size_t steps = 0;          // robot steps added (Initialize included)
    std::size_t person_states = 0;  // person states created
    std::size_t observations = 0;   // person observations added
    std::size_t robot_pose_observations = 0;
    std::size_t tracks_created = 0;
    std::size_t tracks_removed = 0;  // tracks whose last state left the window
    std::size_t marginalized_steps = 0;
    std::size_t dropped_prior_directions = 0;  // null directions dropped by marginalisation
    std::size_t solves = 0;                    // Update calls that ran the solver
    std::size_t iterations = 0;                // LM iterations over all solves
    std::size_t failed_solves = 0;             // the solver failed (estimates kept)
    double last_solve_ms = 0.0;                // solve time (wall) of the last Update
    double last_marginalization_ms = 0.0;
    std::size_t state_blocks = 0;     // parameter blocks now in the problem
    std::size_t residual_blocks = 0;  // residual blocks now in the problem
    std::size_t max_state_blocks_in_window = 0;
    std::string last_message;  // the solver's message of the last solve
    // One line: "120 steps (30 in window), 410 person states, ...".
    std::string BriefReport() const;
  };

  // Estimates at one step.
  struct StepEstimate {
    int index = 0;
    double t = 0.0;
    Pose2 T_map_base;
    std::vector<PersonEstimate> people;  // without covariance
    std::vector<std::pair<int, perception::BodyProbabilities>>
        body;  // (track id, evidence) at this step
  };

  // Default options. (Two constructors, not `const Options& = {}`: a nested
  // struct with member initialisers cannot be a default argument in GCC.)
  SlammotSmoother();
  // Throws std::invalid_argument for invalid options.
  explicit SlammotSmoother(const Options& options);
  ~SlammotSmoother();
  SlammotSmoother(SlammotSmoother&&) noexcept;
  SlammotSmoother& operator=(SlammotSmoother&&) noexcept;
  SlammotSmoother(const SlammotSmoother&) = delete;
  SlammotSmoother& operator=(const SlammotSmoother&) = delete;

  // The first step: the robot pose prior in the map frame, covariance of
  // (x, y, theta) (m^2, rad^2), SPD. Throws InputError if called twice, or
  // for non-finite input or a covariance that is not SPD.
  void Initialize(double t, const Pose2& T_map_base, const Eigen::Matrix3d& covariance);
  // A new robot step at t > previous t: the relative motion T_prev_curr
  // since the previous step with its covariance (x, y, theta in the
  // previous base frame), SPD. Returns the step index (0 = Initialize).
  // Throws InputError before Initialize, for t not increasing, non-finite
  // input or a non-SPD covariance.
  int AddRobotStep(double t, const Pose2& T_prev_curr, const Eigen::Matrix3d& covariance);
  // Absolute constraint on the current robot pose (scan match against the
  // static map). Throws InputError as AddRobotStep.
  void AddRobotPoseObservation(const Pose2& T_map_base, const Eigen::Matrix3d& covariance);
  // Person `id` observed at the current step at p_base (m, base frame) with
  // covariance (m^2, SPD). Creates the person's state at this step if needed
  // (a new track: initialised from the observation through the current robot
  // estimate, with the new-track prior; a known track: predicted from its
  // latest state and linked to it by the motion factor). Several
  // observations of one person at one step are allowed. Throws InputError
  // before Initialize, for non-finite input, a non-SPD covariance or an id
  // ended by EndPerson whose states are still in the window.
  void AddPersonObservation(int id,
                            const Eigen::Vector2d& p_base,
                            const Eigen::Matrix2d& covariance_base);
  // Person `id` alive but unobserved at the current step (coasting): a state
  // with only the motion factor. Throws InputError for an unknown or ended
  // id, or one that already has a state at the current step.
  void ContinuePerson(int id);
  // The motion mode of track `id` from the current step on (it replaces the
  // motion factor into the current step if that exists). Throws InputError
  // for an unknown or ended id.
  void SetPersonMode(int id, PersonMotionMode mode);
  // Body-behavior evidence of track `id` kept with the current step (not a
  // residual; handed on with the step's estimates). Throws InputError for an
  // unknown id, a track without a state at the current step, or
  // probabilities outside [0, 1] or not summing to 1 (1e-6).
  void AttachBodyObservation(int id, const perception::BodyProbabilities& p);
  // No further states of track `id`; it disappears once its states have
  // left the window. Throws InputError for an unknown or ended id.
  void EndPerson(int id);

  // Optimises the window (warm-started) and marginalises the steps older
  // than window_s into the linear prior. Throws InputError before Initialize.
  void Update();

  // The current step's robot pose, and its marginal covariance (computed on
  // request from the window's information, equal to ceres::Covariance on the
  // window problem; ambient (x, y, theta)). Throws
  // InvariantError if the window problem were rank-deficient (the priors
  // this class adds make it full rank).
  Pose2 RobotPose() const;
  Eigen::Matrix3d RobotCovariance() const;
  // Track `id` at its latest state in the window (the current step unless
  // it was not observed or continued there); nullopt for an unknown id.
  std::optional<PersonEstimate> Person(int id, bool with_covariance = false) const;
  // The prediction of track `id` to time t (>= its latest state's t) from
  // its latest estimate and marginal covariance (4x4; one sparse Cholesky
  // of the window's information gives every track's, cached until the next
  // change): mean position and its covariance (m^2). nullopt for an unknown
  // id; throws InputError for t earlier than the track's latest state or
  // non-finite.
  std::optional<std::pair<Eigen::Vector2d, Eigen::Matrix2d>> PredictPerson(int id, double t) const;
  // Ids of the tracks alive (not ended) with a state in the window.
  std::vector<int> Tracks() const;

  // Estimates of the steps that left the window (their final online
  // estimates), in order, drained by the caller. In batch mode nothing
  // leaves the window: Window() after the last Update() holds every step.
  std::vector<StepEstimate> TakeFinalized();
  // The current window's estimates, oldest first.
  std::vector<StepEstimate> Window() const;

  const Summary& summary() const;
  const Options& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAMMOT_SLAMMOT_SMOOTHER_H_
