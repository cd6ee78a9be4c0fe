// `bcm map render | query | eval`: the behavior cognitive map
// (cognition/README.md) — its figures over the occupancy map, one cell's
// posterior as JSON, and the exhibition experiment (map_experiment.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/cognition/map_render.h"
#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/slam/ros_map.h"
#include "bcm/evaluation/map/map_experiment.h"

#include "command.h"

namespace bcm::tools {
namespace {

using cognition::CognitiveMap;

struct MapArgs {
  std::string map, occupancy, out;
  double x = 0.0, y = 0.0, radius_m = 0.6;
  bool json = false;
  std::string builtin = "exhibition";
  std::uint64_t seed = 1;
  double minutes = 30.0;
  std::string save_map;
  evaluation::MapExperimentOptions experiment;
};

// The ROS map_server pair `bcm slam` writes (ros_map.h) as the renderer's
// background.
cognition::OccupancyBackground ReadOccupancyBackground(const std::string& yaml_path) {
  const estimation::RosMap map = estimation::ReadRosMap(yaml_path);
  cognition::OccupancyBackground g{
      map.origin_x_m, map.origin_y_m, map.resolution_m, map.width, map.height, map.occupied};
  g.Validate();
  return g;
}

int RunRender(const MapArgs& a) {
  RequireRegularFile(a.map, "map");
  const CognitiveMap map = CognitiveMap::Load(a.map);
  cognition::MapRenderer renderer;
  if (!a.occupancy.empty()) renderer.SetBackground(ReadOccupancyBackground(a.occupancy));
  std::filesystem::create_directories(a.out);
  const std::vector<std::string> paths = renderer.WriteAll(map, a.out);
  if (a.json) {
    nlohmann::ordered_json j;
    j["outputs"] = paths;
    std::cout << j.dump() << "\n";
  } else {
    for (const auto& p : paths) std::printf("wrote %s\n", p.c_str());
  }
  return 0;
}

nlohmann::ordered_json IntervalJson(const CognitiveMap::Interval& i) {
  return {{"mean", i.mean}, {"lower", i.lower}, {"upper", i.upper}};
}

int RunQuery(const MapArgs& a) {
  RequireRegularFile(a.map, "map");
  if (!std::isfinite(a.x) || !std::isfinite(a.y)) {
    throw InputError("--x / --y must be finite");
  }
  const CognitiveMap map = CognitiveMap::Load(a.map);
  const auto cell = map.CellAt({a.x, a.y});
  if (!cell) {
    std::ostringstream os;
    os << "point (" << a.x << ", " << a.y << ") is outside the map's " << map.cells_x() << " x "
       << map.cells_y() << " grid";
    throw InputError(os.str());
  }
  const CognitiveMap::CellQuery q = map.Query(*cell);
  nlohmann::ordered_json j;
  j["cell"] = {{"ix", q.cell.ix}, {"iy", q.cell.iy}};
  j["center_m"] = {q.center_m.x(), q.center_m.y()};
  j["seen"] = q.seen;
  nlohmann::ordered_json behavior, mass;
  for (int b = 0; b < cognition::kNumBodyBehaviors; ++b) {
    const std::string name(perception::ToString(static_cast<perception::BodyBehavior>(b)));
    behavior[name] = IntervalJson(q.behavior[b]);
    mass[name] = q.mass[b];
  }
  j["behavior"] = behavior;
  j["most_likely"] = std::string(perception::ToString(q.most_likely));
  if (q.frequency_ratio) {
    nlohmann::ordered_json ratio;
    for (int b = 0; b < cognition::kNumBodyBehaviors; ++b) {
      ratio[std::string(perception::ToString(static_cast<perception::BodyBehavior>(b)))] =
          (*q.frequency_ratio)[b];
    }
    j["frequency_ratio"] = ratio;
  } else {
    j["frequency_ratio"] = nullptr;
  }
  j["mass_s"] = mass;
  j["empty_evidence_s"] = q.empty_evidence;
  // Seen but empty: observed, with more empty evidence than person evidence.
  const double person = q.mass[0] + q.mass[1] + q.mass[2];
  j["seen_but_empty"] = q.seen && q.empty_evidence > person;
  j["occupancy"] = IntervalJson(q.occupancy);
  j["observations"] = q.observations;
  j["first_observed_s"] = q.first_observed_s;
  j["last_observed_s"] = q.last_observed_s;
  nlohmann::ordered_json near = nlohmann::ordered_json::array();
  for (const auto& n : map.MostLikelyNear({a.x, a.y}, a.radius_m, 5)) {
    near.push_back({{"cell", {{"ix", n.cell.ix}, {"iy", n.cell.iy}}},
                    {"center_m", {n.center_m.x(), n.center_m.y()}},
                    {"behavior", std::string(perception::ToString(n.behavior))},
                    {"probability", n.probability},
                    {"mass_s", n.mass}});
  }
  j["nearby"] = near;
  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}

int RunEval(const MapArgs& a) {
  if (a.builtin != "exhibition") {
    throw InputError("--builtin '" + a.builtin + "': the only builtin scenario is exhibition");
  }
  evaluation::MapExperimentOptions o = a.experiment;
  o.seed = a.seed;
  o.minutes = a.minutes;
  ThrowIfInvalid(o, "");
  const auto t0 = std::chrono::steady_clock::now();
  const evaluation::MapExperimentResult r = RunMapExperiment(o);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.save_map.empty()) r.map.Save(a.save_map);
  if (a.json) {
    std::cout << r.ToJson() << "\n";
  } else {
    std::printf(
        "normal judged normal %.4f (%zu intervals), abnormal judged abnormal %.4f (%zu)\n"
        "most likely: table %s, posters %s, bench %s\n"
        "relearn %.0f s, false alarms after %.4f (%zu intervals); %.0f s simulated in %.1f s\n",
        r.NormalFraction(),
        r.normal_intervals,
        r.AbnormalFraction(),
        r.abnormal_intervals,
        r.most_likely_table.c_str(),
        r.most_likely_posters.c_str(),
        r.most_likely_bench.c_str(),
        r.relearn_s,
        r.FalseAlarmFraction(),
        r.intervals_after_relearn,
        r.simulated_s,
        wall_s);
  }
  return 0;
}

}  // namespace

void AddMapCommand(CLI::App& app, CommandAction* action) {
  auto args = std::make_shared<MapArgs>();
  CLI::App* map = app.add_subcommand("map", "the behavior cognitive map: render, query, eval");
  map->require_subcommand(1);

  CLI::App* render = map->add_subcommand(
      "render", "PNG heat maps per behavior layer, total and normality (paper Fig. 13b)");
  render->add_option("--map", args->map, "a saved cognitive map (.bcmmap)")->required();
  render->add_option("--occupancy", args->occupancy, "occupancy map YAML (bcm slam's map.yaml)");
  render->add_option("--out", args->out, "output folder (created if missing)")->required();
  render->add_flag("--json", args->json, "print the written paths as JSON");
  render->callback([args, action] { *action = [args] { return RunRender(*args); }; });

  CLI::App* query = map->add_subcommand(
      "query", "P(behavior | cell) with credible intervals, frequency ratio, nearby behaviors");
  query->add_option("--map", args->map, "a saved cognitive map (.bcmmap)")->required();
  query->add_option("--x", args->x, "x in the map frame (m)")->required();
  query->add_option("--y", args->y, "y in the map frame (m)")->required();
  query->add_option("--radius", args->radius_m, "radius for the nearby behaviors (m)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  query->add_flag("--json", args->json, "one line of JSON (default: indented)");
  query->callback([args, action] { *action = [args] { return RunQuery(*args); }; });

  CLI::App* eval = map->add_subcommand(
      "eval", "the exhibition experiment: normality, most likely behaviors, re-learning");
  eval->add_option("--builtin", args->builtin, "builtin scenario")->capture_default_str();
  eval->add_option("--seed", args->seed, "random seed")->capture_default_str();
  eval->add_option("--minutes", args->minutes, "simulated minutes per phase")
      ->capture_default_str();
  eval->add_option("--save-map", args->save_map, "save the final map here");
  eval->add_option("--half-life", args->experiment.map.half_life_s, "map forgetting half-life (s)")
      ->capture_default_str();
  eval->add_option("--occupancy-threshold",
                   args->experiment.map.occupancy_threshold,
                   "map occupancy threshold")
      ->capture_default_str();
  eval->add_option("--change-min-recent",
                   args->experiment.map.change_min_recent_s,
                   "recent person evidence (s) a block needs for change detection")
      ->capture_default_str();
  eval->add_option("--change-contradiction",
                   args->experiment.map.change_contradiction,
                   "abnormal share of recent evidence that re-learns a block")
      ->capture_default_str();
  eval->add_option("--change-window",
                   args->experiment.map.change_window_s,
                   "window (s) in which a block needs --change-min-visits visits")
      ->capture_default_str();
  eval->add_option("--change-min-visits",
                   args->experiment.map.change_min_visits,
                   "separate visits a block needs for change detection")
      ->capture_default_str();
  eval->add_option("--occupancy-smoothing",
                   args->experiment.map.occupancy_smoothing_m,
                   "sd (m) of the place the occupancy test pools over")
      ->capture_default_str();
  eval->add_flag("--json", args->json, "print the figures as JSON");
  eval->callback([args, action] { *action = [args] { return RunEval(*args); }; });
}

}  // namespace bcm::tools
