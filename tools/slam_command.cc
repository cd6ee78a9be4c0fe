// `bcm slam` and `bcm eval slam`: 2D laser SLAM over a CARMEN or project log
// (docs/slam.md), and the Kuemmerle relations metric of a trajectory.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/image.h"
#include "bcm/core/line_reader.h"
#include "bcm/estimation/log/log.h"
#include "bcm/estimation/slam/laser_slam.h"
#include "bcm/estimation/slam/occupancy_grid.h"
#include "bcm/estimation/slam/ros_map.h"
#include "bcm/evaluation/datasets/carmen_reader.h"
#include "bcm/evaluation/datasets/relations_reader.h"
#include "bcm/evaluation/slam/slam_evaluation.h"
#include "bcm/evaluation/slam/trajectory_io.h"

#include "command.h"

namespace bcm::tools {
namespace {

namespace est = bcm::estimation;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The SLAM input of a log, with what the output needs.
struct SlamInput {
  std::string format;  // "carmen" or "project"
  std::vector<est::SlamScan> scans;
  est::Pose2 T_base_laser;  // scans are in the laser frame
  std::size_t time_regressions = 0;
  std::string read_report;
};

bool IsProjectLog(const std::string& path) {
  LineReader reader(path);
  std::string line;
  while (reader.Next(&line)) {
    const auto tokens = SplitWhitespace(line);
    if (tokens.empty()) continue;
    return tokens[0][0] == '{';
  }
  throw ParseError(path, 0, "", "the log is empty");
}

SlamInput ReadCarmen(const std::string& path) {
  evaluation::CarmenReader::Options o;
  o.allow_time_regressions = true;  // counted and reported (Radish intel needs it)
  const evaluation::CarmenLog log = evaluation::CarmenReader(o).Read(path);
  if (log.scans.empty()) throw ParseError(path, 0, "", "no FLASER scan in the log");
  SlamInput in;
  in.format = "carmen";
  for (const evaluation::CarmenScan& s : log.scans) in.scans.push_back({s.scan, s.T_odom_base});
  in.time_regressions = log.summary.scan_time_regressions;
  in.read_report = log.summary.BriefReport();
  return in;
}

// Odometry at time t by linear interpolation between the records around it
// (heading along the shorter arc); within 0.1 s outside the records, the
// nearest record. `odom` is sorted by time (the reader enforces it).
est::Pose2 OdometryAt(const std::vector<est::OdometryRecord>& odom,
                      double t,
                      const std::string& path) {
  constexpr double kHoldS = 0.1;
  if (t < odom.front().t - kHoldS || t > odom.back().t + kHoldS) {
    char buf[200];
    std::snprintf(buf,
                  sizeof(buf),
                  "a scan at t %.6f s is outside the odometry records [%.6f, %.6f] s by more "
                  "than %.1f s: no odometry for it",
                  t,
                  odom.front().t,
                  odom.back().t,
                  kHoldS);
    throw InputError("'" + path + "': " + buf);
  }
  auto it = std::lower_bound(
      odom.begin(), odom.end(), t, [](const est::OdometryRecord& r, double v) { return r.t < v; });
  if (it == odom.begin()) return odom.front().T_odom_base;
  if (it == odom.end()) return odom.back().T_odom_base;
  const est::OdometryRecord& b = *it;
  const est::OdometryRecord& a = *(it - 1);
  const double u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
  const est::Pose2 d = a.T_odom_base.between(b.T_odom_base);
  return a.T_odom_base * est::Pose2(u * d.x(), u * d.y(), u * d.theta());
}

SlamInput ReadProject(const std::string& path) {
  est::LogReadSummary summary;
  const est::Log log = est::ReadLog(path, {}, &summary);
  SlamInput in;
  in.format = "project";
  if (log.header.laser) in.T_base_laser = log.header.laser->T_base_laser;
  std::vector<est::OdometryRecord> odom;
  std::vector<const est::LaserScan*> scans;
  for (const est::LogRecord& r : log.records) {
    if (const auto* o = std::get_if<est::OdometryRecord>(&r)) odom.push_back(*o);
    if (const auto* s = std::get_if<est::ScanRecord>(&r)) scans.push_back(&s->scan);
  }
  if (scans.empty()) throw ParseError(path, 0, "", "no scan record in the log");
  if (odom.empty()) throw ParseError(path, 0, "", "no odometry record in the log");
  for (std::size_t i = 1; i < odom.size(); ++i) {
    if (odom[i].t < odom[i - 1].t) {
      throw InputError("'" + path + "': odometry record " + std::to_string(i) +
                       " goes back in time");
    }
  }
  for (const est::LaserScan* s : scans) {
    // The laser's odometry: the SLAM poses are laser poses.
    in.scans.push_back({*s, OdometryAt(odom, s->t, path) * in.T_base_laser});
  }
  in.read_report =
      std::to_string(scans.size()) + " scans, " + std::to_string(odom.size()) + " odometry records";
  return in;
}

struct ProgressLine {
  bool tty = isatty(2) != 0;
  int last = -1;
  void operator()(std::size_t done, std::size_t total) {
    if (total < 200) return;  // short runs: no progress line
    const int percent = static_cast<int>(100 * done / total);
    const int step = tty ? 1 : 25;
    if (percent / step == last / step && done != total) return;
    if (percent == last) return;
    last = percent;
    if (tty) {
      std::cerr << "\rslam: " << done << "/" << total << " scans (" << percent << "%)"
                << (done == total ? "\n" : "") << std::flush;
    } else {
      std::cerr << "slam: " << done << "/" << total << " scans (" << percent << "%)\n";
    }
  }
};

int RunSlam(const std::string& log_path,
            const std::string& out_dir,
            double resolution_m,
            bool json) {
  const auto t0 = Clock::now();
  RequireRegularFile(log_path, "SLAM log");
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw InputError("--resolution " + std::to_string(resolution_m) + " must be > 0 (m)");
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (!std::filesystem::is_directory(out_dir)) {
    throw InputError("--out '" + out_dir + "' is not a directory and cannot be created" +
                     (ec ? ": " + ec.message() : std::string()));
  }
  const SlamInput in = IsProjectLog(log_path) ? ReadProject(log_path) : ReadCarmen(log_path);
  const auto t_read = Clock::now();

  // The online API, scan by scan; the per-scan update time is the front
  // end plus any solve a closing loop triggers. The final full solve
  // (Finish) is the batch result (LaserSlam::Run is the same loop).
  est::OnlineLaserSlam slam;
  std::vector<double> update_s;
  double online_solve_s = 0.0;  // Ceres time of the online solves
  update_s.reserve(in.scans.size());
  ProgressLine progress_line;
  for (std::size_t i = 0; i < in.scans.size(); ++i) {
    const auto before = Clock::now();
    const est::KeyframeUpdate u = slam.AddScan(in.scans[i]);
    update_s.push_back(Seconds(before, Clock::now()));
    if (u.solved) online_solve_s += u.solve.solve_time_s;
    progress_line(i + 1, in.scans.size());
  }
  const auto t_finish = Clock::now();
  const est::LaserSlamResult result = slam.Finish();
  const double finish_s = Seconds(t_finish, Clock::now());
  const auto t_slam = Clock::now();

  std::vector<double> t_s;
  std::vector<est::Pose2> T_world_base;
  std::vector<est::LaserScan> scans;
  const est::Pose2 T_laser_base = in.T_base_laser.inverse();
  for (std::size_t i = 0; i < in.scans.size(); ++i) {
    t_s.push_back(in.scans[i].scan.t);
    T_world_base.push_back(result.T_world_scan[i] * T_laser_base);
    scans.push_back(in.scans[i].scan);
  }
  const std::string dir = out_dir + "/";
  evaluation::WriteTumTrajectory(dir + "trajectory.tum", t_s, T_world_base);
  est::OccupancyGrid::Options grid_options;
  grid_options.resolution_m = resolution_m;
  est::OccupancyGrid grid(grid_options);
  const est::OccupancyGridSummary map = grid.Build(scans, result.T_world_scan);
  est::WriteRosMap(grid, dir + "map.pgm", dir + "map.yaml");
  WritePng(est::RenderMap(grid), dir + "map.png");
  const auto t_end = Clock::now();

  std::vector<double> sorted = update_s;
  std::sort(sorted.begin(), sorted.end());
  const double median_ms = sorted.empty() ? 0.0 : 1e3 * sorted[sorted.size() / 2];
  const double max_ms = sorted.empty() ? 0.0 : 1e3 * sorted.back();
  const est::LaserSlamSummary& s = result.summary;
  if (json) {
    nlohmann::json j;
    j["log"] = log_path;
    j["format"] = in.format;
    j["scans"] = s.scans;
    j["time_regressions"] = in.time_regressions;
    j["matches_accepted"] = s.matches_accepted;
    j["matches_rejected"] = s.matches_rejected;
    j["matches_recovered"] = s.matches_recovered;
    j["anchors_accepted"] = s.anchors_accepted;
    j["anchors_rejected"] = s.anchors_rejected;
    j["loop_candidates"] = s.loop_candidates;
    j["loops_accepted"] = s.loops_accepted;
    j["loops_rejected"] = s.loops_rejected;
    j["solves"] = s.solves;
    j["update_ms_median"] = median_ms;
    j["update_ms_max"] = max_ms;
    j["final_solve_ms"] = 1e3 * finish_s;
    j["online_solves_s"] = online_solve_s;
    j["map"] = {{"width", map.width},
                {"height", map.height},
                {"resolution_m", resolution_m},
                {"occupied_cells", map.occupied_cells},
                {"free_cells", map.free_cells}};
    j["read_s"] = Seconds(t0, t_read);
    j["slam_s"] = Seconds(t_read, t_slam);
    j["wall_s"] = Seconds(t0, t_end);
    j["outputs"] = {dir + "trajectory.tum", dir + "map.pgm", dir + "map.yaml", dir + "map.png"};
    std::cout << j.dump() << "\n";
  } else {
    std::printf("log: %s (%s): %s\n", log_path.c_str(), in.format.c_str(), in.read_report.c_str());
    std::printf(
        "scans: %zu (scan matches %zu accepted, %zu of them by the recovery search; %zu "
        "rejected)\n",
        s.scans,
        s.matches_accepted,
        s.matches_recovered,
        s.matches_rejected);
    std::printf(
        "local anchors: %zu accepted, %zu rejected\n", s.anchors_accepted, s.anchors_rejected);
    std::printf("loops: %zu accepted, %zu rejected of %zu candidates; %zu solves\n",
                s.loops_accepted,
                s.loops_rejected,
                s.loop_candidates,
                s.solves);
    std::printf("update per scan: median %.2f ms, max %.1f ms; final solve %.1f ms\n",
                median_ms,
                max_ms,
                1e3 * finish_s);
    std::printf("map: %s\n", map.BriefReport().c_str());
    std::printf("wall time: %.2f s (read %.2f s, slam %.2f s, outputs %.2f s)\n",
                Seconds(t0, t_end),
                Seconds(t0, t_read),
                Seconds(t_read, t_slam),
                Seconds(t_slam, t_end));
    std::printf("wrote %strajectory.tum, map.pgm, map.yaml, map.png\n", dir.c_str());
  }
  return 0;
}

int RunEvalSlam(const std::string& trajectory_path,
                const std::string& relations_path,
                const std::string& reference_path,
                bool json) {
  if (relations_path.empty() == reference_path.empty()) {
    throw InputError("bcm eval slam: give exactly one of --relations and --reference");
  }
  const evaluation::TumTrajectory traj = evaluation::ReadTumTrajectory(trajectory_path);
  evaluation::RelationsScore score;
  std::size_t unmatched = 0;
  if (!relations_path.empty()) {
    const evaluation::RelationsFile file = evaluation::RelationsReader().Read(relations_path);
    const evaluation::RelationMatching m =
        evaluation::MatchRelationsToScans(file.relations, traj.t_s);
    if (m.matched.empty()) {
      throw InputError("'" + relations_path + "': none of its " +
                       std::to_string(file.relations.size()) +
                       " relations has both ends within 1 ms of a pose of '" + trajectory_path +
                       "' (" + m.BriefReport() + ")");
    }
    unmatched = m.unmatched;
    score = evaluation::ScoreRelations(file.relations, m.matched, traj.T_world_base);
  } else {
    // The reference: the FLASER x y theta of the log (the answer, read here
    // for scoring only), scan by scan in file order like the trajectory.
    evaluation::CarmenReader::Options o;
    o.allow_time_regressions = true;
    const evaluation::CarmenLog log = evaluation::CarmenReader(o).Read(reference_path);
    if (log.scans.size() != traj.t_s.size()) {
      throw InputError("'" + trajectory_path + "' has " + std::to_string(traj.t_s.size()) +
                       " poses but the reference log '" + reference_path + "' has " +
                       std::to_string(log.scans.size()) +
                       " scans (a trajectory from `bcm slam` has one pose per scan)");
    }
    std::vector<double> t_s;
    std::vector<est::Pose2> ref;
    for (std::size_t i = 0; i < log.scans.size(); ++i) {
      const double dt = std::abs(log.scans[i].scan.t - traj.t_s[i]);
      if (dt > 2e-6) {
        char buf[220];
        std::snprintf(buf,
                      sizeof(buf),
                      "pose %zu (line %zu) is at t %.6f s but scan %zu of the reference is at "
                      "%.6f s (they must agree within 2 us)",
                      i,
                      traj.line[i],
                      traj.t_s[i],
                      i,
                      log.scans[i].scan.t);
        throw InputError("'" + trajectory_path + "': " + buf);
      }
      t_s.push_back(log.scans[i].scan.t);
      ref.push_back(log.scans[i].reference_T_world_base);
    }
    const evaluation::SampledRelations sampled =
        evaluation::SampleRelations(t_s, ref, {0.5, 2.0, 8.0, 32.0});
    if (sampled.matches.empty()) {
      throw InputError("'" + reference_path +
                       "': its trajectory is shorter than 0.5 m of path: "
                       "no relation to sample");
    }
    score = evaluation::ScoreRelations(sampled.relations, sampled.matches, traj.T_world_base);
  }
  if (json) {
    nlohmann::json j;
    j["n"] = score.n;
    j["trans_mean_m"] = score.trans_mean_m;
    j["trans_std_m"] = score.trans_std_m;
    j["rot_mean_deg"] = score.rot_mean_deg;
    j["rot_std_deg"] = score.rot_std_deg;
    if (!relations_path.empty()) j["unmatched"] = unmatched;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << score.BriefReport() << "\n";
    if (unmatched > 0) std::cout << unmatched << " relations matched no pose pair\n";
  }
  return 0;
}

}  // namespace

void AddSlamCommand(CLI::App& app, CommandAction* action) {
  struct SlamArgs {
    std::string log, out;
    double resolution_m = 0.05;
    bool json = false;
  };
  auto args = std::make_shared<SlamArgs>();
  CLI::App* slam = app.add_subcommand(
      "slam", "2D laser SLAM over a CARMEN (.gz) or project log: trajectory.tum and maps");
  slam->add_option("--log", args->log, "CARMEN log (FLASER odometry and ranges) or project log")
      ->required();
  slam->add_option("--out", args->out, "output folder (created if missing)")->required();
  slam->add_option("--resolution", args->resolution_m, "map cell size (m)");
  slam->add_flag("--json", args->json, "print the summary as JSON");
  slam->callback([args, action] {
    *action = [args] { return RunSlam(args->log, args->out, args->resolution_m, args->json); };
  });

  struct EvalArgs {
    std::string trajectory, relations, reference;
    bool json = false;
  };
  auto eval_args = std::make_shared<EvalArgs>();
  CLI::App* eval = app.add_subcommand("eval", "evaluate results");
  eval->require_subcommand(1);
  CLI::App* eval_slam =
      eval->add_subcommand("slam", "Kuemmerle relations error of a TUM trajectory (docs/slam.md)");
  eval_slam->add_option("--trajectory", eval_args->trajectory, "TUM trajectory")->required();
  auto* rel = eval_slam->add_option("--relations", eval_args->relations, "relations file");
  auto* ref = eval_slam->add_option(
      "--reference",
      eval_args->reference,
      "CARMEN log whose FLASER x y theta is the reference (relations sampled from it)");
  rel->excludes(ref);
  eval_slam->add_flag("--json", eval_args->json, "print the score as JSON");
  eval_slam->callback([eval_args, action] {
    *action = [eval_args] {
      return RunEvalSlam(
          eval_args->trajectory, eval_args->relations, eval_args->reference, eval_args->json);
    };
  });
}

}  // namespace bcm::tools
