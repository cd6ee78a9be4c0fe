// The simulator: steps a Scenario at a fixed rate — the robot (route or
// commands, noisy odometry), the visitors (scripted, random arrivals,
// replays), the laser (ray cast against walls, objects and people's legs or
// seated torsos) and the camera (2D skeletons of the posed 3D body models)
// — and emits everything as log records in time order: odometry, scans,
// camera frames and ground truth (the robot's true pose and every present
// person's PersonTruth). Deterministic: a seed gives the same records, bit
// for bit.
//
// Pipeline: Scenario -> Simulator -> estimation::LogWriter (bcm simulate)
// or straight into perception / estimation (the tour guide, which also
// commands the robot through robot() and asks people to move with
// AskToLeave()).
//
//   bcm::simulation::Simulator sim({}, bcm::simulation::BuiltinExhibitionScenario(), 1);
//   bcm::estimation::LogWriter writer("log.jsonl", sim.Header("example"));
//   auto summary = sim.Run([&](const bcm::estimation::LogRecord& r) { writer.Write(r); });
//   writer.Close();
#ifndef BCM_SIMULATION_SIMULATOR_H_
#define BCM_SIMULATION_SIMULATOR_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/log.h"
#include "bcm/simulation/camera_model.h"
#include "bcm/simulation/geometry.h"
#include "bcm/simulation/laser_model.h"
#include "bcm/simulation/robot.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/visitor.h"

namespace bcm::simulation {

using RecordSink = std::function<void(const estimation::LogRecord&)>;

// Scene ids of the shapes a person is made of: kPersonIdBase + person id.
inline constexpr int kPersonIdBase = 100000;

// A person the laser could see at a scan: inside its range and field of
// view with at least min_observable_beams beams whose first (noiseless) hit
// is that person. The crowd benchmark's people_gt.csv lists these.
struct ObservedPerson {
  double t = 0.0;
  int id = 0;
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();
  int beams = 0;
};

// Who came, when, what they were.
struct VisitorInfo {
  int id = 0;
  VisitorKind kind = VisitorKind::kScripted;
  std::string label;  // the scripted visitor's label, "random", or the replay's path
  double arrival_s = 0.0;
  double departure_s = 0.0;  // planned (scripted, random) or the trajectory's end (replay)
};

struct SimulationSummary {
  double sim_time_s = 0.0;
  std::size_t steps = 0;
  std::size_t odometry_records = 0;
  std::size_t scan_records = 0;
  std::size_t camera_records = 0;
  std::size_t skeletons = 0;  // over all camera records
  std::size_t ground_truth_records = 0;
  std::size_t visitors = 0;             // created (all kinds)
  std::size_t arrivals_refused = 0;     // random arrivals while max_present were in
  std::size_t robot_blocked_steps = 0;  // steps the safety stop held the robot
  // Steps whose robot footprint overlapped a wall or an object. The
  // simulator does not stop a robot commanded into something: it counts it.
  std::size_t robot_collision_steps = 0;
  // Steps with a present person within 0.2 m (a person's radius) of the
  // robot's footprint. Visitors do not avoid the robot, so people walking
  // into it from the side or behind count here too.
  std::size_t robot_person_contact_steps = 0;
  std::string BriefReport() const;
};

class Simulator {
 public:
  struct Options {
    // Simulation steps per second; every rate of the scenario (odometry,
    // laser, camera, ground truth) must divide it exactly. In [1, 10000].
    double step_hz = 100.0;
    bool ground_truth = true;  // emit GroundTruthRecords
    // Beams on a person for it to count as observable (ObservedPerson); >= 1.
    int min_observable_beams = 3;
    bool record_observations = true;  // keep the ObservedPerson list
    bool IsValid(std::string* why) const;
  };

  // Validates the scenario (InputError), the options and the rates
  // (std::invalid_argument), reads the replay files (ParseError / InputError),
  // and places everything at t = 0.
  Simulator(const Options& options, const Scenario& scenario, std::uint64_t seed);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // The log header: the sensor set-ups, `source` as the free-text origin.
  estimation::LogHeader Header(const std::string& source) const;

  // Emits the records of the current time (the first call: t = 0), then
  // advances one step. Records come in non-decreasing time; at equal times
  // odometry, scan, camera, ground truth.
  void Step(const RecordSink& sink);
  // Steps until the scenario's duration (its last records are at t =
  // duration_s) and returns the summary.
  SimulationSummary Run(const RecordSink& sink);
  // Steps while time() <= t_s (and the duration is not over).
  void RunUntil(double t_s, const RecordSink& sink);
  bool finished() const;

  double time() const;  // the time of the next records to be emitted
  Robot& robot() { return *robot_; }
  const Robot& robot() const { return *robot_; }
  const Scenario& scenario() const { return scenario_; }
  const World& world() const { return scenario_.world; }
  // Makes person `id` abandon its program and leave through the door now.
  // False for an unknown or absent id, a replay, or one already leaving.
  bool AskToLeave(int id);
  // The people present now (after the last Step).
  std::vector<estimation::PersonTruth> PeopleNow() const;

  const SimulationSummary& summary() const { return summary_; }
  const std::vector<VisitorInfo>& visitors() const { return visitor_info_; }
  const std::vector<ObservedPerson>& observations() const { return observations_; }
  // Ground-truth paths sampled at the ground-truth rate, for rendering.
  const std::map<int, std::vector<Eigen::Vector2d>>& person_paths() const { return person_paths_; }
  const std::vector<Eigen::Vector2d>& robot_path() const { return robot_path_; }

 private:
  bool Every(double rate_hz) const;
  void Arrivals(double t);
  void EmitScan(double t, const RecordSink& sink);
  void EmitCamera(double t, const RecordSink& sink);
  double DrawSpeed();

  Options options_;
  Scenario scenario_;
  std::shared_ptr<const Navigator> navigator_;
  std::unique_ptr<Robot> robot_;
  std::optional<LaserModel> laser_;
  std::optional<CameraModel> camera_;
  Scene static_scene_;
  std::vector<Visitor> visitors_;  // not gone yet
  std::vector<VisitorInfo> visitor_info_;
  std::mt19937_64 arrival_rng_, laser_rng_, camera_rng_;
  double next_arrival_s_ = 0.0;
  int next_id_ = 1;
  long long tick_ = 0;
  long long last_tick_ = 0;
  bool started_ = false;
  SimulationSummary summary_;
  std::vector<ObservedPerson> observations_;
  std::map<int, std::vector<Eigen::Vector2d>> person_paths_;
  std::vector<Eigen::Vector2d> robot_path_;
};

// Writes `observations` as CSV with the header `t,id,x,y` (map frame,
// metres), one row per observable person per laser scan. IoError on failure.
void WriteObservationsCsv(const std::vector<ObservedPerson>& observations, const std::string& path);
// Writes the visitor list as CSV `id,kind,label,arrival_s,departure_s`.
void WriteVisitorsCsv(const std::vector<VisitorInfo>& visitors, const std::string& path);

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_SIMULATOR_H_
