// `bcm smooth`: SLAMMOT over a project log (docs/slammot.md): the robot
// trajectory, the people tracks and the static map, online (fixed-lag) or
// batch, with the factor-graph smoother or the Kalman baseline. With
// --profile FILE, the cost of every scan step over the log (wall and CPU
// time of its Slammot::Add, the process's resident memory after it) is
// written as CSV, and summarised per bin in summary.json.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/image.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"
#include "bcm/core/progress.h"
#include "bcm/estimation/log/log.h"
#include "bcm/estimation/slam/occupancy_grid.h"
#include "bcm/estimation/slam/ros_map.h"
#include "bcm/estimation/slam/slam_map.h"
#include "bcm/estimation/slammot/slammot.h"
#include "bcm/evaluation/datasets/log_formats.h"
#include "bcm/evaluation/mot/track_csv.h"
#include "bcm/evaluation/slam/trajectory_io.h"

#include "command.h"

namespace bcm::tools {
namespace {

namespace est = bcm::estimation;
using Clock = std::chrono::steady_clock;

struct SmoothArgs {
  std::string log, out, mode = "online", tracker = "graph", solver = "builtin";
  bool no_people = false;
  bool json = false;
  double window_s = 3.0;
  std::string profile;                          // --profile: per-step CSV path ("" = none)
  double profile_bin_s = 60.0;                  // --profile-bin: summary.json bin width (s)
  est::TrackManager::Options tracking;          // --confirm-hits, --confirmed-max-coast, ...
  std::string assignment = "gate-cost";         // tracking.assignment
  std::string map_covariance = "cost-hessian";  // mapper.matcher.covariance
  std::string static_map = "pose-graph";        // static_map
  std::string save_map;                         // --save-map: SlamMap file ("" = none)
};

// One scan step of the profile.
struct ProfileRow {
  double t = 0.0;
  double wall_ms = 0.0;
  double cpu_ms = 0.0;
  double rss_mb = 0.0;
  std::size_t static_voxels = 0;
  std::size_t voxels = 0;
  std::size_t track_rows = 0;
  double outputs_mb = 0.0;  // what Slammot keeps for the outputs (see OutputsMb)
};

// The memory Slammot holds for the files written at the end, which grows
// with the log by design: the track rows (tracks.csv), the robot poses
// (trajectory.tum) and the static returns of every scan (the map). Their
// vectors' contents, not the allocator's overhead; the rest of the
// resident memory is the estimator's (map, window, tracks).
double OutputsMb(const est::Slammot& slammot) {
  const auto& scans = slammot.static_scans();
  const double per_scan =
      scans.empty() ? 0.0
                    : static_cast<double>(sizeof(est::LaserScan) +
                                          scans.back().ranges_m.capacity() * sizeof(double));
  const double bytes = static_cast<double>(slammot.tracks().capacity() * sizeof(est::TrackState)) +
                       static_cast<double>(slammot.robot_poses().capacity() * sizeof(est::Pose2) +
                                           slammot.robot_times().capacity() * sizeof(double)) +
                       per_scan * static_cast<double>(scans.capacity());
  return bytes / (1024.0 * 1024.0);
}

// The process's CPU time (s): the steps run on this one thread, the
// process clock also counts any Ceres or library thread.
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Resident set size (MB) from /proc/self/statm (its second field, in
// pages); 0 where /proc is not there.
double ResidentMb() {
  std::ifstream statm("/proc/self/statm");
  long size_pages = 0, resident_pages = 0;
  if (!(statm >> size_pages >> resident_pages)) return 0.0;
  return static_cast<double>(resident_pages) * static_cast<double>(sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The profile per bin of bin_s seconds of log time (from the first scan):
// steps, step wall and CPU time (median, max), resident memory (min, max).
nlohmann::json ProfileBins(const std::vector<ProfileRow>& rows, double bin_s) {
  nlohmann::json bins = nlohmann::json::array();
  if (rows.empty()) return bins;
  const double t0 = rows.front().t;
  std::size_t i = 0;
  while (i < rows.size()) {
    const auto bin = static_cast<long>(std::floor((rows[i].t - t0) / bin_s));
    std::vector<double> wall, cpu;
    double rss_min = rows[i].rss_mb, rss_max = rows[i].rss_mb;
    double rest_max = rows[i].rss_mb - rows[i].outputs_mb;
    std::size_t last = i;
    for (; i < rows.size() && static_cast<long>(std::floor((rows[i].t - t0) / bin_s)) == bin; ++i) {
      wall.push_back(rows[i].wall_ms);
      cpu.push_back(rows[i].cpu_ms);
      rss_min = std::min(rss_min, rows[i].rss_mb);
      rss_max = std::max(rss_max, rows[i].rss_mb);
      rest_max = std::max(rest_max, rows[i].rss_mb - rows[i].outputs_mb);
      last = i;
    }
    nlohmann::json b;
    b["t_start_s"] = t0 + static_cast<double>(bin) * bin_s;
    b["steps"] = wall.size();
    b["step_ms_median"] = Median(wall);
    b["step_ms_max"] = *std::max_element(wall.begin(), wall.end());
    b["cpu_ms_median"] = Median(cpu);
    b["cpu_ms_max"] = *std::max_element(cpu.begin(), cpu.end());
    b["rss_mb_min"] = rss_min;
    b["rss_mb_max"] = rss_max;
    b["outputs_mb"] = rows[last].outputs_mb;
    b["rss_less_outputs_mb_max"] = rest_max;
    b["static_voxels"] = rows[last].static_voxels;
    bins.push_back(b);
  }
  return bins;
}

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The value of a flag that names one of two choices, or InputError
// "--flag 'value': must be a or b".
template <typename E>
E Choice(const std::string& flag,
         const std::string& value,
         const char* a,
         E a_value,
         const char* b,
         E b_value) {
  if (value == a) return a_value;
  if (value == b) return b_value;
  throw InputError(flag + " '" + value + "': must be " + a + " or " + b);
}

// The SLAMMOT options the flags choose; InputError naming the flag for a
// bad choice or value.
est::Slammot::Options SmoothOptions(const SmoothArgs& a) {
  est::Slammot::Options options;
  using Mode = est::Slammot::Options::Mode;
  using Tracker = est::Slammot::Options::Tracker;
  using Solver = est::SlammotSmoother::Options::Solver;
  using Assignment = est::TrackManager::Options::Assignment;
  options.mode = Choice("--mode", a.mode, "online", Mode::kOnline, "batch", Mode::kBatch);
  options.tracker =
      Choice("--tracker", a.tracker, "graph", Tracker::kFactorGraph, "kalman", Tracker::kKalman);
  options.smoother.solver =
      Choice("--solver", a.solver, "builtin", Solver::kBuiltin, "ceres", Solver::kCeres);
  if (!(a.window_s > 0.0)) {
    throw InputError("--window " + std::to_string(a.window_s) + ": must be > 0 (s)");
  }
  if (!(a.profile_bin_s > 0.0) || !std::isfinite(a.profile_bin_s)) {
    std::ostringstream why;
    why << "--profile-bin " << a.profile_bin_s << ": must be finite and > 0 (s)";
    throw InputError(why.str());
  }
  options.smoother.window_s = a.window_s;
  options.track_people = !a.no_people;
  using StaticMap = est::Slammot::Options::StaticMap;
  options.static_map = Choice("--static-map",
                              a.static_map,
                              "pose-graph",
                              StaticMap::kPoseGraph,
                              "voxel",
                              StaticMap::kVoxelMap);
  if (!a.save_map.empty() && options.static_map != StaticMap::kPoseGraph) {
    throw InputError("--save-map needs --static-map pose-graph (the voxel map is not saved)");
  }
  options.tracking = a.tracking;
  options.mapper.matcher.covariance = Choice("--map-covariance",
                                             a.map_covariance,
                                             "cost-hessian",
                                             est::ScanCovariance::kCostHessian,
                                             "point-to-line",
                                             est::ScanCovariance::kPointToLine);
  options.tracking.assignment = Choice("--assignment",
                                       a.assignment,
                                       "gate-cost",
                                       Assignment::kGateCost,
                                       "most-pairs",
                                       Assignment::kMostPairs);
  ThrowIfInvalid(options.tracking,
                 "track manager options (--confirm-hits, --confirmed-max-coast, "
                 "--max-gate-distance, --reacquire-gate): ");
  return options;
}

// The log's records, whatever its format (told by its content,
// evaluation/datasets/log_formats.h): a project log streamed from the file
// (one reader per pass), a CARMEN log or leg_tracker scans file converted
// into project records in memory. A recording without odometry (the
// leg_tracker scans) gets one odometry record at its first scan, the
// identity at rest: the sensor is held still, the scan matching alone
// moves it.
class SmoothSource {
 public:
  explicit SmoothSource(const std::string& path)
      : path_(path), format_(evaluation::DetectLogFormat(path)) {
    if (format_ == evaluation::LogFormat::kProject) {
      reader_.emplace(path);
      return;
    }
    converted_ = evaluation::ReadRecordedLog(path);
    auto& records = converted_.log.records;
    if (!converted_.has_odometry && !records.empty()) {
      held_still_ = true;
      est::OdometryRecord still;
      still.t = est::RecordTime(records.front());
      records.insert(records.begin(), still);
    }
  }
  evaluation::LogFormat format() const { return format_; }
  bool held_still() const { return held_still_; }
  const std::string& read_report() const { return converted_.read_report; }
  const est::LogHeader& header() const {
    return reader_ ? reader_->header() : converted_.log.header;
  }
  std::optional<est::LogRecord> Next() {
    if (reader_) return reader_->Next();
    if (next_ >= converted_.log.records.size()) return std::nullopt;
    return converted_.log.records[next_++];
  }
  // Back to the first record (a new reader for a project log).
  void Rewind() {
    if (reader_) reader_.emplace(path_);
    next_ = 0;
  }

 private:
  std::string path_;
  evaluation::LogFormat format_;
  std::optional<est::LogReader> reader_;
  evaluation::ConvertedLog converted_;
  std::size_t next_ = 0;
  bool held_still_ = false;
};

// "laser, odometry; no camera": the sensors whose records the run used
// (from the SLAMMOT counts).
std::string SensorsUsed(const est::Slammot::Summary& s, bool held_still) {
  std::string used = s.scans > 0 ? "laser" : "";
  std::string missing;
  auto add = [](std::string* list, const std::string& item) {
    *list += (list->empty() ? "" : ", ") + item;
  };
  if (held_still) {
    add(&missing, "no odometry (sensor held still)");
  } else if (s.odometry > 0) {
    add(&used, "odometry");
  } else {
    add(&missing, "no odometry");
  }
  if (s.camera_frames > 0) {
    add(&used, "camera");
  } else {
    add(&missing, "no camera");
  }
  return missing.empty() ? used : used + "; " + missing;
}

// The map frame: the first ground-truth pose, if the log has one (a first
// pass), so that tracks and trajectory compare with the truth. On a
// terminal (not --json) the pass goes on to the log's end, for the
// progress line's time left.
struct FirstPass {
  std::string anchor = "origin";
  double t_first = 0.0, t_last = 0.0;
};

FirstPass ReadFirstPass(const SmoothArgs& a, SmoothSource* source, est::Slammot::Options* options) {
  FirstPass f;
  bool have_first = false;
  while (auto record = source->Next()) {
    f.t_last = est::RecordTime(*record);
    if (!have_first) f.t_first = f.t_last, have_first = true;
    if (const auto* g = std::get_if<est::GroundTruthRecord>(&*record)) {
      if (f.anchor == "origin") {
        options->initial_pose = g->T_map_base;
        f.anchor = "first ground-truth pose";
      }
      if (!ProgressLine::StderrIsTerminal() || a.json) break;
    }
  }
  source->Rewind();
  return f;
}

// The summary as text, from its JSON (j) and the SLAMMOT and map reports.
void PrintSmoothText(const nlohmann::json& j,
                     const std::string& slammot_report,
                     const std::optional<est::OccupancyGridSummary>& map,
                     const std::string& dir) {
  std::printf("log: %s (%s); sensors: %s\n",
              j["log"].get<std::string>().c_str(),
              j["format"].get<std::string>().c_str(),
              j["sensors"].get<std::string>().c_str());
  if (j.contains("read")) std::printf("read: %s\n", j["read"].get<std::string>().c_str());
  std::printf("%s\n", slammot_report.c_str());
  if (map) std::printf("map: %s\n", map->BriefReport().c_str());
  if (j.contains("robot_ate_m")) {
    std::printf("robot ATE vs ground truth: %.3f m rmse (max %.3f m)\n",
                j["robot_ate_m"].get<double>(),
                j["robot_ate_max_m"].get<double>());
  }
  std::printf("%zu people, %zu track rows; step median %.2f ms, max %.1f ms; %.2f s wall\n",
              j["tracks"].get<std::size_t>(),
              j["track_rows"].get<std::size_t>(),
              j["step_ms_median"].get<double>(),
              j["step_ms_max"].get<double>(),
              j["wall_s"].get<double>());
  std::printf("wrote %strajectory.tum, tracks.csv, map.pgm, map.yaml, map.png, summary.json\n",
              dir.c_str());
}

int RunSmooth(const SmoothArgs& a) {
  const auto t0 = Clock::now();
  RequireRegularFile(a.log, "log");
  est::Slammot::Options options = SmoothOptions(a);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (!std::filesystem::is_directory(a.out)) {
    throw InputError("--out '" + a.out + "' is not a directory and cannot be created" +
                     (ec ? ": " + ec.message() : std::string()));
  }
  // The profile may go into --out (just created).
  if (!a.profile.empty()) {
    const std::filesystem::path parent = std::filesystem::path(a.profile).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent)) {
      throw InputError("--profile '" + a.profile + "': the folder '" + parent.string() +
                       "' does not exist");
    }
  }

  // The map frame: the first ground-truth pose, if the log has one (a
  // first pass), so that tracks and trajectory compare with the truth.
  ProgressLine progress("smooth", ProgressLine::StderrIsTerminal() && !a.json);
  SmoothSource reader(a.log);
  const FirstPass first = ReadFirstPass(a, &reader, &options);
  const std::string anchor = first.anchor;
  const double t_first = first.t_first, t_last = first.t_last;
  est::Slammot slammot(reader.header(), options);
  // Ground truth, if the log has it: the robot's true pose per time.
  std::map<double, est::Pose2> truth;
  const bool profiling = !a.profile.empty();
  std::vector<ProfileRow> profile;
  while (auto record = reader.Next()) {
    progress.Update(est::RecordTime(*record) - t_first, t_last - t_first);
    if (const auto* g = std::get_if<est::GroundTruthRecord>(&*record)) truth[g->t] = g->T_map_base;
    const auto* scan = std::get_if<est::ScanRecord>(&*record);
    if (!profiling || scan == nullptr) {
      slammot.Add(*record);
      continue;
    }
    const auto w0 = Clock::now();
    const double c0 = ProcessCpuSeconds();
    slammot.Add(*record);
    const double c1 = ProcessCpuSeconds();
    const auto w1 = Clock::now();
    ProfileRow row;
    row.t = scan->scan.t;
    row.wall_ms = 1e3 * Seconds(w0, w1);
    row.cpu_ms = 1e3 * (c1 - c0);
    row.rss_mb = ResidentMb();
    row.static_voxels = slammot.mapper().summary().static_voxels;
    row.voxels = slammot.mapper().summary().voxels;
    row.track_rows = slammot.tracks().size();
    row.outputs_mb = OutputsMb(slammot);
    profile.push_back(row);
  }
  const auto t_finish = Clock::now();
  const double cpu_finish = ProcessCpuSeconds();
  progress.Finish();
  slammot.Finish();
  const double finish_cpu_s = ProcessCpuSeconds() - cpu_finish;
  const auto t_run = Clock::now();
  if (profiling) {
    std::ostringstream csv;
    csv << "t,step_ms,step_cpu_ms,rss_mb,outputs_mb,static_voxels,voxels,track_rows\n";
    for (const ProfileRow& r : profile) {
      csv << r.t << ',' << r.wall_ms << ',' << r.cpu_ms << ',' << r.rss_mb << ',' << r.outputs_mb
          << ',' << r.static_voxels << ',' << r.voxels << ',' << r.track_rows << '\n';
    }
    WriteFileAtomically(a.profile, csv.str());
  }

  if (!a.save_map.empty()) est::SaveSlamMap(slammot.ExportMap(a.log), a.save_map);
  const std::string dir = a.out + "/";
  const auto& times = slammot.robot_times();
  const auto& poses = slammot.robot_poses();
  evaluation::WriteTumTrajectory(dir + "trajectory.tum", times, poses);
  evaluation::WriteTracksCsv(dir + "tracks.csv", slammot.tracks());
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
  std::optional<evaluation::AteResult> ate;
  if (!truth.empty()) {
    std::vector<est::Pose2> ref, estimate;
    for (std::size_t i = 0; i < times.size(); ++i) {
      auto it = truth.lower_bound(times[i] - 1e-3);
      if (it != truth.end() && std::abs(it->first - times[i]) <= 1e-3) {
        ref.push_back(it->second);
        estimate.push_back(poses[i]);
      }
    }
    if (ref.size() >= 2) ate = evaluation::AbsoluteTrajectoryError(ref, estimate);
  }
  const auto t_end = Clock::now();

  const est::Slammot::Summary& s = slammot.summary();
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
  j["format"] = evaluation::ToString(reader.format());
  j["sensors"] = SensorsUsed(s, reader.held_still());
  if (reader.format() != evaluation::LogFormat::kProject) j["read"] = reader.read_report();
  j["mode"] = a.mode;
  j["tracker"] = a.tracker;
  j["window_s"] = a.window_s;
  j["solver"] = a.solver;
  j["map_frame"] = anchor;
  j["static_map"] = a.static_map;
  if (s.pose_graph) {
    j["keyframes"] = s.slam.keyframes;
    j["revisits"] = s.slam.revisits;
    j["loops_accepted"] = s.slam.loops_accepted;
    j["loops_degenerate"] = s.slam.loops_degenerate;
    j["solves"] = s.slam.solves;
  }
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
  j["finish_s"] = Seconds(t_finish, t_run);  // the batch solve (batch mode), else the flush
  j["finish_cpu_s"] = finish_cpu_s;
  j["wall_s"] = Seconds(t0, t_end);
  j["cpu_s"] = ProcessCpuSeconds();
  j["rss_mb_end"] = ResidentMb();
  if (profiling) {
    std::vector<double> wall, cpu;
    for (const ProfileRow& r : profile) {
      wall.push_back(r.wall_ms);
      cpu.push_back(r.cpu_ms);
    }
    nlohmann::json p;
    p["csv"] = a.profile;
    p["steps"] = profile.size();
    p["step_ms_median"] = Median(wall);
    p["step_ms_max"] = wall.empty() ? 0.0 : *std::max_element(wall.begin(), wall.end());
    p["cpu_ms_median"] = Median(cpu);
    p["cpu_ms_max"] = cpu.empty() ? 0.0 : *std::max_element(cpu.begin(), cpu.end());
    p["bin_s"] = a.profile_bin_s;
    p["bins"] = ProfileBins(profile, a.profile_bin_s);
    j["profile"] = p;
  }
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
  if (profiling) j["outputs"].push_back(a.profile);
  if (!a.save_map.empty()) j["outputs"].push_back(a.save_map);
  WriteFileAtomically(dir + "summary.json", j.dump(2) + "\n");
  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    PrintSmoothText(j, s.BriefReport(), map, dir);
  }
  return 0;
}

}  // namespace

void AddSmoothCommand(CLI::App& app, CommandAction* action) {
  auto args = std::make_shared<SmoothArgs>();
  CLI::App* cmd = app.add_subcommand(
      "smooth", "SLAMMOT over a recorded log: robot trajectory, people tracks, static map");
  cmd->add_option("--log",
                  args->log,
                  "the log, plain or gzip'd, its format told by its content (not its name; "
                  "docs/log-format.md): the project log (JSON Lines), a CARMEN / Radish log "
                  "(FLASER scans with their raw odometry; the reference pose is not read) or a "
                  "leg_tracker scans file (no odometry: the sensor is held still)")
      ->required();
  cmd->add_option("--out", args->out, "output folder (created if missing)")->required();
  cmd->add_option("--mode", args->mode, "online (fixed-lag) or batch")->capture_default_str();
  cmd->add_option("--tracker", args->tracker, "graph (SLAMMOT smoother) or kalman (baseline)")
      ->capture_default_str();
  cmd->add_option("--window", args->window_s, "fixed-lag window (s)")->capture_default_str();
  cmd->add_option("--solver",
                  args->solver,
                  "window solver: builtin (Levenberg-Marquardt on the window's normal equations) "
                  "or ceres (ceres::Solve, the reference)")
      ->capture_default_str();
  cmd->add_flag("--no-people", args->no_people, "SLAM only: no people in the graph");
  cmd->add_option("--static-map",
                  args->static_map,
                  "the map frame: pose-graph (the laser SLAM's keyframed pose graph, loop "
                  "closures; bcm slam's trajectory on a log without people) or voxel (the "
                  "tracking frame's voxel map alone, no loop closure)")
      ->capture_default_str();
  cmd->add_option("--save-map",
                  args->save_map,
                  "save the pose graph's map (keyframes, graph; map frame of the outputs) to this "
                  "file, for bcm slam --load-map (docs/slam.md)");
  // The track manager's life-cycle options most often tuned
  // (docs/tracking.md, TrackManager::Options); both trackers use them.
  est::TrackManager::Options& t = args->tracking;
  cmd->add_option("--confirm-hits", t.confirm_hits, "hits within 1 s that confirm a track")
      ->capture_default_str();
  cmd->add_option("--confirmed-max-coast",
                  t.confirmed_max_coast_s,
                  "a confirmed track dies when unseen longer (s)")
      ->capture_default_str();
  cmd->add_option("--max-gate-distance",
                  t.max_gate_distance_m,
                  "Euclidean cap of a track-detection match (m)")
      ->capture_default_str();
  cmd->add_option("--assignment",
                  args->assignment,
                  "gate-cost (least summed d^2, a miss costing the gate) or most-pairs")
      ->capture_default_str();
  cmd->add_option("--map-covariance",
                  args->map_covariance,
                  "covariance of the map matches: cost-hessian (the matcher's Laplace "
                  "approximation, fixed sigmas where it is not positive definite) or "
                  "point-to-line (docs/slam.md, \"The matcher's covariance\")")
      ->capture_default_str();
  cmd->add_option("--reacquire-gate",
                  t.reacquire_gate_m,
                  "Euclidean gate of the coasting tracks' re-acquisition stage (m; 0 = off)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print the summary as JSON");
  cmd->add_option("--profile",
                  args->profile,
                  "write per scan step t,step_ms,step_cpu_ms,rss_mb,outputs_mb,static_voxels,"
                  "voxels,track_rows to this CSV (and per-bin figures to summary.json)");
  cmd->add_option("--profile-bin", args->profile_bin_s, "profile bin in summary.json (s)")
      ->capture_default_str();
  cmd->callback([args, action] { *action = [args] { return RunSmooth(*args); }; });
}

}  // namespace bcm::tools
