// Pipeline: the lasting state (SaveState, the constructor from a saved
// state) and the relocalisation that starts a run in a saved map.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/line_reader.h"
#include "bcm/pipeline/pipeline.h"

namespace bcm::pipeline {
namespace {

namespace est = bcm::estimation;
namespace fs = std::filesystem;

constexpr const char* kStateFile = "state.txt";
constexpr const char* kStateMagic = "bcm_pipeline_state 1";

// Every digit of a double (the shortest text that reads back the same).
std::string Num(double v) { return FormatNumber(v, 17); }

// A scan of the set-up's geometry, for CheckScanFitsMap.
est::LaserScan SetupScan(const est::LaserSetup& laser) {
  est::LaserScan scan;
  scan.angle_min_rad = laser.angle_min_rad;
  scan.angle_increment_rad = laser.angle_increment_rad;
  scan.range_min_m = laser.range_min_m;
  scan.range_max_m = laser.range_max_m;
  scan.ranges_m.assign(laser.num_beams, laser.range_max_m);
  return scan;
}

// "origin (x, y), w x h m, cells c m".
std::string Area(const cognition::CognitiveMap::Options& o) {
  return "origin (" + Num(o.origin_x_m) + ", " + Num(o.origin_y_m) + "), " + Num(o.width_m) +
         " x " + Num(o.height_m) + " m, cells " + Num(o.cell_size_m) + " m";
}

// key -> value of DIR/state.txt; ParseError naming the line for anything
// but the magic line and one "key value" per known key. hand_library is
// optional (a state saved without a library, or before libraries were
// saved: version 1 either way).
std::map<std::string, std::string> ReadStateFile(const std::string& path) {
  if (!fs::is_regular_file(path)) {
    throw InputError("Pipeline: no saved state at '" + path +
                     "' (SaveState writes it last: the folder was never saved to, or the save "
                     "did not finish)");
  }
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  std::map<std::string, std::string> kv;
  const std::set<std::string> known = {
      "static_map", "cognitive_map", "keyframes", "saved_at_s", "hand_library"};
  while (std::getline(in, line)) {
    ++n;
    if (n == 1) {
      if (line != kStateMagic)
        throw ParseError(path, n, "magic", "'" + line + "' is not '" + kStateMagic + "'");
      continue;
    }
    if (line.empty()) continue;
    const std::size_t sp = line.find(' ');
    const std::string key = line.substr(0, sp);
    if (!known.count(key))
      throw ParseError(path,
                       n,
                       key,
                       "unknown key (static_map, cognitive_map, keyframes, saved_at_s, "
                       "hand_library)");
    if (sp == std::string::npos || sp + 1 >= line.size())
      throw ParseError(path, n, key, "no value");
    if (!kv.emplace(key, line.substr(sp + 1)).second) throw ParseError(path, n, key, "given twice");
  }
  if (n == 0) throw ParseError(path, 1, "magic", "empty file");
  for (const char* key : {"static_map", "cognitive_map", "keyframes", "saved_at_s"}) {
    if (!kv.count(key)) throw ParseError(path, n, key, "missing");
  }
  for (const char* key : {"static_map", "cognitive_map", "hand_library"}) {
    if (kv.count(key) && kv[key].find('/') != std::string::npos)
      throw ParseError(path, n, key, "'" + kv[key] + "' is not a file name in the state folder");
  }
  return kv;
}

}  // namespace

est::SlamMap Pipeline::StaticMap() const {
  if (!slammot_ || slammot_->PoseGraphSummary().scans == 0) {
    if (loaded_map_) return *loaded_map_;
    throw InputError("Pipeline::StaticMap: no scan step yet");
  }
  est::SlamMap now = slammot_->ExportMap("bcm::pipeline");
  if (!loaded_map_) return now;
  est::SlamMap m = *loaded_map_;
  int submaps = 0;
  for (const est::SlamMapKeyframe& k : m.keyframes) submaps = std::max(submaps, k.submap + 1);
  const std::int64_t offset = static_cast<std::int64_t>(m.keyframes.size());
  for (est::SlamMapKeyframe& k : now.keyframes) {
    k.submap += submaps;
    m.keyframes.push_back(std::move(k));
  }
  for (est::SlamMapConstraint& c : now.constraints) {
    c.from += offset;
    c.to += offset;
    m.constraints.push_back(c);
  }
  m.source = loaded_map_->source + " + bcm::pipeline";
  return m;
}

void Pipeline::SaveState(const std::string& dir) const {
  const est::SlamMap m = StaticMap();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir))
    throw IoError("Pipeline::SaveState: cannot create the folder '" + dir + "'" +
                  (ec ? ": " + ec.message() : std::string()));
  // New files under new names, then the state file that names them
  // (atomically): a crash leaves the previous save whole.
  const std::string stamp = std::to_string(summary_.decision_steps) + "-" +
                            std::to_string(summary_.scans) + "-" +
                            std::to_string(m.keyframes.size());
  const std::string static_name = "static_map." + stamp + ".bcmslam";
  const std::string cognitive_name = "cognitive_map." + stamp + ".bcmmap";
  const std::string hand_name = hand_library_ ? "hand_library." + stamp + ".bcmlib" : "";
  std::map<std::string, std::string> previous;
  try {
    previous = ReadStateFile(dir + "/" + kStateFile);
  } catch (const InputError&) {
    // no usable earlier save: nothing to clean up
  }
  est::SaveSlamMap(m, dir + "/" + static_name);
  map_.Save(dir + "/" + cognitive_name);
  if (hand_library_) hand_library_->Save(dir + "/" + hand_name);
  std::ostringstream state;
  state << kStateMagic << "\n"
        << "static_map " << static_name << "\n"
        << "cognitive_map " << cognitive_name << "\n"
        << "keyframes " << m.keyframes.size() << "\n"
        << "saved_at_s " << Num(released_s_ + map_time_offset_s_) << "\n";
  if (hand_library_) state << "hand_library " << hand_name << "\n";
  WriteFileAtomically(dir + "/" + kStateFile, state.str());
  const std::set<std::string> kept = {static_name, cognitive_name, hand_name};
  for (const char* key : {"static_map", "cognitive_map", "hand_library"}) {
    const auto it = previous.find(key);
    if (it != previous.end() && !kept.count(it->second))
      fs::remove(dir + "/" + it->second, ec);  // best effort: the new save is complete
  }
}

void Pipeline::LoadState(const std::string& dir) {
  const std::string state_path = dir + "/" + kStateFile;
  std::map<std::string, std::string> kv = ReadStateFile(state_path);
  est::SlamMap map = est::LoadSlamMap(dir + "/" + kv["static_map"]);
  est::CheckScanFitsMap(
      map,
      SetupScan(*sensors_.laser),
      "Pipeline: saved map '" + dir + "/" + kv["static_map"] + "' against the laser set-up");
  cognition::CognitiveMap cognitive =
      cognition::CognitiveMap::Load(dir + "/" + kv["cognitive_map"]);
  const cognition::CognitiveMap::Options& a = cognitive.options();
  const cognition::CognitiveMap::Options& b = options_.map;
  if (a.origin_x_m != b.origin_x_m || a.origin_y_m != b.origin_y_m || a.width_m != b.width_m ||
      a.height_m != b.height_m || a.cell_size_m != b.cell_size_m) {
    throw InputError("Pipeline: the saved cognitive map '" + dir + "/" + kv["cognitive_map"] +
                     "' covers " + Area(a) + "; options.map covers " + Area(b) +
                     " (another building, or other options)");
  }
  std::optional<perception::HandBehaviorLibrary> hand;
  if (kv.count("hand_library")) {
    const std::string path = dir + "/" + kv["hand_library"];
    hand = perception::HandBehaviorLibrary::Load(path);
    if (hand->num_recordings() == 0 || !hand->has_densities())
      throw InputError("Pipeline: the saved hand library '" + path + "' has " +
                       (hand->num_recordings() == 0 ? "no recording" : "no densities") +
                       " (SetHandLibrary refuses such a library; the file is not a saved one)");
  }
  saved_map_time_s_ = std::strtod(kv["saved_at_s"].c_str(), nullptr);  // checked on reading
  if (hand) hand_library_ = std::move(hand);
  map_ = std::move(cognitive);
  accumulators_ =
      cognition::ResponseAccumulators(map_.cells_x(), map_.cells_y(), options_.responses);
  relocalizer_ = std::make_shared<const est::Relocalizer>(map);
  loaded_map_ = std::move(map);
  summary_.map_frame = "the saved map's (" + dir + ")";
}

bool Pipeline::TryRelocalize(const est::LogRecord& record) {
  if (const auto* o = std::get_if<est::OdometryRecord>(&record)) {
    last_odometry_ = *o;
    return false;
  }
  const auto* s = std::get_if<est::ScanRecord>(&record);
  if (!s || s->scan.t - last_relocalize_s_ < options_.relocalize_every_s) return false;
  last_relocalize_s_ = s->scan.t;
  ++summary_.relocalizations_tried;
  const est::RelocalizationResult r = relocalizer_->Relocalize(s->scan);
  if (!r.ok) {
    ++summary_.relocalizations_refused;
    summary_.last_refusal = r.reason;
    return false;
  }
  StartSlammot(r.T_world_scan * sensors_.laser->T_base_laser.inverse());
  if (last_odometry_) slammot_->Add(*last_odometry_);
  slammot_->Add(record);
  summary_.relocalized_s = s->scan.t;
  summary_.relocalization_score = r.score;
  return true;
}

}  // namespace bcm::pipeline
