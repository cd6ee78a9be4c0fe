#include "bcm/estimation/slam/slam_map.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <utility>

#include "bcm/core/binary_io.h"
#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/line_reader.h"

namespace bcm::estimation {
namespace {

using binary_io::Reader;
using binary_io::Writer;

constexpr binary_io::Envelope kEnvelope{"BCMSLAM1", 1, "SLAM map"};
// Two geometries are the same laser when they agree to this (rad, m).
constexpr double kGeometryTolerance = 1e-9;
// The bytes of one keyframe before its ranges, and of one constraint.
constexpr std::size_t kKeyframeHeadBytes = 3 * 8 + 4 + 8;
constexpr std::size_t kConstraintBytes = 2 * 8 + 3 * 8 + 9 * 8 + 1;

std::string SensorText(const SlamMapSensor& s) {
  return std::to_string(s.beams) + " beams from " + FormatNumber(s.angle_min_rad) + " rad by " +
         FormatNumber(s.angle_increment_rad) + " rad, ranges [" + FormatNumber(s.range_min_m) +
         ", " + FormatNumber(s.range_max_m) + "] m";
}

// "" if the sensor is valid, else the rule it breaks.
std::string SensorProblem(const SlamMapSensor& s) {
  if (s.beams < 1) return "beams " + std::to_string(s.beams) + " must be >= 1";
  if (!std::isfinite(s.angle_min_rad)) return "angle_min_rad must be finite";
  if (!(s.angle_increment_rad > 0.0) || !std::isfinite(s.angle_increment_rad)) {
    return "angle_increment_rad " + FormatNumber(s.angle_increment_rad) + " must be finite and > 0";
  }
  if (!(s.range_min_m >= 0.0) || !std::isfinite(s.range_max_m) ||
      !(s.range_min_m < s.range_max_m)) {
    return "range limits [" + FormatNumber(s.range_min_m) + ", " + FormatNumber(s.range_max_m) +
           "] must satisfy 0 <= range_min_m < range_max_m < inf";
  }
  return "";
}

bool Near(double a, double b) { return std::abs(a - b) <= kGeometryTolerance; }

// "" if the scan has the sensor's geometry (all five values), else the first
// difference with both values.
std::string GeometryDifference(const SlamMapSensor& s, const LaserScan& scan, bool range_min) {
  auto differs = [](const char* field, double scan_value, double map_value) {
    return std::string(field) + " " + FormatNumber(scan_value) + " differs from the map's " +
           FormatNumber(map_value);
  };
  if (static_cast<std::size_t>(s.beams) != scan.ranges_m.size()) {
    return "beam count " + std::to_string(scan.ranges_m.size()) + " differs from the map's " +
           std::to_string(s.beams);
  }
  if (!Near(scan.angle_min_rad, s.angle_min_rad)) {
    return differs("angle_min_rad", scan.angle_min_rad, s.angle_min_rad);
  }
  if (!Near(scan.angle_increment_rad, s.angle_increment_rad)) {
    return differs("angle_increment_rad", scan.angle_increment_rad, s.angle_increment_rad);
  }
  if (!Near(scan.range_max_m, s.range_max_m)) {
    return differs("range_max_m", scan.range_max_m, s.range_max_m);
  }
  if (range_min && !Near(scan.range_min_m, s.range_min_m)) {
    return differs("range_min_m", scan.range_min_m, s.range_min_m);
  }
  return "";
}

void ValidateConstraint(const SlamMapConstraint& c,
                        std::size_t index,
                        std::size_t keyframes,
                        const std::string& where) {
  const std::string at = where + ": constraint " + std::to_string(index) + ": ";
  const auto n = static_cast<std::int64_t>(keyframes);
  for (const auto& [name, id] : {std::pair{"from", c.from}, std::pair{"to", c.to}}) {
    if (id < 0 || id >= n) {
      throw InputError(at + name + " " + std::to_string(id) + " names no keyframe (the map has " +
                       std::to_string(keyframes) + ", ids 0 .. " + std::to_string(keyframes - 1) +
                       ")");
    }
  }
  if (c.from == c.to) {
    throw InputError(at + "from and to are both keyframe " + std::to_string(c.from));
  }
  if (!c.T_from_to.IsFinite()) throw InputError(at + "T_from_to is not finite");
  if (!c.information.allFinite()) throw InputError(at + "information is not finite");
  const int kind = static_cast<int>(c.kind);
  if (kind < 0 || kind > static_cast<int>(ConstraintKind::kLoopClosure)) {
    throw InputError(at + "kind " + std::to_string(kind) + " is not a ConstraintKind");
  }
}

}  // namespace

bool SlamMapSensor::operator==(const SlamMapSensor& o) const {
  return beams == o.beams && angle_min_rad == o.angle_min_rad &&
         angle_increment_rad == o.angle_increment_rad && range_min_m == o.range_min_m &&
         range_max_m == o.range_max_m;
}

bool SlamMapKeyframe::operator==(const SlamMapKeyframe& o) const {
  return T_world_scan == o.T_world_scan && scan == o.scan && submap == o.submap;
}

bool SlamMapConstraint::operator==(const SlamMapConstraint& o) const {
  return from == o.from && to == o.to && T_from_to == o.T_from_to && information == o.information &&
         kind == o.kind;
}

bool SlamMap::operator==(const SlamMap& o) const {
  return sensor == o.sensor && keyframes == o.keyframes && constraints == o.constraints &&
         source == o.source;
}

SlamMapSensor SensorOf(const LaserScan& scan) {
  return {static_cast<int>(scan.ranges_m.size()),
          scan.angle_min_rad,
          scan.angle_increment_rad,
          scan.range_min_m,
          scan.range_max_m};
}

SlamMap MakeSlamMap(const std::vector<LaserScan>& scans,
                    const std::vector<Pose2>& T_world_scan,
                    std::string source) {
  if (scans.size() != T_world_scan.size()) {
    throw InputError("MakeSlamMap: " + std::to_string(scans.size()) + " scans but " +
                     std::to_string(T_world_scan.size()) + " poses, expected one pose per scan");
  }
  if (scans.empty()) throw InputError("MakeSlamMap: no scan, a map needs at least one keyframe");
  SlamMap map;
  map.sensor = SensorOf(scans.front());
  map.source = std::move(source);
  map.keyframes.reserve(scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i)
    map.keyframes.push_back({T_world_scan[i], scans[i], 0});
  ValidateSlamMap(map, "MakeSlamMap");
  return map;
}

SlamMap SlamMapWithout(const SlamMap& map, std::size_t first, std::size_t last) {
  const std::size_t n = map.keyframes.size();
  const std::size_t end = std::min(last, n == 0 ? 0 : n - 1);
  if (first > last || (first == 0 && end + 1 >= n)) {
    throw InputError("SlamMapWithout: keyframes " + std::to_string(first) + " .. " +
                     std::to_string(last) + " of " + std::to_string(n) +
                     ": first must be <= last and some keyframe must be left");
  }
  SlamMap out;
  out.sensor = map.sensor;
  out.source = map.source;
  const auto removed = [&](std::int64_t id) {
    return id >= static_cast<std::int64_t>(first) && id <= static_cast<std::int64_t>(end);
  };
  const std::int64_t gap = first < n ? static_cast<std::int64_t>(end - first + 1) : 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!removed(static_cast<std::int64_t>(i))) out.keyframes.push_back(map.keyframes[i]);
  }
  for (SlamMapConstraint c : map.constraints) {
    if (removed(c.from) || removed(c.to)) continue;
    if (c.from > static_cast<std::int64_t>(end)) c.from -= gap;
    if (c.to > static_cast<std::int64_t>(end)) c.to -= gap;
    out.constraints.push_back(c);
  }
  return out;
}

void ValidateSlamMap(const SlamMap& map, const std::string& where) {
  if (map.keyframes.empty()) throw InputError(where + ": the map has no keyframe");
  const std::string sensor = SensorProblem(map.sensor);
  if (!sensor.empty()) throw InputError(where + ": sensor: " + sensor);
  for (std::size_t i = 0; i < map.keyframes.size(); ++i) {
    const SlamMapKeyframe& k = map.keyframes[i];
    const std::string at = where + ": keyframe " + std::to_string(i);
    if (!k.T_world_scan.IsFinite()) throw InputError(at + ": T_world_scan is not finite");
    if (k.submap < 0) {
      throw InputError(at + ": submap " + std::to_string(k.submap) + " must be >= 0");
    }
    ValidateScan(k.scan, at);
    const std::string difference = GeometryDifference(map.sensor, k.scan, true);
    if (!difference.empty()) {
      throw InputError(at + ": scan " + difference + " (" + SensorText(map.sensor) +
                       "): every keyframe must share the map's laser geometry");
    }
  }
  for (std::size_t i = 0; i < map.constraints.size(); ++i) {
    ValidateConstraint(map.constraints[i], i, map.keyframes.size(), where);
  }
}

void CheckScanFitsMap(const SlamMap& map, const LaserScan& scan, const std::string& where) {
  const std::string difference = GeometryDifference(map.sensor, scan, false);
  if (!difference.empty()) {
    throw InputError(where + ": the scan does not fit the map: " + difference +
                     " (map: " + SensorText(map.sensor) + ")");
  }
}

std::string SerializeSlamMap(const SlamMap& map) {
  ValidateSlamMap(map, "SaveSlamMap");
  Writer w;
  const SlamMapSensor& s = map.sensor;
  w.U32(static_cast<std::uint32_t>(s.beams));
  for (double v : {s.angle_min_rad, s.angle_increment_rad, s.range_min_m, s.range_max_m}) w.F64(v);
  w.String(map.source);
  w.U64(map.keyframes.size());
  for (const SlamMapKeyframe& k : map.keyframes) {
    for (double v : {k.T_world_scan.x(), k.T_world_scan.y(), k.T_world_scan.theta()}) w.F64(v);
    w.I32(k.submap);
    w.F64(k.scan.t);
    for (double r : k.scan.ranges_m) w.F64(r);
  }
  w.U64(map.constraints.size());
  for (const SlamMapConstraint& c : map.constraints) {
    w.I64(c.from);
    w.I64(c.to);
    for (double v : {c.T_from_to.x(), c.T_from_to.y(), c.T_from_to.theta()}) w.F64(v);
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) w.F64(c.information(r, col));
    }
    w.U8(static_cast<std::uint8_t>(c.kind));
  }
  return binary_io::Wrap(kEnvelope, w.str());
}

namespace {

SlamMapSensor ReadSensor(Reader& r) {
  SlamMapSensor s;
  const std::uint32_t beams = r.U32("sensor.beams");
  if (beams < 1 || beams > (1u << 20)) {
    r.Fail("sensor.beams", std::to_string(beams) + " must be in [1, 1048576]");
  }
  s.beams = static_cast<int>(beams);
  s.angle_min_rad = r.Finite("sensor.angle_min_rad");
  s.angle_increment_rad = r.Finite("sensor.angle_increment_rad");
  s.range_min_m = r.Finite("sensor.range_min_m");
  s.range_max_m = r.Finite("sensor.range_max_m");
  const std::string problem = SensorProblem(s);
  if (!problem.empty()) r.Fail("sensor", problem);
  return s;
}

std::vector<SlamMapKeyframe> ReadKeyframes(Reader& r, const SlamMapSensor& s) {
  const std::uint64_t count = r.U64("keyframes");
  if (count == 0) r.Fail("keyframes", "count 0: a map holds at least one keyframe");
  r.NeedItems(count, kKeyframeHeadBytes + 8 * static_cast<std::size_t>(s.beams), "keyframes");
  std::vector<SlamMapKeyframe> keyframes(count);
  for (SlamMapKeyframe& k : keyframes) {
    const double x = r.Finite("keyframe.x"), y = r.Finite("keyframe.y");
    k.T_world_scan = Pose2(x, y, r.Finite("keyframe.theta"));
    k.submap = r.I32("keyframe.submap");
    if (k.submap < 0) r.Fail("keyframe.submap", std::to_string(k.submap) + " must be >= 0");
    k.scan.t = r.Finite("keyframe.t");
    k.scan.angle_min_rad = s.angle_min_rad;
    k.scan.angle_increment_rad = s.angle_increment_rad;
    k.scan.range_min_m = s.range_min_m;
    k.scan.range_max_m = s.range_max_m;
    k.scan.ranges_m.resize(s.beams);
    for (double& range : k.scan.ranges_m) range = r.NonNegative("keyframe.range");
  }
  return keyframes;
}

std::vector<SlamMapConstraint> ReadConstraints(Reader& r, std::size_t keyframes) {
  const std::uint64_t count = r.U64("constraints");
  r.NeedItems(count, kConstraintBytes, "constraints");
  std::vector<SlamMapConstraint> constraints(count);
  const auto n = static_cast<std::int64_t>(keyframes);
  for (SlamMapConstraint& c : constraints) {
    c.from = r.I64("constraint.from");
    c.to = r.I64("constraint.to");
    if (c.from < 0 || c.from >= n || c.to < 0 || c.to >= n || c.from == c.to) {
      r.Fail("constraint.from",
             "keyframes " + std::to_string(c.from) + " -> " + std::to_string(c.to) +
                 ": each must be one of the map's " + std::to_string(keyframes) +
                 " keyframes, and they must differ");
    }
    const double x = r.Finite("constraint.x"), y = r.Finite("constraint.y");
    c.T_from_to = Pose2(x, y, r.Finite("constraint.theta"));
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col)
        c.information(row, col) = r.Finite("constraint.information");
    }
    const std::uint8_t kind = r.U8("constraint.kind");
    if (kind > static_cast<std::uint8_t>(ConstraintKind::kLoopClosure)) {
      r.Fail("constraint.kind", std::to_string(kind) + " is not a ConstraintKind (0, 1 or 2)");
    }
    c.kind = static_cast<ConstraintKind>(kind);
  }
  return constraints;
}

}  // namespace

SlamMap DeserializeSlamMap(std::string_view bytes, const std::string& path) {
  Reader r(binary_io::Unwrap(bytes, path, kEnvelope), path);
  SlamMap map;
  map.sensor = ReadSensor(r);
  map.source = r.String("source");
  map.keyframes = ReadKeyframes(r, map.sensor);
  map.constraints = ReadConstraints(r, map.keyframes.size());
  if (!r.done()) r.Fail("payload", std::to_string(r.remaining()) + " trailing bytes after the map");
  return map;
}

void SaveSlamMap(const SlamMap& map, const std::string& path) {
  WriteFileAtomically(path, SerializeSlamMap(map));
}

SlamMap LoadSlamMap(const std::string& path) {
  return DeserializeSlamMap(binary_io::ReadFile(path, "SLAM map"), path);
}

}  // namespace bcm::estimation
