// A simulation scenario: the world, the robot (start, route, limits,
// odometry noise), the sensors (laser and camera set-ups with their noise
// models), the visitors (a random arrival process with a program mix,
// scripted visitors, replays of real ETH/UCY trajectories) and the
// duration. Read from a JSON file whose format is docs/scenario-format.md:
// unknown keys are rejected (naming the key and listing the known ones),
// every value is validated, and errors name the file and the field path
// ("visitors.scripted[1].program[0].duration_s").
//
// Pipeline: scenario file or BuiltinExhibitionScenario() -> Simulator.
//
//   bcm::simulation::Scenario s = bcm::simulation::LoadScenario("exhibition.json");
//   s.duration_s = 60.0;
//   s.Validate();
//   bcm::simulation::Simulator sim({}, s, /*seed=*/1);
#ifndef BCM_SIMULATION_SCENARIO_H_
#define BCM_SIMULATION_SCENARIO_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/log.h"
#include "bcm/estimation/pose2.h"
#include "bcm/simulation/camera_model.h"
#include "bcm/simulation/laser_model.h"
#include "bcm/simulation/robot.h"
#include "bcm/simulation/visitor.h"
#include "bcm/simulation/world.h"

namespace bcm::simulation {

struct RobotSetup {
  // Start pose; unset: the world's robot post.
  std::optional<estimation::Pose2> start;
  // The route it follows from the start (empty: it stays idle until
  // commanded); "tour_path" in the file copies the world's tour path.
  std::vector<Eigen::Vector2d> route;
  bool loop = true;                // restart the route at its end
  double odometry_rate_hz = 20.0;  // odometry records per second; > 0
  Robot::Options options;
  bool operator==(const RobotSetup& o) const;
};

struct LaserSensor {
  estimation::LaserSetup setup;                   // geometry, rate, mounting (logged in the header)
  double spurious_max_range_probability = 0.005;  // LaserModel::Options
  bool operator==(const LaserSensor& o) const;
};

struct CameraSensor {
  estimation::CameraSetup setup;  // intrinsics, rate, mounting (logged in the header)
  CameraModel::Options model;     // noise, misses, occlusion
  bool operator==(const CameraSensor& o) const;
};

// Walking speed of generated visitors: normal(mean, sd), redrawn until it is
// in [min, max].
struct SpeedDistribution {
  double mean_mps = 1.2;  // (0, 3]
  double sd_mps = 0.15;   // >= 0
  double min_mps = 0.8;   // (0, mean]
  double max_mps = 1.6;   // [mean, 3]
  bool operator==(const SpeedDistribution& o) const;
};

// Random normal visitors arriving through the door as a Poisson process.
struct ArrivalProcess {
  double rate_per_min = 1.5;  // mean arrivals per minute; >= 0 (0: none)
  double start_s = 0.0;       // first possible arrival; >= 0
  double end_s = 1e9;         // no arrivals after; >= start_s
  // An arrival while this many generated visitors are in the room is
  // refused (counted in the simulator's summary). >= 1.
  int max_present = 8;
  RandomProgramOptions mix;
  bool operator==(const ArrivalProcess& o) const;
};

struct ScriptedVisitor {
  std::string label;                // free text carried to the visitor list ("abnormal: punch")
  double arrival_s = 0.0;           // >= 0
  std::optional<double> speed_mps;  // unset: the speed distribution's mean
  std::optional<Eigen::Vector2d> start;  // unset: outside the door
  Program program;
  bool operator==(const ScriptedVisitor& o) const;
};

// Real trajectories replayed as walking people: person id = ped_id +
// id_offset, position T_map_data * (x, y), time t + time_offset_s.
struct ReplaySource {
  std::string path;  // an obsmat.txt (relative paths: relative to the scenario file)
  estimation::Pose2 T_map_data;
  double time_offset_s = 0.0;
  int id_offset = 0;  // >= 0
  bool operator==(const ReplaySource& o) const;
};

struct Scenario {
  std::string name = "unnamed";
  World world;
  RobotSetup robot;
  std::optional<LaserSensor> laser;    // unset: no laser
  std::optional<CameraSensor> camera;  // unset: no camera
  double ground_truth_rate_hz = 10.0;  // ground-truth records per second; > 0
  SpeedDistribution speed;
  ArrivalProcess arrivals;
  std::vector<ScriptedVisitor> scripted;  // ids 1..N in this order
  std::vector<ReplaySource> replays;
  double duration_s = 120.0;  // > 0

  // Throws InputError naming the scenario, the field and the rule (world,
  // robot start not free, route through a wall or object at the robot's
  // radius, rates, sensor set-ups and model options, programs, speeds).
  void Validate() const;
  bool operator==(const Scenario& o) const;
};

// The paper's exhibition (BuiltinExhibition()): the robot follows the tour
// path in a loop from its post at 0.5 m/s, a SICK LMS-291-like laser at 10
// Hz (180 deg, 0.5 deg, 8 m, 1 cm noise) 0.2 m ahead of the base centre and
// 0.3 m high, a 640 x 480 camera at 5 Hz 0.8 m high looking forward;
// random visitors at 1.5 per minute (posters 40 %, guidebook 35 %, bench
// 25 %), and four scripted ones that show every body behavior early:
// a guidebook reader (t = 0 s), a visitor who sits on the bench (t = 4 s),
// one who waves at the display case (t = 10 s), and one who obstructs the
// tour path for 30 s while phoning (t = 25 s). 120 s. examples/scenarios/
// exhibition.json is the same scenario as a file.
Scenario BuiltinExhibitionScenario();

// Parses a scenario from JSON text; `source` names it in errors (a path).
// Relative replay paths are resolved against `base_dir` (if not empty).
// Throws ParseError(source, line, field, ...) for syntax errors (with the
// line), unknown keys, wrong types and invalid values, then Validate()s.
Scenario ParseScenario(const std::string& json_text,
                       const std::string& source,
                       const std::string& base_dir = "");
// Reads and parses a scenario file (InputError for a missing file or a
// directory).
Scenario LoadScenario(const std::string& path);

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_SCENARIO_H_
