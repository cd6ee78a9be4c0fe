// `bcm eval mot`: CLEAR-MOT, IDF1 and HOTA of people tracks against the
// ground truth in the ground plane (docs/mot-evaluation.md).
//
//   bcm eval mot --gt sim/people_gt.csv --tracks out/tracks.csv --json
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/evaluation/mot/mot_evaluation.h"
#include "bcm/evaluation/mot/track_csv.h"

#include "command.h"

namespace bcm::tools {
namespace {

namespace est = bcm::estimation;
using Clock = std::chrono::steady_clock;

struct MotArgs {
  std::string gt, tracks, motchallenge_out;
  std::string unmatched = "refuse";
  evaluation::MotEvaluationOptions options;
  bool json = false;
};

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

int RunEvalMot(const MotArgs& args) {
  evaluation::MotEvaluationOptions options = args.options;
  options.unmatched_track_times = evaluation::UnmatchedTrackTimesFromString(args.unmatched);
  ThrowIfInvalid(options, "bcm eval mot: ");
  const Clock::time_point t0 = Clock::now();
  const evaluation::TrackCsv gt = evaluation::ReadTrackCsv(args.gt);
  const evaluation::TrackCsv tracks = evaluation::ReadTrackCsv(args.tracks);
  if (gt.points.empty()) {
    throw InputError("'" + args.gt +
                     "': the ground truth has a header but no row: nothing to score "
                     "(MOTA, IDF1 and HOTA are undefined without ground-truth points)");
  }
  const Clock::time_point t_read = Clock::now();
  evaluation::MotMetrics m;
  try {
    m = evaluation::EvaluateMot(gt.points, tracks.points, options);
  } catch (const InputError& e) {
    throw InputError("'" + args.gt + "' against '" + args.tracks + "': " + e.what());
  }
  const Clock::time_point t_eval = Clock::now();
  if (!args.motchallenge_out.empty()) {
    evaluation::WriteMotChallengeCsv(
        args.motchallenge_out, tracks.points, args.options.time_tolerance_s);
  }
  if (args.json) {
    nlohmann::ordered_json j;
    j["mota"] = m.mota;
    j["motp_m"] = m.motp_m;
    j["idf1"] = m.idf1;
    j["hota"] = m.hota;
    j["id_switches"] = m.id_switches;
    j["gt_tracks"] = m.gt_tracks;
    j["deta"] = m.deta;
    j["assa"] = m.assa;
    j["loca"] = m.loca;
    j["idp"] = m.idp;
    j["idr"] = m.idr;
    j["idtp"] = m.idtp;
    j["matches"] = m.matches;
    j["fp"] = m.false_positives;
    j["fn"] = m.misses;
    j["fragmentations"] = m.fragmentations;
    j["mostly_tracked"] = m.mostly_tracked;
    j["partially_tracked"] = m.partially_tracked;
    j["mostly_lost"] = m.mostly_lost;
    j["gt_points"] = m.gt_points;
    j["hyp_points"] = m.hyp_points;
    j["hyp_tracks"] = m.hyp_tracks;
    j["ignored_hyp_points"] = m.ignored_hyp_points;
    j["hyp_only_frames"] = m.hyp_only_frames;
    j["frames"] = m.frames;
    j["unmatched_track_times"] = evaluation::ToString(options.unmatched_track_times);
    j["threshold_m"] = args.options.threshold_m;
    j["time_tolerance_s"] = args.options.time_tolerance_s;
    nlohmann::ordered_json alpha = nlohmann::ordered_json::array();
    for (int a = 0; a < evaluation::kHotaAlphaCount; ++a) {
      alpha.push_back({{"alpha", evaluation::HotaAlpha(a)},
                       {"hota", m.hota_alpha[a]},
                       {"deta", m.deta_alpha[a]},
                       {"assa", m.assa_alpha[a]},
                       {"loca", m.loca_alpha[a]}});
    }
    j["hota_per_alpha"] = alpha;
    j["read_s"] = Seconds(t0, t_read);
    j["eval_s"] = Seconds(t_read, t_eval);
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::printf("ground truth: %s (%zu points, %zu people, %zu frames)\n",
              args.gt.c_str(),
              m.gt_points,
              m.gt_tracks,
              m.frames);
  std::printf(
      "tracks:       %s (%zu points, %zu tracks", args.tracks.c_str(), m.hyp_points, m.hyp_tracks);
  if (m.ignored_hyp_points > 0) {
    std::printf("; %zu points near no ground-truth frame ignored", m.ignored_hyp_points);
  }
  if (m.hyp_only_frames > 0) {
    std::printf("; %zu frames without ground truth, their points false positives",
                m.hyp_only_frames);
  }
  std::printf(")\nthreshold %.3f m, time tolerance %.6g s\n\n",
              args.options.threshold_m,
              args.options.time_tolerance_s);
  std::printf("  %-22s %10s\n", "metric", "value");
  auto row = [](const char* name, double v) { std::printf("  %-22s %10.4f\n", name, v); };
  auto count = [](const char* name, std::size_t v) { std::printf("  %-22s %10zu\n", name, v); };
  row("MOTA", m.mota);
  row("MOTP (m)", m.motp_m);
  row("IDF1", m.idf1);
  row("IDP", m.idp);
  row("IDR", m.idr);
  row("HOTA", m.hota);
  row("DetA", m.deta);
  row("AssA", m.assa);
  row("LocA", m.loca);
  count("matches", m.matches);
  count("false positives", m.false_positives);
  count("misses", m.misses);
  count("ID switches", m.id_switches);
  count("fragmentations", m.fragmentations);
  count("mostly tracked", m.mostly_tracked);
  count("partially tracked", m.partially_tracked);
  count("mostly lost", m.mostly_lost);
  std::printf(
      "\nwall time: read %.3f s, evaluate %.3f s\n", Seconds(t0, t_read), Seconds(t_read, t_eval));
  if (!args.motchallenge_out.empty()) {
    std::printf("wrote %s\n", args.motchallenge_out.c_str());
  }
  return 0;
}

}  // namespace

void AddMotCommand(CLI::App& app, CommandAction* action) {
  CLI::App* eval = app.get_subcommand("eval");
  auto args = std::make_shared<MotArgs>();
  CLI::App* mot = eval->add_subcommand(
      "mot",
      "CLEAR-MOT, IDF1 and HOTA of people tracks in the ground plane (docs/mot-evaluation.md)");
  mot->add_option("--gt", args->gt, "ground truth CSV (t,id,x,y; map frame, m)")->required();
  mot->add_option("--tracks", args->tracks, "tracks CSV (header starting t,id,x,y)")->required();
  mot->add_option("--threshold", args->options.threshold_m, "match distance (m)")
      ->capture_default_str();
  mot->add_option("--time-tolerance",
                  args->options.time_tolerance_s,
                  "time stamps closer than this are one frame (s)")
      ->capture_default_str();
  mot->add_option("--unmatched-track-times",
                  args->unmatched,
                  "track rows at times with no ground-truth row: refuse (an error), ignore "
                  "(left out, counted), false-positives (frames without ground truth)")
      ->capture_default_str();
  mot->add_option("--motchallenge-out",
                  args->motchallenge_out,
                  "also write the tracks in the MOTChallenge text format to this file");
  mot->add_flag("--json", args->json, "print the metrics as JSON");
  mot->callback([args, action] { *action = [args] { return RunEvalMot(*args); }; });
}

}  // namespace bcm::tools
