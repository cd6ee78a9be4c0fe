// `bcm eval relocalization`: how well a scan is found in a saved laser map
// with no initial pose (relocalizer.h, docs/slam.md "Saved maps and
// relocalisation"). The laser SLAM runs on --map-log; each of --samples
// random scans is relocalised against the map made without it and its 5
// neighbours on each side and compared with its SLAM pose; the scans of
// each --other-log (another building) are relocalised against the whole map
// and should be refused.
//
//   bcm eval relocalization --map-log intel.log --samples 100 --seed 1
//       --other-log aces-corrected.log.gz --other-log freiburg-079-corrected.log.gz
//   (one line)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/slam/laser_slam.h"
#include "bcm/estimation/slam/relocalizer.h"
#include "bcm/estimation/slam/slam_map.h"
#include "bcm/evaluation/datasets/carmen_reader.h"

#include "command.h"
#include "percentile.h"

namespace bcm::tools {
namespace {

namespace est = bcm::estimation;
using Clock = std::chrono::steady_clock;

// A relocalised scan counts as found within these of its SLAM pose.
constexpr double kFoundM = 0.1;
constexpr double kFoundDeg = 2.0;
// Scans left out of the map on each side of the query.
constexpr std::size_t kNeighbours = 5;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

struct RelocalizationArgs {
  std::string map_log;
  std::vector<std::string> other_logs;
  std::string save_map;
  int samples = 100;
  unsigned seed = 1;
  bool json = false;
  est::Relocalizer::Options options;
};

evaluation::CarmenLog ReadCarmen(const std::string& path) {
  RequireRegularFile(path, "CARMEN log");
  evaluation::CarmenReader::Options o;
  o.allow_time_regressions = true;  // counted by the reader (Radish intel needs it)
  evaluation::CarmenLog log = evaluation::CarmenReader(o).Read(path);
  if (log.scans.empty()) throw ParseError(path, 0, "", "no FLASER scan in the log");
  return log;
}

// `count` distinct indices of [0, n), in random order.
std::vector<std::size_t> Sample(std::size_t n, std::size_t count, std::mt19937& rng) {
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(std::min(n, count));
  return all;
}

struct OwnScans {
  std::size_t samples = 0, found = 0, refused = 0, wrong = 0;  // wrong: accepted but off
  std::vector<double> error_m, error_deg;                      // accepted ones
  std::vector<double> build_s, relocalize_s;
  std::vector<std::string> misses;                // a line per refused or wrong scan
  nlohmann::json rows = nlohmann::json::array();  // per scan: index, ok, scores, errors
};

nlohmann::json Row(std::size_t i, const est::RelocalizationResult& r) {
  nlohmann::json peaks = nlohmann::json::array();
  for (const est::RelocalizationPeak& p : r.peaks) {
    peaks.push_back({{"pose", {p.T_world_scan.x(), p.T_world_scan.y(), p.T_world_scan.theta()}},
                     {"search_score", p.search_score},
                     {"score", p.score},
                     {"see_through", p.see_through},
                     {"unexpected", p.unexpected},
                     {"verified", p.verified}});
  }
  return {{"scan", i},
          {"peaks", peaks},
          {"ok", r.ok},
          {"score", r.score},
          {"search_score", r.search_score},
          {"second_score", r.second_score},
          {"second_search_score", r.second_search_score},
          {"candidates", r.candidates_scored},
          {"reason", r.reason}};
}

OwnScans RelocaliseOwnScans(const est::SlamMap& map,
                            const std::vector<std::size_t>& picks,
                            const est::Relocalizer::Options& options) {
  OwnScans out;
  for (const std::size_t i : picks) {
    const auto t0 = Clock::now();
    const est::Relocalizer relocalizer(
        est::SlamMapWithout(map, i < kNeighbours ? 0 : i - kNeighbours, i + kNeighbours), options);
    const auto t1 = Clock::now();
    const est::RelocalizationResult r = relocalizer.Relocalize(map.keyframes[i].scan);
    out.build_s.push_back(Seconds(t0, t1));
    out.relocalize_s.push_back(Seconds(t1, Clock::now()));
    ++out.samples;
    if (out.samples % 10 == 0) std::cerr << "relocalization: " << out.samples << " own scans\n";
    out.rows.push_back(Row(i, r));
    const est::Pose2& slam_pose = map.keyframes[i].T_world_scan;
    out.rows.back()["slam_pose"] = {slam_pose.x(), slam_pose.y(), slam_pose.theta()};
    if (!r.ok) {
      ++out.refused;
      out.misses.push_back("scan " + std::to_string(i) + ": " + r.BriefReport());
      continue;
    }
    const est::Pose2& truth = map.keyframes[i].T_world_scan;
    const double e_m = (r.T_world_scan.translation() - truth.translation()).norm();
    const double e_deg =
        std::abs(est::WrapAngle(r.T_world_scan.theta() - truth.theta())) * 180 / M_PI;
    out.error_m.push_back(e_m);
    out.error_deg.push_back(e_deg);
    out.rows.back()["error_m"] = e_m;
    out.rows.back()["error_deg"] = e_deg;
    if (e_m < kFoundM && e_deg < kFoundDeg) {
      ++out.found;
    } else {
      ++out.wrong;
      out.misses.push_back("scan " + std::to_string(i) + ": off by " + std::to_string(e_m) +
                           " m, " + std::to_string(e_deg) + " deg: " + r.BriefReport());
    }
  }
  return out;
}

struct OtherScans {
  std::string log;
  std::size_t samples = 0, refused = 0, geometry = 0;  // geometry: refused as another laser
  std::vector<double> relocalize_s;
  std::vector<std::string> accepted;  // a line per accepted scan
  nlohmann::json rows = nlohmann::json::array();
};

OtherScans RelocaliseOtherScans(const est::Relocalizer& relocalizer,
                                const std::string& path,
                                std::size_t samples,
                                std::mt19937& rng) {
  OtherScans out;
  out.log = path;
  const evaluation::CarmenLog log = ReadCarmen(path);
  for (const std::size_t i : Sample(log.scans.size(), samples, rng)) {
    const auto t0 = Clock::now();
    const est::RelocalizationResult r = relocalizer.Relocalize(log.scans[i].scan);
    out.relocalize_s.push_back(Seconds(t0, Clock::now()));
    ++out.samples;
    if (out.samples % 10 == 0) {
      std::cerr << "relocalization: " << out.samples << " scans of " << path << "\n";
    }
    out.rows.push_back(Row(i, r));
    if (r.ok) {
      out.accepted.push_back("scan " + std::to_string(i) + ": " + r.BriefReport());
    } else {
      ++out.refused;
      if (r.reason.find("does not fit the map") != std::string::npos) ++out.geometry;
    }
  }
  return out;
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

nlohmann::json Json(const OwnScans& own, const std::vector<OtherScans>& others, double slam_s) {
  nlohmann::json j;
  j["slam_s"] = slam_s;
  j["samples"] = own.samples;
  j["found"] = own.found;
  j["refused"] = own.refused;
  j["wrong"] = own.wrong;
  j["found_fraction"] = own.samples ? double(own.found) / own.samples : 0.0;
  for (double p : {50.0, 90.0, 95.0, 100.0}) {
    const std::string key = "p" + std::to_string(static_cast<int>(p));
    j["error_m"][key] = Percentile(own.error_m, p / 100.0);
    j["error_deg"][key] = Percentile(own.error_deg, p / 100.0);
  }
  j["build_s_mean"] = Mean(own.build_s);
  j["relocalize_s_mean"] = Mean(own.relocalize_s);
  j["relocalize_s_p95"] = Percentile(own.relocalize_s, 0.95);
  j["scans"] = own.rows;
  for (const OtherScans& o : others) {
    j["other"].push_back({{"log", o.log},
                          {"samples", o.samples},
                          {"refused", o.refused},
                          {"refused_geometry", o.geometry},
                          {"refused_fraction", o.samples ? double(o.refused) / o.samples : 0.0},
                          {"relocalize_s_mean", Mean(o.relocalize_s)},
                          {"scans", o.rows}});
  }
  return j;
}

void PrintText(const RelocalizationArgs& args,
               const OwnScans& own,
               const std::vector<OtherScans>& others,
               double slam_s,
               const est::Relocalizer::Summary& map) {
  std::printf(
      "map: %s, SLAM %.2f s; %s\n", args.map_log.c_str(), slam_s, map.BriefReport().c_str());
  std::printf(
      "own scans (map without each and its %zu neighbours each side), %zu samples, seed %u:\n",
      kNeighbours,
      own.samples,
      args.seed);
  std::printf("  localised within %.2f m / %.1f deg: %zu (%.1f %%); refused %zu; wrong %zu\n",
              kFoundM,
              kFoundDeg,
              own.found,
              own.samples ? 100.0 * own.found / own.samples : 0.0,
              own.refused,
              own.wrong);
  std::printf("  error of the accepted (m):   p50 %.4f  p90 %.4f  p95 %.4f  max %.4f\n",
              Percentile(own.error_m, 0.5),
              Percentile(own.error_m, 0.9),
              Percentile(own.error_m, 0.95),
              Percentile(own.error_m, 1.0));
  std::printf("  error of the accepted (deg): p50 %.3f  p90 %.3f  p95 %.3f  max %.3f\n",
              Percentile(own.error_deg, 0.5),
              Percentile(own.error_deg, 0.9),
              Percentile(own.error_deg, 0.95),
              Percentile(own.error_deg, 1.0));
  std::printf("  time per relocalisation: mean %.3f s, p95 %.3f s (map build mean %.3f s)\n",
              Mean(own.relocalize_s),
              Percentile(own.relocalize_s, 0.95),
              Mean(own.build_s));
  for (const std::string& line : own.misses) std::printf("    %s\n", line.c_str());
  for (const OtherScans& o : others) {
    std::printf(
        "other log %s: %zu samples, refused %zu (%.1f %%; %zu as another laser), mean %.3f s\n",
        o.log.c_str(),
        o.samples,
        o.refused,
        o.samples ? 100.0 * o.refused / o.samples : 0.0,
        o.geometry,
        Mean(o.relocalize_s));
    for (const std::string& line : o.accepted) std::printf("    accepted %s\n", line.c_str());
  }
}

int RunEvalRelocalization(const RelocalizationArgs& args) {
  if (args.samples < 1) {
    throw InputError("--samples " + std::to_string(args.samples) + " must be >= 1");
  }
  ThrowIfInvalid(args.options, "bcm eval relocalization: ");  // before the SLAM run
  const evaluation::CarmenLog log = ReadCarmen(args.map_log);
  for (const std::string& other : args.other_logs) RequireRegularFile(other, "CARMEN log");
  std::vector<est::SlamScan> input;
  std::vector<est::LaserScan> scans;
  for (const auto& s : log.scans) {
    input.push_back({s.scan, s.T_odom_base});  // only ranges and raw odometry enter SLAM
    scans.push_back(s.scan);
  }
  const auto t0 = Clock::now();
  const est::LaserSlamResult slam = est::LaserSlam().Run(input);
  const double slam_s = Seconds(t0, Clock::now());
  const est::SlamMap map = est::MakeSlamMap(scans, slam.T_world_scan, args.map_log);
  if (!args.save_map.empty()) est::SaveSlamMap(map, args.save_map);

  std::mt19937 rng(args.seed);
  const est::Relocalizer::Options& options = args.options;
  const OwnScans own = RelocaliseOwnScans(
      map, Sample(scans.size(), static_cast<std::size_t>(args.samples), rng), options);
  const est::Relocalizer whole(map, options);
  std::vector<OtherScans> others;
  for (const std::string& other : args.other_logs) {
    others.push_back(
        RelocaliseOtherScans(whole, other, static_cast<std::size_t>(args.samples), rng));
  }
  if (args.json) {
    std::cout << Json(own, others, slam_s).dump() << "\n";
  } else {
    PrintText(args, own, others, slam_s, whole.summary());
  }
  return 0;
}

}  // namespace

void AddRelocalizationCommand(CLI::App& app, CommandAction* action) {
  CLI::App* eval = app.get_subcommand("eval");
  auto args = std::make_shared<RelocalizationArgs>();
  CLI::App* reloc = eval->add_subcommand(
      "relocalization",
      "relocalise random scans of a log in its own SLAM map, and scans of other logs "
      "(docs/slam.md)");
  reloc->add_option("--map-log", args->map_log, "CARMEN log to map (laser SLAM)")->required();
  reloc->add_option("--samples", args->samples, "random scans per log")->capture_default_str();
  reloc->add_option("--seed", args->seed, "random seed")->capture_default_str();
  reloc->add_option("--other-log",
                    args->other_logs,
                    "CARMEN log of another place whose scans should be refused (repeatable)");
  reloc->add_option("--save-map", args->save_map, "also save the SLAM map to this file");
  // The relocaliser's options that decide its figures (relocalizer.h).
  est::Relocalizer::Options& o = args->options;
  const auto option = [reloc](const char* flag, auto& value, const char* field) {
    reloc->add_option(flag, value, std::string("Relocalizer::Options::") + field)
        ->capture_default_str();
  };
  option("--min-score", o.min_score, "min_score");
  option("--min-search-score", o.min_search_score, "min_search_score");
  option("--peaks", o.peaks, "peaks");
  option("--ambiguity-ratio", o.ambiguity_ratio, "ambiguity_ratio");
  option("--floor-ratio", o.second_peak_floor_ratio, "second_peak_floor_ratio");
  option("--search-resolution", o.search_resolution_m, "search_resolution_m");
  option("--search-sigma", o.search_sigma_m, "search_sigma_m");
  option("--search-voxel", o.search_voxel_m, "search_voxel_m");
  option("--step-range", o.angular_step_range_m, "angular_step_range_m");
  option("--depth", o.branch_and_bound_depth, "branch_and_bound_depth");
  option("--sigma", o.sigma_m, "sigma_m");
  option("--free-space-resolution", o.free_space_resolution_m, "free_space_resolution_m");
  option("--free-space-margin", o.free_space_margin_m, "free_space_margin_m");
  option("--see-through-weight", o.see_through_weight, "see_through_weight");
  option("--unexpected-weight", o.unexpected_weight, "unexpected_weight");
  reloc->add_flag("--json", args->json, "print the figures as JSON");
  reloc->callback([args, action] { *action = [args] { return RunEvalRelocalization(*args); }; });
}

}  // namespace bcm::tools
