// `bcm map render | query | eval`: the behavior cognitive map (issue 8,
// cognition/README.md) — its figures over the occupancy map, one cell's
// posterior as JSON, and the exhibition experiment (map_experiment.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

// Reads the ROS map_server pair `bcm slam` writes (occupancy_grid.h,
// WriteRosMap): a YAML file with image, resolution, origin, negate,
// occupied_thresh, free_thresh, and a binary (P5) or ASCII (P2) PGM whose
// top row is the highest y. Occupied: (255 - v) / 255 > occupied_thresh
// (v inverted when negate is 1), as map_server reads it.
cognition::OccupancyBackground ReadRosMap(const std::string& yaml_path) {
  RequireRegularFile(yaml_path, "occupancy map YAML");
  std::ifstream in(yaml_path);
  std::string line, image;
  double resolution = -1.0, ox = 0.0, oy = 0.0, occupied_thresh = 0.65;
  int negate = 0;
  bool have_origin = false;
  std::size_t number = 0;
  auto fail = [&](const std::string& field, const std::string& message) {
    throw ParseError(yaml_path, number, field, message);
  };
  auto number_of = [&](const std::string& field, std::string text) {
    text.erase(0, text.find_first_not_of(" \t"));
    text.erase(text.find_last_not_of(" \t\r") + 1);
    return ParseDouble(text, SourceLocation{yaml_path, number, field});
  };
  while (std::getline(in, line)) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon), value = line.substr(colon + 1);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key == "image") {
      value.erase(0, value.find_first_not_of(" \t\"'"));
      value.erase(value.find_last_not_of(" \t\r\"'") + 1);
      image = value;
    } else if (key == "resolution") {
      resolution = number_of(key, value);
      if (!(resolution > 0)) fail(key, "must be > 0");
    } else if (key == "origin") {
      const std::size_t a = value.find('['), b = value.find(']');
      if (a == std::string::npos || b == std::string::npos || b < a) {
        fail(key, "must be a list [x, y, yaw]");
      }
      std::vector<std::string> parts;
      std::stringstream ss(value.substr(a + 1, b - a - 1));
      std::string part;
      while (std::getline(ss, part, ',')) parts.push_back(part);
      if (parts.size() != 3) fail(key, "must have 3 entries [x, y, yaw]");
      ox = number_of(key, parts[0]);
      oy = number_of(key, parts[1]);
      if (number_of(key, parts[2]) != 0.0) fail(key, "a rotated map (yaw != 0) is not supported");
      have_origin = true;
    } else if (key == "negate") {
      negate = static_cast<int>(number_of(key, value));
      if (negate != 0 && negate != 1) fail(key, "must be 0 or 1");
    } else if (key == "occupied_thresh") {
      occupied_thresh = number_of(key, value);
      if (!(occupied_thresh > 0 && occupied_thresh < 1)) fail(key, "must be in (0, 1)");
    }
  }
  number = 0;
  if (image.empty()) fail("image", "missing");
  if (resolution <= 0) fail("resolution", "missing");
  if (!have_origin) fail("origin", "missing");
  const std::filesystem::path pgm_path =
      std::filesystem::path(image).is_absolute()
          ? std::filesystem::path(image)
          : std::filesystem::path(yaml_path).parent_path() / image;
  RequireRegularFile(pgm_path.string(), "occupancy map image");
  std::ifstream pgm(pgm_path, std::ios::binary);
  const std::string pgm_name = pgm_path.string();
  auto token = [&]() {
    std::string t;
    while (pgm) {
      const int c = pgm.get();
      if (c == '#') {
        while (pgm && pgm.get() != '\n') {
        }
        continue;
      }
      if (c == EOF) break;
      if (std::isspace(c)) {
        if (!t.empty()) break;
        continue;
      }
      t.push_back(static_cast<char>(c));
    }
    return t;
  };
  const std::string magic = token();
  if (magic != "P5" && magic != "P2") {
    throw ParseError(pgm_name, 1, "magic", "'" + magic + "' is not a PGM (P5 or P2)");
  }
  const SourceLocation where{pgm_name, 1, "header"};
  const long long w = ParseInt(token(), where), h = ParseInt(token(), where);
  const long long max_value = ParseInt(token(), where);
  if (w <= 0 || h <= 0 || w > 32768 || h > 32768 || max_value <= 0 || max_value > 255) {
    throw ParseError(pgm_name, 1, "header", "size or maximum out of range (8-bit PGM only)");
  }
  cognition::OccupancyBackground g;
  g.origin_x_m = ox;
  g.origin_y_m = oy;
  g.resolution_m = resolution;
  g.width = static_cast<int>(w);
  g.height = static_cast<int>(h);
  g.occupied.assign(static_cast<std::size_t>(w * h), false);
  for (long long row = 0; row < h; ++row) {
    for (long long col = 0; col < w; ++col) {
      int v;
      if (magic == "P5") {
        v = pgm.get();
        if (v == EOF) throw ParseError(pgm_name, 1, "pixels", "truncated image data");
      } else {
        const std::string t = token();
        if (t.empty()) throw ParseError(pgm_name, 1, "pixels", "truncated image data");
        v = static_cast<int>(ParseInt(t, SourceLocation{pgm_name, 1, "pixels"}));
      }
      double occ = (max_value - v) / static_cast<double>(max_value);
      if (negate) occ = 1.0 - occ;
      g.occupied[static_cast<std::size_t>((h - 1 - row) * w + col)] = occ > occupied_thresh;
    }
  }
  g.Validate();
  return g;
}

int RunRender(const MapArgs& a) {
  RequireRegularFile(a.map, "map");
  const CognitiveMap map = CognitiveMap::Load(a.map);
  cognition::MapRenderer renderer;
  if (!a.occupancy.empty()) renderer.SetBackground(ReadRosMap(a.occupancy));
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
