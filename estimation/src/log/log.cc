#include "bcm/estimation/log/log.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"
#include "bcm/core/strict_json.h"

// The format is specified in docs/log-format.md; keep the two in step.
//
// Writing does not build a JSON tree: each record is printed straight into a
// reused line buffer (std::to_chars gives the shortest text that reads back
// bit-identical). Reading parses one line at a time with the library's strict
// JSON reader (bcm/core/strict_json.h): repeated keys are refused, a syntax
// error names the field where the parser was.

namespace bcm::estimation {
namespace {

using nlohmann::json;

constexpr std::string_view kFormatName = "bcm-log";

// A record or header that breaks a rule (field and message), thrown by the
// checks below and turned into InputError (writer) or ParseError (reader).
using strict_json::Fail;
using strict_json::Index;
using strict_json::Join;
using strict_json::Shown;
using strict_json::Violation;

std::string Num(double v) { return FormatNumber(v, 17); }

// ---------------------------------------------------------------------------
// Checks shared by the writer (before anything is written) and the reader
// (after a line is decoded).

void CheckFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) Fail(field, "value " + Num(v) + " is not finite");
}

void CheckPositive(double v, const std::string& field) {
  if (!std::isfinite(v) || !(v > 0.0)) Fail(field, "value " + Num(v) + " must be finite and > 0");
}

// Finite and within kMaxCoordinateM.
void CheckCoordinate(double v, const std::string& field) {
  CheckFinite(v, field);
  if (std::abs(v) > kMaxCoordinateM) {
    Fail(field,
         "value " + Num(v) + " is beyond the coordinate limit of +-" + Num(kMaxCoordinateM) +
             " m (kMaxCoordinateM)");
  }
}

void CheckPose(const Pose2& pose, const std::string& field) {
  CheckCoordinate(pose.x(), Join(field, "x_m"));
  CheckCoordinate(pose.y(), Join(field, "y_m"));
  CheckFinite(pose.theta(), Join(field, "theta_rad"));
}

void CheckLaserSetup(const LaserSetup& laser) {
  CheckFinite(laser.angle_min_rad, "laser.angle_min_rad");
  CheckPositive(laser.angle_increment_rad, "laser.angle_increment_rad");
  if (laser.num_beams < 1) {
    Fail("laser.num_beams", "value " + std::to_string(laser.num_beams) + " must be >= 1");
  }
  if (!std::isfinite(laser.range_min_m) || !(laser.range_min_m >= 0.0)) {
    Fail("laser.range_min_m", "value " + Num(laser.range_min_m) + " must be finite and >= 0");
  }
  if (!std::isfinite(laser.range_max_m) || !(laser.range_max_m > laser.range_min_m)) {
    Fail("laser.range_max_m",
         "value " + Num(laser.range_max_m) + " must be finite and > range_min_m (" +
             Num(laser.range_min_m) + ")");
  }
  if (!std::isfinite(laser.range_noise_sd_m) || !(laser.range_noise_sd_m >= 0.0)) {
    Fail("laser.range_noise_sd_m",
         "value " + Num(laser.range_noise_sd_m) + " must be finite and >= 0");
  }
  CheckPositive(laser.rate_hz, "laser.rate_hz");
  CheckPose(laser.T_base_laser, "laser.T_base_laser");
  CheckFinite(laser.height_m, "laser.height_m");
}

void CheckCameraSetup(const CameraSetup& camera) {
  if (camera.width_px < 1) {
    Fail("camera.width_px", "value " + std::to_string(camera.width_px) + " must be >= 1");
  }
  if (camera.height_px < 1) {
    Fail("camera.height_px", "value " + std::to_string(camera.height_px) + " must be >= 1");
  }
  CheckPositive(camera.fx_px, "camera.fx_px");
  CheckPositive(camera.fy_px, "camera.fy_px");
  CheckFinite(camera.cx_px, "camera.cx_px");
  CheckFinite(camera.cy_px, "camera.cy_px");
  CheckPositive(camera.rate_hz, "camera.rate_hz");
  CheckPose(camera.T_base_camera, "camera.T_base_camera");
  CheckFinite(camera.height_m, "camera.height_m");
}

void CheckHeader(const LogHeader& header) {
  if (header.version != kLogFormatVersion) {
    Fail("version",
         "version " + std::to_string(header.version) + " is not supported (this build knows " +
             "version " + std::to_string(kLogFormatVersion) + ")");
  }
  if (header.laser) CheckLaserSetup(*header.laser);
  if (header.camera) CheckCameraSetup(*header.camera);
}

void CheckScan(const LaserScan& scan, const LogHeader& header) {
  CheckFinite(scan.t, "t");
  CheckFinite(scan.angle_min_rad, "angle_min_rad");
  CheckPositive(scan.angle_increment_rad, "angle_increment_rad");
  if (!std::isfinite(scan.range_min_m) || !(scan.range_min_m >= 0.0)) {
    Fail("range_min_m", "value " + Num(scan.range_min_m) + " must be finite and >= 0");
  }
  if (!std::isfinite(scan.range_max_m) || !(scan.range_max_m > scan.range_min_m)) {
    Fail("range_max_m",
         "value " + Num(scan.range_max_m) + " must be finite and > range_min_m (" +
             Num(scan.range_min_m) + ")");
  }
  if (scan.ranges_m.empty()) Fail("ranges_m", "scan has no beams");
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r) || r < 0.0) {
      Fail(Index("ranges_m", i), "range " + Num(r) + " must be finite and >= 0");
    }
  }
  if (header.laser && static_cast<long long>(scan.ranges_m.size()) != header.laser->num_beams) {
    Fail("ranges_m",
         "scan has " + std::to_string(scan.ranges_m.size()) +
             " beams but the header's laser.num_beams is " +
             std::to_string(header.laser->num_beams));
  }
  // The laser module's own rule is the final word on a scan's geometry.
  try {
    ValidateScan(scan, "scan");
  } catch (const InputError& e) {
    Fail("ranges_m", e.what());
  }
}

void CheckPeopleSkeletons(const std::vector<perception::Skeleton2D>& people) {
  for (std::size_t i = 0; i < people.size(); ++i) {
    const std::string where = Index("people", i);
    try {
      perception::ValidateSkeleton(people[i], where);
    } catch (const InputError& e) {
      Fail(Join(where, "keypoints"), e.what());
    }
  }
}

void CheckTruth(const GroundTruthRecord& truth) {
  CheckFinite(truth.t, "t");
  CheckPose(truth.T_map_base, "T_map_base");
  for (std::size_t i = 0; i < truth.people.size(); ++i) {
    const PersonTruth& p = truth.people[i];
    const std::string where = Index("people", i);
    for (std::size_t j = 0; j < i; ++j) {
      if (truth.people[j].id == p.id) {
        Fail(Join(where, "id"),
             "person id " + std::to_string(p.id) + " appears twice (also people[" +
                 std::to_string(j) + "]); ids must be unique within a record");
      }
    }
    CheckCoordinate(p.p_map.x(), Join(where, "p_map_m") + "[0]");
    CheckCoordinate(p.p_map.y(), Join(where, "p_map_m") + "[1]");
    CheckFinite(p.v_map.x(), Join(where, "v_map_mps") + "[0]");
    CheckFinite(p.v_map.y(), Join(where, "v_map_mps") + "[1]");
    CheckFinite(p.heading_rad, Join(where, "heading_rad"));
    const int body = static_cast<int>(p.body);
    if (body < 0 || body >= perception::kNumBodyBehaviors) {
      Fail(Join(where, "body"), "body behavior value " + std::to_string(body) + " is not defined");
    }
    const int hand = static_cast<int>(p.hand);
    if (hand < 0 || hand >= perception::kNumHandBehaviors) {
      Fail(Join(where, "hand"), "hand behavior value " + std::to_string(hand) + " is not defined");
    }
  }
}

void CheckRecord(const LogRecord& record, const LogHeader& header) {
  if (const auto* odom = std::get_if<OdometryRecord>(&record)) {
    CheckFinite(odom->t, "t");
    CheckPose(odom->T_odom_base, "T_odom_base");
    CheckFinite(odom->v_mps, "v_mps");
    CheckFinite(odom->omega_radps, "omega_radps");
  } else if (const auto* scan = std::get_if<ScanRecord>(&record)) {
    CheckScan(scan->scan, header);
  } else if (const auto* camera = std::get_if<CameraRecord>(&record)) {
    CheckFinite(camera->t, "t");
    CheckPeopleSkeletons(camera->people);
  } else {
    CheckTruth(std::get<GroundTruthRecord>(record));
  }
}

const char* TypeName(const LogRecord& record) {
  switch (record.index()) {
    case 0:
      return "odom";
    case 1:
      return "scan";
    case 2:
      return "camera";
    default:
      return "truth";
  }
}

// ---------------------------------------------------------------------------
// Writing: straight into a string, no JSON tree.

void AppendDouble(std::string* out, double v) {
  char buffer[40];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  BCM_CHECK(result.ec == std::errc(), "to_chars failed for " << v);
  out->append(buffer, result.ptr);
  // "2" or "-0" would read back as an integer (and -0 as +0): keep it a float.
  if (std::find_if(buffer, result.ptr, [](char c) { return c == '.' || c == 'e'; }) == result.ptr) {
    out->append(".0");
  }
}

void AppendInt(std::string* out, long long v) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  out->append(buffer, result.ptr);
}

// `"key":` (keys are ASCII identifiers, never need escaping).
void AppendKey(std::string* out, std::string_view key) {
  out->push_back('"');
  out->append(key);
  out->append("\":");
}

void AppendNumberField(std::string* out, std::string_view key, double v) {
  out->push_back(',');
  AppendKey(out, key);
  AppendDouble(out, v);
}

void AppendPose(std::string* out, std::string_view key, const Pose2& pose) {
  out->push_back(',');
  AppendKey(out, key);
  out->append("{\"x_m\":");
  AppendDouble(out, pose.x());
  AppendNumberField(out, "y_m", pose.y());
  AppendNumberField(out, "theta_rad", pose.theta());
  out->push_back('}');
}

void AppendVector2(std::string* out, std::string_view key, const Eigen::Vector2d& v) {
  out->push_back(',');
  AppendKey(out, key);
  out->push_back('[');
  AppendDouble(out, v.x());
  out->push_back(',');
  AppendDouble(out, v.y());
  out->push_back(']');
}

std::string HeaderLine(const LogHeader& header) {
  std::string out = "{\"format\":\"bcm-log\",\"version\":";
  AppendInt(&out, header.version);
  out += ",\"source\":";
  try {
    out += json(header.source).dump();
  } catch (const json::exception& e) {
    Fail("source", std::string("is not valid UTF-8 text: ") + e.what());
  }
  if (header.laser) {
    const LaserSetup& l = *header.laser;
    out += ",\"laser\":{\"angle_min_rad\":";
    AppendDouble(&out, l.angle_min_rad);
    AppendNumberField(&out, "angle_increment_rad", l.angle_increment_rad);
    out += ",\"num_beams\":";
    AppendInt(&out, l.num_beams);
    AppendNumberField(&out, "range_min_m", l.range_min_m);
    AppendNumberField(&out, "range_max_m", l.range_max_m);
    AppendNumberField(&out, "range_noise_sd_m", l.range_noise_sd_m);
    AppendNumberField(&out, "rate_hz", l.rate_hz);
    AppendPose(&out, "T_base_laser", l.T_base_laser);
    AppendNumberField(&out, "height_m", l.height_m);
    out += '}';
  }
  if (header.camera) {
    const CameraSetup& c = *header.camera;
    out += ",\"camera\":{\"width_px\":";
    AppendInt(&out, c.width_px);
    out += ",\"height_px\":";
    AppendInt(&out, c.height_px);
    AppendNumberField(&out, "fx_px", c.fx_px);
    AppendNumberField(&out, "fy_px", c.fy_px);
    AppendNumberField(&out, "cx_px", c.cx_px);
    AppendNumberField(&out, "cy_px", c.cy_px);
    AppendNumberField(&out, "rate_hz", c.rate_hz);
    AppendPose(&out, "T_base_camera", c.T_base_camera);
    AppendNumberField(&out, "height_m", c.height_m);
    out += '}';
  }
  out += "}\n";
  return out;
}

void AppendRecord(std::string* out, const LogRecord& record) {
  out->append("{\"type\":\"");
  out->append(TypeName(record));
  out->push_back('"');
  if (const auto* odom = std::get_if<OdometryRecord>(&record)) {
    AppendNumberField(out, "t", odom->t);
    AppendPose(out, "T_odom_base", odom->T_odom_base);
    AppendNumberField(out, "v_mps", odom->v_mps);
    AppendNumberField(out, "omega_radps", odom->omega_radps);
  } else if (const auto* scan_record = std::get_if<ScanRecord>(&record)) {
    const LaserScan& scan = scan_record->scan;
    AppendNumberField(out, "t", scan.t);
    AppendNumberField(out, "angle_min_rad", scan.angle_min_rad);
    AppendNumberField(out, "angle_increment_rad", scan.angle_increment_rad);
    AppendNumberField(out, "range_min_m", scan.range_min_m);
    AppendNumberField(out, "range_max_m", scan.range_max_m);
    out->append(",\"ranges_m\":[");
    for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
      if (i > 0) out->push_back(',');
      AppendDouble(out, scan.ranges_m[i]);
    }
    out->push_back(']');
  } else if (const auto* camera = std::get_if<CameraRecord>(&record)) {
    AppendNumberField(out, "t", camera->t);
    out->append(",\"people\":[");
    for (std::size_t i = 0; i < camera->people.size(); ++i) {
      if (i > 0) out->push_back(',');
      out->append("{\"keypoints\":[");
      const auto& keypoints = camera->people[i].keypoints;
      for (std::size_t k = 0; k < keypoints.size(); ++k) {
        if (k > 0) out->push_back(',');
        AppendDouble(out, keypoints[k].p.x());
        out->push_back(',');
        AppendDouble(out, keypoints[k].p.y());
        out->push_back(',');
        AppendDouble(out, keypoints[k].confidence);
      }
      out->append("]}");
    }
    out->push_back(']');
  } else {
    const auto& truth = std::get<GroundTruthRecord>(record);
    AppendNumberField(out, "t", truth.t);
    AppendPose(out, "T_map_base", truth.T_map_base);
    out->append(",\"people\":[");
    for (std::size_t i = 0; i < truth.people.size(); ++i) {
      const PersonTruth& p = truth.people[i];
      if (i > 0) out->push_back(',');
      out->append("{\"id\":");
      AppendInt(out, p.id);
      AppendVector2(out, "p_map_m", p.p_map);
      AppendVector2(out, "v_map_mps", p.v_map);
      AppendNumberField(out, "heading_rad", p.heading_rad);
      out->append(",\"body\":\"");
      out->append(perception::ToString(p.body));
      out->append("\",\"hand\":\"");
      out->append(perception::ToString(p.hand));
      out->append("\",\"walking\":");
      out->append(p.walking ? "true" : "false");
      out->push_back('}');
    }
    out->push_back(']');
  }
  out->append("}\n");
}

// ---------------------------------------------------------------------------
// Reading: typed access to a parsed line, every failure a Violation.

using strict_json::CheckKeys;

const json& Member(const json& object, std::string_view key) { return *object.find(key); }

// The field name is built only on failure: these run for every number.
double GetDouble(const json& object, std::string_view key, const std::string& prefix) {
  const json& value = Member(object, key);
  if (value.is_number()) {
    const double v = value.get<double>();
    if (std::isfinite(v)) return v;
  }
  return strict_json::Number(value, Join(prefix, key));
}

double GetElement(const json& array, std::size_t i, std::string_view array_field) {
  const json& value = array[i];
  if (value.is_number()) {
    const double v = value.get<double>();
    if (std::isfinite(v)) return v;
  }
  return strict_json::Number(value, Index(array_field, i));
}

int GetInt(const json& object, std::string_view key, const std::string& prefix) {
  return strict_json::Integer(Member(object, key), Join(prefix, key));
}

const std::string& GetString(const json& object, std::string_view key, const std::string& prefix) {
  return strict_json::String(Member(object, key), Join(prefix, key));
}

bool GetBool(const json& object, std::string_view key, const std::string& prefix) {
  return strict_json::Bool(Member(object, key), Join(prefix, key));
}

const json& GetArray(const json& object, std::string_view key, const std::string& prefix) {
  return strict_json::Array(Member(object, key), Join(prefix, key));
}

using strict_json::Object;

Pose2 GetPose(const json& object, std::string_view key, const std::string& prefix) {
  const std::string field = Join(prefix, key);
  const json& pose = Object(Member(object, key), field);
  CheckKeys(pose, field, {"x_m", "y_m", "theta_rad"});
  const double x = GetDouble(pose, "x_m", field);
  const double y = GetDouble(pose, "y_m", field);
  const double theta = GetDouble(pose, "theta_rad", field);
  if (!(theta >= -M_PI && theta <= M_PI)) {
    Fail(Join(field, "theta_rad"),
         "angle " + Num(theta) + " rad is outside [-pi, pi] (angles are written wrapped)");
  }
  return Pose2(x, y, theta);
}

Eigen::Vector2d GetVector2(const json& object, std::string_view key, const std::string& prefix) {
  const json& array = GetArray(object, key, prefix);
  const std::string field = Join(prefix, key);
  if (array.size() != 2) {
    Fail(field, "has " + std::to_string(array.size()) + " numbers, expected 2 ([x, y])");
  }
  return {GetElement(array, 0, field), GetElement(array, 1, field)};
}

LogHeader DecodeHeader(const json& j) {
  if (!j.is_object()) {
    Fail("format",
         "the first line is a JSON " + std::string(j.type_name()) +
             ", expected the header object {\"format\":\"bcm-log\",\"version\":1,...}");
  }
  if (j.find("format") == j.end()) {
    Fail("format",
         "missing: the first line must be the header {\"format\":\"bcm-log\",\"version\":1,...}");
  }
  if (!j["format"].is_string() || j["format"].get_ref<const std::string&>() != kFormatName) {
    Fail("format", "value " + Shown(j["format"]) + " is not \"bcm-log\": not a bcm log");
  }
  if (j.find("version") == j.end()) Fail("version", "missing");
  LogHeader header;
  header.version = GetInt(j, "version", "");
  if (header.version != kLogFormatVersion) {
    Fail("version",
         "log format version " + std::to_string(header.version) +
             " is not supported: this reader knows version " + std::to_string(kLogFormatVersion));
  }
  CheckKeys(j, "", {"format", "version", "source"}, {"laser", "camera"});
  header.source = GetString(j, "source", "");
  if (auto it = j.find("laser"); it != j.end()) {
    const json& l = Object(*it, "laser");
    CheckKeys(l,
              "laser",
              {"angle_min_rad",
               "angle_increment_rad",
               "num_beams",
               "range_min_m",
               "range_max_m",
               "range_noise_sd_m",
               "rate_hz",
               "T_base_laser",
               "height_m"});
    LaserSetup laser;
    laser.angle_min_rad = GetDouble(l, "angle_min_rad", "laser");
    laser.angle_increment_rad = GetDouble(l, "angle_increment_rad", "laser");
    laser.num_beams = GetInt(l, "num_beams", "laser");
    laser.range_min_m = GetDouble(l, "range_min_m", "laser");
    laser.range_max_m = GetDouble(l, "range_max_m", "laser");
    laser.range_noise_sd_m = GetDouble(l, "range_noise_sd_m", "laser");
    laser.rate_hz = GetDouble(l, "rate_hz", "laser");
    laser.T_base_laser = GetPose(l, "T_base_laser", "laser");
    laser.height_m = GetDouble(l, "height_m", "laser");
    header.laser = laser;
  }
  if (auto it = j.find("camera"); it != j.end()) {
    const json& c = Object(*it, "camera");
    CheckKeys(c,
              "camera",
              {"width_px",
               "height_px",
               "fx_px",
               "fy_px",
               "cx_px",
               "cy_px",
               "rate_hz",
               "T_base_camera",
               "height_m"});
    CameraSetup camera;
    camera.width_px = GetInt(c, "width_px", "camera");
    camera.height_px = GetInt(c, "height_px", "camera");
    camera.fx_px = GetDouble(c, "fx_px", "camera");
    camera.fy_px = GetDouble(c, "fy_px", "camera");
    camera.cx_px = GetDouble(c, "cx_px", "camera");
    camera.cy_px = GetDouble(c, "cy_px", "camera");
    camera.rate_hz = GetDouble(c, "rate_hz", "camera");
    camera.T_base_camera = GetPose(c, "T_base_camera", "camera");
    camera.height_m = GetDouble(c, "height_m", "camera");
    header.camera = camera;
  }
  CheckHeader(header);
  return header;
}

perception::Skeleton2D DecodeSkeleton(const json& value, const std::string& field) {
  const json& object = Object(value, field);
  CheckKeys(object, field, {"keypoints"});
  const json& array = GetArray(object, "keypoints", field);
  const std::string keypoints_field = Join(field, "keypoints");
  constexpr std::size_t kNumbers = 3 * perception::kNumCoco18;
  if (array.size() != kNumbers) {
    Fail(keypoints_field,
         "has " + std::to_string(array.size()) + " numbers, expected " + std::to_string(kNumbers) +
             " (18 COCO-18 keypoints as x_px, y_px, confidence)");
  }
  perception::Skeleton2D skeleton;
  for (int k = 0; k < perception::kNumCoco18; ++k) {
    perception::Keypoint2D& keypoint = skeleton.keypoints[k];
    keypoint.p.x() = GetElement(array, 3 * k, keypoints_field);
    keypoint.p.y() = GetElement(array, 3 * k + 1, keypoints_field);
    keypoint.confidence = GetElement(array, 3 * k + 2, keypoints_field);
  }
  return skeleton;
}

PersonTruth DecodePersonTruth(const json& value, const std::string& field) {
  const json& object = Object(value, field);
  CheckKeys(
      object, field, {"id", "p_map_m", "v_map_mps", "heading_rad", "body", "hand", "walking"});
  PersonTruth person;
  person.id = GetInt(object, "id", field);
  person.p_map = GetVector2(object, "p_map_m", field);
  person.v_map = GetVector2(object, "v_map_mps", field);
  person.heading_rad = GetDouble(object, "heading_rad", field);
  try {
    person.body = perception::BodyBehaviorFromString(GetString(object, "body", field));
  } catch (const InputError& e) {
    Fail(Join(field, "body"), e.what());
  }
  try {
    person.hand = perception::HandBehaviorFromString(GetString(object, "hand", field));
  } catch (const InputError& e) {
    Fail(Join(field, "hand"), e.what());
  }
  person.walking = GetBool(object, "walking", field);
  return person;
}

LogRecord DecodeRecord(const json& j, const LogHeader& header) {
  if (!j.is_object()) {
    Fail("", "expected a record object, got a JSON " + std::string(j.type_name()));
  }
  auto type_it = j.find("type");
  if (type_it == j.end()) Fail("type", "missing (a record needs \"type\" and \"t\")");
  if (!type_it->is_string()) {
    Fail("type", "expected a string, got " + std::string(type_it->type_name()));
  }
  const std::string& type = type_it->get_ref<const std::string&>();
  LogRecord record;
  if (type == "odom") {
    CheckKeys(j, "", {"type", "t", "T_odom_base", "v_mps", "omega_radps"});
    OdometryRecord odom;
    odom.t = GetDouble(j, "t", "");
    odom.T_odom_base = GetPose(j, "T_odom_base", "");
    odom.v_mps = GetDouble(j, "v_mps", "");
    odom.omega_radps = GetDouble(j, "omega_radps", "");
    record = odom;
  } else if (type == "scan") {
    CheckKeys(j,
              "",
              {"type",
               "t",
               "angle_min_rad",
               "angle_increment_rad",
               "range_min_m",
               "range_max_m",
               "ranges_m"});
    ScanRecord scan_record;
    LaserScan& scan = scan_record.scan;
    scan.t = GetDouble(j, "t", "");
    scan.angle_min_rad = GetDouble(j, "angle_min_rad", "");
    scan.angle_increment_rad = GetDouble(j, "angle_increment_rad", "");
    scan.range_min_m = GetDouble(j, "range_min_m", "");
    scan.range_max_m = GetDouble(j, "range_max_m", "");
    const json& ranges = GetArray(j, "ranges_m", "");
    scan.ranges_m.reserve(ranges.size());
    for (std::size_t i = 0; i < ranges.size(); ++i) {
      scan.ranges_m.push_back(GetElement(ranges, i, "ranges_m"));
    }
    record = std::move(scan_record);
  } else if (type == "camera") {
    CheckKeys(j, "", {"type", "t", "people"});
    CameraRecord camera;
    camera.t = GetDouble(j, "t", "");
    const json& people = GetArray(j, "people", "");
    camera.people.reserve(people.size());
    for (std::size_t i = 0; i < people.size(); ++i) {
      camera.people.push_back(DecodeSkeleton(people[i], Index("people", i)));
    }
    record = std::move(camera);
  } else if (type == "truth") {
    CheckKeys(j, "", {"type", "t", "T_map_base", "people"});
    GroundTruthRecord truth;
    truth.t = GetDouble(j, "t", "");
    truth.T_map_base = GetPose(j, "T_map_base", "");
    const json& people = GetArray(j, "people", "");
    truth.people.reserve(people.size());
    for (std::size_t i = 0; i < people.size(); ++i) {
      truth.people.push_back(DecodePersonTruth(people[i], Index("people", i)));
    }
    record = std::move(truth);
  } else {
    Fail("type", "unknown record type \"" + type + "\" (known: odom, scan, camera, truth)");
  }
  CheckRecord(record, header);
  return record;
}

bool IsBlank(const std::string& line) {
  return std::all_of(line.begin(), line.end(), [](char c) { return c == ' ' || c == '\t'; });
}

// Parses one line strictly (repeated keys refused); a syntax error becomes a
// Violation naming where the parser was, with a hint for a cut line.
class LineParser {
 public:
  json Parse(const std::string& line) {
    try {
      return parser_.Parse(line);
    } catch (const strict_json::SyntaxError& e) {
      if (e.repeated_key) Fail(e.field, e.message);
      std::string message = e.message;
      // nlohmann counts lines within the parsed text, which is one line.
      if (const auto at = message.find("at line 1, column "); at != std::string::npos) {
        message.replace(at, std::strlen("at line 1, column "), "at column ");
      }
      std::string hint;
      const auto last = line.find_last_not_of(" \t");
      if (last == std::string::npos || line[last] != '}') {
        hint = " (truncated line? a record must end with '}')";
      }
      Fail(e.field, "not valid JSON: " + message + hint);
    }
  }

 private:
  strict_json::Parser parser_;
};

}  // namespace

// ---------------------------------------------------------------------------
// Equality and small helpers.

bool LogHeader::operator==(const LogHeader& o) const {
  return version == o.version && source == o.source && laser == o.laser && camera == o.camera;
}

bool WithinCoordinateLimit(double x, double y) {
  return std::abs(x) <= kMaxCoordinateM && std::abs(y) <= kMaxCoordinateM;
}

bool OdometryRecord::operator==(const OdometryRecord& o) const {
  return t == o.t && T_odom_base == o.T_odom_base && v_mps == o.v_mps &&
         omega_radps == o.omega_radps;
}

bool CameraRecord::operator==(const CameraRecord& o) const {
  return t == o.t && people == o.people;
}

bool PersonTruth::operator==(const PersonTruth& o) const {
  return id == o.id && p_map == o.p_map && v_map == o.v_map && heading_rad == o.heading_rad &&
         body == o.body && hand == o.hand && walking == o.walking;
}

bool GroundTruthRecord::operator==(const GroundTruthRecord& o) const {
  return t == o.t && T_map_base == o.T_map_base && people == o.people;
}

double RecordTime(const LogRecord& record) {
  switch (record.index()) {
    case 0:
      return std::get<OdometryRecord>(record).t;
    case 1:
      return std::get<ScanRecord>(record).scan.t;
    case 2:
      return std::get<CameraRecord>(record).t;
    default:
      return std::get<GroundTruthRecord>(record).t;
  }
}

bool LogReadOptions::IsValid(std::string* why) const {
  // Both values of the one flag are meaningful; kept for the Options pattern.
  if (why != nullptr) why->clear();
  return true;
}

std::string LogReadSummary::BriefReport() const {
  std::ostringstream out;
  out << "log: " << lines << " lines, " << records << " records read; skipped " << skipped_malformed
      << " malformed, " << skipped_out_of_order << " out of order, " << skipped_blank << " blank";
  return out.str();
}

// ---------------------------------------------------------------------------
// LogReader

struct LogReader::Impl {
  Impl(const std::string& path, const LogReadOptions& options)
      : path(path), options(options), lines(path) {}

  std::string path;
  LogReadOptions options;
  LineReader lines;
  LineParser parser;
  LogHeader header;
  LogReadSummary summary;
  std::string line;
  bool have_previous = false;
  double previous_t = 0.0;
  std::size_t previous_line = 0;

  // The next non-blank line, or false at the end of the file.
  bool NextLine() {
    while (lines.Next(&line)) {
      ++summary.lines;
      if (!IsBlank(line)) return true;
      ++summary.skipped_blank;
    }
    return false;
  }
};

LogReader::LogReader(const std::string& path, const LogReadOptions& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "LogReadOptions: ");
  impl_ = std::make_unique<Impl>(path, options);
  Impl& s = *impl_;
  if (!s.NextLine()) {
    throw ParseError(path,
                     0,
                     "format",
                     s.summary.lines == 0 ? "empty file: expected a bcm-log header line"
                                          : "only blank lines: expected a bcm-log header line");
  }
  try {
    s.header = DecodeHeader(s.parser.Parse(s.line));
  } catch (const Violation& v) {
    throw ParseError(path, s.lines.line_number(), v.field, "header: " + v.message);
  }
}

LogReader::~LogReader() = default;

const LogHeader& LogReader::header() const { return impl_->header; }

const LogReadSummary& LogReader::summary() const { return impl_->summary; }

std::optional<LogRecord> LogReader::Next() {
  Impl& s = *impl_;
  while (s.NextLine()) {
    const std::size_t line_number = s.lines.line_number();
    std::optional<LogRecord> record;
    try {
      record = DecodeRecord(s.parser.Parse(s.line), s.header);
    } catch (const Violation& v) {
      if (s.options.lenient) {
        ++s.summary.skipped_malformed;
        continue;
      }
      throw ParseError(s.path, line_number, v.field, v.message);
    }
    const double t = RecordTime(*record);
    if (s.have_previous && t < s.previous_t) {
      if (s.options.lenient) {
        ++s.summary.skipped_out_of_order;
        continue;
      }
      throw ParseError(s.path,
                       line_number,
                       "t",
                       "time " + Num(t) + " s is earlier than the previous record's " +
                           Num(s.previous_t) + " s (line " + std::to_string(s.previous_line) +
                           "); records must be in non-decreasing time");
    }
    s.have_previous = true;
    s.previous_t = t;
    s.previous_line = line_number;
    ++s.summary.records;
    return record;
  }
  return std::nullopt;
}

Log ReadLog(const std::string& path, const LogReadOptions& options, LogReadSummary* summary) {
  LogReader reader(path, options);
  Log log;
  log.header = reader.header();
  while (auto record = reader.Next()) log.records.push_back(std::move(*record));
  if (summary != nullptr) *summary = reader.summary();
  return log;
}

// ---------------------------------------------------------------------------
// LogWriter

struct LogWriter::Impl {
  ~Impl() {
    if (file != nullptr) std::fclose(file);  // only when the constructor threw
  }
  std::string path;
  LogHeader header;
  int flush_every = 64;
  std::FILE* file = nullptr;
  std::string line;  // reused buffer: one record's text
  std::size_t records_written = 0;
  bool have_previous = false;
  double previous_t = 0.0;

  [[noreturn]] void FailIo(const std::string& what) const {
    throw IoError("log '" + path + "': " + what + ": " + std::strerror(errno));
  }
  void WriteText(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), file) != text.size()) FailIo("write failed");
  }
};

LogWriter::LogWriter(const std::string& path, const LogHeader& header, int flush_every)
    : impl_(std::make_unique<Impl>()) {
  if (flush_every < 1) {
    throw InputError("LogWriter '" + path + "': flush_every " + std::to_string(flush_every) +
                     " must be >= 1");
  }
  std::string header_line;
  try {
    CheckHeader(header);
    header_line = HeaderLine(header);
  } catch (const Violation& v) {
    throw InputError("LogWriter '" + path + "': header field '" + v.field + "': " + v.message);
  }
  Impl& s = *impl_;
  s.path = path;
  s.header = header;
  s.flush_every = flush_every;
  s.file = std::fopen(path.c_str(), "wb");
  if (s.file == nullptr) s.FailIo("cannot create");
  s.WriteText(header_line);
  if (std::fflush(s.file) != 0) s.FailIo("flush failed");
}

LogWriter::~LogWriter() {
  if (impl_ && impl_->file != nullptr) {
    try {
      Close();
    } catch (const IoError&) {
      // Documented: a destructor cannot report; call Close() to see errors.
    }
  }
}

void LogWriter::Write(const LogRecord& record) {
  Impl& s = *impl_;
  // Built only on failure: Write runs for every record.
  auto where = [&] {
    return "LogWriter '" + s.path + "': record " + std::to_string(s.records_written) + " (" +
           TypeName(record) + ")";
  };
  if (s.file == nullptr) throw InputError(where() + ": the writer is closed");
  try {
    CheckRecord(record, s.header);
  } catch (const Violation& v) {
    throw InputError(where() + ": field '" + v.field + "': " + v.message);
  }
  const double t = RecordTime(record);
  if (s.have_previous && t < s.previous_t) {
    throw InputError(where() + ": field 't': time " + Num(t) +
                     " s is earlier than the previous record's " + Num(s.previous_t) +
                     " s; records must be in non-decreasing time");
  }
  s.line.clear();
  AppendRecord(&s.line, record);
  s.WriteText(s.line);
  s.have_previous = true;
  s.previous_t = t;
  ++s.records_written;
  if (s.records_written % static_cast<std::size_t>(s.flush_every) == 0 &&
      std::fflush(s.file) != 0) {
    s.FailIo("flush failed");
  }
}

void LogWriter::Close() {
  Impl& s = *impl_;
  if (s.file == nullptr) return;
  std::FILE* file = s.file;
  s.file = nullptr;
  const bool flushed = std::fflush(file) == 0;
  const int flush_errno = errno;
  const bool synced = flushed && ::fsync(::fileno(file)) == 0;
  const int sync_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (!flushed) {
    errno = flush_errno;
    s.FailIo("flush failed");
  }
  if (!synced) {
    errno = sync_errno;
    s.FailIo("fsync failed");
  }
  if (!closed) s.FailIo("close failed");
}

std::size_t LogWriter::records_written() const { return impl_->records_written; }

void WriteLog(const std::string& path, const Log& log) {
  // Check everything first so that a bad record leaves no half-written file.
  try {
    CheckHeader(log.header);
    (void)HeaderLine(log.header);
  } catch (const Violation& v) {
    throw InputError("WriteLog '" + path + "': header field '" + v.field + "': " + v.message);
  }
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    const LogRecord& record = log.records[i];
    auto where = [&] {
      return "WriteLog '" + path + "': record " + std::to_string(i) + " (" + TypeName(record) + ")";
    };
    try {
      CheckRecord(record, log.header);
    } catch (const Violation& v) {
      throw InputError(where() + ": field '" + v.field + "': " + v.message);
    }
    if (i > 0 && RecordTime(record) < RecordTime(log.records[i - 1])) {
      throw InputError(where() + ": field 't': time " + Num(RecordTime(record)) +
                       " s is earlier than the previous record's " +
                       Num(RecordTime(log.records[i - 1])) + " s");
    }
  }
  LogWriter writer(path, log.header);
  for (const LogRecord& record : log.records) writer.Write(record);
  writer.Close();
}

}  // namespace bcm::estimation
