#include "bcm/simulation/scenario.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/strict_json.h"

namespace bcm::simulation {
namespace {

using estimation::Pose2;
using json = nlohmann::json;

std::string Num(double x) { return FormatNumber(x, 17); }

// A field error found while checking a scenario: where (the JSON path) and
// what.
struct FieldError {
  std::string field;
  std::string message;
};

bool SameCameraModel(const CameraModel::Options& a, const CameraModel::Options& b) {
  return a.pixel_noise_sd_px == b.pixel_noise_sd_px && a.miss_probability == b.miss_probability &&
         a.min_distance_m == b.min_distance_m && a.max_distance_m == b.max_distance_m &&
         a.confidence_near == b.confidence_near && a.confidence_far == b.confidence_far &&
         a.confidence_sd == b.confidence_sd && a.occlusion == b.occlusion &&
         a.self_occlusion == b.self_occlusion && a.person_radius_m == b.person_radius_m &&
         a.min_keypoints == b.min_keypoints;
}

// ------------------------------------------------------------ validation

std::optional<FieldError> Check(const Scenario& s) {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(s.duration_s)) return FieldError{"duration_s", Num(s.duration_s) + " must be > 0"};
  if (!positive(s.ground_truth_rate_hz)) {
    return FieldError{"ground_truth_rate_hz", Num(s.ground_truth_rate_hz) + " must be > 0"};
  }
  try {
    s.world.Validate();
  } catch (const InputError& e) {
    return FieldError{"world", e.what()};
  }
  // Robot.
  std::string why;
  if (!s.robot.options.IsValid(&why)) return FieldError{"robot", why};
  if (!positive(s.robot.odometry_rate_hz)) {
    return FieldError{"robot.odometry_rate_hz", Num(s.robot.odometry_rate_hz) + " must be > 0"};
  }
  const double radius = s.robot.options.radius_m;
  const Pose2 start = s.robot.start.value_or(s.world.robot_post);
  if (!start.IsFinite()) return FieldError{"robot.start", "is not finite"};
  if (!s.world.IsFree(start.translation(), radius)) {
    return FieldError{"robot.start",
                      "(" + Num(start.x()) + ", " + Num(start.y()) +
                          ") is not free for the robot (radius " + Num(radius) + " m)"};
  }
  if (s.robot.route.size() == 1) return FieldError{"robot.route", "has 1 point (needs >= 2)"};
  for (std::size_t i = 0; i + 1 < s.robot.route.size(); ++i) {
    const auto& a = s.robot.route[i];
    const auto& b = s.robot.route[i + 1];
    if (!std::isfinite(a.x() + a.y() + b.x() + b.y())) {
      return FieldError{"robot.route", "point " + std::to_string(i) + " is not finite"};
    }
    if (!s.world.IsSegmentFree(a, b, radius)) {
      return FieldError{"robot.route",
                        "segment " + std::to_string(i) + " (" + Num(a.x()) + ", " + Num(a.y()) +
                            ") - (" + Num(b.x()) + ", " + Num(b.y()) +
                            ") passes within the robot's radius of a wall or object"};
    }
  }
  // Sensors.
  if (s.laser) {
    const estimation::LaserSetup& l = s.laser->setup;
    LaserModel::Options o = LaserModel::Options::FromSetup(l);
    o.spurious_max_range_probability = s.laser->spurious_max_range_probability;
    if (!o.IsValid(&why)) return FieldError{"sensors.laser", why};
    if (!positive(l.rate_hz))
      return FieldError{"sensors.laser.rate_hz", Num(l.rate_hz) + " must be > 0"};
    if (!(l.height_m > 0.0 && l.height_m <= 2.0)) {
      return FieldError{"sensors.laser.height_m", Num(l.height_m) + " must be in (0, 2]"};
    }
    if (!l.T_base_laser.IsFinite())
      return FieldError{"sensors.laser.T_base_laser", "is not finite"};
  }
  if (s.camera) {
    try {
      CameraModel model(s.camera->setup, s.camera->model);
    } catch (const std::invalid_argument& e) {
      return FieldError{"sensors.camera", e.what()};
    }
    if (!positive(s.camera->setup.rate_hz)) {
      return FieldError{"sensors.camera.rate_hz", Num(s.camera->setup.rate_hz) + " must be > 0"};
    }
  }
  // Visitors.
  const SpeedDistribution& v = s.speed;
  if (!(v.mean_mps > 0.0 && v.mean_mps <= 3.0)) {
    return FieldError{"visitors.speed.mean_mps", Num(v.mean_mps) + " must be in (0, 3]"};
  }
  if (!(v.sd_mps >= 0.0) || !std::isfinite(v.sd_mps)) {
    return FieldError{"visitors.speed.sd_mps", Num(v.sd_mps) + " must be >= 0"};
  }
  if (!(v.min_mps > 0.0 && v.min_mps <= v.mean_mps)) {
    return FieldError{"visitors.speed.min_mps", Num(v.min_mps) + " must be in (0, mean_mps]"};
  }
  if (!(v.max_mps >= v.mean_mps && v.max_mps <= 3.0)) {
    return FieldError{"visitors.speed.max_mps", Num(v.max_mps) + " must be in [mean_mps, 3]"};
  }
  const ArrivalProcess& a = s.arrivals;
  if (!(a.rate_per_min >= 0.0) || !std::isfinite(a.rate_per_min)) {
    return FieldError{"visitors.arrivals.rate_per_min", Num(a.rate_per_min) + " must be >= 0"};
  }
  if (!(a.start_s >= 0.0) || !std::isfinite(a.start_s)) {
    return FieldError{"visitors.arrivals.start_s", Num(a.start_s) + " must be >= 0"};
  }
  if (!(a.end_s >= a.start_s) || std::isnan(a.end_s)) {
    return FieldError{"visitors.arrivals.end_s", Num(a.end_s) + " must be >= start_s"};
  }
  if (a.max_present < 1) {
    return FieldError{"visitors.arrivals.max_present",
                      std::to_string(a.max_present) + " must be >= 1"};
  }
  if (a.rate_per_min > 0.0) {
    if (!a.mix.IsValid(&why)) return FieldError{"visitors.arrivals", why};
    try {  // the mix must be drawable in this world
      std::mt19937_64 rng(1);
      RandomNormalProgram(s.world, a.mix, rng);
    } catch (const InputError& e) {
      return FieldError{"visitors.arrivals.mix", e.what()};
    }
  }
  for (std::size_t i = 0; i < s.scripted.size(); ++i) {
    const ScriptedVisitor& sv = s.scripted[i];
    const std::string f = "visitors.scripted[" + std::to_string(i) + "]";
    if (!(sv.arrival_s >= 0.0) || !std::isfinite(sv.arrival_s)) {
      return FieldError{f + ".arrival_s", Num(sv.arrival_s) + " must be >= 0"};
    }
    if (sv.speed_mps && !(*sv.speed_mps > 0.0 && *sv.speed_mps <= 3.0)) {
      return FieldError{f + ".speed_mps", Num(*sv.speed_mps) + " must be in (0, 3]"};
    }
    if (sv.start && !s.world.IsFree(*sv.start, 0.2)) {
      return FieldError{
          f + ".start",
          "(" + Num(sv.start->x()) + ", " + Num(sv.start->y()) + ") is not free for a person"};
    }
    try {
      ValidateProgram(sv.program, s.world, "program");
    } catch (const InputError& e) {
      return FieldError{f + ".program", e.what()};
    }
  }
  for (std::size_t i = 0; i < s.replays.size(); ++i) {
    const ReplaySource& r = s.replays[i];
    const std::string f = "visitors.replay[" + std::to_string(i) + "]";
    if (r.path.empty()) return FieldError{f + ".path", "is empty"};
    if (!r.T_map_data.IsFinite()) return FieldError{f + ".T_map_data", "is not finite"};
    if (!std::isfinite(r.time_offset_s)) return FieldError{f + ".time_offset_s", "is not finite"};
    if (r.id_offset < 0) {
      return FieldError{f + ".id_offset", std::to_string(r.id_offset) + " must be >= 0"};
    }
  }
  return std::nullopt;
}

// ------------------------------------------------------------ JSON parsing

class Parser {
 public:
  Parser(std::string source, std::string base_dir)
      : source_(std::move(source)), base_dir_(std::move(base_dir)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw ParseError(source_, 0, field, message);
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return strict_json::Join(path, key);
  }
  static std::string Index(const std::string& path, std::size_t i) {
    return strict_json::Index(path, i);
  }

  // The library's strict JSON reader (bcm/core/strict_json.h), its
  // violations turned into this file's ParseError.
  template <typename F>
  auto Strict(F read) const {
    try {
      return read();
    } catch (const strict_json::Violation& v) {
      Fail(v.field, v.message);
    }
  }

  // Requires an object whose keys are all in `known` (each optional).
  void Keys(const json& j,
            const std::string& path,
            std::initializer_list<std::string_view> known) const {
    Strict([&] {
      strict_json::CheckKeys(strict_json::Object(j, path), path, {}, known);
      return 0;
    });
  }

  double Number(const json& j, const std::string& field) const {
    return Strict([&] { return strict_json::Number(j, field); });
  }
  int Integer(const json& j, const std::string& field) const {
    return Strict([&] { return strict_json::Integer(j, field); });
  }
  bool Bool(const json& j, const std::string& field) const {
    return Strict([&] { return strict_json::Bool(j, field); });
  }
  std::string String(const json& j, const std::string& field) const {
    return Strict([&] { return strict_json::String(j, field); });
  }
  Eigen::Vector2d Point(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 2) Fail(field, "must be a point [x, y] (metres)");
    return {Number(j[0], Index(field, 0)), Number(j[1], Index(field, 1))};
  }
  Pose2 Pose(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 3) Fail(field, "must be a pose [x, y, theta_rad]");
    return Pose2(Number(j[0], Index(field, 0)),
                 Number(j[1], Index(field, 1)),
                 Number(j[2], Index(field, 2)));
  }
  std::vector<Eigen::Vector2d> Points(const json& j, const std::string& field) const {
    if (!j.is_array()) Fail(field, "must be an array of points [[x, y], ...]");
    std::vector<Eigen::Vector2d> points;
    for (std::size_t i = 0; i < j.size(); ++i) points.push_back(Point(j[i], Index(field, i)));
    return points;
  }
  void Range(const json& j, const std::string& field, double* lo, double* hi) const {
    if (!j.is_array() || j.size() != 2) Fail(field, "must be a range [min, max]");
    *lo = Number(j[0], Index(field, 0));
    *hi = Number(j[1], Index(field, 1));
  }

  // Reads j[key] into *out when present.
  template <typename T, typename F>
  void Optional(const json& j, const std::string& path, const char* key, T* out, F read) const {
    auto it = j.find(key);
    if (it != j.end()) *out = read(*it, Join(path, key));
  }
  void Num(const json& j, const std::string& path, const char* key, double* out) const {
    Optional(j, path, key, out, [&](const json& v, const std::string& f) { return Number(v, f); });
  }
  void Int(const json& j, const std::string& path, const char* key, int* out) const {
    Optional(j, path, key, out, [&](const json& v, const std::string& f) { return Integer(v, f); });
  }
  void Flag(const json& j, const std::string& path, const char* key, bool* out) const {
    Optional(j, path, key, out, [&](const json& v, const std::string& f) { return Bool(v, f); });
  }

  World ParseWorld(const json& j, const std::string& path) const {
    if (j.is_object() && j.contains("builtin")) {
      Keys(j, path, {"builtin"});
      const std::string name = String(j["builtin"], Join(path, "builtin"));
      if (name != "exhibition")
        Fail(Join(path, "builtin"), "unknown builtin world '" + name + "' (known: exhibition)");
      return BuiltinExhibition();
    }
    Keys(j,
         path,
         {"name",
          "walls",
          "objects",
          "door_inside",
          "door_outside",
          "tour_path",
          "robot_post",
          "extent_min",
          "extent_max"});
    World w;
    w.name = "custom";
    Optional(j, path, "name", &w.name, [&](const json& v, const std::string& f) {
      return String(v, f);
    });
    if (auto it = j.find("walls"); it != j.end()) {
      if (!it->is_array()) Fail(Join(path, "walls"), "must be an array of polylines");
      for (std::size_t i = 0; i < it->size(); ++i) {
        w.walls.push_back(Points((*it)[i], Index(Join(path, "walls"), i)));
      }
    }
    if (auto it = j.find("objects"); it != j.end()) {
      if (!it->is_array()) Fail(Join(path, "objects"), "must be an array of objects");
      for (std::size_t i = 0; i < it->size(); ++i) {
        w.objects.push_back(ParseObject((*it)[i], Index(Join(path, "objects"), i)));
      }
    }
    for (const char* key : {"door_inside", "door_outside", "extent_min", "extent_max"}) {
      if (!j.contains(key)) Fail(Join(path, key), "is required");
    }
    w.door_inside = Point(j["door_inside"], Join(path, "door_inside"));
    w.door_outside = Point(j["door_outside"], Join(path, "door_outside"));
    w.extent_min = Point(j["extent_min"], Join(path, "extent_min"));
    w.extent_max = Point(j["extent_max"], Join(path, "extent_max"));
    Optional(j, path, "tour_path", &w.tour_path, [&](const json& v, const std::string& f) {
      return Points(v, f);
    });
    Optional(j, path, "robot_post", &w.robot_post, [&](const json& v, const std::string& f) {
      return Pose(v, f);
    });
    return w;
  }

  WorldObject ParseObject(const json& j, const std::string& path) const {
    Keys(j, path, {"name", "kind", "polygon", "zone"});
    WorldObject o;
    for (const char* key : {"name", "kind", "polygon"}) {
      if (!j.contains(key)) Fail(Join(path, key), "is required");
    }
    o.name = String(j["name"], Join(path, "name"));
    try {
      o.kind = ObjectKindFromString(String(j["kind"], Join(path, "kind")));
    } catch (const ParseError&) {
      throw;
    } catch (const InputError& e) {
      Fail(Join(path, "kind"), e.what());
    }
    o.polygon = Points(j["polygon"], Join(path, "polygon"));
    if (auto it = j.find("zone"); it != j.end()) {
      const std::string zp = Join(path, "zone");
      Keys(*it, zp, {"at", "radius_m", "facing_rad", "body"});
      if (!it->contains("at")) Fail(Join(zp, "at"), "is required");
      o.has_zone = true;
      o.zone.p_map = Point((*it)["at"], Join(zp, "at"));
      Num(*it, zp, "radius_m", &o.zone.radius_m);
      Num(*it, zp, "facing_rad", &o.zone.facing_rad);
      if (auto b = it->find("body"); b != it->end()) {
        try {
          o.zone.body = perception::BodyBehaviorFromString(String(*b, Join(zp, "body")));
        } catch (const ParseError&) {
          throw;
        } catch (const InputError& e) {
          Fail(Join(zp, "body"), e.what());
        }
      } else {
        o.zone.body = o.kind == ObjectKind::kTable   ? perception::BodyBehavior::kPickUp
                      : o.kind == ObjectKind::kBench ? perception::BodyBehavior::kSit
                                                     : perception::BodyBehavior::kStand;
      }
    }
    return o;
  }

  void ParseRobot(const json& j, const std::string& path, const World& world, RobotSetup* r) const {
    Keys(j,
         path,
         {"start",
          "route",
          "loop",
          "odometry_rate_hz",
          "max_v_mps",
          "max_omega_radps",
          "max_accel_mps2",
          "max_alpha_radps2",
          "lookahead_m",
          "goal_tolerance_m",
          "heading_tolerance_rad",
          "radius_m",
          "stop_distance_m",
          "odometry_noise"});
    if (auto it = j.find("start"); it != j.end()) r->start = Pose(*it, Join(path, "start"));
    if (auto it = j.find("route"); it != j.end()) {
      const std::string f = Join(path, "route");
      if (it->is_string()) {
        const std::string name = it->get<std::string>();
        if (name == "tour_path") {
          r->route = world.tour_path;
        } else if (name == "none") {
          r->route.clear();
        } else {
          Fail(f, "unknown route '" + name + "' (known: tour_path, none, or [[x, y], ...])");
        }
      } else {
        r->route = Points(*it, f);
      }
    }
    Flag(j, path, "loop", &r->loop);
    Num(j, path, "odometry_rate_hz", &r->odometry_rate_hz);
    Robot::Options& o = r->options;
    Num(j, path, "max_v_mps", &o.max_v_mps);
    Num(j, path, "max_omega_radps", &o.max_omega_radps);
    Num(j, path, "max_accel_mps2", &o.max_accel_mps2);
    Num(j, path, "max_alpha_radps2", &o.max_alpha_radps2);
    Num(j, path, "lookahead_m", &o.lookahead_m);
    Num(j, path, "goal_tolerance_m", &o.goal_tolerance_m);
    Num(j, path, "heading_tolerance_rad", &o.heading_tolerance_rad);
    Num(j, path, "radius_m", &o.radius_m);
    Num(j, path, "stop_distance_m", &o.stop_distance_m);
    if (auto it = j.find("odometry_noise"); it != j.end()) {
      const std::string np = Join(path, "odometry_noise");
      Keys(*it, np, {"trans_var_per_m", "trans_var_per_rad", "rot_var_per_rad", "rot_var_per_m"});
      Num(*it, np, "trans_var_per_m", &o.odometry_noise.trans_var_per_m);
      Num(*it, np, "trans_var_per_rad", &o.odometry_noise.trans_var_per_rad);
      Num(*it, np, "rot_var_per_rad", &o.odometry_noise.rot_var_per_rad);
      Num(*it, np, "rot_var_per_m", &o.odometry_noise.rot_var_per_m);
    }
  }

  void ParseSensors(const json& j, const std::string& path, Scenario* s) const {
    Keys(j, path, {"laser", "camera"});
    if (auto it = j.find("laser"); it != j.end()) {
      if (it->is_null()) {
        s->laser.reset();
      } else {
        const std::string lp = Join(path, "laser");
        Keys(*it,
             lp,
             {"angle_min_rad",
              "angle_increment_rad",
              "num_beams",
              "range_min_m",
              "range_max_m",
              "range_noise_sd_m",
              "rate_hz",
              "T_base_laser",
              "height_m",
              "spurious_max_range_probability"});
        LaserSensor l = s->laser.value_or(LaserSensor{});
        Num(*it, lp, "angle_min_rad", &l.setup.angle_min_rad);
        Num(*it, lp, "angle_increment_rad", &l.setup.angle_increment_rad);
        Int(*it, lp, "num_beams", &l.setup.num_beams);
        Num(*it, lp, "range_min_m", &l.setup.range_min_m);
        Num(*it, lp, "range_max_m", &l.setup.range_max_m);
        Num(*it, lp, "range_noise_sd_m", &l.setup.range_noise_sd_m);
        Num(*it, lp, "rate_hz", &l.setup.rate_hz);
        Optional(*it,
                 lp,
                 "T_base_laser",
                 &l.setup.T_base_laser,
                 [&](const json& v, const std::string& f) { return Pose(v, f); });
        Num(*it, lp, "height_m", &l.setup.height_m);
        Num(*it, lp, "spurious_max_range_probability", &l.spurious_max_range_probability);
        s->laser = l;
      }
    }
    if (auto it = j.find("camera"); it != j.end()) {
      if (it->is_null()) {
        s->camera.reset();
      } else {
        const std::string cp = Join(path, "camera");
        Keys(*it,
             cp,
             {"width_px",
              "height_px",
              "fx_px",
              "fy_px",
              "cx_px",
              "cy_px",
              "rate_hz",
              "T_base_camera",
              "height_m",
              "model"});
        CameraSensor c = s->camera.value_or(CameraSensor{});
        Int(*it, cp, "width_px", &c.setup.width_px);
        Int(*it, cp, "height_px", &c.setup.height_px);
        Num(*it, cp, "fx_px", &c.setup.fx_px);
        Num(*it, cp, "fy_px", &c.setup.fy_px);
        Num(*it, cp, "cx_px", &c.setup.cx_px);
        Num(*it, cp, "cy_px", &c.setup.cy_px);
        Num(*it, cp, "rate_hz", &c.setup.rate_hz);
        Optional(*it,
                 cp,
                 "T_base_camera",
                 &c.setup.T_base_camera,
                 [&](const json& v, const std::string& f) { return Pose(v, f); });
        Num(*it, cp, "height_m", &c.setup.height_m);
        if (auto m = it->find("model"); m != it->end()) {
          const std::string mp = Join(cp, "model");
          Keys(*m,
               mp,
               {"pixel_noise_sd_px",
                "miss_probability",
                "min_distance_m",
                "max_distance_m",
                "confidence_near",
                "confidence_far",
                "confidence_sd",
                "occlusion",
                "self_occlusion",
                "person_radius_m",
                "min_keypoints"});
          CameraModel::Options& o = c.model;
          Num(*m, mp, "pixel_noise_sd_px", &o.pixel_noise_sd_px);
          Num(*m, mp, "miss_probability", &o.miss_probability);
          Num(*m, mp, "min_distance_m", &o.min_distance_m);
          Num(*m, mp, "max_distance_m", &o.max_distance_m);
          Num(*m, mp, "confidence_near", &o.confidence_near);
          Num(*m, mp, "confidence_far", &o.confidence_far);
          Num(*m, mp, "confidence_sd", &o.confidence_sd);
          Flag(*m, mp, "occlusion", &o.occlusion);
          Flag(*m, mp, "self_occlusion", &o.self_occlusion);
          Num(*m, mp, "person_radius_m", &o.person_radius_m);
          Int(*m, mp, "min_keypoints", &o.min_keypoints);
        }
        s->camera = c;
      }
    }
  }

  ProgramStep ParseStep(const json& j, const std::string& path) const {
    Keys(j, path, {"do", "at", "along", "duration_s", "hand", "facing_rad"});
    if (!j.contains("do")) Fail(Join(path, "do"), "is required (what the step does)");
    ProgramStep step;
    try {
      step.kind = StepKindFromString(String(j["do"], Join(path, "do")));
    } catch (const ParseError&) {
      throw;
    } catch (const InputError& e) {
      Fail(Join(path, "do"), e.what());
    }
    if (j.contains("at") && j.contains("along")) {
      Fail(Join(path, "along"), "give either 'at' or 'along', not both");
    }
    if (auto it = j.find("at"); it != j.end()) {
      if (it->is_string()) {
        step.place = Place::Zone(it->get<std::string>());
      } else {
        step.place = Place::Point(Point(*it, Join(path, "at")));
      }
    }
    if (auto it = j.find("along"); it != j.end()) {
      step.place = Place::TourPath(Number(*it, Join(path, "along")));
    }
    Num(j, path, "duration_s", &step.duration_s);
    if (auto it = j.find("hand"); it != j.end()) {
      try {
        step.hand = perception::HandBehaviorFromString(String(*it, Join(path, "hand")));
      } catch (const ParseError&) {
        throw;
      } catch (const InputError& e) {
        Fail(Join(path, "hand"), e.what());
      }
    }
    if (auto it = j.find("facing_rad"); it != j.end()) {
      step.facing_rad = Number(*it, Join(path, "facing_rad"));
    }
    return step;
  }

  void ParseVisitors(const json& j, const std::string& path, Scenario* s) const {
    Keys(j, path, {"speed", "arrivals", "scripted", "replay"});
    if (auto it = j.find("speed"); it != j.end()) {
      const std::string sp = Join(path, "speed");
      Keys(*it, sp, {"mean_mps", "sd_mps", "min_mps", "max_mps"});
      Num(*it, sp, "mean_mps", &s->speed.mean_mps);
      Num(*it, sp, "sd_mps", &s->speed.sd_mps);
      Num(*it, sp, "min_mps", &s->speed.min_mps);
      Num(*it, sp, "max_mps", &s->speed.max_mps);
    }
    if (auto it = j.find("arrivals"); it != j.end()) {
      const std::string ap = Join(path, "arrivals");
      Keys(*it,
           ap,
           {"rate_per_min",
            "start_s",
            "end_s",
            "max_present",
            "mix",
            "posters_per_visit",
            "look_s",
            "sit_s",
            "pick_up_s"});
      ArrivalProcess& a = s->arrivals;
      Num(*it, ap, "rate_per_min", &a.rate_per_min);
      Num(*it, ap, "start_s", &a.start_s);
      Num(*it, ap, "end_s", &a.end_s);
      Int(*it, ap, "max_present", &a.max_present);
      if (auto m = it->find("mix"); m != it->end()) {
        const std::string mp = Join(ap, "mix");
        Keys(*m, mp, {"posters", "guidebook", "bench"});
        Num(*m, mp, "posters", &a.mix.weight_posters);
        Num(*m, mp, "guidebook", &a.mix.weight_guidebook);
        Num(*m, mp, "bench", &a.mix.weight_bench);
      }
      if (auto r = it->find("posters_per_visit"); r != it->end()) {
        const std::string f = Join(ap, "posters_per_visit");
        if (!r->is_array() || r->size() != 2) Fail(f, "must be a range [min, max]");
        a.mix.min_posters = Integer((*r)[0], Index(f, 0));
        a.mix.max_posters = Integer((*r)[1], Index(f, 1));
      }
      if (auto r = it->find("look_s"); r != it->end()) {
        Range(*r, Join(ap, "look_s"), &a.mix.min_look_s, &a.mix.max_look_s);
      }
      if (auto r = it->find("sit_s"); r != it->end()) {
        Range(*r, Join(ap, "sit_s"), &a.mix.min_sit_s, &a.mix.max_sit_s);
      }
      Num(*it, ap, "pick_up_s", &a.mix.pick_up_s);
    }
    if (auto it = j.find("scripted"); it != j.end()) {
      const std::string sp = Join(path, "scripted");
      if (!it->is_array()) Fail(sp, "must be an array of visitors");
      for (std::size_t i = 0; i < it->size(); ++i) {
        const json& v = (*it)[i];
        const std::string vp = Index(sp, i);
        Keys(v, vp, {"label", "arrival_s", "speed_mps", "start", "program"});
        ScriptedVisitor sv;
        Optional(v, vp, "label", &sv.label, [&](const json& x, const std::string& f) {
          return String(x, f);
        });
        Num(v, vp, "arrival_s", &sv.arrival_s);
        if (auto x = v.find("speed_mps"); x != v.end())
          sv.speed_mps = Number(*x, Join(vp, "speed_mps"));
        if (auto x = v.find("start"); x != v.end()) sv.start = Point(*x, Join(vp, "start"));
        const std::string pp = Join(vp, "program");
        if (!v.contains("program") || !v["program"].is_array() || v["program"].empty()) {
          Fail(pp, "is required: a non-empty array of steps");
        }
        for (std::size_t k = 0; k < v["program"].size(); ++k) {
          sv.program.push_back(ParseStep(v["program"][k], Index(pp, k)));
        }
        s->scripted.push_back(std::move(sv));
      }
    }
    if (auto it = j.find("replay"); it != j.end()) {
      const std::string rp = Join(path, "replay");
      if (!it->is_array()) Fail(rp, "must be an array of replay sources");
      for (std::size_t i = 0; i < it->size(); ++i) {
        const json& v = (*it)[i];
        const std::string vp = Index(rp, i);
        Keys(v, vp, {"path", "T_map_data", "time_offset_s", "id_offset"});
        ReplaySource r;
        if (!v.contains("path")) Fail(Join(vp, "path"), "is required");
        r.path = String(v["path"], Join(vp, "path"));
        if (!r.path.empty() && r.path[0] != '/' && !base_dir_.empty())
          r.path = base_dir_ + "/" + r.path;
        Optional(v, vp, "T_map_data", &r.T_map_data, [&](const json& x, const std::string& f) {
          return Pose(x, f);
        });
        Num(v, vp, "time_offset_s", &r.time_offset_s);
        Int(v, vp, "id_offset", &r.id_offset);
        s->replays.push_back(std::move(r));
      }
    }
  }

  Scenario ParseScenario(const json& j) const {
    Keys(j,
         "",
         {"name", "duration_s", "ground_truth_rate_hz", "world", "robot", "sensors", "visitors"});
    Scenario s;
    s.laser = LaserSensor{};
    s.camera = CameraSensor{};
    s.arrivals.rate_per_min = 0.0;  // a file has visitors only when it says so
    Optional(
        j, "", "name", &s.name, [&](const json& v, const std::string& f) { return String(v, f); });
    Num(j, "", "duration_s", &s.duration_s);
    Num(j, "", "ground_truth_rate_hz", &s.ground_truth_rate_hz);
    if (!j.contains("world"))
      Fail("world", "is required ({\"builtin\": \"exhibition\"} or a world)");
    s.world = ParseWorld(j["world"], "world");
    s.robot.route = s.world.tour_path;
    if (auto it = j.find("robot"); it != j.end()) ParseRobot(*it, "robot", s.world, &s.robot);
    if (auto it = j.find("sensors"); it != j.end()) ParseSensors(*it, "sensors", &s);
    if (auto it = j.find("visitors"); it != j.end()) ParseVisitors(*it, "visitors", &s);
    return s;
  }

 private:
  std::string source_;
  std::string base_dir_;
};

}  // namespace

bool RobotSetup::operator==(const RobotSetup& o) const {
  return start == o.start && route == o.route && loop == o.loop &&
         odometry_rate_hz == o.odometry_rate_hz && options == o.options;
}
bool LaserSensor::operator==(const LaserSensor& o) const {
  return setup == o.setup && spurious_max_range_probability == o.spurious_max_range_probability;
}
bool CameraSensor::operator==(const CameraSensor& o) const {
  return setup == o.setup && SameCameraModel(model, o.model);
}
bool SpeedDistribution::operator==(const SpeedDistribution& o) const {
  return mean_mps == o.mean_mps && sd_mps == o.sd_mps && min_mps == o.min_mps &&
         max_mps == o.max_mps;
}
bool ArrivalProcess::operator==(const ArrivalProcess& o) const {
  return rate_per_min == o.rate_per_min && start_s == o.start_s && end_s == o.end_s &&
         max_present == o.max_present && mix == o.mix;
}
bool ScriptedVisitor::operator==(const ScriptedVisitor& o) const {
  return label == o.label && arrival_s == o.arrival_s && speed_mps == o.speed_mps &&
         start == o.start && program == o.program;
}
bool ReplaySource::operator==(const ReplaySource& o) const {
  return path == o.path && T_map_data == o.T_map_data && time_offset_s == o.time_offset_s &&
         id_offset == o.id_offset;
}
bool Scenario::operator==(const Scenario& o) const {
  return name == o.name && world == o.world && robot == o.robot && laser == o.laser &&
         camera == o.camera && ground_truth_rate_hz == o.ground_truth_rate_hz && speed == o.speed &&
         arrivals == o.arrivals && scripted == o.scripted && replays == o.replays &&
         duration_s == o.duration_s;
}

void Scenario::Validate() const {
  if (auto error = Check(*this)) {
    throw InputError("scenario '" + name + "': " + error->field + ": " + error->message);
  }
}

Scenario BuiltinExhibitionScenario() {
  using perception::HandBehavior;
  Scenario s;
  s.name = "exhibition";
  s.world = BuiltinExhibition();
  s.robot.route = s.world.tour_path;
  s.robot.loop = true;
  LaserSensor laser;
  laser.setup.T_base_laser = Pose2(0.2, 0.0, 0.0);
  laser.setup.height_m = 0.3;
  s.laser = laser;
  CameraSensor camera;
  camera.setup.T_base_camera = Pose2(0.1, 0.0, 0.0);
  camera.setup.height_m = 0.8;
  s.camera = camera;
  s.arrivals.rate_per_min = 1.5;
  s.duration_s = 120.0;
  {
    ScriptedVisitor v;
    v.label = "normal: guidebook, poster";
    v.arrival_s = 0.0;
    v.program = {ProgramStep::Make(StepKind::kPickUp, Place::Zone("table"), 2.5),
                 ProgramStep::Make(StepKind::kStandAndLook, Place::Zone("poster_6"), 15.0),
                 ProgramStep::Make(StepKind::kStandAndLook, Place::Zone("poster_5"), 12.0),
                 ProgramStep::Make(StepKind::kLeave, Place::Here(), 0.0)};
    s.scripted.push_back(v);
  }
  {
    ScriptedVisitor v;
    v.label = "normal: poster, bench";
    v.arrival_s = 4.0;
    v.program = {ProgramStep::Make(StepKind::kStandAndLook, Place::Zone("poster_1"), 12.0),
                 ProgramStep::Make(StepKind::kSit, Place::Zone("bench"), 40.0),
                 ProgramStep::Make(StepKind::kLeave, Place::Here(), 0.0)};
    s.scripted.push_back(v);
  }
  {
    ScriptedVisitor v;
    v.label = "abnormal: waves at the display case";
    v.arrival_s = 10.0;
    v.program = {
        ProgramStep::Make(
            StepKind::kStandAndLook, Place::Zone("display_case"), 15.0, HandBehavior::kWave),
        ProgramStep::Make(StepKind::kLeave, Place::Here(), 0.0)};
    s.scripted.push_back(v);
  }
  {
    ScriptedVisitor v;
    v.label = "abnormal: obstructs the tour path, phoning";
    v.arrival_s = 25.0;
    v.program = {
        ProgramStep::Make(StepKind::kObstruct, Place::TourPath(0.3), 30.0, HandBehavior::kPhone),
        ProgramStep::Make(StepKind::kLeave, Place::Here(), 0.0)};
    s.scripted.push_back(v);
  }
  return s;
}

Scenario ParseScenario(const std::string& json_text,
                       const std::string& source,
                       const std::string& base_dir) {
  json j;
  try {
    strict_json::Parser parser;
    j = parser.Parse(json_text);
  } catch (const strict_json::SyntaxError& e) {
    if (e.repeated_key) throw ParseError(source, 0, e.field, e.message);
    throw ParseError(
        source, strict_json::LineAt(json_text, e.byte), e.field, "JSON syntax error: " + e.message);
  }
  Parser parser(source, base_dir);
  Scenario s = parser.ParseScenario(j);
  if (auto error = Check(s)) throw ParseError(source, 0, error->field, error->message);
  return s;
}

Scenario LoadScenario(const std::string& path) {
  RequireRegularFile(path, "scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open scenario file '" + path + "'");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw IoError("cannot read scenario file '" + path + "'");
  const std::size_t slash = path.find_last_of('/');
  const std::string base_dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return ParseScenario(content.str(), path, base_dir);
}

}  // namespace bcm::simulation
