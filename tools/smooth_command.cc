// `bcm smooth`: SLAMMOT over a project log (docs/slammot.md): the robot
// trajectory, the people tracks and the static map, online (fixed-lag) or
// batch, with the factor-graph smoother or the Kalman baseline.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/image.h"
#include "bcm/core/line_reader.h"
#include "bcm/estimation/log.h"
#include "bcm/estimation/occupancy_grid.h"
#include "bcm/estimation/slammot.h"
#include "bcm/estimation/track_csv.h"
#include "bcm/estimation/trajectory_io.h"

#include "command.h"

namespace bcm::tools {
namespace {

namespace est = bcm::estimation;
using Clock = std::chrono::steady_clock;

struct SmoothArgs {
  std::string log, out, mode = "online", tracker = "graph";
  bool no_people = false;
  bool json = false;
  double window_s = 3.0;
};

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

int RunSmooth(const SmoothArgs& a) {
  const auto t0 = Clock::now();
  RequireRegularFile(a.log, "log");
  est::SlammotOptions options;
  if (a.mode == "online") {
    options.mode = est::SlammotOptions::Mode::kOnline;
  } else if (a.mode == "batch") {
    options.mode = est::SlammotOptions::Mode::kBatch;
  } else {
    throw InputError("--mode '" + a.mode + "': must be online or batch");
  }
  if (a.tracker == "graph") {
    options.tracker = est::SlammotOptions::Tracker::kFactorGraph;
  } else if (a.tracker == "kalman") {
    options.tracker = est::SlammotOptions::Tracker::kKalman;
  } else {
    throw InputError("--tracker '" + a.tracker + "': must be graph or kalman");
  }
  if (!(a.window_s > 0.0)) {
    throw InputError("--window " + std::to_string(a.window_s) + ": must be > 0 (s)");
  }
  options.smoother.window_s = a.window_s;
  options.track_people = !a.no_people;
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (!std::filesystem::is_directory(a.out)) {
    throw InputError("--out '" + a.out + "' is not a directory and cannot be created" +
                     (ec ? ": " + ec.message() : std::string()));
  }

  // The map frame: the first ground-truth pose, if the log has one (a
  // first pass), so that tracks and trajectory compare with the truth.
  std::string anchor = "origin";
  {
    est::LogReader first(a.log);
    while (auto record = first.Next()) {
      if (const auto* g = std::get_if<est::GroundTruthRecord>(&*record)) {
        options.initial_pose = g->T_map_base;
        anchor = "first ground-truth pose";
        break;
      }
    }
  }
  est::LogReader reader(a.log);
  est::Slammot slammot(reader.header(), options);
  // Ground truth, if the log has it: the robot's true pose per time.
  std::map<double, est::Pose2> truth;
  while (auto record = reader.Next()) {
    if (const auto* g = std::get_if<est::GroundTruthRecord>(&*record)) truth[g->t] = g->T_map_base;
    slammot.Add(*record);
  }
  slammot.Finish();
  const auto t_run = Clock::now();

  const std::string dir = a.out + "/";
  const auto& times = slammot.robot_times();
  const auto& poses = slammot.robot_poses();
  est::WriteTumTrajectory(dir + "trajectory.tum", times, poses);
  est::WriteTracksCsv(dir + "tracks.csv", slammot.tracks());
  std::vector<est::Pose2> scan_poses;
  const est::Pose2 T_base_laser = reader.header().laser->T_base_laser;
  for (const est::Pose2& T : poses) scan_poses.push_back(T * T_base_laser);
  std::optional<est::OccupancyGridSummary> map;
  if (!poses.empty()) {
    est::OccupancyGrid grid;
    map = grid.Build(slammot.static_scans(), scan_poses);
    est::WriteRosMap(grid, dir + "map.pgm", dir + "map.yaml");
    WritePng(est::RenderMap(grid), dir + "map.png");
  }
  // Robot ATE against the ground truth at the scan times (within 1 ms).
  std::optional<est::AteResult> ate;
  if (!truth.empty()) {
    std::vector<est::Pose2> ref, estimate;
    for (std::size_t i = 0; i < times.size(); ++i) {
      auto it = truth.lower_bound(times[i] - 1e-3);
      if (it != truth.end() && std::abs(it->first - times[i]) <= 1e-3) {
        ref.push_back(it->second);
        estimate.push_back(poses[i]);
      }
    }
    if (ref.size() >= 2) ate = est::AbsoluteTrajectoryError(ref, estimate);
  }
  const auto t_end = Clock::now();

  const est::SlammotSummary& s = slammot.summary();
  std::vector<double> step = s.step_ms;
  std::sort(step.begin(), step.end());
  const double median_ms = step.empty() ? 0.0 : step[step.size() / 2];
  const double max_ms = step.empty() ? 0.0 : step.back();
  std::size_t people = 0;
  {
    std::vector<int> ids;
    for (const auto& r : slammot.tracks()) ids.push_back(r.id);
    std::sort(ids.begin(), ids.end());
    people = std::unique(ids.begin(), ids.end()) - ids.begin();
  }
  nlohmann::json j;
  j["log"] = a.log;
  j["mode"] = a.mode;
  j["tracker"] = a.tracker;
  j["window_s"] = a.window_s;
  j["map_frame"] = anchor;
  j["scans"] = s.scans;
  j["tracks"] = people;
  j["track_rows"] = s.track_rows;
  j["births"] = s.tracking.births;
  j["confirmations"] = s.tracking.confirmations;
  j["deaths"] = s.tracking.deaths;
  j["reacquisitions"] = s.tracking.reacquisitions;
  j["detections"] = s.detections;
  j["detections_rejected"] = s.detections_rejected;
  j["scans_matched"] = s.mapper.matched;
  j["scans_not_matched"] = s.mapper.match_failed;
  j["step_ms_median"] = median_ms;
  j["step_ms_max"] = max_ms;
  j["run_s"] = Seconds(t0, t_run);
  j["wall_s"] = Seconds(t0, t_end);
  if (ate) {
    j["robot_ate_m"] = ate->rmse_m;
    j["robot_ate_max_m"] = ate->max_m;
  }
  j["outputs"] = {dir + "trajectory.tum",
                  dir + "tracks.csv",
                  dir + "map.pgm",
                  dir + "map.yaml",
                  dir + "map.png",
                  dir + "summary.json"};
  WriteFileAtomically(dir + "summary.json", j.dump(2) + "\n");
  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%s\n", s.BriefReport().c_str());
    if (map) std::printf("map: %s\n", map->BriefReport().c_str());
    if (ate)
      std::printf("robot ATE vs ground truth: %.3f m rmse (max %.3f m)\n", ate->rmse_m, ate->max_m);
    std::printf("%zu people, %zu track rows; step median %.2f ms, max %.1f ms; %.2f s wall\n",
                people,
                s.track_rows,
                median_ms,
                max_ms,
                Seconds(t0, t_end));
    std::printf("wrote %strajectory.tum, tracks.csv, map.pgm, map.yaml, map.png, summary.json\n",
                dir.c_str());
  }
  return 0;
}

}  // namespace

void AddSmoothCommand(CLI::App& app, CommandAction* action) {
  auto args = std::make_shared<SmoothArgs>();
  CLI::App* cmd = app.add_subcommand(
      "smooth", "SLAMMOT over a project log: robot trajectory, people tracks, static map");
  cmd->add_option("--log", args->log, "project log (JSON Lines, docs/log-format.md)")->required();
  cmd->add_option("--out", args->out, "output folder (created if missing)")->required();
  cmd->add_option("--mode", args->mode, "online (fixed-lag) or batch")->capture_default_str();
  cmd->add_option("--tracker", args->tracker, "graph (SLAMMOT smoother) or kalman (baseline)")
      ->capture_default_str();
  cmd->add_option("--window", args->window_s, "fixed-lag window (s)")->capture_default_str();
  cmd->add_flag("--no-people", args->no_people, "SLAM only: no people in the graph");
  cmd->add_flag("--json", args->json, "print the summary as JSON");
  cmd->callback([args, action] { *action = [args] { return RunSmooth(*args); }; });
}

}  // namespace bcm::tools
