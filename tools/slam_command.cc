// `bcm slam` and `bcm eval slam`: 2D laser SLAM over a CARMEN or project log
// (docs/slam.md), and the Kuemmerle relations metric of a trajectory.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <optional>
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
#include "bcm/estimation/slam/relocalizer.h"
#include "bcm/estimation/slam/ros_map.h"
#include "bcm/evaluation/datasets/carmen_reader.h"
#include "bcm/evaluation/datasets/leg_tracker_reader.h"
#include "bcm/evaluation/datasets/log_formats.h"
#include "bcm/evaluation/datasets/relations_reader.h"
#include "bcm/evaluation/slam/slam_evaluation.h"
#include "bcm/evaluation/slam/trajectory_io.h"

#include "command.h"
#include "percentile.h"

namespace bcm::tools {
namespace {

namespace est = bcm::estimation;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The SLAM input of a log, with what the output needs.
struct SlamInput {
  std::string format;   // evaluation::ToString(LogFormat): "carmen", "project", ...
  std::string sensors;  // "laser, odometry; no camera"
  std::vector<est::SlamScan> scans;
  est::Pose2 T_base_laser;  // scans are in the laser frame
  std::size_t time_regressions = 0;
  std::string read_report;
};

SlamInput ReadCarmen(const std::string& path) {
  evaluation::CarmenReader::Options o;
  o.allow_time_regressions = true;  // counted and reported (Radish intel needs it)
  const evaluation::CarmenLog log = evaluation::CarmenReader(o).Read(path);
  if (log.scans.empty()) throw ParseError(path, 0, "", "no FLASER scan in the log");
  SlamInput in;
  in.format = "carmen";
  in.sensors = "laser, odometry; no camera";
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
  // A record at the scan's time is the odometry (as SLAMMOT takes it, so
  // that `bcm smooth` sees the same input).
  if (it->t == t) return it->T_odom_base;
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
  bool camera = false;
  for (const est::LogRecord& r : log.records) {
    camera = camera || std::holds_alternative<est::CameraRecord>(r);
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
  in.sensors = camera ? "laser, odometry; camera not used" : "laser, odometry; no camera";
  return in;
}

// A leg_tracker scans file: the laser alone, no odometry (a still sensor
// in the shared demo; the scan matching alone moves it).
SlamInput ReadLegTracker(const std::string& path) {
  evaluation::LegTrackerReader::Options o;
  o.nan_as_invalid = true;
  const evaluation::LegTrackerScans file = evaluation::LegTrackerReader(o).ReadScans(path);
  SlamInput in;
  in.format = evaluation::ToString(evaluation::LogFormat::kLegTrackerScans);
  in.sensors = "laser; no odometry, no camera";
  for (const evaluation::LegTrackerScan& s : file.scans)
    in.scans.push_back({s.scan, est::Pose2(), false});
  in.read_report = file.summary.BriefReport();
  return in;
}

// The SLAM input of a log in any format bcm reads, told by its content
// (evaluation/datasets/log_formats.h).
SlamInput ReadSlamInput(const std::string& path) {
  switch (evaluation::DetectLogFormat(path)) {
    case evaluation::LogFormat::kProject:
      return ReadProject(path);
    case evaluation::LogFormat::kCarmen:
      return ReadCarmen(path);
    case evaluation::LogFormat::kLegTrackerScans:
      break;
  }
  return ReadLegTracker(path);
}

// "slam: 1200/6001 scans (20%), 310 scans/s, 31x real time, 15 s left":
// rewritten in place on a terminal, every 25 % otherwise; logs under 200
// scans get none.
struct ProgressLine {
  bool tty = isatty(2) != 0;
  int last = -1;
  Clock::time_point start = Clock::now();
  void operator()(std::size_t done, std::size_t total, double log_s) {
    if (total < 200) return;
    const int percent = static_cast<int>(100 * done / total);
    const int step = tty ? 1 : 25;
    if (percent / step == last / step && done != total) return;
    if (percent == last) return;
    last = percent;
    const double elapsed = Seconds(start, Clock::now());
    char rate[160] = "";
    if (elapsed > 0.0) {
      std::snprintf(rate,
                    sizeof(rate),
                    ", %.0f scans/s, %.1fx real time, %.0f s left",
                    done / elapsed,
                    log_s / elapsed,
                    elapsed * (total - done) / std::max<std::size_t>(done, 1));
    }
    std::cerr << (tty ? "\r" : "") << "slam: " << done << "/" << total << " scans (" << percent
              << "%"
              << ")" << rate << (tty && done != total ? "" : "\n") << std::flush;
  }
};

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct SlamArgs {
  std::string log, out;
  double resolution_m = 0.05;
  std::string odometry = "log";  // or "none"
  double keyframe_distance_m = est::LaserSlam::Options().keyframe_min_distance_m;
  double keyframe_angle_rad = est::LaserSlam::Options().keyframe_min_angle_rad;
  double revisit_radius_m = est::LaserSlam::Options().revisit_radius_m;
  std::string timing;              // per-scan CSV, or empty
  std::string save_map, load_map;  // SlamMap files, or empty
  bool json = false;
};

// Resident memory of this process (MiB), from /proc/self/statm; 0 where
// that file is not there.
double ResidentMiB() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0.0;
  long pages = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &pages, &resident);
  std::fclose(f);
  return n == 2 ? resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0) : 0.0;
}

// The online run, scan by scan, with its timing; the per-scan update time
// is the front end plus any solve a closing loop triggers. The final full
// solve (Finish) is the batch result (LaserSlam::Run is the same loop).
struct SlamRun {
  est::LaserSlamResult result;
  std::vector<double> update_s;
  double online_solve_s = 0.0;  // Ceres time of the online solves
  double finish_s = 0.0;
  double cpu_s = 0.0;
  double log_s = 0.0;  // the log's time span
  est::SlamMap map;    // ExportMap, when asked for
};

// `timing`, if not null, gets one CSV row per scan: its update time, what
// it became, the graph's size and the process's resident memory.
// `map_source` not empty: the map is exported into SlamRun::map.
SlamRun RunOnline(const SlamInput& in,
                  const est::LaserSlam::Options& options,
                  std::string* timing,
                  const std::string& map_source) {
  SlamRun run;
  est::OnlineLaserSlam slam(options);
  run.log_s = in.scans.back().scan.t - in.scans.front().scan.t;
  run.update_s.reserve(in.scans.size());
  ProgressLine progress_line;
  if (timing != nullptr) *timing = "scan,t_s,update_ms,keyframe,revisit,solved,keyframes,rss_mib\n";
  const double cpu0 = CpuSeconds();
  for (std::size_t i = 0; i < in.scans.size(); ++i) {
    const auto before = Clock::now();
    const est::KeyframeUpdate u = slam.AddScan(in.scans[i]);
    run.update_s.push_back(Seconds(before, Clock::now()));
    if (u.solved) run.online_solve_s += u.solve.solve_time_s;
    progress_line(i + 1, in.scans.size(), in.scans[i].scan.t - in.scans.front().scan.t);
    if (timing != nullptr) {
      char row[200];
      std::snprintf(row,
                    sizeof(row),
                    "%zu,%.6f,%.4f,%d,%d,%d,%zu,%.1f\n",
                    i,
                    in.scans[i].scan.t,
                    1e3 * run.update_s.back(),
                    u.keyframe ? 1 : 0,
                    u.revisit ? 1 : 0,
                    u.solved ? 1 : 0,
                    slam.num_keyframes(),
                    ResidentMiB());
      *timing += row;
    }
  }
  const auto t_finish = Clock::now();
  run.result = slam.Finish();
  run.finish_s = Seconds(t_finish, Clock::now());
  if (!map_source.empty()) run.map = slam.ExportMap(map_source);
  run.cpu_s = CpuSeconds() - cpu0;
  return run;
}

// The laser-only global search's counts (LaserSlamSummary::global_*).
void GlobalSearchJson(const est::LaserSlamSummary& s, nlohmann::json* out) {
  nlohmann::json& j = *out;
  j["global_searches"] = s.global_searches;
  j["global_kept_local"] = s.global_kept_local;
  j["global_placed"] = s.global_placed;
  j["global_widened"] = s.global_widened;
  j["global_ambiguous"] = s.global_ambiguous;
  j["global_no_peak"] = s.global_no_peak;
  j["global_free_space_changed"] = s.global_free_space_changed;
}

void PrintGlobalSearch(const est::LaserSlamSummary& s) {
  if (s.global_searches > 0) {
    std::printf(
        "laser-only global search: %zu keyframes, %zu kept the match near the guess, %zu placed "
        "by a peak of the search, %zu searched again on the wider submap, %zu still ambiguous "
        "(the peak nearest the guess taken), %zu without a peak (the match near the guess "
        "kept), %zu placements moved by the free-space check\n",
        s.global_searches,
        s.global_kept_local,
        s.global_placed,
        s.global_widened,
        s.global_ambiguous,
        s.global_no_peak,
        s.global_free_space_changed);
  }
}

// "log: PATH (FORMAT): what the reader read" and "sensors: ...".
void PrintLogLines(const SlamArgs& args, const SlamInput& in) {
  std::printf("log: %s (%s): %s\nsensors: %s\n",
              args.log.c_str(),
              in.format.c_str(),
              in.read_report.c_str(),
              in.sensors.c_str());
}

void PrintSlamSummary(const SlamArgs& args,
                      const SlamInput& in,
                      const SlamRun& run,
                      const est::OccupancyGridSummary& map,
                      const std::vector<double>& phase_s) {
  const est::LaserSlamSummary& s = run.result.summary;
  const double median_ms = 1e3 * Percentile(run.update_s, 0.5);
  const double p99_ms = 1e3 * Percentile(run.update_s, 0.99);
  const double max_ms = 1e3 * Percentile(run.update_s, 1.0);
  const double rtf = run.cpu_s > 0.0 ? run.log_s / run.cpu_s : 0.0;
  const std::string dir = args.out + "/";
  if (args.json) {
    nlohmann::json j;
    j["log"] = args.log;
    j["format"] = in.format;
    j["sensors"] = in.sensors;
    j["odometry"] = s.scans_without_odometry == s.scans ? "none" : "log";
    j["scans"] = s.scans;
    j["keyframes"] = s.keyframes;
    j["revisits"] = s.revisits;
    j["revisit_constraints"] = s.revisit_constraints;
    j["tracked"] = s.tracked;
    j["tracking_failed"] = s.tracking_failed;
    j["time_regressions"] = in.time_regressions;
    j["matches_accepted"] = s.matches_accepted;
    j["matches_rejected"] = s.matches_rejected;
    j["matches_recovered"] = s.matches_recovered;
    GlobalSearchJson(s, &j);
    j["anchors_accepted"] = s.anchors_accepted;
    j["anchors_rejected"] = s.anchors_rejected;
    j["loop_candidates"] = s.loop_candidates;
    j["loops_accepted"] = s.loops_accepted;
    j["loops_rejected"] = s.loops_rejected;
    j["loops_degenerate"] = s.loops_degenerate;
    j["loops_deferred"] = s.loops_deferred;
    j["solves"] = s.solves;
    j["update_ms_median"] = median_ms;
    j["update_ms_p99"] = p99_ms;
    j["update_ms_max"] = max_ms;
    j["final_solve_ms"] = 1e3 * run.finish_s;
    j["online_solves_s"] = run.online_solve_s;
    j["log_s"] = run.log_s;
    j["slam_cpu_s"] = run.cpu_s;
    j["real_time_factor"] = rtf;
    j["map"] = {{"width", map.width},
                {"height", map.height},
                {"resolution_m", args.resolution_m},
                {"occupied_cells", map.occupied_cells},
                {"free_cells", map.free_cells}};
    j["read_s"] = phase_s[0];
    j["slam_s"] = phase_s[1];
    j["wall_s"] = phase_s[0] + phase_s[1] + phase_s[2];
    j["outputs"] = {dir + "trajectory.tum", dir + "map.pgm", dir + "map.yaml", dir + "map.png"};
    std::cout << j.dump() << "\n";
    return;
  }
  PrintLogLines(args, in);
  std::printf(
      "scans: %zu, %zu keyframes (%zu revisits of other keyframes instead of new ones, %zu "
      "constraints), %zu tracked between keyframes (%zu tracking failures)%s\n",
      s.scans,
      s.keyframes,
      s.revisits,
      s.revisit_constraints,
      s.tracked,
      s.tracking_failed,
      s.scans_without_odometry == s.scans ? "; no odometry: laser only" : "");
  std::printf("keyframe matches: %zu accepted, %zu of them by the recovery search; %zu rejected\n",
              s.matches_accepted,
              s.matches_recovered,
              s.matches_rejected);
  PrintGlobalSearch(s);
  std::printf(
      "local anchors: %zu accepted, %zu rejected\n", s.anchors_accepted, s.anchors_rejected);
  std::printf(
      "loops: %zu accepted, %zu rejected (%zu degenerate) of %zu candidates, %zu "
      "deferrals; %zu solves\n",
      s.loops_accepted,
      s.loops_rejected,
      s.loops_degenerate,
      s.loop_candidates,
      s.loops_deferred,
      s.solves);
  std::printf(
      "update per scan: median %.2f ms, 99th percentile %.1f ms, max %.1f ms; final "
      "solve %.1f ms\n",
      median_ms,
      p99_ms,
      max_ms,
      1e3 * run.finish_s);
  std::printf(
      "speed: %.1f s of log in %.2f s of CPU: %.1fx real time\n", run.log_s, run.cpu_s, rtf);
  std::printf("map: %s\n", map.BriefReport().c_str());
  std::printf("wall time: %.2f s (read %.2f s, slam %.2f s, outputs %.2f s)\n",
              phase_s[0] + phase_s[1] + phase_s[2],
              phase_s[0],
              phase_s[1],
              phase_s[2]);
  std::printf("wrote %strajectory.tum, map.pgm, map.yaml, map.png\n", dir.c_str());
}

est::LaserSlam::Options SlamOptions(const SlamArgs& args) {
  est::LaserSlam::Options o;
  o.keyframe_min_distance_m = args.keyframe_distance_m;
  o.keyframe_min_angle_rad = args.keyframe_angle_rad;
  o.revisit_radius_m = args.revisit_radius_m;
  std::string why;
  if (!o.IsValid(&why)) throw InputError("bcm slam: " + why);
  return o;
}

// The occupancy map of `scans` at `poses`, written to the output folder as
// map.pgm + map.yaml (ROS map_server) and map.png.
est::OccupancyGridSummary WriteMaps(const std::vector<est::LaserScan>& scans,
                                    const std::vector<est::Pose2>& poses,
                                    const SlamArgs& args) {
  est::OccupancyGrid::Options grid_options;
  grid_options.resolution_m = args.resolution_m;
  est::OccupancyGrid grid(grid_options);
  const est::OccupancyGridSummary summary = grid.Build(scans, poses);
  const std::string dir = args.out + "/";
  est::WriteRosMap(grid, dir + "map.pgm", dir + "map.yaml");
  WritePng(est::RenderMap(grid), dir + "map.png");
  return summary;
}

struct LocalizationCounts {
  std::size_t tracked = 0, relocalized = 0, refused = 0;
  std::vector<std::string> reasons;  // the first refusals
  std::vector<double> update_s;
  double cpu_s = 0.0, log_s = 0.0, wall_s = 0.0, read_s = 0.0;
};

void PrintLocalizationSummary(const SlamArgs& args,
                              const SlamInput& in,
                              const est::SlamMap& map,
                              const LocalizationCounts& c,
                              const est::OccupancyGridSummary& grid,
                              bool wrote_trajectory) {
  const std::string dir = args.out + "/";
  const double log_s = c.log_s;
  const double rtf = c.cpu_s > 0.0 ? log_s / c.cpu_s : 0.0;
  if (args.json) {
    nlohmann::json j;
    j["log"] = args.log;
    j["map"] = args.load_map;
    j["mode"] = "localization";
    j["scans"] = in.scans.size();
    j["tracked"] = c.tracked;
    j["relocalized"] = c.relocalized;
    j["refused"] = c.refused;
    j["refusals"] = c.reasons;
    j["update_ms_median"] = 1e3 * Percentile(c.update_s, 0.5);
    j["update_ms_p99"] = 1e3 * Percentile(c.update_s, 0.99);
    j["slam_c.cpu_s"] = c.cpu_s;
    j["real_time_factor"] = rtf;
    j["wall_s"] = c.wall_s;
    j["read_s"] = c.read_s;
    std::cout << j.dump() << "\n";
  } else {
    PrintLogLines(args, in);
    std::printf(
        "localisation in %s (%zu keyframes, not changed): %zu scans, %zu tracked, %zu "
        "relocalised, %zu refused\n",
        args.load_map.c_str(),
        map.keyframes.size(),
        in.scans.size(),
        c.tracked,
        c.relocalized,
        c.refused);
    for (const std::string& r : c.reasons) std::printf("  refused %s\n", r.c_str());
    std::printf("update per scan: median %.2f ms, 99th percentile %.1f ms\n",
                1e3 * Percentile(c.update_s, 0.5),
                1e3 * Percentile(c.update_s, 0.99));
    std::printf("speed: %.1f s of log in %.2f s of CPU: %.1fx real time\n", log_s, c.cpu_s, rtf);
    std::printf("map: %s\n", grid.BriefReport().c_str());
    std::printf("wrote %s%smap.pgm, map.yaml, map.png\n",
                dir.c_str(),
                wrote_trajectory ? "trajectory.tum, " : "");
  }
}

// Localisation in a saved map (--load-map): each scan tracked from the
// last pose and the odometry step, relocalised globally when there is no
// pose yet or tracking fails; the map is not changed. The trajectory has
// the localised scans; the maps are the loaded map's.
int RunLocalization(const SlamArgs& args, const SlamInput& in, Clock::time_point t0) {
  const est::SlamMap map = est::LoadSlamMap(args.load_map);
  est::CheckScanFitsMap(map, in.scans.front().scan, "'" + args.log + "' scan 0");
  const est::Relocalizer relocalizer(map);
  const auto t_read = Clock::now();
  std::size_t tracked = 0, relocalized = 0, refused = 0;
  std::vector<std::string> reasons;  // the first refusals
  std::vector<double> t_s, update_s;
  std::vector<est::Pose2> T_world_base;
  const est::Pose2 T_laser_base = in.T_base_laser.inverse();
  std::optional<est::Pose2> last;
  const double cpu0 = CpuSeconds();
  ProgressLine progress_line;
  for (std::size_t i = 0; i < in.scans.size(); ++i) {
    const est::SlamScan& s = in.scans[i];
    const auto before = Clock::now();
    std::optional<est::Pose2> pose;
    if (last) {
      const bool step = i > 0 && s.has_odometry && in.scans[i - 1].has_odometry;
      const est::Pose2 guess =
          step ? *last * in.scans[i - 1].T_odom_base.between(s.T_odom_base) : *last;
      const est::LocalizationResult r = relocalizer.Track(s.scan, guess);
      if (r.ok) {
        pose = r.T_world_scan;
        ++tracked;
      }
    }
    if (!pose) {
      const est::RelocalizationResult r = relocalizer.Relocalize(s.scan);
      if (r.ok) {
        pose = r.T_world_scan;
        ++relocalized;
      } else {
        ++refused;
        if (reasons.size() < 3) reasons.push_back("scan " + std::to_string(i) + ": " + r.reason);
      }
    }
    update_s.push_back(Seconds(before, Clock::now()));
    last = pose;
    if (pose) {
      t_s.push_back(s.scan.t);
      T_world_base.push_back(*pose * T_laser_base);
    }
    progress_line(i + 1, in.scans.size(), s.scan.t - in.scans.front().scan.t);
  }
  const double cpu_s = CpuSeconds() - cpu0;
  const std::string dir = args.out + "/";
  if (!t_s.empty()) evaluation::WriteTumTrajectory(dir + "trajectory.tum", t_s, T_world_base);
  std::vector<est::LaserScan> scans;
  std::vector<est::Pose2> poses;
  for (const est::SlamMapKeyframe& k : map.keyframes) {
    scans.push_back(k.scan);
    poses.push_back(k.T_world_scan);
  }
  const est::OccupancyGridSummary grid_summary = WriteMaps(scans, poses, args);
  LocalizationCounts counts{tracked, relocalized, refused, reasons, update_s, cpu_s};
  counts.log_s = in.scans.back().scan.t - in.scans.front().scan.t;
  counts.wall_s = Seconds(t0, Clock::now());
  counts.read_s = Seconds(t0, t_read);
  PrintLocalizationSummary(args, in, map, counts, grid_summary, !t_s.empty());
  return 0;
}

int RunSlam(const SlamArgs& args) {
  const auto t0 = Clock::now();
  RequireRegularFile(args.log, "SLAM log");
  if (!(args.resolution_m > 0.0) || !std::isfinite(args.resolution_m)) {
    throw InputError("--resolution " + std::to_string(args.resolution_m) + " must be > 0 (m)");
  }
  if (args.odometry != "log" && args.odometry != "none") {
    throw InputError("--odometry '" + args.odometry + "' must be 'log' or 'none'");
  }
  const est::LaserSlam::Options options = SlamOptions(args);
  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  if (!std::filesystem::is_directory(args.out)) {
    throw InputError("--out '" + args.out + "' is not a directory and cannot be created" +
                     (ec ? ": " + ec.message() : std::string()));
  }
  SlamInput in = ReadSlamInput(args.log);
  if (args.odometry == "none") {
    for (est::SlamScan& s : in.scans) s.has_odometry = false;
    if (in.format != "leg-tracker-scans") in.sensors += " (odometry ignored: --odometry none)";
  }
  const auto t_read = Clock::now();
  if (!args.load_map.empty()) return RunLocalization(args, in, t0);
  std::string timing;
  const SlamRun run = RunOnline(
      in, options, args.timing.empty() ? nullptr : &timing, args.save_map.empty() ? "" : args.log);
  if (!args.timing.empty()) WriteFileAtomically(args.timing, timing);
  if (!args.save_map.empty()) est::SaveSlamMap(run.map, args.save_map);
  const auto t_slam = Clock::now();

  std::vector<double> t_s;
  std::vector<est::Pose2> T_world_base;
  std::vector<est::LaserScan> scans;
  const est::Pose2 T_laser_base = in.T_base_laser.inverse();
  for (std::size_t i = 0; i < in.scans.size(); ++i) {
    t_s.push_back(in.scans[i].scan.t);
    T_world_base.push_back(run.result.T_world_scan[i] * T_laser_base);
    scans.push_back(in.scans[i].scan);
  }
  const std::string dir = args.out + "/";
  evaluation::WriteTumTrajectory(dir + "trajectory.tum", t_s, T_world_base);
  const est::OccupancyGridSummary map = WriteMaps(scans, run.result.T_world_scan, args);
  const auto t_end = Clock::now();
  PrintSlamSummary(
      args, in, run, map, {Seconds(t0, t_read), Seconds(t_read, t_slam), Seconds(t_slam, t_end)});
  return 0;
}

// ATE of a TUM trajectory against the truth records of a project log
// (`bcm simulate`), pose by pose at the same time (within 1 ms).
int RunEvalSlamTruth(const evaluation::TumTrajectory& traj,
                     const std::string& truth_path,
                     bool json) {
  const est::Log log = est::ReadLog(truth_path);
  std::vector<std::pair<double, est::Pose2>> truth;
  for (const est::LogRecord& r : log.records) {
    if (const auto* g = std::get_if<est::GroundTruthRecord>(&r))
      truth.emplace_back(g->t, g->T_map_base);
  }
  if (truth.empty()) throw ParseError(truth_path, 0, "", "no truth record in the log");
  std::sort(
      truth.begin(), truth.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<est::Pose2> reference, estimate;
  std::size_t unmatched = 0;
  for (std::size_t i = 0; i < traj.t_s.size(); ++i) {
    auto it = std::lower_bound(
        truth.begin(), truth.end(), traj.t_s[i] - 1e-3, [](const auto& a, double t) {
          return a.first < t;
        });
    if (it == truth.end() || std::abs(it->first - traj.t_s[i]) > 1e-3) {
      ++unmatched;
      continue;
    }
    reference.push_back(it->second);
    estimate.push_back(traj.T_world_base[i]);
  }
  if (reference.size() < 2) {
    throw InputError("'" + traj.path + "': fewer than 2 of its " + std::to_string(traj.t_s.size()) +
                     " poses have a truth record of '" + truth_path + "' within 1 ms");
  }
  const evaluation::AteResult ate = evaluation::AbsoluteTrajectoryError(reference, estimate);
  if (json) {
    nlohmann::json j;
    j["n"] = ate.n;
    j["unmatched"] = unmatched;
    j["ate_rmse_m"] = ate.rmse_m;
    j["ate_mean_m"] = ate.mean_m;
    j["ate_max_m"] = ate.max_m;
    j["ate_rot_rmse_deg"] = ate.rot_rmse_deg;
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%zu poses: ATE rmse %.4f m (mean %.4f, max %.4f), heading rmse %.3f deg\n",
                ate.n,
                ate.rmse_m,
                ate.mean_m,
                ate.max_m,
                ate.rot_rmse_deg);
    if (unmatched > 0) std::printf("%zu poses matched no truth record\n", unmatched);
  }
  return 0;
}

int RunEvalSlam(const std::string& trajectory_path,
                const std::string& relations_path,
                const std::string& reference_path,
                const std::string& truth_path,
                bool json) {
  if (relations_path.empty() + reference_path.empty() + truth_path.empty() != 2) {
    throw InputError("bcm eval slam: give exactly one of --relations, --reference and --truth");
  }
  const evaluation::TumTrajectory traj = evaluation::ReadTumTrajectory(trajectory_path);
  if (!truth_path.empty()) return RunEvalSlamTruth(traj, truth_path, json);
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
  auto args = std::make_shared<SlamArgs>();
  CLI::App* slam =
      app.add_subcommand("slam", "2D laser SLAM over a recorded log: trajectory.tum and maps");
  slam->add_option("--log",
                   args->log,
                   "the log, plain or gzip'd, its format told by its content (not its name; "
                   "docs/log-format.md): a CARMEN / Radish log (FLASER ranges and raw odometry), "
                   "the project log (JSON Lines) or a leg_tracker scans file (no odometry)")
      ->required();
  slam->add_option("--out", args->out, "output folder (created if missing)")->required();
  slam->add_option("--resolution", args->resolution_m, "map cell size (m)");
  slam->add_option("--odometry",
                   args->odometry,
                   "'log' (default) or 'none': ignore the log's odometry (laser only)");
  slam->add_option("--keyframe-distance",
                   args->keyframe_distance_m,
                   "travel that makes a scan a keyframe (m; 0, with --keyframe-angle 0 and "
                   "--revisit-radius 0: every scan)");
  slam->add_option(
      "--keyframe-angle", args->keyframe_angle_rad, "turn that makes a scan a keyframe (rad)");
  slam->add_option("--revisit-radius",
                   args->revisit_radius_m,
                   "reuse an older keyframe this near instead of adding one (m; 0 = off)");
  auto* save = slam->add_option(
      "--save-map", args->save_map, "save the map (keyframes, graph) to this file (docs/slam.md)");
  auto* load = slam->add_option("--load-map",
                                args->load_map,
                                "localise in this saved map instead of mapping (the map is not "
                                "changed; relocalised globally where tracking is lost)");
  save->excludes(load);
  slam->add_option("--timing",
                   args->timing,
                   "write a CSV with each scan's update time, keyframes and resident memory");
  slam->add_flag("--json", args->json, "print the summary as JSON");
  slam->callback([args, action] { *action = [args] { return RunSlam(*args); }; });

  struct EvalArgs {
    std::string trajectory, relations, reference, truth;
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
  auto* truth = eval_slam->add_option(
      "--truth", eval_args->truth, "project log whose truth records are the reference (ATE)");
  rel->excludes(ref);
  truth->excludes(rel);
  truth->excludes(ref);
  eval_slam->add_flag("--json", eval_args->json, "print the score as JSON");
  eval_slam->callback([eval_args, action] {
    *action = [eval_args] {
      return RunEvalSlam(eval_args->trajectory,
                         eval_args->relations,
                         eval_args->reference,
                         eval_args->truth,
                         eval_args->json);
    };
  });
}

}  // namespace bcm::tools
