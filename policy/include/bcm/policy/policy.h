// The decision policy (paper Sec. 4.2-4.3, Fig. 14): from the cognitive
// map's judgements and response events, the tracked people and the robot's
// pose, decide whether the robot should approach someone and ask them to
// move (they obstruct the tour path), approach and offer help (someone picks
// up or sits where people usually only stand), warn (say something from
// where it is), or do nothing; drive the approach with a state machine; and
// hand the robot control code commands: go to a pose, say a text, stop,
// resume the tour. Plain C++: the caller polls TakeCommands() or sets a
// callback; no middleware.
//
// Pipeline: CognitiveMap::Judge + ResponseAccumulators (cognition) and the
// SLAMMOT tracks (converted to TrackedPerson) -> Policy::Tick (here) ->
// commands -> the robot's navigation and speech.
//
//   bcm::policy::Policy policy(obstacles, tour_path);      // ObstacleMap, polyline
//   bcm::policy::PolicyInput in;
//   in.t_s = t; in.T_map_robot = pose; in.touring = true;
//   in.people = people;                                      // TrackedPerson
//   in.judgements = {{7, cell, map.Judge(interval)}};        // per person
//   auto summary = policy.Tick(in);
//   for (const auto& c : policy.TakeCommands()) robot.Execute(c);
//
// States. Idle (at the post) and Guiding (following the tour; the caller
// says which with PolicyInput::touring) are the base. A candidate response
// that needs an approach (AskToMove, OfferHelp) plans an approach pose
// (PolicyGeometry::ApproachPose) and goes to Approach (commands Stop when
// guiding, then GoTo). Approach -> Respond when the robot is within
// arrive_tolerance_m / arrive_tolerance_rad of the goal (Say). Respond ->
// Return when the target leaves, stops obstructing (AskToMove), or after
// respond_duration_s; Approach -> Return when the target leaves, stops
// obstructing, or after approach_timeout_s. Return commands GoTo back to the
// pose the robot left from; on arrival (or after return_timeout_s) it goes
// back to the base state, commanding ResumeTour when it was guiding. A
// candidate of a strictly higher priority pre-empts Approach and Respond;
// in Return any approach candidate does.
//
// Candidates, per person not in cool-down:
//   AskToMove  the person is in the tour-path corridor and either has a
//              response event, or has been judged abnormal while standing
//              (speed <= still_speed_mps) for obstruction_dwell_s;
//   OfferHelp  a response event off the path, most likely body behavior
//              pick up or sit;
//   Warn       a response event off the path, most likely behavior stand:
//              one Say from where the robot is, no state change;
// priority AskToMove > OfferHelp > Warn, then the larger event value, then
// the lower normality score, then the nearer person, then the lower id.
// Cool-down: a person whose response ended (or who was warned) is not
// chosen again for cooldown_s; a person for whom no approach pose exists is
// retried after refusal_retry_s (each refusal logged once per try).
//
// Safety: every GoTo pose is checked with PolicyGeometry::PoseFree against
// the static map and all people right before it is issued; a pose that
// collides is never commanded (a refusal is logged instead).
//
// Bad input (Tick throws InputError and changes nothing): time not finite
// or going backwards, a non-finite robot pose, an invalid or duplicate
// person, a judgement or event naming a person not in `people`, two
// judgements or two events for one person, an event for a person judged
// normal in the same tick (conflicting), an event from the future, a
// normality score outside [0, 1].
#ifndef BCM_POLICY_POLICY_H_
#define BCM_POLICY_POLICY_H_

#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/cognition/response_accumulator.h"
#include "bcm/estimation/pose2.h"
#include "bcm/policy/geometry.h"
#include "bcm/policy/obstacle_map.h"
#include "bcm/policy/tracked_person.h"

namespace bcm::policy {

enum class PolicyState : int { kIdle = 0, kGuiding = 1, kApproach = 2, kRespond = 3, kReturn = 4 };
// By priority, lowest first.
enum class ResponseKind : int { kNone = 0, kWarn = 1, kOfferHelp = 2, kAskToMove = 3 };
enum class CommandKind : int { kGoTo = 0, kSay = 1, kStop = 2, kResumeTour = 3 };
// "idle", "guiding", "approach", "respond", "return"; "none", "warn",
// "offer_help", "ask_to_move"; "go_to", "say", "stop", "resume_tour".
// FromString throws InputError for an unknown name.
std::string_view ToString(PolicyState state);
std::string_view ToString(ResponseKind kind);
std::string_view ToString(CommandKind kind);
PolicyState PolicyStateFromString(std::string_view name);
ResponseKind ResponseKindFromString(std::string_view name);

// A command for the robot control code.
struct Command {
  CommandKind kind = CommandKind::kStop;
  double t_s = 0.0;
  estimation::Pose2 goal;  // kGoTo: T_map_robot to reach (checked collision-free)
  // kGoTo: an A* path from the robot to the goal over the inflated grid
  // (start, cell centres, goal); empty when the grid has none (the goal is
  // still free, e.g. the robot stands inside the inflation of a wall).
  std::vector<Eigen::Vector2d> path_m;
  std::string text;    // kSay
  int person_id = -1;  // the person it concerns (-1: none)
  ResponseKind response = ResponseKind::kNone;
  // "go_to (2.8, 3, 0) for person 7 (ask_to_move)".
  std::string BriefReport() const;
};

// The cognitive map's judgement of one person's latest interval.
struct PersonJudgement {
  int person_id = 0;
  cognition::CellIndex cell;  // the cognitive-map cell of the person's mean
  cognition::CognitiveMap::Normality normality;
};

// A response accumulator that fired, attributed to the person in its cell.
struct PersonEvent {
  int person_id = 0;
  cognition::ResponseEvent event;
};

struct PolicyInput {
  double t_s = 0.0;               // finite, >= the previous tick's
  estimation::Pose2 T_map_robot;  // finite
  bool touring = true;            // the robot follows its tour (base state Guiding, else Idle)
  std::vector<TrackedPerson> people;
  std::vector<PersonJudgement> judgements;
  std::vector<PersonEvent> events;
};

// kRetarget: the target's track ended and a new track at its place took
// over (the tracker re-born the same person under a new id).
enum class LogKind : int { kTransition = 0, kRefusal = 1, kWarn = 2, kRetarget = 3 };
std::string_view ToString(LogKind kind);

// One line of the decision log: every state change, every refusal to act,
// every warning, with the reason.
struct LogEntry {
  LogKind kind = LogKind::kTransition;
  double t_s = 0.0;
  PolicyState from = PolicyState::kIdle;
  PolicyState to = PolicyState::kIdle;
  ResponseKind response = ResponseKind::kNone;
  int person_id = -1;
  std::optional<cognition::CellIndex> cell;  // the person's cognitive-map cell, if judged
  std::optional<double> normality_score;     // its normality score, if judged
  std::string reason;
  // "t=12.5 guiding -> approach (ask_to_move) person 7 cell (13, 10) score
  // 0.08: obstructs the tour path at s = 2.5 m".
  std::string ToString() const;
};

struct TickSummary {
  PolicyState state = PolicyState::kIdle;  // after the tick
  std::size_t candidates = 0;              // responses considered this tick
  std::size_t commands = 0;                // issued this tick
  std::size_t transitions = 0;
  std::size_t refusals = 0;
  std::size_t warnings = 0;
  std::optional<int> target_person;
  // "t=12.5 approach (target 7): 1 candidates, 2 commands, 1 transitions, 0 refusals".
  double t_s = 0.0;
  std::string BriefReport() const;
};

class Policy {
 public:
  struct Options {
    PolicyGeometry::Options geometry;
    double approach_timeout_s = 30.0;    // Approach gives up; finite, > 0
    double respond_duration_s = 20.0;    // longest Respond; finite, > 0
    double return_timeout_s = 40.0;      // Return gives up (resumes anyway); finite, > 0
    double cooldown_s = 60.0;            // per person after a response; finite, >= 0
    double refusal_retry_s = 5.0;        // retry a refused person after; finite, > 0
    double arrive_tolerance_m = 0.2;     // at the goal when this close; finite, > 0
    double arrive_tolerance_rad = 0.35;  // and heading this close; in (0, pi]
    double replan_distance_m = 0.5;      // target moved this far: new approach pose; finite, > 0
    double still_speed_mps = 0.3;        // standing, for an obstruction; finite, >= 0
    double obstruction_dwell_s = 2.0;    // judged abnormal in the corridor this long; finite, >= 0
    // Arrived at a person the camera has not seen (TrackedPerson::
    // seen_by_camera false): wait this long, facing it, for the camera to
    // see someone, then give up and return (a refusal: nobody to speak
    // to). Warnings, spoken without an approach, go only to people the
    // camera has seen. Finite, > 0.
    double confirm_timeout_s = 5.0;
    // The target's track ended (the tracker may re-create the same person
    // under a new id, a second or two later): the nearest person standing
    // (speed <= still_speed_mps) within retarget_distance_m of the target's
    // last position becomes the target, the approach going on, logged as
    // kRetarget. While approaching, the robot drives on and waits up to
    // retarget_grace_s for such a track; then (or at once in Respond) the
    // person left (Return). Both finite, >= 0; a distance of 0 disables.
    double retarget_distance_m = 0.7;
    double retarget_grace_s = 5.0;
    std::string ask_to_move_text =
        "Excuse me, you are standing on the tour path. Could you please "
        "step aside?";
    std::string offer_help_text = "Hello, can I help you?";
    std::string warn_text = "Please be careful.";
    bool IsValid(std::string* why) const;
  };

  // Throws InputError for an empty map or a tour path with < 2 points or a
  // non-finite point; std::invalid_argument for invalid options.
  Policy(ObstacleMap map, std::vector<Eigen::Vector2d> tour_path_m);
  Policy(ObstacleMap map, std::vector<Eigen::Vector2d> tour_path_m, const Options& options);

  // Replaces the static obstacles (a map that grew or was corrected): the
  // next ticks plan on it; the state, the goal and the log are kept.
  void SetStaticMap(ObstacleMap map);

  // One decision step (see the header comment). Throws InputError, state
  // unchanged, for bad input.
  [[nodiscard]] TickSummary Tick(const PolicyInput& input);

  // The commands issued since the last call, oldest first (also when a
  // callback is set).
  std::vector<Command> TakeCommands();
  // Called with every command as it is issued (from inside Tick); empty to unset.
  void SetCommandCallback(std::function<void(const Command&)> callback);

  PolicyState state() const { return state_; }
  // The person being approached / responded to.
  std::optional<int> target_person() const;
  ResponseKind target_response() const { return target_ ? target_->kind : ResponseKind::kNone; }
  // The goal of the last GoTo in Approach or Return.
  std::optional<estimation::Pose2> goal() const { return goal_; }
  const std::vector<LogEntry>& log() const { return log_; }
  const PolicyGeometry& geometry() const { return geometry_; }
  const std::vector<Eigen::Vector2d>& tour_path() const { return tour_path_m_; }
  const Options& options() const { return options_; }
  // The end of the person's cool-down (nullopt when none was set).
  std::optional<double> CooldownUntil(int person_id) const;

 private:
  struct Candidate {
    ResponseKind kind = ResponseKind::kNone;
    int person_id = -1;
    double event_value = 0.0;
    double score = 1.0;
    double distance_m = 0.0;
    std::optional<cognition::CellIndex> cell;
    std::optional<double> normality_score;
    std::string reason;
  };
  struct Target {
    ResponseKind kind = ResponseKind::kNone;
    int person_id = -1;
    Eigen::Vector2d planned_p_map = Eigen::Vector2d::Zero();  // where it was when planned
    Eigen::Vector2d last_p_map = Eigen::Vector2d::Zero();     // where it was last seen
    std::optional<cognition::CellIndex> cell;
    std::optional<double> normality_score;
    std::optional<double> lost_since_s;  // its track gone since (approach: retarget grace)
  };

  void Validate(const PolicyInput& in) const;
  std::vector<Candidate> Candidates(const PolicyInput& in) const;
  bool Better(const Candidate& a, const Candidate& b) const;
  void Issue(Command command);
  void Transition(double t_s, PolicyState to, const std::string& reason);
  void Refuse(double t_s, const Candidate& c, const std::string& reason);
  bool Obstructing(const TrackedPerson& p) const;
  // The target's track is gone: the person standing nearest its last
  // position within retarget_distance_m becomes the target (logged), or
  // nullptr.
  const TrackedPerson* Retarget(const PolicyInput& in);
  // Plans and starts an approach; false (refusal logged) if impossible.
  bool StartApproach(const PolicyInput& in, const Candidate& c, const std::string& why);
  void BeginReturn(const PolicyInput& in, const std::string& reason);
  bool TryGoTo(const PolicyInput& in, const estimation::Pose2& goal, const std::string& what);
  bool Arrived(const PolicyInput& in) const;
  PolicyState BaseState(bool touring) const;

  Options options_;
  PolicyGeometry geometry_;
  std::vector<Eigen::Vector2d> tour_path_m_;

  PolicyState state_ = PolicyState::kIdle;
  bool started_ = false;
  double t_last_s_ = 0.0;
  std::optional<Target> target_;
  std::optional<estimation::Pose2> goal_;
  bool goal_pending_ = false;  // Return's GoTo could not be issued yet
  estimation::Pose2 return_pose_;
  bool resume_tour_ = false;
  double state_since_s_ = 0.0;
  std::map<int, double> cooldown_until_;
  std::map<int, double> retry_after_;
  std::optional<double> arrived_unseen_since_;  // at the approach pose, nobody seen yet
  std::map<int, double> obstruct_since_;        // judged abnormal, standing in the corridor since
  std::vector<Command> queue_;
  std::function<void(const Command&)> callback_;
  std::vector<LogEntry> log_;
  TickSummary* current_ = nullptr;  // the summary being filled by Tick
};

}  // namespace bcm::policy

#endif  // BCM_POLICY_POLICY_H_
