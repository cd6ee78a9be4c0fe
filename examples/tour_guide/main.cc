// The tour guide (issue 9, paper Sec. 4.2-4.3, Fig. 13b and 14): the whole
// pipeline on the simulated exhibition, closed loop.
//
//   simulator (laser, odometry) -> SLAMMOT online (robot pose, people tracks
//   with covariance) -> cognitive map (learning phase: record; use phase:
//   judge, response accumulators) -> policy -> robot commands (GoTo, Stop,
//   resume the tour) fed back into the simulated robot; the policy's Say
//   ("please step aside") asks the simulated person nearest to the track to
//   leave (Simulator::AskToLeave).
//
// Run: build/bin/tour_guide [--seed N] [--learn-minutes M] [--use-seconds S]
//      [--response-threshold X] [--scenario FILE] [--out DIR] [--json].
// docs/tour-guide.md describes the stages, the figures and what is missing.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/cognition/map_render.h"
#include "bcm/cognition/response_accumulator.h"
#include "bcm/core/error.h"
#include "bcm/core/image.h"
#include "bcm/estimation/slammot.h"
#include "bcm/policy/geometry.h"
#include "bcm/policy/obstacle_map.h"
#include "bcm/policy/policy.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/simulator.h"

namespace {

namespace cog = bcm::cognition;
namespace est = bcm::estimation;
namespace pol = bcm::policy;
namespace sim = bcm::simulation;
using Clock = std::chrono::steady_clock;

struct Args {
  std::uint64_t seed = 1;
  double learn_minutes = 20.0;
  double use_seconds = 0.0;         // 0: the scenario's duration
  double response_threshold = 3.0;  // ResponseAccumulators::Options::threshold
  std::string scenario;
  std::string out = "tour-guide-out";
  bool json = false;
};

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// The world's walls and objects rasterised at 5 cm over its extent: a cell
// is occupied when a disc of half a cell at its centre touches something.
pol::ObstacleMap Obstacles(const sim::World& world) {
  const double res = 0.05;
  const Eigen::Vector2d size = world.extent_max - world.extent_min;
  const int w = static_cast<int>(std::ceil(size.x() / res));
  const int h = static_cast<int>(std::ceil(size.y() / res));
  pol::ObstacleMap map(w, h, res, world.extent_min);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      if (!world.IsFree(map.CellCenter(ix, iy), 0.5 * res)) map.SetOccupied(ix, iy, true);
    }
  }
  return map;
}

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

struct Figures {
  int obstructions = 0;
  int responded = 0;
  std::vector<double> delays;
  int false_responses = 0;
  int returned = 0;
  int collisions = 0;
  int commanded_colliding = 0;
};

struct StageTimes {
  double simulation = 0, slammot = 0, map = 0, policy = 0;
};

int Run(const Args& a) {
  const auto wall_start = Clock::now();
  sim::Scenario s =
      a.scenario.empty() ? sim::BuiltinExhibitionScenario() : sim::LoadScenario(a.scenario);
  if (!s.laser) throw bcm::InputError("tour_guide: scenario '" + s.name + "' has no laser");
  const double learn_s = std::round(a.learn_minutes * 60.0);
  const double use_s = a.use_seconds > 0 ? a.use_seconds : s.duration_s;
  // Learning phase first: the scenario's scripted visitors come after it.
  for (sim::ScriptedVisitor& v : s.scripted) v.arrival_s += learn_s;
  s.duration_s = learn_s + use_s;
  s.Validate();
  std::set<int> obstructors;  // true ids of scripted obstructing visitors
  for (std::size_t i = 0; i < s.scripted.size(); ++i) {
    for (const sim::ProgramStep& step : s.scripted[i].program) {
      if (step.kind == sim::StepKind::kObstruct && s.scripted[i].arrival_s < s.duration_s)
        obstructors.insert(static_cast<int>(i + 1));
    }
  }

  sim::Simulator::Options so;
  so.record_observations = false;
  sim::Simulator simulator(so, s, a.seed);
  est::SlammotOptions sopt;
  sopt.initial_pose = s.robot.start.value_or(s.world.robot_post);
  // Every confirmed track's beams stay out of the static map, also those of
  // a person first seen standing (the default 0.5 m of walking lets an
  // obstructor the robot first sees standing still be mapped as structure
  // within seconds, and its track is lost).
  sopt.walked_min_m = 0.0;
  est::Slammot slammot(simulator.Header("tour_guide"), sopt);

  cog::CognitiveMap::Options mopt;
  mopt.origin_x_m = s.world.extent_min.x();
  mopt.origin_y_m = s.world.extent_min.y();
  mopt.width_m = s.world.extent_max.x() - s.world.extent_min.x();
  mopt.height_m = s.world.extent_max.y() - s.world.extent_min.y();
  // As the map experiment (tools/map_experiment.h): an exhibit's cell holds
  // someone a few per cent of the time it is seen, the default 0.05 calls
  // the exhibits empty.
  mopt.occupancy_threshold = 0.01;
  cog::CognitiveMap map(mopt);
  cog::ResponseAccumulators::Options aopt;
  aopt.threshold = a.response_threshold;
  cog::ResponseAccumulators accumulators(map.cells_x(), map.cells_y(), aopt);

  pol::ObstacleMap obstacles = Obstacles(s.world);
  pol::Policy policy(obstacles, s.world.tour_path);

  Figures f;
  StageTimes st;
  std::map<int, double> obstruction_start;  // true id -> time it stood at its spot
  std::set<int> responded_ids;
  std::vector<std::string> timeline;
  std::optional<est::Pose2> pending_goal;  // after a route to it
  auto say = [&](double t, const std::string& line) {
    std::ostringstream os;
    os << "t=" << t << " " << line;
    timeline.push_back(os.str());
  };

  auto sink = [&](const est::LogRecord& r) {
    if (const auto* gt = std::get_if<est::GroundTruthRecord>(&r)) {
      for (const est::PersonTruth& p : gt->people) {
        if (obstructors.count(p.id) && !p.walking && !obstruction_start.count(p.id) &&
            !responded_ids.count(p.id)) {
          obstruction_start[p.id] = gt->t;
          say(gt->t, "truth: visitor " + std::to_string(p.id) + " stands at its obstruction spot");
        }
      }
    }
    const auto t0 = Clock::now();
    slammot.Add(r);
    st.slammot += Seconds(Clock::now() - t0);
  };

  // Body probabilities: no trained body model is loaded, so every track gets
  // the fixed "standing" vector (stand 0.8, sit 0.1, pick up 0.1) whatever
  // the person does: sitting and picking up are not told apart, and the
  // map's judgements rest on occupancy (docs/tour-guide.md).
  const cog::BodyProbabilities body{0.8, 0.1, 0.1};
  double next_tick = 1.0;
  while (!simulator.finished()) {
    const double slam_before = st.slammot;
    const auto t0 = Clock::now();
    simulator.Step(sink);
    st.simulation += Seconds(Clock::now() - t0) - (st.slammot - slam_before);
    sim::Robot& robot = simulator.robot();
    if (pending_goal && robot.arrived() && robot.mode() == sim::RobotMode::kFollowRoute) {
      robot.Execute(sim::RobotCommand::GoTo(*pending_goal));
      pending_goal.reset();
    }
    const double t = simulator.time();
    if (t + 1e-9 < next_tick) continue;
    next_tick += 1.0;

    // Cognitive map.
    const auto t1 = Clock::now();
    const std::vector<est::TrackState> tracks = slammot.CurrentPeople();
    const est::Pose2 T_map_robot = slammot.CurrentRobotPose();
    std::vector<cog::PersonInterval> intervals;
    std::vector<pol::TrackedPerson> people;
    for (const est::TrackState& tr : tracks) {
      Eigen::Matrix2d cov = 0.5 * (tr.cov_p + tr.cov_p.transpose());
      if (!cov.allFinite() || cov.trace() <= 0) cov = 0.01 * Eigen::Matrix2d::Identity();
      cog::PersonInterval in;
      in.t_s = t;
      in.p_map_person = tr.p_map;
      in.covariance_m2 = cov + 1e-6 * Eigen::Matrix2d::Identity();
      in.body_probabilities = body;
      in.speed_mps = tr.v_map.norm();
      intervals.push_back(in);
      pol::TrackedPerson p;
      p.id = tr.id;
      p.t_s = t;
      p.p_map = tr.p_map;
      p.covariance_m2 = cov;
      p.v_map_mps = tr.v_map;
      p.body_probabilities = body;
      people.push_back(p);
    }
    const bool learning = t <= learn_s;
    std::vector<pol::PersonJudgement> judgements;
    std::vector<pol::PersonEvent> events;
    if (learning) {
      (void)map.Record(intervals);
      // Seen but empty: the cells within 5 m ahead of the robot, not near a
      // tracked person (occlusion by objects ignored, as the map experiment).
      std::vector<cog::CellIndex> empty;
      const double c = mopt.cell_size_m;
      const Eigen::Vector2d heading(std::cos(T_map_robot.theta()), std::sin(T_map_robot.theta()));
      for (int iy = 0; iy < map.cells_y(); ++iy) {
        for (int ix = 0; ix < map.cells_x(); ++ix) {
          const Eigen::Vector2d p = map.CellCenter({ix, iy});
          const Eigen::Vector2d d = p - T_map_robot.translation();
          if (d.norm() > 5.0 || d.dot(heading) < 0) continue;
          bool near = false;
          for (const auto& in : intervals) near |= (in.p_map_person - p).norm() < 0.5 + c;
          if (!near) empty.push_back({ix, iy});
        }
      }
      (void)map.RecordEmpty(empty, t);
    } else {
      for (std::size_t i = 0; i < intervals.size(); ++i) {
        const auto cell = map.CellAt(intervals[i].p_map_person);
        if (!cell) continue;
        // Pedestrians are not judged (as in the paper).
        if (intervals[i].speed_mps > mopt.pedestrian_speed_mps) continue;
        const cog::CognitiveMap::Normality n = map.Judge(intervals[i]);
        judgements.push_back({people[i].id, *cell, n});
        if (n.decision == cog::Decision::kAbnormal) {
          if (auto e = accumulators.Add(*cell, t, 1.0 - n.score)) {
            events.push_back({people[i].id, *e});
          }
        }
      }
    }
    st.map += Seconds(Clock::now() - t1);
    if (learning) continue;

    // Policy.
    const auto t2 = Clock::now();
    pol::PolicyInput pin;
    pin.t_s = t;
    pin.T_map_robot = T_map_robot;
    pin.touring = true;
    pin.people = people;
    pin.judgements = judgements;
    pin.events = events;
    (void)policy.Tick(pin);
    for (const pol::Command& c : policy.TakeCommands()) {
      say(t, "command: " + c.BriefReport());
      switch (c.kind) {
        case pol::CommandKind::kStop:
          robot.Execute(sim::RobotCommand::Stop());
          pending_goal.reset();
          break;
        case pol::CommandKind::kGoTo:
          if (!policy.geometry().PoseFree(c.goal, {})) ++f.commanded_colliding;
          // Straight when the segment is free of the static map (the
          // simulated robot drives straight to a goal), else along A*'s path.
          if (c.path_m.size() >= 2 &&
              !policy.geometry().SegmentFree(T_map_robot.translation(), c.goal.translation())) {
            robot.Execute(sim::RobotCommand::FollowRoute(c.path_m, false));
            pending_goal = c.goal;
          } else {
            robot.Execute(sim::RobotCommand::GoTo(c.goal));
            pending_goal.reset();
          }
          break;
        case pol::CommandKind::kResumeTour:
          robot.Execute(sim::RobotCommand::FollowRoute(
              RouteFrom(s.world.tour_path, robot.T_map_base().translation()), s.robot.loop));
          pending_goal.reset();
          break;
        case pol::CommandKind::kSay: {
          // Who is spoken to: the true person nearest to the track.
          const auto track = std::find_if(
              people.begin(), people.end(), [&](const auto& p) { return p.id == c.person_id; });
          int true_id = -1;
          double best = 1.0;  // m
          if (track != people.end()) {
            for (const est::PersonTruth& p : simulator.PeopleNow()) {
              const double d = (p.p_map - track->p_map).norm();
              if (d < best) best = d, true_id = p.id;
            }
          }
          std::string what =
              "track " + std::to_string(c.person_id) + " -> person " + std::to_string(true_id);
          if (obstructors.count(true_id)) {
            if (!responded_ids.count(true_id)) {
              responded_ids.insert(true_id);
              ++f.responded;
              const auto it = obstruction_start.find(true_id);
              f.delays.push_back(it != obstruction_start.end() ? t - it->second : 0.0);
            }
          } else {
            ++f.false_responses;
            what += " (not a scripted obstructor: false response)";
          }
          if (c.response == pol::ResponseKind::kAskToMove && true_id >= 0) {
            what += simulator.AskToLeave(true_id) ? ", asked to leave" : ", already leaving";
          }
          say(t, "said \"" + c.text + "\" to " + what);
          break;
        }
      }
    }
    st.policy += Seconds(Clock::now() - t2);
  }

  for (const pol::LogEntry& e : policy.log()) {
    if (e.kind == pol::LogKind::kTransition && e.from == pol::PolicyState::kReturn &&
        e.reason.rfind("returned to", 0) == 0)
      ++f.returned;
  }
  // Obstructions: the scripted obstructors that reached their spot (or were
  // spoken to before) within the run.
  std::set<int> obstructed = responded_ids;
  for (const auto& [id, t0] : obstruction_start) obstructed.insert(id);
  f.obstructions = static_cast<int>(obstructed.size());
  const sim::SimulationSummary& summary = simulator.summary();
  f.collisions = static_cast<int>(summary.robot_collision_steps) + f.commanded_colliding;
  const double wall_s = Seconds(Clock::now() - wall_start);
  const double sim_s = summary.sim_time_s;

  // Report.
  std::filesystem::create_directories(a.out);
  cog::MapRenderer renderer;
  cog::OccupancyBackground bg;
  bg.origin_x_m = obstacles.origin_m().x();
  bg.origin_y_m = obstacles.origin_m().y();
  bg.resolution_m = obstacles.resolution_m();
  bg.width = obstacles.width();
  bg.height = obstacles.height();
  for (std::uint8_t v : obstacles.cells()) bg.occupied.push_back(v != 0);
  renderer.SetBackground(bg);
  const std::vector<std::string> pngs = renderer.WriteAll(map, a.out);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double peak_mb = ru.ru_maxrss / 1024.0;

  nlohmann::ordered_json j;
  j["seed"] = a.seed;
  j["sim_time_s"] = sim_s;
  j["wall_time_s"] = wall_s;
  j["obstructions"] = f.obstructions;
  j["responded"] = f.responded;
  j["response_delay_s"] = f.delays;
  j["false_responses"] = f.false_responses;
  j["returned_to_post"] = f.returned;
  j["collisions"] = f.collisions;

  std::ofstream md(a.out + "/report.md");
  md << "# Tour guide report\n\n"
     << "Scenario `" << s.name << "`, seed " << a.seed << ": " << learn_s
     << " s learning phase (random visitors, the map records the SLAMMOT tracks), then " << use_s
     << " s use phase (the scenario's scripted visitors; the map judges, the policy acts).\n\n"
     << "Body probabilities: fixed (stand 0.8, sit 0.1, pick up 0.1), no body model. Response "
        "threshold "
     << a.response_threshold << ".\n\n"
     << "## Figures\n\n```json\n"
     << j.dump(2) << "\n```\n\n"
     << "- scripted obstructions: " << f.obstructions << ", responded: " << f.responded
     << ", false responses: " << f.false_responses << "\n"
     << "- returns completed: " << f.returned << "\n"
     << "- robot collision steps (simulator): " << summary.robot_collision_steps
     << ", commanded GoTo poses colliding (FCL): " << f.commanded_colliding << "\n"
     << "- " << summary.BriefReport() << "\n\n"
     << "## Wall time per stage\n\n| stage | wall s |\n|---|---|\n"
     << "| simulation | " << st.simulation << " |\n| SLAMMOT | " << st.slammot << " |\n"
     << "| cognitive map | " << st.map << " |\n| policy | " << st.policy << " |\n"
     << "| total | " << wall_s << " |\n\n"
     << "Simulated / wall time: " << (wall_s > 0 ? sim_s / wall_s : 0.0)
     << "x. Peak resident memory " << peak_mb << " MB (getrusage ru_maxrss).\n\n"
     << "## Behavior map (after learning)\n\n";
  for (const std::string& p : pngs) {
    const std::string name = std::filesystem::path(p).filename().string();
    md << "![" << name << "](" << name << ")\n";
  }
  md << "\n## Event timeline\n\n";
  for (const std::string& line : timeline) md << "- " << line << "\n";
  md << "\n## Policy log\n\n";
  for (const pol::LogEntry& e : policy.log()) md << "- " << e.ToString() << "\n";
  md.close();
  if (!md) throw bcm::IoError("tour_guide: cannot write " + a.out + "/report.md");

  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "tour guide: " << f.responded << "/" << f.obstructions
              << " obstructions responded, " << f.false_responses << " false responses, "
              << f.returned << " returns, " << f.collisions << " collisions; " << sim_s
              << " s simulated in " << wall_s << " s\nreport: " << a.out << "/report.md\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tour_guide: the whole pipeline on the simulated exhibition"};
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
  app.add_option("--out", a.out, "report directory");
  app.add_flag("--json", a.json, "print the figures as one JSON object");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(a);
  } catch (const bcm::InputError& e) {
    std::cerr << "tour_guide: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tour_guide: " << e.what() << "\n";
    return 1;
  }
}
