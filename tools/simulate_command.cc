// `bcm simulate`: runs the simulator on a scenario file or a built-in
// scenario (the exhibition, or the crowd benchmark around an ETH/UCY
// obsmat.txt given with --trajectories, docs/crowd-benchmark.md) and
// writes DIR/log.jsonl (the log, ground truth included), DIR/people_gt.csv
// (`t,id,x,y`: the people the laser could see at each scan),
// DIR/visitors.csv (who came, when, with which label) and DIR/world.png (the
// room with everyone's ground-truth path).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <variant>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/core/image.h"
#include "bcm/estimation/log/log.h"
#include "bcm/simulation/crowd_scenario.h"
#include "bcm/simulation/render.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/simulator.h"

#include "command.h"

namespace bcm::tools {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string builtin;
  std::string out;
  std::string trajectories;  // --builtin crowd: the obsmat.txt
  int loops = 1;             // --builtin crowd: copies of the file, one after the other
  bool loops_given = false;
  int density = 1;  // --builtin crowd: time-shifted copies replayed at once
  bool density_given = false;
  unsigned long long seed = 1;
  double duration_s = 0.0;
  bool duration_given = false;
  bool verify = false;
};

int RunSimulate(const SimulateArgs& args) {
  if (args.scenario.empty() == args.builtin.empty()) {
    throw InputError("simulate: give exactly one of --scenario FILE or --builtin NAME");
  }
  if (args.duration_given && !(args.duration_s > 0.0 && std::isfinite(args.duration_s))) {
    std::ostringstream s;
    s << "simulate: --duration " << args.duration_s << " must be a positive number of seconds";
    throw InputError(s.str());
  }
  simulation::Scenario scenario;
  simulation::CrowdLayout layout;  // --builtin crowd: what the scene builder decided
  std::string source = "bcm simulate";
  if (!args.builtin.empty()) {
    if (args.builtin != "exhibition" && args.builtin != "crowd") {
      throw InputError("simulate: unknown --builtin '" + args.builtin +
                       "' (known: exhibition, crowd)");
    }
    source += " --builtin " + args.builtin;
  }
  const bool crowd = args.builtin == "crowd";
  if (crowd && args.trajectories.empty()) {
    throw InputError("simulate: --builtin crowd needs --trajectories PATH (an ETH/UCY obsmat.txt)");
  }
  if (!crowd && !args.trajectories.empty()) {
    throw InputError("simulate: --trajectories '" + args.trajectories +
                     "' is only for --builtin crowd (" +
                     (args.builtin.empty() ? std::string("the scenario file")
                                           : "the " + args.builtin + " scenario") +
                     " has its own people)");
  }
  if (!crowd && args.loops_given) {
    throw InputError("simulate: --loops is only for --builtin crowd");
  }
  if (crowd && (args.loops < 1 || args.loops > 100)) {
    throw InputError("simulate: --loops " + std::to_string(args.loops) + " must be in [1, 100]");
  }
  if (!crowd && args.density_given) {
    throw InputError("simulate: --density is only for --builtin crowd");
  }
  if (crowd && (args.density < 1 || args.density > 20)) {
    throw InputError("simulate: --density " + std::to_string(args.density) + " must be in [1, 20]");
  }
  if (crowd) {
    simulation::CrowdOptions options;
    options.loops = args.loops;
    options.density = args.density;
    scenario = simulation::BuiltinCrowdScenario(args.trajectories, options, &layout);
    source += " --trajectories " + args.trajectories + " --loops " + std::to_string(args.loops);
    if (args.density != 1) source += " --density " + std::to_string(args.density);
  } else if (!args.builtin.empty()) {
    scenario = simulation::BuiltinExhibitionScenario();
  } else {
    scenario = simulation::LoadScenario(args.scenario);
    source += " --scenario " + args.scenario;
  }
  if (args.duration_given) scenario.duration_s = args.duration_s;
  source += " --seed " + std::to_string(args.seed);
  {
    std::ostringstream s;
    s << " --duration " << scenario.duration_s;
    source += s.str();
  }

  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  if (ec || !std::filesystem::is_directory(args.out)) {
    throw IoError("simulate: cannot create the output folder '" + args.out +
                  "': " + (ec ? ec.message() : "not a directory"));
  }
  const std::string log_path = args.out + "/log.jsonl";
  const auto start = std::chrono::steady_clock::now();
  simulation::Simulator simulator({}, scenario, args.seed);
  estimation::LogWriter writer(log_path, simulator.Header(source));
  std::vector<estimation::LogRecord> kept;
  std::size_t present_max = 0, present_sum = 0;  // people in the ground truth records
  const simulation::SimulationSummary summary =
      simulator.Run([&](const estimation::LogRecord& record) {
        writer.Write(record);
        if (args.verify) kept.push_back(record);
        if (const auto* truth = std::get_if<estimation::GroundTruthRecord>(&record)) {
          present_max = std::max(present_max, truth->people.size());
          present_sum += truth->people.size();
        }
      });
  writer.Close();
  simulation::WriteObservationsCsv(simulator.observations(), args.out + "/people_gt.csv");
  simulation::WriteVisitorsCsv(simulator.visitors(), args.out + "/visitors.csv");
  simulation::RenderOptions render;
  {
    std::ostringstream title;
    title << scenario.name << ", seed " << args.seed << ", " << scenario.duration_s << " s, "
          << summary.visitors << " people";
    render.title = title.str();
  }
  WritePng(simulation::RenderWorld(
               simulator.world(), simulator.person_paths(), simulator.robot_path(), render),
           args.out + "/world.png");
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // People observable at the same scan (observations come grouped by scan).
  std::size_t in_view_max = 0;
  {
    std::size_t run = 0;
    for (std::size_t i = 0; i < simulator.observations().size(); ++i) {
      run = (i > 0 && simulator.observations()[i].t == simulator.observations()[i - 1].t) ? run + 1
                                                                                          : 1;
      in_view_max = std::max(in_view_max, run);
    }
  }
  const double in_view_mean =
      summary.scan_records > 0
          ? static_cast<double>(simulator.observations().size()) / summary.scan_records
          : 0.0;

  std::cout << "scenario:      " << scenario.name << " (seed " << args.seed << ")\n"
            << "sim time:      " << summary.sim_time_s << " s in " << summary.steps << " steps\n"
            << "wall time:     " << wall_s << " s (" << summary.sim_time_s / wall_s
            << "x real time, writing included)\n"
            << "records:       " << writer.records_written() << " = " << summary.odometry_records
            << " odometry + " << summary.scan_records << " scans + " << summary.camera_records
            << " camera frames (" << summary.skeletons << " skeletons) + "
            << summary.ground_truth_records << " ground truth\n"
            << "people:        " << summary.visitors << " (" << summary.arrivals_refused
            << " random arrivals refused: room full); present at a time: max " << present_max
            << ", mean "
            << (summary.ground_truth_records > 0
                    ? static_cast<double>(present_sum) / summary.ground_truth_records
                    : 0.0)
            << "\n"
            << "observations:  " << simulator.observations().size()
            << " person-scans with >= 3 laser beams on the person (per scan: max " << in_view_max
            << ", mean " << in_view_mean << ")\n"
            << "robot:         " << simulator.robot().distance_travelled_m()
            << " m travelled, held by people for " << summary.robot_blocked_steps
            << " steps, in collision with walls/objects for " << summary.robot_collision_steps
            << " steps, touched by people for " << summary.robot_person_contact_steps << " steps\n"
            << "wrote:         " << log_path << ", " << args.out << "/people_gt.csv, " << args.out
            << "/visitors.csv, " << args.out << "/world.png\n";
  if (crowd) {
    const Eigen::Vector2d lo = scenario.robot.route[0];
    const Eigen::Vector2d hi = scenario.robot.route[2];
    std::cout << "crowd scene:   people's area (" << layout.area_min.x() << ", "
              << layout.area_min.y() << ") - (" << layout.area_max.x() << ", "
              << layout.area_max.y() << "), patrol loop (" << lo.x() << ", " << lo.y() << ") - ("
              << hi.x() << ", " << hi.y() << "), " << layout.structures_placed
              << " structures; standing people in the way " << layout.route_standing_people
              << ", people ahead " << layout.route_people_ahead << " (docs/crowd-benchmark.md)\n";
  }
  if (args.verify) {
    const estimation::Log log = estimation::ReadLog(log_path);
    if (!(log.header == simulator.Header(source)) || log.records != kept) {
      std::cerr << "error: " << log_path << " does not read back as written\n";
      return 1;
    }
    std::cout << "verified:      " << log_path << " reads back identically (" << log.records.size()
              << " records)\n";
  }
  return 0;
}

}  // namespace

void AddSimulateCommand(CLI::App& app, CommandAction* action) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate the exhibition, the crowd benchmark (--builtin crowd --trajectories "
      "obsmat.txt) or a scenario file: writes DIR/log.jsonl, DIR/people_gt.csv, "
      "DIR/visitors.csv, DIR/world.png");
  CLI::Option* scenario = cmd->add_option(
      "--scenario", args->scenario, "scenario file (JSON, docs/scenario-format.md)");
  CLI::Option* builtin =
      cmd->add_option("--builtin", args->builtin, "built-in scenario: exhibition or crowd");
  scenario->excludes(builtin);
  builtin->excludes(scenario);
  cmd->add_option("--trajectories",
                  args->trajectories,
                  "--builtin crowd: the ETH/UCY obsmat.txt whose people are replayed");
  cmd->add_option(
      "--loops", args->loops, "--builtin crowd: replay the file this many times in a row");
  cmd->add_option("--density",
                  args->density,
                  "--builtin crowd: replay each copy this many times at once, time-shifted "
                  "by span / density (a denser crowd on the same paths)");
  cmd->add_option("--seed", args->seed, "random seed (same seed, same log)")->capture_default_str();
  cmd->add_option("--duration", args->duration_s, "simulated seconds (default: the scenario's)");
  cmd->add_option("--out", args->out, "output folder (created if missing)")->required();
  cmd->add_flag("--verify", args->verify, "read the log back and check it equals what was written");
  cmd->callback([args, action, cmd] {
    args->duration_given = cmd->count("--duration") > 0;
    args->loops_given = cmd->count("--loops") > 0;
    args->density_given = cmd->count("--density") > 0;
    *action = [args] { return RunSimulate(*args); };
  });
}

}  // namespace bcm::tools
