// Visitors of the simulated exhibition: people who follow a scripted
// behavior program (walk to an exhibit, stand and look, pick up a guidebook,
// sit on the bench, wave / punch / throw / phone / eat / clap while
// standing, obstruct the tour path, leave by the door), people who replay a
// real ETH/UCY trajectory, and the ground truth each produces (position,
// velocity, heading, body behavior, hand behavior, walking flag).
//
// A scripted visitor's program is turned, when the visitor is created, into
// a timeline of phases (a walk along a planned collision-free polyline at
// the visitor's speed, or an activity at a spot): Update(t) only looks the
// phase up, so positions are exact at any time and a visitor never enters a
// wall or an object (the Navigator plans around them with the visitor's
// clearance, on a visibility graph of the world's object corners).
//
// Pipeline: Scenario (programs, arrival process) -> Visitor (here) ->
// Simulator (body model, laser legs, camera skeletons, ground truth).
//
//   auto nav = std::make_shared<bcm::simulation::Navigator>(world);
//   using bcm::simulation::ProgramStep;
//   bcm::simulation::Program program = {
//       ProgramStep::Make(StepKind::kPickUp, Place::Zone("table"), 2.5),
//       ProgramStep::Make(StepKind::kStandAndLook, Place::Zone("poster_2"), 20.0),
//       ProgramStep::Make(StepKind::kLeave)};
//   bcm::simulation::Visitor v(7, program, nav, /*arrival_s=*/3.0, /*speed=*/1.2, /*seed=*/1);
//   v.Update(10.0);
//   if (v.present()) use(v.truth(), v.body_state());
#ifndef BCM_SIMULATION_VISITOR_H_
#define BCM_SIMULATION_VISITOR_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/log.h"
#include "bcm/estimation/pose2.h"
#include "bcm/perception/behavior.h"
#include "bcm/simulation/body_model.h"
#include "bcm/simulation/eth_ucy_reader.h"
#include "bcm/simulation/world.h"

namespace bcm::simulation {

// What one program step does. Each walks to its place first (if it has one
// and the visitor is not there), then:
//   walk_to         nothing more (walking only);
//   stand_and_look  stands facing the zone's object (a poster or exhibit);
//   stand           stands (at a zone, a point or where it is);
//   pick_up         the pick-up body behavior (a guidebook at the table);
//   sit             sits (on the bench at its zone, on the floor elsewhere);
//   obstruct        stands on the tour path;
//   leave           walks out through the door; the visitor is then gone.
// Hand behaviors (wave, punch, ...) are done during stand / stand_and_look /
// obstruct / sit steps, for the step's whole duration.
enum class StepKind : int {
  kWalkTo = 0,
  kStandAndLook = 1,
  kStand = 2,
  kPickUp = 3,
  kSit = 4,
  kObstruct = 5,
  kLeave = 6,
};
inline constexpr int kNumStepKinds = 7;
// "walk_to", "stand_and_look", "stand", "pick_up", "sit", "obstruct",
// "leave"; FromString throws InputError listing the known names.
std::string_view ToString(StepKind kind);
StepKind StepKindFromString(std::string_view name);

// Where a step happens.
struct Place {
  enum class Type : int { kHere = 0, kZone = 1, kPoint = 2, kTourPath = 3 };
  Type type = Type::kHere;
  std::string zone;                                 // kZone: object name
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // kPoint: map frame, m
  double tour_fraction = 0.0;                       // kTourPath: in [0, 1] of its length

  static Place Here() { return Place{}; }
  static Place Zone(std::string name) {
    Place p;
    p.type = Type::kZone;
    p.zone = std::move(name);
    return p;
  }
  static Place Point(const Eigen::Vector2d& point) {
    Place p;
    p.type = Type::kPoint;
    p.point = point;
    return p;
  }
  static Place TourPath(double fraction) {
    Place p;
    p.type = Type::kTourPath;
    p.tour_fraction = fraction;
    return p;
  }
  bool operator==(const Place& o) const;
};

struct ProgramStep {
  StepKind kind = StepKind::kWalkTo;
  Place place;
  double duration_s = 0.0;  // activities: > 0; walk_to and leave: 0
  perception::HandBehavior hand = perception::HandBehavior::kNone;
  // Heading while there (map frame); unset: the zone's facing, else the
  // direction the visitor arrived from.
  std::optional<double> facing_rad;

  static ProgramStep Make(StepKind kind,
                          Place place = Place::Here(),
                          double duration_s = 0.0,
                          perception::HandBehavior hand = perception::HandBehavior::kNone) {
    ProgramStep step;
    step.kind = kind;
    step.place = std::move(place);
    step.duration_s = duration_s;
    step.hand = hand;
    return step;
  }
  bool operator==(const ProgramStep& o) const;
};

using Program = std::vector<ProgramStep>;

// Throws InputError naming `where`, the step index and the rule: unknown
// zone, a pick_up / stand_and_look / sit zone of the wrong kind, a point not
// free for a person, a tour-path fraction outside [0, 1] or a world without
// a tour path, a duration <= 0 for an activity or != 0 for walk_to / leave,
// a hand behavior on walk_to / pick_up / leave, steps after leave.
void ValidateProgram(const Program& program, const World& world, const std::string& where);

// Collision-free paths for a disc of radius clearance_m: a straight line if
// it is free, else the shortest path on a visibility graph whose nodes are
// the world's object corners pushed outwards, the door points and the zone
// spots.
class Navigator {
 public:
  // Throws InputError for an invalid world or clearance_m not in (0, 1].
  explicit Navigator(const World& world, double clearance_m = 0.2);

  // The polyline from `from` to `to` (both included), or nullopt when there
  // is no collision-free path (e.g. an end point is not free).
  std::optional<std::vector<Eigen::Vector2d>> Plan(const Eigen::Vector2d& from,
                                                   const Eigen::Vector2d& to) const;
  const World& world() const { return world_; }
  double clearance_m() const { return clearance_m_; }
  const std::vector<Eigen::Vector2d>& nodes() const { return nodes_; }

 private:
  World world_;
  double clearance_m_;
  std::vector<Eigen::Vector2d> nodes_;
  std::vector<std::vector<std::pair<int, double>>> edges_;
};

// How random normal visitors are drawn (the arrival process's program mix):
// a visitor looks at posters / exhibits only, or first picks up a guidebook
// at the table, or ends by sitting on the bench; then leaves.
struct RandomProgramOptions {
  double weight_posters = 0.4;     // >= 0
  double weight_guidebook = 0.35;  // >= 0; > 0 needs a table in the world
  double weight_bench = 0.25;      // >= 0; > 0 needs a bench in the world
  int min_posters = 1;             // posters / exhibits looked at, >= 0
  int max_posters = 3;             // >= min_posters
  double min_look_s = 8.0;         // time per poster, uniform in [min, max]; > 0
  double max_look_s = 25.0;        // >= min_look_s
  double min_sit_s = 20.0;         // time on the bench; > 0
  double max_sit_s = 50.0;         // >= min_sit_s
  double pick_up_s = 2.5;          // one pick-up motion; > 0
  bool IsValid(std::string* why) const;
  bool operator==(const RandomProgramOptions& o) const;
};

// A normal visitor's program drawn from `options` (weights need not sum to
// 1; at least one > 0). Throws InputError if a weighted kind's object is
// missing from the world (no table, no bench, no poster or exhibit).
Program RandomNormalProgram(const World& world,
                            const RandomProgramOptions& options,
                            std::mt19937_64& rng);

enum class VisitorKind : int { kScripted = 0, kRandom = 1, kReplay = 2 };
std::string_view ToString(VisitorKind kind);

class Visitor {
 public:
  // A scripted (or random) visitor entering at `start` (default: the
  // world's door_outside) at arrival_s, walking at speed_mps. Plans the
  // whole program now; zone spots are scattered within each zone's radius
  // (drawn from `seed`). Throws InputError (invalid program, speed not in
  // (0, 3], a start point not free, a place that cannot be reached).
  Visitor(int id,
          const Program& program,
          std::shared_ptr<const Navigator> navigator,
          double arrival_s,
          double speed_mps,
          std::uint64_t seed,
          std::optional<Eigen::Vector2d> start = std::nullopt,
          VisitorKind kind = VisitorKind::kScripted);
  // A replay of a real trajectory: T_map_data maps the data's ground plane
  // into the map, time_offset_s shifts its clock (present over [start +
  // offset, end + offset]). Walking when faster than 0.25 m/s.
  static Visitor Replay(int id,
                        const Trajectory& trajectory,
                        const estimation::Pose2& T_map_data,
                        double time_offset_s);

  // Moves the visitor to time t (t must not decrease; InputError otherwise).
  void Update(double t);
  // Abandons the rest of the program at time t (>= the last Update) and
  // walks out through the door (a person asked to move). Returns false if
  // the visitor cannot (a replay, not present, already leaving).
  bool AskToLeave(double t);

  int id() const { return id_; }
  VisitorKind kind() const { return kind_; }
  bool present() const { return present_; }  // in the world at the last Update
  bool gone() const { return gone_; }        // left for good
  double arrival_s() const { return arrival_s_; }
  double departure_s() const;  // planned time of leaving the world
  const estimation::PersonTruth& truth() const { return truth_; }
  const BodyState& body_state() const { return body_state_; }
  const BodyShape& shape() const { return shape_; }
  estimation::Pose2 T_map_person() const;
  // The index of the program step being done (-1 when not scripted or not
  // present).
  int current_step() const { return current_step_; }

 private:
  struct Phase {
    double t0 = 0.0, t1 = 0.0;
    bool walking = false;
    std::vector<Eigen::Vector2d> path;            // walking: the polyline
    std::vector<double> cumulative_m;             // walking: arc length at each vertex
    Eigen::Vector2d p = Eigen::Vector2d::Zero();  // activity: spot
    double facing_rad = 0.0;
    perception::BodyBehavior body = perception::BodyBehavior::kStand;
    perception::HandBehavior hand = perception::HandBehavior::kNone;
    double seat_height_m = 0.45;
    int step = -1;
  };
  Visitor() = default;
  void AddWalk(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double* t, int step);
  void BuildPhases(const Program& program, const Eigen::Vector2d& start, std::mt19937_64* rng);

  int id_ = 0;
  VisitorKind kind_ = VisitorKind::kScripted;
  std::shared_ptr<const Navigator> navigator_;
  double arrival_s_ = 0.0;
  double speed_mps_ = 1.2;
  std::vector<Phase> phases_;
  std::size_t phase_index_ = 0;
  bool leaving_ = false;
  // Replay.
  std::optional<Trajectory> trajectory_;
  estimation::Pose2 T_map_data_;
  double time_offset_s_ = 0.0;
  double last_heading_rad_ = 0.0;

  double last_t_ = -1e300;
  bool present_ = false;
  bool gone_ = false;
  int current_step_ = -1;
  estimation::PersonTruth truth_;
  BodyState body_state_;
  BodyShape shape_;
};

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_VISITOR_H_
