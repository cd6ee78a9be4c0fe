#include "bcm/simulation/visitor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"

#include "sim_random.h"

namespace bcm::simulation {
namespace {

using estimation::Pose2;
using perception::BodyBehavior;
using perception::HandBehavior;

constexpr std::string_view kStepNames[kNumStepKinds] = {
    "walk_to", "stand_and_look", "stand", "pick_up", "sit", "obstruct", "leave"};

constexpr double kPersonClearanceM = 0.2;  // a standing person's footprint radius
constexpr double kFloorSeatHeightM = 0.2;  // pelvis height when sitting on the floor
constexpr double kBenchSeatHeightM = 0.45;
constexpr double kReplayWalkingSpeedMps = 0.25;

bool Finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

std::string Str(const Eigen::Vector2d& p) { return FormatPoint(p); }

bool IsActivity(StepKind kind) { return kind != StepKind::kWalkTo && kind != StepKind::kLeave; }

}  // namespace

std::string_view ToString(StepKind kind) {
  const int i = static_cast<int>(kind);
  BCM_CHECK(i >= 0 && i < kNumStepKinds, "StepKind value " << i);
  return kStepNames[i];
}

StepKind StepKindFromString(std::string_view name) {
  for (int i = 0; i < kNumStepKinds; ++i) {
    if (kStepNames[i] == name) return static_cast<StepKind>(i);
  }
  std::string known;
  for (int i = 0; i < kNumStepKinds; ++i) known += (i ? ", " : "") + std::string(kStepNames[i]);
  throw InputError("unknown program step '" + std::string(name) + "' (known: " + known + ")");
}

std::string_view ToString(VisitorKind kind) {
  switch (kind) {
    case VisitorKind::kScripted:
      return "scripted";
    case VisitorKind::kRandom:
      return "random";
    case VisitorKind::kReplay:
      return "replay";
  }
  BCM_CHECK(false, "VisitorKind value " << static_cast<int>(kind));
}

bool Place::operator==(const Place& o) const {
  if (type != o.type) return false;
  switch (type) {
    case Type::kHere:
      return true;
    case Type::kZone:
      return zone == o.zone;
    case Type::kPoint:
      return point == o.point;
    case Type::kTourPath:
      return tour_fraction == o.tour_fraction;
  }
  return false;
}

bool ProgramStep::operator==(const ProgramStep& o) const {
  return kind == o.kind && place == o.place && duration_s == o.duration_s && hand == o.hand &&
         facing_rad == o.facing_rad;
}

void ValidateProgram(const Program& program, const World& world, const std::string& where) {
  for (std::size_t i = 0; i < program.size(); ++i) {
    const ProgramStep& step = program[i];
    const std::string at =
        where + ": step " + std::to_string(i) + " (" + std::string(ToString(step.kind)) + "): ";
    if (step.kind == StepKind::kLeave && i + 1 != program.size()) {
      throw InputError(at + "leave must be the last step (" +
                       std::to_string(program.size() - i - 1) + " steps follow it)");
    }
    const Place& place = step.place;
    switch (place.type) {
      case Place::Type::kHere:
        if (step.kind == StepKind::kWalkTo) throw InputError(at + "walk_to needs a place");
        if (step.kind == StepKind::kStandAndLook) {
          throw InputError(at + "stand_and_look needs a poster or exhibit zone");
        }
        if (step.kind == StepKind::kObstruct) {
          throw InputError(at + "obstruct needs a place on the tour path");
        }
        break;
      case Place::Type::kZone: {
        if (!world.HasObject(place.zone)) {
          try {
            world.Object(place.zone);
          } catch (const InputError& e) {
            throw InputError(at + e.what());
          }
        }
        const WorldObject& object = world.Object(place.zone);
        if (!object.has_zone) {
          throw InputError(at + "object '" + place.zone + "' (" +
                           std::string(ToString(object.kind)) + ") has no activity zone");
        }
        if (step.kind == StepKind::kStandAndLook && object.kind != ObjectKind::kPoster &&
            object.kind != ObjectKind::kExhibit) {
          throw InputError(at + "stand_and_look needs a poster or exhibit, '" + place.zone +
                           "' is a " + std::string(ToString(object.kind)));
        }
        if (step.kind == StepKind::kPickUp && object.kind != ObjectKind::kTable) {
          throw InputError(at + "pick_up at a zone needs a table, '" + place.zone + "' is a " +
                           std::string(ToString(object.kind)));
        }
        if (step.kind == StepKind::kObstruct) {
          throw InputError(at + "obstruct needs a place on the tour path, not a zone");
        }
        break;
      }
      case Place::Type::kPoint:
        if (!Finite(place.point)) throw InputError(at + "the point is not finite");
        if (!world.IsFree(place.point, kPersonClearanceM)) {
          throw InputError(at + "point " + Str(place.point) +
                           " is not free for a person (0.2 m from every wall and object, inside "
                           "the world's extent)");
        }
        if (step.kind == StepKind::kStandAndLook || step.kind == StepKind::kObstruct) {
          throw InputError(at + std::string(ToString(step.kind)) +
                           (step.kind == StepKind::kObstruct ? " needs a place on the tour path"
                                                             : " needs a poster or exhibit zone"));
        }
        break;
      case Place::Type::kTourPath: {
        if (world.tour_path.size() < 2) {
          throw InputError(at + "the world '" + world.name + "' has no tour path");
        }
        if (!(place.tour_fraction >= 0.0 && place.tour_fraction <= 1.0)) {
          std::ostringstream s;
          s << at << "tour path fraction " << place.tour_fraction << " is not in [0, 1]";
          throw InputError(s.str());
        }
        const Eigen::Vector2d p = world.TourPathPoint(place.tour_fraction);
        if (!world.IsFree(p, kPersonClearanceM)) {
          throw InputError(at + "the tour path point " + Str(p) + " is not free for a person");
        }
        if (step.kind == StepKind::kStandAndLook) {
          throw InputError(at + "stand_and_look needs a poster or exhibit zone");
        }
        break;
      }
    }
    if (IsActivity(step.kind)) {
      if (!(step.duration_s > 0.0) || !std::isfinite(step.duration_s)) {
        std::ostringstream s;
        s << at << "duration_s = " << step.duration_s << " must be finite and > 0";
        throw InputError(s.str());
      }
    } else if (step.duration_s != 0.0) {
      std::ostringstream s;
      s << at << "duration_s = " << step.duration_s << " must be 0 (it takes as long as the walk)";
      throw InputError(s.str());
    }
    if (step.hand != HandBehavior::kNone &&
        (step.kind == StepKind::kWalkTo || step.kind == StepKind::kPickUp ||
         step.kind == StepKind::kLeave)) {
      throw InputError(at + "hand behavior '" + std::string(perception::ToString(step.hand)) +
                       "' is only done while standing or sitting");
    }
    if (step.facing_rad && !std::isfinite(*step.facing_rad)) {
      throw InputError(at + "facing_rad is not finite");
    }
    if (step.facing_rad && !IsActivity(step.kind)) {
      throw InputError(at + "facing_rad is only meaningful for an activity");
    }
  }
}

// ---------------------------------------------------------------- Navigator

Navigator::Navigator(const World& world, double clearance_m)
    : world_(world), clearance_m_(clearance_m) {
  world_.Validate();
  if (!(clearance_m > 0.0 && clearance_m <= 1.0)) {
    std::ostringstream s;
    s << "Navigator: clearance_m = " << clearance_m << " must be in (0, 1]";
    throw InputError(s.str());
  }
  const double offset = 1.6 * clearance_m + 0.05;
  std::vector<Eigen::Vector2d> candidates;
  auto bisector_nodes = [&](const Eigen::Vector2d& prev,
                            const Eigen::Vector2d& v,
                            const Eigen::Vector2d& next,
                            bool both_sides) {
    Eigen::Vector2d d = (v - prev).normalized() + (v - next).normalized();
    if (d.norm() < 1e-9) d = Eigen::Vector2d(-(next - prev).y(), (next - prev).x());
    d.normalize();
    candidates.push_back(v + offset * d);
    if (both_sides) candidates.push_back(v - offset * d);
  };
  for (const WorldObject& object : world_.objects) {
    const auto& poly = object.polygon;
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
      bisector_nodes(poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n], false);
    }
    if (object.has_zone) candidates.push_back(object.zone.p_map);
  }
  for (const auto& wall : world_.walls) {
    for (std::size_t i = 1; i + 1 < wall.size(); ++i) {
      bisector_nodes(wall[i - 1], wall[i], wall[i + 1], true);
    }
    // Around the free ends of a wall (door jambs).
    for (std::size_t e : {std::size_t{0}, wall.size() - 1}) {
      const Eigen::Vector2d end = wall[e];
      const Eigen::Vector2d inner = wall[e == 0 ? 1 : wall.size() - 2];
      const Eigen::Vector2d dir = (end - inner).normalized();
      const Eigen::Vector2d perp(-dir.y(), dir.x());
      candidates.push_back(end + offset * dir + offset * perp);
      candidates.push_back(end + offset * dir - offset * perp);
    }
  }
  candidates.push_back(world_.door_inside);
  candidates.push_back(world_.door_outside);
  for (const Eigen::Vector2d& c : candidates) {
    if (world_.IsFree(c, clearance_m_)) nodes_.push_back(c);
  }
  edges_.resize(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    for (std::size_t j = i + 1; j < nodes_.size(); ++j) {
      if (world_.IsSegmentFree(nodes_[i], nodes_[j], clearance_m_)) {
        const double d = (nodes_[i] - nodes_[j]).norm();
        edges_[i].push_back({static_cast<int>(j), d});
        edges_[j].push_back({static_cast<int>(i), d});
      }
    }
  }
}

std::optional<std::vector<Eigen::Vector2d>> Navigator::Plan(const Eigen::Vector2d& from,
                                                            const Eigen::Vector2d& to) const {
  if (!Finite(from) || !Finite(to)) return std::nullopt;
  if (!world_.IsFree(from, clearance_m_) || !world_.IsFree(to, clearance_m_)) return std::nullopt;
  if (world_.IsSegmentFree(from, to, clearance_m_)) {
    return std::vector<Eigen::Vector2d>{from, to};
  }
  // Dijkstra over the nodes plus from (index n) and to (index n + 1).
  const int n = static_cast<int>(nodes_.size());
  const int source = n, target = n + 1;
  std::vector<std::vector<std::pair<int, double>>> extra(n + 2);
  for (int i = 0; i < n; ++i) {
    if (world_.IsSegmentFree(from, nodes_[i], clearance_m_)) {
      extra[source].push_back({i, (from - nodes_[i]).norm()});
    }
    if (world_.IsSegmentFree(nodes_[i], to, clearance_m_)) {
      extra[i].push_back({target, (to - nodes_[i]).norm()});
    }
  }
  std::vector<double> dist(n + 2, std::numeric_limits<double>::infinity());
  std::vector<int> previous(n + 2, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  dist[source] = 0.0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[u]) continue;
    if (u == target) break;
    auto relax = [&](int v, double w) {
      if (dist[u] + w < dist[v]) {
        dist[v] = dist[u] + w;
        previous[v] = u;
        queue.push({dist[v], v});
      }
    };
    if (u < n) {
      for (const auto& [v, w] : edges_[u]) relax(v, w);
    }
    for (const auto& [v, w] : extra[u]) relax(v, w);
  }
  if (previous[target] < 0) return std::nullopt;
  std::vector<Eigen::Vector2d> path;
  for (int v = target; v >= 0; v = previous[v]) {
    path.push_back(v == source ? from : v == target ? to : nodes_[v]);
    if (v == source) break;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

// ------------------------------------------------------ random programs

bool RandomProgramOptions::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  // Durations in seconds: finite and > 0, each maximum at least its minimum.
  auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
  auto at_least = [](double x, double min) { return x >= min && std::isfinite(x); };
  check.Rule(at_least(weight_posters, 0.0), "weight_posters", weight_posters, "must be >= 0");
  check.Rule(at_least(weight_guidebook, 0.0), "weight_guidebook", weight_guidebook, "must be >= 0");
  check.Rule(at_least(weight_bench, 0.0), "weight_bench", weight_bench, "must be >= 0");
  check.Require(weight_posters + weight_guidebook + weight_bench > 0.0,
                "weight_posters + weight_guidebook + weight_bench must be > 0");
  check.AtLeast("min_posters", min_posters, 0);
  check.Rule(max_posters >= min_posters,
             "max_posters",
             max_posters,
             "must be >= min_posters = " + std::to_string(min_posters));
  check.Rule(positive(min_look_s), "min_look_s", min_look_s, "must be > 0");
  check.Rule(at_least(max_look_s, min_look_s), "max_look_s", max_look_s, "must be >= min_look_s");
  check.Rule(positive(min_sit_s), "min_sit_s", min_sit_s, "must be > 0");
  check.Rule(at_least(max_sit_s, min_sit_s), "max_sit_s", max_sit_s, "must be >= min_sit_s");
  check.Rule(positive(pick_up_s), "pick_up_s", pick_up_s, "must be > 0");
  return check.ok();
}

bool RandomProgramOptions::operator==(const RandomProgramOptions& o) const {
  return weight_posters == o.weight_posters && weight_guidebook == o.weight_guidebook &&
         weight_bench == o.weight_bench && min_posters == o.min_posters &&
         max_posters == o.max_posters && min_look_s == o.min_look_s && max_look_s == o.max_look_s &&
         min_sit_s == o.min_sit_s && max_sit_s == o.max_sit_s && pick_up_s == o.pick_up_s;
}

Program RandomNormalProgram(const World& world,
                            const RandomProgramOptions& options,
                            std::mt19937_64& rng) {
  ThrowIfInvalid(options, "RandomProgramOptions: ");
  std::vector<std::string> sights = world.ObjectNames(ObjectKind::kPoster);
  for (const std::string& name : world.ObjectNames(ObjectKind::kExhibit)) sights.push_back(name);
  const std::vector<std::string> tables = world.ObjectNames(ObjectKind::kTable);
  const std::vector<std::string> benches = world.ObjectNames(ObjectKind::kBench);
  if (options.weight_guidebook > 0.0 && tables.empty()) {
    throw InputError("RandomNormalProgram: weight_guidebook > 0 but world '" + world.name +
                     "' has no table");
  }
  if (options.weight_bench > 0.0 && benches.empty()) {
    throw InputError("RandomNormalProgram: weight_bench > 0 but world '" + world.name +
                     "' has no bench");
  }
  if (options.max_posters > 0 && sights.empty()) {
    throw InputError("RandomNormalProgram: max_posters > 0 but world '" + world.name +
                     "' has no poster or exhibit");
  }
  const double total = options.weight_posters + options.weight_guidebook + options.weight_bench;
  const double u = internal::Uniform01(rng) * total;
  const int type = u < options.weight_posters                              ? 0
                   : u < options.weight_posters + options.weight_guidebook ? 1
                                                                           : 2;
  Program program;
  if (type == 1) {
    const std::string& table = tables[internal::UniformInt(rng, 0, tables.size() - 1)];
    program.push_back(ProgramStep::Make(StepKind::kPickUp, Place::Zone(table), options.pick_up_s));
  }
  const int count =
      std::min<int>(internal::UniformInt(rng, options.min_posters, options.max_posters),
                    static_cast<int>(sights.size()));
  for (int k = 0; k < count; ++k) {  // partial Fisher-Yates: distinct sights
    const int j = internal::UniformInt(rng, k, static_cast<int>(sights.size()) - 1);
    std::swap(sights[k], sights[j]);
    program.push_back(
        ProgramStep::Make(StepKind::kStandAndLook,
                          Place::Zone(sights[k]),
                          internal::UniformIn(rng, options.min_look_s, options.max_look_s)));
  }
  if (type == 2) {
    const std::string& bench = benches[internal::UniformInt(rng, 0, benches.size() - 1)];
    program.push_back(
        ProgramStep::Make(StepKind::kSit,
                          Place::Zone(bench),
                          internal::UniformIn(rng, options.min_sit_s, options.max_sit_s)));
  }
  program.push_back(ProgramStep::Make(StepKind::kLeave, Place::Here(), 0.0));
  return program;
}

// ---------------------------------------------------------------- Visitor

Visitor::Visitor(int id,
                 const Program& program,
                 std::shared_ptr<const Navigator> navigator,
                 double arrival_s,
                 double speed_mps,
                 std::uint64_t seed,
                 std::optional<Eigen::Vector2d> start,
                 VisitorKind kind)
    : id_(id),
      kind_(kind),
      navigator_(std::move(navigator)),
      arrival_s_(arrival_s),
      speed_mps_(speed_mps) {
  const std::string where = "visitor " + std::to_string(id);
  if (!navigator_) throw InputError(where + ": no navigator");
  if (kind == VisitorKind::kReplay) throw InputError(where + ": use Visitor::Replay for replays");
  if (id < 0) throw InputError(where + ": id must be >= 0");
  if (!std::isfinite(arrival_s)) throw InputError(where + ": arrival_s is not finite");
  if (!(speed_mps > 0.0 && speed_mps <= 3.0)) {
    std::ostringstream s;
    s << where << ": speed_mps = " << speed_mps << " must be in (0, 3]";
    throw InputError(s.str());
  }
  const World& world = navigator_->world();
  ValidateProgram(program, world, where);
  const Eigen::Vector2d p0 = start.value_or(world.door_outside);
  if (!Finite(p0) || !world.IsFree(p0, navigator_->clearance_m())) {
    throw InputError(where + ": start point " + Str(p0) + " is not free for a person");
  }
  std::mt19937_64 rng(seed);
  shape_.height_m = std::clamp(1.70 + 0.08 * internal::Normal01(rng), 1.5, 1.95);
  shape_.phase_offset_s = internal::UniformIn(rng, 0.0, 2.0);
  BuildPhases(program, p0, &rng);
  last_heading_rad_ = 0.0;
}

Visitor Visitor::Replay(int id,
                        const Trajectory& trajectory,
                        const Pose2& T_map_data,
                        double time_offset_s) {
  if (id < 0) throw InputError("replay visitor " + std::to_string(id) + ": id must be >= 0");
  if (trajectory.samples.empty()) {
    throw InputError("replay visitor " + std::to_string(id) + ": empty trajectory");
  }
  if (!T_map_data.IsFinite() || !std::isfinite(time_offset_s)) {
    throw InputError("replay visitor " + std::to_string(id) + ": non-finite transform or offset");
  }
  Visitor v;
  v.id_ = id;
  v.kind_ = VisitorKind::kReplay;
  v.trajectory_ = trajectory;
  v.T_map_data_ = T_map_data;
  v.time_offset_s_ = time_offset_s;
  v.arrival_s_ = trajectory.start_t() + time_offset_s;
  std::mt19937_64 rng(static_cast<std::uint64_t>(id) * 0x9E3779B97F4A7C15ULL + 1);
  v.shape_.height_m = std::clamp(1.70 + 0.08 * internal::Normal01(rng), 1.5, 1.95);
  v.shape_.phase_offset_s = internal::UniformIn(rng, 0.0, 2.0);
  return v;
}

void Visitor::AddWalk(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double* t, int step) {
  if ((to - from).norm() < 1e-9) return;
  auto path = navigator_->Plan(from, to);
  if (!path) {
    throw InputError("visitor " + std::to_string(id_) + ": step " + std::to_string(step) +
                     ": no collision-free path from " + Str(from) + " to " + Str(to));
  }
  Phase phase;
  phase.walking = true;
  phase.path = *path;
  phase.cumulative_m.push_back(0.0);
  for (std::size_t i = 1; i < phase.path.size(); ++i) {
    phase.cumulative_m.push_back(phase.cumulative_m.back() +
                                 (phase.path[i] - phase.path[i - 1]).norm());
  }
  phase.t0 = *t;
  phase.t1 = *t + phase.cumulative_m.back() / speed_mps_;
  phase.step = step;
  const Eigen::Vector2d d = phase.path.back() - phase.path[phase.path.size() - 2];
  phase.facing_rad = std::atan2(d.y(), d.x());
  *t = phase.t1;
  phases_.push_back(std::move(phase));
}

void Visitor::BuildPhases(const Program& program,
                          const Eigen::Vector2d& start,
                          std::mt19937_64* rng) {
  const World& world = navigator_->world();
  const double clearance = navigator_->clearance_m();
  Eigen::Vector2d p = start;
  double t = arrival_s_;
  double heading = 0.0;
  bool left = false;
  for (std::size_t i = 0; i < program.size() && !left; ++i) {
    const ProgramStep& step = program[i];
    const int s = static_cast<int>(i);
    if (step.kind == StepKind::kLeave) {
      AddWalk(p, world.door_inside, &t, s);
      AddWalk(world.door_inside, world.door_outside, &t, s);
      left = true;
      break;
    }
    std::optional<double> zone_facing;
    double seat_height = kFloorSeatHeightM;
    Eigen::Vector2d target = p;
    switch (step.place.type) {
      case Place::Type::kHere:
        break;
      case Place::Type::kZone: {
        const WorldObject& object = world.Object(step.place.zone);
        target = object.zone.p_map;
        for (int attempt = 0; attempt < 30 && object.zone.radius_m > 0.0; ++attempt) {
          const double r = object.zone.radius_m * std::sqrt(internal::Uniform01(*rng));
          const double a = internal::UniformIn(*rng, -M_PI, M_PI);
          const Eigen::Vector2d q =
              object.zone.p_map + r * Eigen::Vector2d(std::cos(a), std::sin(a));
          if (world.IsFree(q, clearance)) {
            target = q;
            break;
          }
        }
        zone_facing = object.zone.facing_rad;
        if (object.kind == ObjectKind::kBench) seat_height = kBenchSeatHeightM;
        break;
      }
      case Place::Type::kPoint:
        target = step.place.point;
        break;
      case Place::Type::kTourPath:
        target = world.TourPathPoint(step.place.tour_fraction);
        break;
    }
    if ((target - p).norm() > 1e-9) {
      AddWalk(p, target, &t, s);
      heading = phases_.back().facing_rad;
      p = target;
    }
    if (!IsActivity(step.kind)) continue;
    Phase phase;
    phase.walking = false;
    phase.p = p;
    phase.t0 = t;
    phase.t1 = t + step.duration_s;
    phase.facing_rad = step.facing_rad.value_or(zone_facing.value_or(heading));
    phase.hand = step.hand;
    phase.seat_height_m = seat_height;
    phase.step = s;
    switch (step.kind) {
      case StepKind::kPickUp:
        phase.body = BodyBehavior::kPickUp;
        break;
      case StepKind::kSit:
        phase.body = BodyBehavior::kSit;
        break;
      default:
        phase.body = BodyBehavior::kStand;
        break;
    }
    t = phase.t1;
    heading = phase.facing_rad;
    phases_.push_back(std::move(phase));
  }
  if (!left) {  // everyone leaves in the end
    const int s = static_cast<int>(program.size());
    AddWalk(p, world.door_inside, &t, s);
    AddWalk(world.door_inside, world.door_outside, &t, s);
  }
  if (phases_.empty()) {  // started at the door with nothing to do: a zero-length stay
    Phase phase;
    phase.p = p;
    phase.t0 = phase.t1 = arrival_s_;
    phases_.push_back(phase);
  }
}

double Visitor::departure_s() const {
  if (kind_ == VisitorKind::kReplay) return trajectory_->end_t() + time_offset_s_;
  return phases_.back().t1;
}

Pose2 Visitor::T_map_person() const { return Pose2(truth_.p_map, truth_.heading_rad); }

void Visitor::Update(double t) {
  if (!std::isfinite(t) || t < last_t_) {
    std::ostringstream s;
    s << "visitor " << id_ << ": Update(" << t << ") goes back in time (last " << last_t_ << ")";
    throw InputError(s.str());
  }
  last_t_ = t;
  truth_.id = id_;
  truth_.hand = HandBehavior::kNone;
  truth_.body = BodyBehavior::kStand;
  body_state_ = BodyState{};
  if (kind_ == VisitorKind::kReplay) {
    const double td = t - time_offset_s_;
    if (td < trajectory_->start_t() || td > trajectory_->end_t()) {
      present_ = false;
      gone_ = td > trajectory_->end_t();
      return;
    }
    present_ = true;
    truth_.p_map = T_map_data_ * trajectory_->PositionAt(td);
    truth_.v_map = T_map_data_.rotation() * trajectory_->VelocityAt(td);
    const double speed = truth_.v_map.norm();
    if (speed > 0.05) last_heading_rad_ = std::atan2(truth_.v_map.y(), truth_.v_map.x());
    truth_.heading_rad = last_heading_rad_;
    truth_.walking = speed > kReplayWalkingSpeedMps;
    body_state_.walking = truth_.walking;
    body_state_.speed_mps = truth_.walking ? std::min(speed, 3.0) : 0.0;
    body_state_.phase_s = td - trajectory_->start_t();
    return;
  }
  if (t < arrival_s_) {
    present_ = false;
    current_step_ = -1;
    return;
  }
  while (phase_index_ < phases_.size() && t >= phases_[phase_index_].t1) ++phase_index_;
  if (phase_index_ >= phases_.size()) {
    present_ = false;
    gone_ = true;
    current_step_ = -1;
    return;
  }
  present_ = true;
  const Phase& phase = phases_[phase_index_];
  current_step_ = phase.step;
  if (phase.walking) {
    const double s = speed_mps_ * (t - phase.t0);
    std::size_t i = 1;
    while (i + 1 < phase.path.size() && phase.cumulative_m[i] < s) ++i;
    const Eigen::Vector2d a = phase.path[i - 1], b = phase.path[i];
    const double length = phase.cumulative_m[i] - phase.cumulative_m[i - 1];
    const double u =
        length > 0 ? std::clamp((s - phase.cumulative_m[i - 1]) / length, 0.0, 1.0) : 1.0;
    const Eigen::Vector2d dir =
        length > 0 ? Eigen::Vector2d((b - a) / length) : Eigen::Vector2d(1, 0);
    truth_.p_map = a + u * (b - a);
    truth_.v_map = speed_mps_ * dir;
    truth_.heading_rad = std::atan2(dir.y(), dir.x());
    truth_.walking = true;
    body_state_.walking = true;
    body_state_.speed_mps = speed_mps_;
    body_state_.phase_s = t - phase.t0;
  } else {
    truth_.p_map = phase.p;
    truth_.v_map = Eigen::Vector2d::Zero();
    truth_.heading_rad = estimation::WrapAngle(phase.facing_rad);
    truth_.body = phase.body;
    truth_.hand = phase.hand;
    truth_.walking = false;
    body_state_.body = phase.body;
    body_state_.hand = phase.hand;
    body_state_.phase_s = t - phase.t0;
    body_state_.seat_height_m = phase.seat_height_m;
  }
}

bool Visitor::AskToLeave(double t) {
  if (kind_ == VisitorKind::kReplay || leaving_ || !std::isfinite(t) || t < last_t_) return false;
  Update(t);
  if (!present_) return false;
  const World& world = navigator_->world();
  const Eigen::Vector2d p = truth_.p_map;
  auto to_door = navigator_->Plan(p, world.door_inside);
  if (!to_door && (p - world.door_inside).norm() > 1e-9) return false;
  // Cut the timeline at t and walk out.
  phases_.resize(phase_index_ + 1);
  phases_.back().t1 = t;
  double time = t;
  const int step = phases_.back().step;
  AddWalk(p, world.door_inside, &time, step);
  AddWalk(world.door_inside, world.door_outside, &time, step);
  leaving_ = true;
  return true;
}

}  // namespace bcm::simulation
