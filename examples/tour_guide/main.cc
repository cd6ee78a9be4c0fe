// The tour guide (paper Sec. 4.2-4.3, Fig. 13b and 14): the whole pipeline
// on the simulated exhibition, closed loop.
//
//   simulator (laser, odometry, camera) -> bcm::pipeline::Pipeline (SLAMMOT
//   on the laser SLAM's pose graph, behavior per track, the static
//   occupancy map, the cognitive map, the policy planning on what it
//   estimated) -> robot commands (GoTo, Stop, resume the tour) fed back into
//   the simulated robot; the policy's Say ("please step aside") asks the
//   simulated person nearest to the track to leave (Simulator::AskToLeave).
//   With --log, the same pipeline on a recorded log, open loop.
//
// What is here is the simulator's side: wiring it to the pipeline, driving
// the simulated robot, and the report (which alone looks at the truth).
//
// Run: build/bin/tour_guide [--seed N] [--learn-minutes M] [--use-seconds S]
//      [--body-model FILE] [--body-train-scale X] [--no-hand-features]
//      [--response-threshold X] [--scenario FILE] [--log FILE] [--out DIR]
//      [--options FILE] [--write-options FILE] [--json] [--version].
// docs/tour-guide.md describes the stages, the figures and what is missing.
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bcm/cognition/map_render.h"
#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/progress.h"
#include "bcm/core/version.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/pipeline/options_file.h"
#include "bcm/pipeline/pipeline.h"
#include "bcm/policy/geometry.h"
#include "bcm/simulation/body_training.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/simulator.h"

namespace {

namespace cog = bcm::cognition;
namespace est = bcm::estimation;
namespace pip = bcm::pipeline;
namespace pol = bcm::policy;
namespace sim = bcm::simulation;
using Clock = std::chrono::steady_clock;

struct Args {
  std::uint64_t seed = 1;
  double learn_minutes = 20.0;
  double use_seconds = 0.0;         // 0: the scenario's duration
  double response_threshold = 3.0;  // ResponseAccumulators::Options::threshold
  std::string scenario;
  std::string log;                // a recorded log instead of the simulator
  bool no_hand_features = false;  // keep the LMA hand features out of the map
  std::string body_model;         // empty: train one at start-up
  double body_train_scale = 0.5;  // x Table 2's window counts
  std::string out = "tour-guide-out";
  bool json = false;
  std::string save_state;     // the pipeline's state saved here at the end of learning
  std::string load_state;     // started from this saved state (no learning, relocalised)
  std::vector<double> start;  // x y theta: the simulated robot's start (default the post)
  std::string judgements;     // CSV of every judgement of the use phase
  std::string options;        // a pipeline options file applied last (docs/pipeline.md)
  std::string write_options;  // the effective pipeline options written here
};

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// The tour loop restarted at the path point closest to p (so resuming the
// tour never cuts across the room to the route's first point).
std::vector<Eigen::Vector2d> RouteFrom(const std::vector<Eigen::Vector2d>& path,
                                       const Eigen::Vector2d& p) {
  const pol::PathObstruction c = pol::ClosestOnPath(path, p);
  std::vector<Eigen::Vector2d> route = {c.p_path_m};
  const int n = static_cast<int>(path.size());
  const bool closed = n > 2 && (path.front() - path.back()).norm() < 1e-9;
  const int m = closed ? n - 1 : n;  // distinct vertices
  for (int k = 1; k <= m; ++k) {
    const Eigen::Vector2d& v = path[(c.segment + k) % m];
    if ((v - route.back()).norm() > 1e-6) route.push_back(v);
    if (!closed && (c.segment + k) == n - 1) break;
  }
  if ((route.back() - c.p_path_m).norm() > 1e-6 && closed) route.push_back(c.p_path_m);
  if (route.size() < 2) route.push_back(path.back());
  return route;
}

// The simulated robot's pure pursuit drives an arc when the target is up to
// 60 degrees off its heading (beyond that it turns in place first); an arc
// from a standstill bulges up to 0.29 x the distance sideways, enough to
// clip an exhibit next to a planned path. So every drive stops the robot,
// turns it in place towards its first target (the first route point at
// least kFaceMinM away, in the estimate's frame), then drives.
struct DriveStep {
  bool face = false;  // turn towards face_target, once stopped
  Eigen::Vector2d face_target = Eigen::Vector2d::Zero();
  bool target_in_truth = false;  // face_target is in the simulator's frame (the tour path)
  sim::RobotCommand command;     // when !face
};
constexpr double kFaceMinM = 0.3;

std::deque<DriveStep> FaceThenDrive(const est::Pose2& T_map_robot,
                                    bool in_truth,
                                    const std::vector<Eigen::Vector2d>& route,
                                    const std::vector<sim::RobotCommand>& commands) {
  std::deque<DriveStep> out;
  const Eigen::Vector2d from = T_map_robot.translation();
  for (const Eigen::Vector2d& q : route) {
    if ((q - from).norm() >= kFaceMinM) {
      DriveStep face;
      face.face = true;
      face.face_target = q;
      face.target_in_truth = in_truth;
      out.push_back(face);
      break;
    }
  }
  for (const sim::RobotCommand& c : commands) {
    DriveStep d;
    d.command = c;
    out.push_back(d);
  }
  return out;
}

// Starts the next step when the robot is ready for it: a face step once it
// stands still (after a Stop, or on arrival), a command once the last one
// arrived. The face is a GoTo to the robot's own position with the heading
// towards the target (its direction in the estimate's frame, turned into
// the simulator's by the estimate's heading error).
void AdvanceDrive(sim::Robot& robot,
                  const est::Pose2& T_map_robot_estimate,
                  std::deque<DriveStep>* drive) {
  while (!drive->empty()) {
    const bool still = std::abs(robot.v_mps()) < 1e-3 && std::abs(robot.omega_radps()) < 1e-3;
    const bool ready = robot.arrived() || (robot.mode() == sim::RobotMode::kIdle && still);
    if (!ready) return;
    const DriveStep step = drive->front();
    drive->pop_front();
    if (step.face) {
      const est::Pose2& T = step.target_in_truth ? robot.T_map_base() : T_map_robot_estimate;
      const Eigen::Vector2d d = step.face_target - T.translation();
      if (d.norm() < kFaceMinM) continue;
      const double heading = std::atan2(d.y(), d.x()) + robot.T_map_base().theta() - T.theta();
      robot.Execute(sim::RobotCommand::GoTo(
          est::Pose2(robot.T_map_base().translation(), est::WrapAngle(heading))));
    } else {
      robot.Execute(step.command);
    }
    return;
  }
}

struct Figures {
  int obstructions = 0;
  int responded = 0;
  std::vector<double> delays;           // obstruction -> the robot speaks to it
  std::vector<double> decision_delays;  // obstruction -> the robot leaves its tour for it
  int false_responses = 0;
  int abnormal_responses = 0;  // Says to scripted abnormal visitors other than the obstructors
  int returned = 0;
  int collisions = 0;
  int commanded_colliding = 0;
};

// The body model: loaded (--body-model) or trained at start-up on simulated
// body data seen by `camera` on a robot with these limits.
struct BodySetup {
  bcm::perception::BodyModel model;
  std::string description;  // for the report
  pip::StageTime time;      // of loading or training (wall)
};

BodySetup MakeBody(const Args& a,
                   const sim::CameraSensor& camera,
                   const sim::Robot::Options& robot) {
  const auto start = Clock::now();
  BodySetup b;
  if (!a.body_model.empty()) {
    bcm::perception::LoadBodyModel(a.body_model, &b.model);
    bcm::pipeline::CheckBodyModelClasses(b.model, "--body-model " + a.body_model);
    b.description = "loaded from " + a.body_model;
  } else {
    sim::BodyTrainingReport r;
    b.model = sim::TrainSimulatedBodyModel(
        camera, robot.max_v_mps, robot.max_omega_radps, a.body_train_scale, a.seed, &r);
    b.description = "trained at start-up on " + std::to_string(r.windows) + " simulated windows (" +
                    std::to_string(r.epochs) + " epochs, validation accuracy " +
                    std::to_string(r.validation_accuracy) + ")";
  }
  b.time.wall_s = Seconds(Clock::now() - start);
  return b;
}

// The pipeline's options for this scenario: its world gives the area of the
// cognitive map (and of the policy's raster) and the tour path; the robot
// starts at its post, which fixes the map frame.
pip::Pipeline::Options PipelineOptions(const Args& a,
                                       const sim::Scenario& s,
                                       double learn_until_s,
                                       double camera_rate_hz) {
  pip::Pipeline::Options o;
  o.slammot.initial_pose = s.robot.start.value_or(s.world.robot_post);
  // Every confirmed track's beams stay out of the static map, also those of
  // a person first seen standing (the default 0.5 m of walking lets an
  // obstructor the robot first sees standing still be mapped as structure
  // within seconds, and its track is lost).
  o.slammot.walked_min_m = 0.0;
  // The robot starts at its post in an empty room, turning: the map
  // bootstraps from its first scans (docs/slammot.md, step 2).
  o.slammot.mapper.bootstrap_from_unconfirmed = true;
  o.map.origin_x_m = s.world.extent_min.x();
  o.map.origin_y_m = s.world.extent_min.y();
  o.map.width_m = s.world.extent_max.x() - s.world.extent_min.x();
  o.map.height_m = s.world.extent_max.y() - s.world.extent_min.y();
  // As the map experiment (evaluation/map/map_experiment.h): an exhibit's
  // cell holds someone a few per cent of the time it is seen, the default
  // 0.05 calls the exhibits empty.
  o.map.occupancy_threshold = 0.01;
  o.responses.threshold = a.response_threshold;
  o.tour_path_m = s.world.tour_path;
  o.learn_until_s = learn_until_s;
  // A track's window is 5 consecutive frames: a gap of more than 1.5 frame
  // periods restarts it.
  o.behavior.max_gap_s = 1.5 / camera_rate_hz;
  o.behavior.hand_features = !a.no_hand_features;
  return o;
}

// --options: the file on top of the options built here (it names what it
// changes); --write-options: the options the pipeline runs with.
pip::Pipeline::Options WithOptionsFile(const Args& a, const pip::Pipeline::Options& built) {
  return a.options.empty() ? built : pip::LoadPipelineOptions(a.options, built);
}
void WriteEffectiveOptions(const Args& a, const pip::Pipeline& pipeline) {
  if (!a.write_options.empty()) pip::WritePipelineOptions(a.write_options, pipeline.options());
}

// The world's walls and objects rasterised at 5 cm: the truth, for the
// report's check of commanded poses only (the pipeline plans on its own map).
pol::ObstacleMap TrueObstacles(const sim::World& world) {
  const double res = 0.05;
  const Eigen::Vector2d size = world.extent_max - world.extent_min;
  pol::ObstacleMap map(static_cast<int>(std::ceil(size.x() / res)),
                       static_cast<int>(std::ceil(size.y() / res)),
                       res,
                       world.extent_min);
  for (int iy = 0; iy < map.height(); ++iy) {
    for (int ix = 0; ix < map.width(); ++ix) {
      if (!world.IsFree(map.CellCenter(ix, iy), 0.5 * res)) map.SetOccupied(ix, iy, true);
    }
  }
  return map;
}

// Rows: the true body behavior of the person at a track (within 0.5 m, not
// walking) whose belief a window updated within `fresh_s`; columns: the
// belief's most likely behavior. One count per decision step and track.
struct BodyConfusion {
  std::array<std::array<long, bcm::perception::kNumBodyBehaviors>,
             bcm::perception::kNumBodyBehaviors>
      counts{};
  void Add(const pip::Snapshot& snap, const std::vector<est::PersonTruth>& truth, double fresh_s) {
    for (const pip::TrackOutput& tr : snap.tracks) {
      if (!tr.body_observed_s || snap.t_s - *tr.body_observed_s > fresh_s) continue;
      const est::PersonTruth* nearest = nullptr;
      double best = 0.5;  // m
      for (const est::PersonTruth& p : truth) {
        const double d = (p.p_map - tr.p_map).norm();
        if (d < best) best = d, nearest = &p;
      }
      if (!nearest || nearest->walking) continue;
      const auto& b = tr.body_belief;
      const int predicted = static_cast<int>(std::max_element(b.begin(), b.end()) - b.begin());
      ++counts[static_cast<int>(nearest->body)][predicted];
    }
  }
};

// The behavior-map PNGs over the pipeline's own obstacle raster; their paths.
std::vector<std::string> WriteMaps(const pip::Pipeline& pipeline, const std::string& out) {
  std::filesystem::create_directories(out);
  cog::MapRenderer renderer;
  cog::OccupancyBackground bg;
  const pol::ObstacleMap& obstacles = pipeline.obstacles();
  bg.origin_x_m = obstacles.origin_m().x();
  bg.origin_y_m = obstacles.origin_m().y();
  bg.resolution_m = obstacles.resolution_m();
  bg.width = obstacles.width();
  bg.height = obstacles.height();
  for (std::uint8_t v : obstacles.cells()) bg.occupied.push_back(v != 0);
  renderer.SetBackground(bg);
  return renderer.WriteAll(pipeline.cognitive_map(), out);
}

double PeakResidentMb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;
}

// A report table row's figures: "wall | CPU |\n".
std::string Row(const pip::StageTime& t) {
  std::ostringstream os;
  os << t.wall_s << " | " << t.cpu_s << " |\n";
  return os.str();
}

// CPU time of the process so far (user + system), s: its time on one
// core, whatever else the machine runs.
double ProcessCpuSeconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
         1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

// The per-stage table of the pipeline's summary, after the body model's
// row and (closed loop) the simulation's.
std::string StageTable(const BodySetup& body,
                       const pip::StageTime* simulation,
                       const pip::Pipeline& pipeline,
                       double wall_s,
                       double cpu_s) {
  const pip::Pipeline::Summary& s = pipeline.summary();
  std::ostringstream md;
  md << "## Time per stage\n\n| stage | wall s | CPU s |\n|---|---|---|\n"
     << "| body model (wall only) | " << body.time.wall_s << " | |\n";
  if (simulation) md << "| simulation | " << Row(*simulation);
  md << "| SLAMMOT (incl. body behavior) | " << Row(s.slammot) << "| static obstacles ("
     << s.obstacle_updates << " updates) | " << Row(s.obstacles) << "| cognitive map | "
     << Row(s.cognitive_map) << "| policy | " << Row(s.policy) << "| total | " << wall_s << " | "
     << cpu_s << " |\n\n";
  return md.str();
}

// DIR/report.md: `head` (title, set-up, figures, times), then the body
// confusion, the maps, the timeline and the policy's decision log.
void WriteReport(const std::string& dir,
                 const std::string& head,
                 const pip::Pipeline& pipeline,
                 const BodyConfusion* confusion,
                 const std::vector<std::string>& pngs,
                 const std::vector<std::string>& timeline) {
  std::ofstream md(dir + "/report.md");
  md << head;
  if (confusion) {
    md << "## Body behavior in the loop\n\n"
       << "Per decision step and track whose belief a window updated within the last second, "
          "with a true person within 0.5 m who is not walking: rows the true behavior, columns "
          "the belief's most likely one.\n\n"
       << "| true \\ predicted | stand | sit | pick up |\n|---|---|---|---|\n";
    for (int r = 0; r < bcm::perception::kNumBodyBehaviors; ++r) {
      md << "| " << ToString(static_cast<bcm::perception::BodyBehavior>(r)) << " |";
      for (int c = 0; c < bcm::perception::kNumBodyBehaviors; ++c)
        md << " " << confusion->counts[r][c] << " |";
      md << "\n";
    }
  }
  md << "\n## Behavior map (after learning)\n\n";
  for (const std::string& p : pngs) {
    const std::string name = std::filesystem::path(p).filename().string();
    md << "![" << name << "](" << name << ")\n";
  }
  md << "\n## Event timeline\n\n";
  for (const std::string& line : timeline) md << "- " << line << "\n";
  md << "\n## Policy log\n\n";
  for (const pol::LogEntry& e : pipeline.policy().log()) md << "- " << e.ToString() << "\n";
  md.close();
  if (!md) throw bcm::IoError("tour_guide: cannot write " + dir + "/report.md");
}

// The scripted visitors' roles: obstructors (a step kObstruct within the
// run) and the other visitors whose label starts with "abnormal" (the
// scenario's convention, as in `bcm map eval`: a response to them is not a
// false one). True ids, 1-based.
struct Roles {
  std::set<int> obstructors, other_abnormal;
};

Roles ScriptedRoles(const sim::Scenario& s) {
  Roles r;
  for (std::size_t i = 0; i < s.scripted.size(); ++i) {
    const int id = static_cast<int>(i + 1);
    for (const sim::ProgramStep& step : s.scripted[i].program) {
      if (step.kind == sim::StepKind::kObstruct && s.scripted[i].arrival_s < s.duration_s)
        r.obstructors.insert(id);
    }
    if (!r.obstructors.count(id) && s.scripted[i].label.rfind("abnormal", 0) == 0)
      r.other_abnormal.insert(id);
  }
  return r;
}

// What a restart is measured by: per decision step the estimate's error
// against the truth (two runs' map frames agree when both are the world's),
// and every judgement of the use phase with the true person it concerns
// (nearest within 0.5 m), to compare runs.
struct Restart {
  std::map<double, est::Pose2> truth;  // the robot's true poses by time (recent)
  std::vector<double> error_m, error_deg;
  std::vector<std::string> judgement_rows;  // "t_use_s,true_id,decision,score"
  void Add(const pip::Snapshot& snap, const std::vector<est::PersonTruth>& people, double learn_s) {
    const auto at = truth.lower_bound(snap.t_s - 1e-6);
    if (at != truth.end() && std::abs(at->first - snap.t_s) < 1e-6) {
      const est::Pose2 d = at->second.inverse() * snap.T_map_robot;
      error_m.push_back(d.translation().norm());
      error_deg.push_back(std::abs(d.theta()) * 180.0 / M_PI);
    }
    truth.erase(truth.begin(), truth.lower_bound(snap.t_s - 1.0));
    for (const pip::TrackOutput& tr : snap.tracks) {
      if (!tr.judgement) continue;
      int id = -1;
      double best = 0.5;  // m
      for (const est::PersonTruth& p : people) {
        const double d = (p.p_map - tr.p_map).norm();
        if (d < best) best = d, id = p.id;
      }
      std::ostringstream row;
      row << std::lround(snap.t_s - learn_s) << "," << id << "," << ToString(tr.judgement->decision)
          << "," << tr.judgement->score;
      judgement_rows.push_back(row.str());
    }
  }
};

// The closed loop's state: what the simulated robot is told to do and what
// the report counts.
struct Loop {
  explicit Loop(const sim::Scenario& s)
      : scenario(s), roles(ScriptedRoles(s)), truth(TrueObstacles(s.world)) {}
  sim::Scenario scenario;
  Roles roles;
  pol::PolicyGeometry truth;  // the true obstacles, for the report only
  Figures f;
  std::map<int, double> obstruction_start;  // true id -> time it stood at its spot
  std::set<int> responded_ids;
  std::map<int, double> response_start;  // true id -> first command for it
  std::map<int, double> spoken_at;       // true id -> first Say to it
  std::vector<std::string> timeline;
  std::deque<DriveStep> drive;  // the robot's next steps (AdvanceDrive)
  void Say(double t, const std::string& line) {
    std::ostringstream os;
    os << "t=" << t << " " << line;
    timeline.push_back(os.str());
  }
};

// Who a track is: the true person nearest to it (within 1 m), -1 for none
// (a ghost track).
int TruePerson(const pip::Snapshot& snap,
               int track_id,
               const std::vector<est::PersonTruth>& truth) {
  const auto track = std::find_if(
      snap.tracks.begin(), snap.tracks.end(), [&](const auto& p) { return p.id == track_id; });
  int true_id = -1;
  double best = 1.0;  // m
  if (track != snap.tracks.end()) {
    for (const est::PersonTruth& p : truth) {
      const double d = (p.p_map - track->p_map).norm();
      if (d < best) best = d, true_id = p.id;
    }
  }
  return true_id;
}

// One command of the policy, executed by the simulated robot and counted.
void Execute(const pol::Command& c,
             const pip::Snapshot& snap,
             const pip::Pipeline& pipeline,
             const std::vector<est::PersonTruth>& truth,
             sim::Simulator& simulator,
             Loop* loop) {
  sim::Robot& robot = simulator.robot();
  const double t = snap.t_s;
  const est::Pose2& T_map_robot = snap.T_map_robot;
  loop->Say(t, "command: " + c.BriefReport());
  const int true_id = c.person_id >= 0 ? TruePerson(snap, c.person_id, truth) : -1;
  // The response starts: the robot leaves its tour for this person.
  if (c.person_id >= 0 && c.kind != pol::CommandKind::kSay &&
      loop->roles.obstructors.count(true_id) && !loop->response_start.count(true_id))
    loop->response_start[true_id] = t;
  switch (c.kind) {
    case pol::CommandKind::kStop:
      robot.Execute(sim::RobotCommand::Stop());
      loop->drive.clear();
      break;
    case pol::CommandKind::kGoTo: {
      if (!loop->truth.PoseFree(c.goal, {})) ++loop->f.commanded_colliding;
      // Straight when the segment is free of the estimated static map, else
      // along A*'s path; stopped and facing the first target first.
      robot.Execute(sim::RobotCommand::Stop());
      if (c.path_m.size() >= 2 && !pipeline.policy().geometry().SegmentFree(
                                      T_map_robot.translation(), c.goal.translation())) {
        loop->drive = FaceThenDrive(
            T_map_robot,
            false,
            c.path_m,
            {sim::RobotCommand::FollowRoute(c.path_m, false), sim::RobotCommand::GoTo(c.goal)});
      } else {
        loop->drive = FaceThenDrive(
            T_map_robot, false, {c.goal.translation()}, {sim::RobotCommand::GoTo(c.goal)});
      }
      break;
    }
    case pol::CommandKind::kResumeTour: {
      const std::vector<Eigen::Vector2d> route =
          RouteFrom(loop->scenario.world.tour_path, robot.T_map_base().translation());
      robot.Execute(sim::RobotCommand::Stop());
      loop->drive =
          FaceThenDrive(robot.T_map_base(),
                        true,
                        route,
                        {sim::RobotCommand::FollowRoute(route, loop->scenario.robot.loop)});
      break;
    }
    case pol::CommandKind::kSay: {
      std::string what =
          "track " + std::to_string(c.person_id) + " -> person " + std::to_string(true_id);
      if (loop->roles.obstructors.count(true_id)) {
        if (loop->responded_ids.insert(true_id).second) {
          ++loop->f.responded;
          loop->spoken_at[true_id] = t;
        }
      } else if (loop->roles.other_abnormal.count(true_id)) {
        ++loop->f.abnormal_responses;
        what += " (a scripted abnormal visitor, not an obstructor)";
      } else {
        ++loop->f.false_responses;
        what += " (a normal visitor or nobody: false response)";
      }
      if (c.response == pol::ResponseKind::kAskToMove && true_id >= 0)
        what += simulator.AskToLeave(true_id) ? ", asked to leave" : ", already leaving";
      loop->Say(t, "said \"" + c.text + "\" to " + what);
      break;
    }
  }
}

// The figures at the end of the run: returns, obstructions, delays.
void Finalise(const pip::Pipeline& pipeline, const sim::Simulator& simulator, Loop* loop) {
  Figures& f = loop->f;
  for (const pol::LogEntry& e : pipeline.policy().log()) {
    if (e.kind == pol::LogKind::kTransition && e.from == pol::PolicyState::kReturn &&
        e.reason.rfind("returned to", 0) == 0)
      ++f.returned;
  }
  // Obstructions: the scripted obstructors that reached their spot (or were
  // spoken to before) within the run.
  std::set<int> obstructed = loop->responded_ids;
  for (const auto& [id, t0] : loop->obstruction_start) obstructed.insert(id);
  f.obstructions = static_cast<int>(obstructed.size());
  // Delays of the responded obstructors, from the truth of when each first
  // stood at its spot (0 if it was spoken to before reaching it).
  for (const auto& [id, t_say] : loop->spoken_at) {
    const auto start = loop->obstruction_start.find(id);
    const double t0 = start != loop->obstruction_start.end() ? start->second : t_say;
    const auto decision = loop->response_start.find(id);
    f.decision_delays.push_back(
        std::max(0.0, (decision != loop->response_start.end() ? decision->second : t_say) - t0));
    f.delays.push_back(std::max(0.0, t_say - t0));
  }
  f.collisions =
      static_cast<int>(simulator.summary().robot_collision_steps) + f.commanded_colliding;
}

// The time spent in the pipeline's stages since `before`.
pip::StageTime PipelineTime(const pip::Pipeline::Summary& now,
                            const pip::Pipeline::Summary& before) {
  pip::StageTime t;
  for (const auto member : {&pip::Pipeline::Summary::slammot,
                            &pip::Pipeline::Summary::cognitive_map,
                            &pip::Pipeline::Summary::obstacles,
                            &pip::Pipeline::Summary::policy}) {
    t.wall_s += (now.*member).wall_s - (before.*member).wall_s;
    t.cpu_s += (now.*member).cpu_s - (before.*member).cpu_s;
  }
  return t;
}

// The closed loop's report (DIR/report.md) and its figures (stdout).
void WriteClosedLoopReport(const Args& a,
                           const sim::Scenario& s,
                           double learn_s,
                           double use_s,
                           const BodySetup& body,
                           const pip::Pipeline& pipeline,
                           const BodyConfusion& confusion,
                           const Restart& restart,
                           const Loop& loop,
                           const sim::Simulator& simulator,
                           const pip::StageTime& simulation,
                           double wall_s,
                           double cpu_start) {
  const Figures& f = loop.f;
  const sim::SimulationSummary& summary = simulator.summary();
  const double sim_s = summary.sim_time_s;
  // Report.
  const std::vector<std::string> pngs = WriteMaps(pipeline, a.out);
  const double peak_mb = PeakResidentMb();
  const double cpu_s = ProcessCpuSeconds() - cpu_start;
  nlohmann::ordered_json j;
  j["seed"] = a.seed;
  j["sim_time_s"] = sim_s;
  j["wall_time_s"] = wall_s;
  j["cpu_time_s"] = cpu_s;
  j["peak_memory_mb"] = peak_mb;
  j["obstructions"] = f.obstructions;
  j["responded"] = f.responded;
  j["response_delay_s"] = f.decision_delays;
  j["speech_delay_s"] = f.delays;
  j["false_responses"] = f.false_responses;
  j["abnormal_responses"] = f.abnormal_responses;
  j["returned_to_post"] = f.returned;
  j["collisions"] = f.collisions;
  const pip::Pipeline::Summary& ps = pipeline.summary();
  if (!a.load_state.empty()) {
    // The restart: when the robot relocalised, and how far its estimate is
    // from the truth (the first run's frame is the world's).
    j["relocalized_s"] = ps.relocalized_s ? nlohmann::json(*ps.relocalized_s) : nlohmann::json();
    j["relocalizations_refused"] = ps.relocalizations_refused;
    j["first_pose_error_m"] = restart.error_m.empty() ? -1.0 : restart.error_m.front();
    j["first_pose_error_deg"] = restart.error_deg.empty() ? -1.0 : restart.error_deg.front();
  }
  if (!restart.error_m.empty()) {
    std::vector<double> e = restart.error_m;
    std::sort(e.begin(), e.end());
    if (!a.load_state.empty() || !a.save_state.empty()) {
      j["pose_error_p50_m"] = e[e.size() / 2];
      j["pose_error_max_m"] = e.back();
    }
  }
  if (!a.judgements.empty()) {
    std::string csv = "t_use_s,true_id,decision,score\n";
    for (const std::string& row : restart.judgement_rows) csv += row + "\n";
    bcm::WriteFileAtomically(a.judgements, csv);
  }

  std::ostringstream md;
  md << "# Tour guide report\n\n"
     << "Scenario `" << s.name << "`, seed " << a.seed << ": " << learn_s
     << " s learning phase (random visitors, the map records the SLAMMOT tracks), then " << use_s
     << " s use phase (the scenario's scripted visitors; the map judges, the policy acts on "
        "the pipeline's own static map).\n\n"
     << "Body behavior: GRU-DHN " << body.description
     << ", run per track on the associated camera skeletons ("
     << pipeline.behaviors().windows_classified()
     << " windows classified), a Bayes filter per track; hand features "
     << (a.no_hand_features ? "off" : "on")
     << "; the map learns only steps with a window classified within the last second; the "
        "policy speaks only to people the camera sees. Response threshold "
     << a.response_threshold << ".\n\n"
     << "## Figures\n\n```json\n"
     << j.dump(2) << "\n```\n\n"
     << "- scripted obstructions: " << f.obstructions << ", responded: " << f.responded
     << ", false responses: " << f.false_responses
     << ", responses to other scripted abnormal visitors: " << f.abnormal_responses << "\n"
     << "- returns completed: " << f.returned << "\n"
     << "- robot collision steps (simulator): " << summary.robot_collision_steps
     << ", commanded GoTo poses colliding with the true obstacles (FCL): " << f.commanded_colliding
     << "\n"
     << "- " << summary.BriefReport() << "\n"
     << "- pipeline: " << pipeline.summary().BriefReport() << "\n\n"
     << StageTable(body, &simulation, pipeline, wall_s, cpu_s)
     << "Simulated / wall time: " << (wall_s > 0 ? sim_s / wall_s : 0.0)
     << "x; simulated / CPU time (" << cpu_s
     << " s user + system): " << (cpu_s > 0 ? sim_s / cpu_s : 0.0) << "x. Peak resident memory "
     << peak_mb << " MB (getrusage ru_maxrss).\n\n";
  WriteReport(a.out, md.str(), pipeline, &confusion, pngs, loop.timeline);

  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "tour guide: " << f.responded << "/" << f.obstructions
              << " obstructions responded, " << f.false_responses << " false responses, "
              << f.returned << " returns, " << f.collisions << " collisions; " << sim_s
              << " s simulated in " << wall_s << " s\nreport: " << a.out << "/report.md\n";
  }
}

int Run(const Args& a) {
  const auto wall_start = Clock::now();
  const double cpu_start = ProcessCpuSeconds();
  sim::Scenario s =
      a.scenario.empty() ? sim::BuiltinExhibitionScenario() : sim::LoadScenario(a.scenario);
  if (!s.laser) throw bcm::InputError("tour_guide: scenario '" + s.name + "' has no laser");
  if (!s.camera) throw bcm::InputError("tour_guide: scenario '" + s.name + "' has no camera");
  const double learn_s = a.load_state.empty() ? std::round(a.learn_minutes * 60.0) : 0.0;
  const double use_s = a.use_seconds > 0 ? a.use_seconds : s.duration_s;
  if (a.start.size() == 3) s.robot.start = est::Pose2(a.start[0], a.start[1], a.start[2]);
  // Learning phase first: the scenario's scripted visitors come after it.
  for (sim::ScriptedVisitor& v : s.scripted) v.arrival_s += learn_s;
  s.duration_s = learn_s + use_s;
  s.Validate();
  Loop loop(s);

  sim::Simulator::Options so;
  so.record_observations = false;
  sim::Simulator simulator(so, s, a.seed);
  pip::Pipeline::Options popt = PipelineOptions(a, s, learn_s, s.camera->setup.rate_hz);
  // Started from a saved state, the saved map fixes the frame: relocalise.
  if (!a.load_state.empty()) popt.slammot.initial_pose.reset();
  popt = WithOptionsFile(a, popt);
  const BodySetup body = MakeBody(a, *s.camera, s.robot.options);
  std::unique_ptr<pip::Pipeline> made =
      a.load_state.empty()
          ? std::make_unique<pip::Pipeline>(simulator.Header("tour_guide"), popt, body.model)
          : std::make_unique<pip::Pipeline>(
                simulator.Header("tour_guide"), popt, body.model, a.load_state);
  pip::Pipeline& pipeline = *made;
  WriteEffectiveOptions(a, pipeline);
  BodyConfusion confusion;
  Restart restart;
  bool saved = false;

  pip::StageTime simulation;
  auto sink = [&](const est::LogRecord& r) {
    if (const auto* gt = std::get_if<est::GroundTruthRecord>(&r)) {
      for (const est::PersonTruth& p : gt->people) {
        if (loop.roles.obstructors.count(p.id) && !p.walking &&
            !loop.obstruction_start.count(p.id) && !loop.responded_ids.count(p.id)) {
          loop.obstruction_start[p.id] = gt->t;
          loop.Say(gt->t,
                   "truth: visitor " + std::to_string(p.id) + " stands at its obstruction spot");
        }
      }
      restart.truth[gt->t] = gt->T_map_base;
      return;  // the pipeline runs on sensor data only
    }
    (void)pipeline.Add(r);
  };
  bcm::ProgressLine progress("tour_guide", bcm::ProgressLine::StderrIsTerminal() && !a.json);
  while (!simulator.finished()) {
    progress.Update(simulator.time(), s.duration_s);
    const pip::Pipeline::Summary before = pipeline.summary();
    const auto w0 = Clock::now();
    const double c0 = ProcessCpuSeconds();
    simulator.Step(sink);
    const pip::StageTime in_pipeline = PipelineTime(pipeline.summary(), before);
    simulation.wall_s += Seconds(Clock::now() - w0) - in_pipeline.wall_s;
    simulation.cpu_s += ProcessCpuSeconds() - c0 - in_pipeline.cpu_s;
    if (!loop.drive.empty() && pipeline.localised())
      AdvanceDrive(simulator.robot(), pipeline.CurrentRobotPose(), &loop.drive);
    for (const pip::Snapshot& snap : pipeline.TakeSnapshots()) {
      const std::vector<est::PersonTruth> truth = simulator.PeopleNow();
      confusion.Add(snap, truth, popt.body_fresh_s);
      restart.Add(snap, truth, learn_s);
      if (!a.save_state.empty() && !saved && !snap.learning) {
        pipeline.SaveState(a.save_state);  // the map learnt, as the use phase starts
        saved = true;
      }
      for (const pol::Command& c : snap.commands)
        Execute(c, snap, pipeline, truth, simulator, &loop);
    }
  }
  pipeline.Flush();
  progress.Finish();
  Finalise(pipeline, simulator, &loop);
  WriteClosedLoopReport(a,
                        s,
                        learn_s,
                        use_s,
                        body,
                        pipeline,
                        confusion,
                        restart,
                        loop,
                        simulator,
                        simulation,
                        Seconds(Clock::now() - wall_start),
                        cpu_start);
  return 0;
}

// --log FILE: the same pipeline on a recorded log, open loop. The robot's
// commands are reported, not executed (the log's robot went where it went);
// the world (tour path, map area) is the scenario's.
// The time of a log's first record and its first ground-truth pose (if any).
std::pair<double, std::optional<est::Pose2>> LogStart(const std::string& path) {
  std::optional<double> t_first;
  est::LogReader reader(path);
  while (auto r = reader.Next()) {
    if (!t_first) t_first = est::RecordTime(*r);
    if (const auto* g = std::get_if<est::GroundTruthRecord>(&*r)) return {*t_first, g->T_map_base};
  }
  return {t_first.value_or(0.0), std::nullopt};
}

int RunLog(const Args& a) {
  const auto wall_start = Clock::now();
  const double cpu_start = ProcessCpuSeconds();
  const sim::Scenario s =
      a.scenario.empty() ? sim::BuiltinExhibitionScenario() : sim::LoadScenario(a.scenario);
  const double learn_s = std::round(a.learn_minutes * 60.0);
  // The map frame: the log's first ground-truth pose if it has one (as
  // `bcm smooth`), else the scenario's robot post.
  const auto [t_first, first_pose] = LogStart(a.log);
  est::LogReader reader(a.log);
  const est::LogHeader& header = reader.header();
  if (!header.camera) {
    throw bcm::InputError("tour_guide: --log " + a.log +
                          ": the header has no camera set-up (body behavior needs skeletons)");
  }
  sim::CameraSensor camera;
  camera.setup = *header.camera;
  if (s.camera) camera.model = s.camera->model;
  pip::Pipeline::Options popt = PipelineOptions(a, s, t_first + learn_s, camera.setup.rate_hz);
  if (first_pose) popt.slammot.initial_pose = *first_pose;
  popt = WithOptionsFile(a, popt);
  const BodySetup body = MakeBody(a, camera, s.robot.options);
  pip::Pipeline pipeline(header, popt, body.model);
  WriteEffectiveOptions(a, pipeline);

  std::vector<std::string> timeline;
  std::map<std::string, int> says;  // response kind -> count
  int commands = 0;
  double t_last = t_first;
  auto report = [&](const std::vector<pip::Snapshot>& snaps) {
    for (const pip::Snapshot& snap : snaps) {
      for (const pol::Command& c : snap.commands) {
        ++commands;
        std::ostringstream os;
        os << "t=" << snap.t_s << " command (not executed): " << c.BriefReport();
        timeline.push_back(os.str());
        if (c.kind == pol::CommandKind::kSay) ++says[std::string(ToString(c.response))];
      }
    }
  };
  bcm::ProgressLine progress("tour_guide", bcm::ProgressLine::StderrIsTerminal() && !a.json);
  while (auto record = reader.Next()) {
    t_last = std::max(t_last, est::RecordTime(*record));
    progress.Update(t_last - t_first, 0.0);
    if (std::holds_alternative<est::GroundTruthRecord>(*record)) continue;  // sensors only
    (void)pipeline.Add(*record);
    report(pipeline.TakeSnapshots());
  }
  pipeline.Finish();
  progress.Finish();
  report(pipeline.TakeSnapshots());
  const double wall_s = Seconds(Clock::now() - wall_start);
  const std::vector<std::string> pngs = WriteMaps(pipeline, a.out);
  const double log_s = t_last - t_first;

  nlohmann::ordered_json j;
  j["log"] = a.log;
  j["log_time_s"] = log_s;
  j["wall_time_s"] = wall_s;
  const double cpu_s = ProcessCpuSeconds() - cpu_start;
  j["cpu_time_s"] = cpu_s;
  j["learn_s"] = learn_s;
  j["commands"] = commands;
  j["says"] = says;
  j["confirmed_tracks"] = pipeline.slammot().summary().tracking.confirmations;
  j["camera_seen_tracks"] = pipeline.behaviors().tracks_classified();
  std::ostringstream md;
  md << "# Tour guide report (recorded log, open loop)\n\n"
     << "Log `" << a.log << "`, " << log_s << " s: the first " << learn_s
     << " s learning (the map records), then use (the map judges, the policy decides). The "
        "commands are not executed: the log's robot went where it went. World (tour path, "
        "map area) of scenario `"
     << s.name << "`. Body behavior: GRU-DHN " << body.description << ".\n\n"
     << "## Figures\n\n```json\n"
     << j.dump(2) << "\n```\n\n"
     << "- " << pipeline.slammot().summary().BriefReport() << "\n"
     << "- pipeline: " << pipeline.summary().BriefReport() << "\n\n"
     << StageTable(body, nullptr, pipeline, wall_s, cpu_s)
     << "Log / wall time: " << (wall_s > 0 ? log_s / wall_s : 0.0)
     << "x; log / CPU time: " << (cpu_s > 0 ? log_s / cpu_s : 0.0) << "x. Peak resident memory "
     << PeakResidentMb() << " MB.\n\n";
  WriteReport(a.out, md.str(), pipeline, nullptr, pngs, timeline);
  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "tour guide (log): " << commands << " commands over " << log_s << " s in "
              << wall_s << " s\nreport: " << a.out << "/report.md\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tour_guide: the whole pipeline on the simulated exhibition"};
  app.set_version_flag("--version", bcm::VersionLine("tour_guide"));
  Args a;
  app.add_option("--seed", a.seed, "simulation seed");
  app.add_option("--learn-minutes", a.learn_minutes, "learning phase, simulated minutes")
      ->check(CLI::Range(0.0, 24.0 * 60.0));
  app.add_option("--use-seconds",
                 a.use_seconds,
                 "use phase, simulated s (default: the scenario's duration)")
      ->check(CLI::Range(0.0, 24.0 * 3600.0));
  app.add_option("--response-threshold",
                 a.response_threshold,
                 "response accumulator threshold (abnormal seconds; default the library's 3)")
      ->check(CLI::Range(0.01, 1000.0));
  app.add_option("--scenario", a.scenario, "scenario file (docs/scenario-format.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--body-model",
                 a.body_model,
                 "body model file (bcm body train --out); default: "
                 "train a GRU-DHN on simulated body data at start-up")
      ->check(CLI::ExistingFile);
  app.add_option("--body-train-scale",
                 a.body_train_scale,
                 "start-up training: fraction of the paper's Table 2 window counts")
      ->check(CLI::Range(0.01, 10.0));
  app.add_option("--log", a.log, "run on a recorded log (open loop) instead of the simulator")
      ->check(CLI::ExistingFile);
  app.add_flag("--no-hand-features",
               a.no_hand_features,
               "keep the camera skeletons' LMA hand features out of the map (default: recorded "
               "and judged)");
  app.add_option("--out", a.out, "report directory");
  app.add_option("--save-state",
                 a.save_state,
                 "save the pipeline's lasting state (static map, cognitive map) to this folder as "
                 "the use phase starts");
  app.add_option("--load-state",
                 a.load_state,
                 "start from a saved state: no learning, the robot relocalises in the saved map")
      ->check(CLI::ExistingDirectory);
  app.add_option("--start", a.start, "the simulated robot's start pose: x y theta (m, m, rad)")
      ->expected(3);
  app.add_option("--judgements", a.judgements, "write every use-phase judgement to this CSV");
  app.add_option("--options",
                 a.options,
                 "pipeline options file (JSON, docs/pipeline.md) applied on top of the ones built "
                 "from the world")
      ->check(CLI::ExistingFile);
  app.add_option(
      "--write-options", a.write_options, "write the pipeline's effective options (JSON) here");
  app.add_flag("--json", a.json, "print the figures as one JSON object");
  CLI11_PARSE(app, argc, argv);
  try {
    return a.log.empty() ? Run(a) : RunLog(a);
  } catch (const bcm::InputError& e) {
    std::cerr << "tour_guide: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tour_guide: " << e.what() << "\n";
    return 1;
  }
}
