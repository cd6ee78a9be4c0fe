#include "bcm/simulation/world.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <string>

#include "bcm/core/error.h"
#include "bcm/core/format.h"

namespace bcm::simulation {
namespace {

constexpr std::string_view kKindNames[kNumObjectKinds] = {
    "poster", "table", "bench", "exhibit", "obstacle"};

bool Finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

std::string Str(const Eigen::Vector2d& p) { return FormatPoint(p); }

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// True if the closed segments [p1, p2] and [q1, q2] intersect.
bool SegmentsIntersect(const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& p2,
                       const Eigen::Vector2d& q1,
                       const Eigen::Vector2d& q2) {
  const Eigen::Vector2d r = p2 - p1, s = q2 - q1;
  const double d1 = Cross(r, q1 - p1), d2 = Cross(r, q2 - p1);
  const double d3 = Cross(s, p1 - q1), d4 = Cross(s, p2 - q1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  return false;  // touching and collinear cases are covered by the distance test
}

double SegmentDistance(const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& p2,
                       const Eigen::Vector2d& q1,
                       const Eigen::Vector2d& q2) {
  if (SegmentsIntersect(p1, p2, q1, q2)) return 0.0;
  return std::min({DistanceToSegment(p1, q1, q2),
                   DistanceToSegment(p2, q1, q2),
                   DistanceToSegment(q1, p1, p2),
                   DistanceToSegment(q2, p1, p2)});
}

// An axis-aligned rectangle polygon, counter-clockwise.
std::vector<Eigen::Vector2d> Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

}  // namespace

std::string_view ToString(ObjectKind kind) {
  const int i = static_cast<int>(kind);
  BCM_CHECK(i >= 0 && i < kNumObjectKinds, "ObjectKind value " << i);
  return kKindNames[i];
}

ObjectKind ObjectKindFromString(std::string_view name) {
  for (int i = 0; i < kNumObjectKinds; ++i) {
    if (kKindNames[i] == name) return static_cast<ObjectKind>(i);
  }
  std::string known;
  for (int i = 0; i < kNumObjectKinds; ++i) known += (i ? ", " : "") + std::string(kKindNames[i]);
  throw InputError("unknown object kind '" + std::string(name) + "' (known: " + known + ")");
}

bool ActivityZone::operator==(const ActivityZone& o) const {
  return p_map == o.p_map && radius_m == o.radius_m && facing_rad == o.facing_rad && body == o.body;
}

bool WorldObject::operator==(const WorldObject& o) const {
  return name == o.name && kind == o.kind && polygon == o.polygon && has_zone == o.has_zone &&
         (!has_zone || zone == o.zone);
}

bool World::operator==(const World& o) const {
  return name == o.name && walls == o.walls && objects == o.objects &&
         door_inside == o.door_inside && door_outside == o.door_outside &&
         tour_path == o.tour_path && robot_post == o.robot_post && extent_min == o.extent_min &&
         extent_max == o.extent_max;
}

const WorldObject& World::Object(std::string_view object_name) const {
  for (const WorldObject& object : objects) {
    if (object.name == object_name) return object;
  }
  std::string known;
  for (const WorldObject& object : objects) known += (known.empty() ? "" : ", ") + object.name;
  throw InputError("world '" + name + "': no object named '" + std::string(object_name) +
                   "' (known: " + (known.empty() ? "none" : known) + ")");
}

bool World::HasObject(std::string_view object_name) const {
  return std::any_of(
      objects.begin(), objects.end(), [&](const WorldObject& o) { return o.name == object_name; });
}

std::vector<std::string> World::ObjectNames(ObjectKind kind) const {
  std::vector<std::string> names;
  for (const WorldObject& object : objects) {
    if (object.kind == kind) names.push_back(object.name);
  }
  return names;
}

Scene World::ToScene() const {
  Scene scene;
  for (const auto& wall : walls) {
    for (std::size_t i = 0; i + 1 < wall.size(); ++i)
      scene.AddSegment(wall[i], wall[i + 1], kWallId);
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    scene.AddPolygon(objects[i].polygon, kObjectIdBase + static_cast<int>(i));
  }
  return scene;
}

bool World::IsFree(const Eigen::Vector2d& p, double clearance_m) const {
  if (p.x() < extent_min.x() || p.y() < extent_min.y() || p.x() > extent_max.x() ||
      p.y() > extent_max.y()) {
    return false;
  }
  for (const auto& wall : walls) {
    for (std::size_t i = 0; i + 1 < wall.size(); ++i) {
      if (DistanceToSegment(p, wall[i], wall[i + 1]) < clearance_m) return false;
    }
  }
  for (const WorldObject& object : objects) {
    if (PolygonContains(object.polygon, p)) return false;
    const std::size_t n = object.polygon.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (DistanceToSegment(p, object.polygon[i], object.polygon[(i + 1) % n]) < clearance_m) {
        return false;
      }
    }
  }
  return true;
}

bool World::IsSegmentFree(const Eigen::Vector2d& a,
                          const Eigen::Vector2d& b,
                          double clearance_m) const {
  for (const auto& wall : walls) {
    for (std::size_t i = 0; i + 1 < wall.size(); ++i) {
      if (SegmentDistance(a, b, wall[i], wall[i + 1]) < clearance_m) return false;
    }
  }
  for (const WorldObject& object : objects) {
    if (PolygonContains(object.polygon, a) || PolygonContains(object.polygon, b)) return false;
    const std::size_t n = object.polygon.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (SegmentDistance(a, b, object.polygon[i], object.polygon[(i + 1) % n]) < clearance_m) {
        return false;
      }
    }
  }
  return true;
}

double World::TourPathLength() const {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < tour_path.size(); ++i) {
    length += (tour_path[i + 1] - tour_path[i]).norm();
  }
  return length;
}

Eigen::Vector2d World::TourPathPoint(double fraction) const {
  if (!(fraction >= 0.0 && fraction <= 1.0)) {
    std::ostringstream s;
    s << "world '" << name << "': tour path fraction " << fraction << " is not in [0, 1]";
    throw InputError(s.str());
  }
  if (tour_path.size() < 2) {
    throw InputError("world '" + name + "': the tour path has fewer than 2 points");
  }
  double remaining = fraction * TourPathLength();
  for (std::size_t i = 0; i + 1 < tour_path.size(); ++i) {
    const double length = (tour_path[i + 1] - tour_path[i]).norm();
    if (remaining <= length && length > 0.0) {
      return tour_path[i] + (tour_path[i + 1] - tour_path[i]) * (remaining / length);
    }
    remaining -= length;
  }
  return tour_path.back();
}

void World::Validate() const {
  const std::string where = "world '" + name + "': ";
  if (!Finite(extent_min) || !Finite(extent_max) || !(extent_max.x() > extent_min.x()) ||
      !(extent_max.y() > extent_min.y())) {
    throw InputError(where + "extent " + Str(extent_min) + " - " + Str(extent_max) +
                     " must be finite with max > min");
  }
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (walls[w].size() < 2) {
      throw InputError(where + "wall " + std::to_string(w) + " has " +
                       std::to_string(walls[w].size()) + " points (a polyline needs >= 2)");
    }
    for (std::size_t i = 0; i < walls[w].size(); ++i) {
      if (!Finite(walls[w][i])) {
        throw InputError(where + "wall " + std::to_string(w) + " point " + std::to_string(i) +
                         " is not finite");
      }
      if (i > 0 && walls[w][i] == walls[w][i - 1]) {
        throw InputError(where + "wall " + std::to_string(w) + " point " + std::to_string(i) +
                         " repeats the previous point " + Str(walls[w][i]) +
                         " (zero-length segment)");
      }
    }
  }
  std::set<std::string> names;
  for (const WorldObject& object : objects) {
    const std::string ow = where + "object '" + object.name + "': ";
    if (object.name.empty()) throw InputError(where + "an object has an empty name");
    if (!names.insert(object.name).second) {
      throw InputError(where + "object name '" + object.name + "' is used twice");
    }
    if (object.polygon.size() < 3) {
      throw InputError(ow + "polygon has " + std::to_string(object.polygon.size()) +
                       " vertices (needs >= 3)");
    }
    for (const auto& p : object.polygon) {
      if (!Finite(p)) throw InputError(ow + "polygon vertex is not finite");
    }
    if (object.has_zone) {
      const ActivityZone& z = object.zone;
      if (!Finite(z.p_map) || !std::isfinite(z.facing_rad) || !std::isfinite(z.radius_m) ||
          z.radius_m < 0.0) {
        throw InputError(ow + "activity zone must have a finite point and facing and radius >= 0");
      }
      if (!IsFree(z.p_map, 0.15)) {
        throw InputError(ow + "activity zone point " + Str(z.p_map) +
                         " is not free (needs 0.15 m from every wall and object, inside the "
                         "extent)");
      }
    }
  }
  for (const auto& p : tour_path) {
    if (!Finite(p)) throw InputError(where + "tour path point is not finite");
  }
  if (!robot_post.IsFinite()) throw InputError(where + "robot post is not finite");
  if (!IsFree(robot_post.translation(), 0.0)) {
    throw InputError(where + "robot post " + Str(robot_post.translation()) +
                     " is inside an object or outside the extent");
  }
  if (!Finite(door_inside) || !Finite(door_outside)) {
    throw InputError(where + "door points are not finite");
  }
  if (!IsFree(door_inside, 0.15)) {
    throw InputError(where + "door_inside " + Str(door_inside) +
                     " is not free (needs 0.15 m from every wall and object, inside the extent)");
  }
}

World BuiltinExhibition() {
  using perception::BodyBehavior;
  World world;
  world.name = "exhibition";
  // The room's outline with the door gap in the south wall at x in [5.6, 6.6].
  world.walls.push_back({{5.6, 0.0}, {0.0, 0.0}, {0.0, 7.0}, {7.0, 7.0}, {7.0, 0.0}, {6.6, 0.0}});
  world.door_inside = {6.1, 0.6};
  world.door_outside = {6.1, -0.6};
  world.extent_min = {-1.0, -1.0};
  world.extent_max = {8.0, 8.0};

  // Posters: boards 3 cm thick, 1 m wide (literal coordinates, so that the
  // scenario file examples/scenarios/exhibition.json can spell them exactly).
  struct PosterSpec {
    const char* name;
    double x0, y0, x1, y1;  // board
    double zx, zy;          // viewing spot, 1 m in front
    double facing_rad;
  };
  const PosterSpec posters[] = {
      {"poster_1", 0.0, 1.3, 0.03, 2.3, 1.0, 1.8, M_PI},
      {"poster_2", 0.0, 2.9, 0.03, 3.9, 1.0, 3.4, M_PI},
      {"poster_3", 0.0, 4.5, 0.03, 5.5, 1.0, 5.0, M_PI},
      {"poster_4", 1.7, 6.97, 2.7, 7.0, 2.2, 6.0, M_PI / 2},
      {"poster_5", 3.3, 6.97, 4.3, 7.0, 3.8, 6.0, M_PI / 2},
      {"poster_6", 4.9, 6.97, 5.9, 7.0, 5.4, 6.0, M_PI / 2},
  };
  for (const PosterSpec& p : posters) {
    WorldObject o;
    o.name = p.name;
    o.kind = ObjectKind::kPoster;
    o.polygon = Rect(p.x0, p.y0, p.x1, p.y1);
    o.has_zone = true;
    o.zone = ActivityZone{{p.zx, p.zy}, 0.25, p.facing_rad, BodyBehavior::kStand};
    world.objects.push_back(o);
  }
  {
    WorldObject o;
    o.name = "table";
    o.kind = ObjectKind::kTable;
    o.polygon = Rect(6.3, 2.0, 7.0, 3.0);
    o.has_zone = true;
    o.zone = ActivityZone{{5.85, 2.5}, 0.2, 0.0, BodyBehavior::kPickUp};
    world.objects.push_back(o);
  }
  {
    WorldObject o;
    o.name = "bench";
    o.kind = ObjectKind::kBench;
    o.polygon = Rect(6.8, 4.2, 7.0, 5.8);
    o.has_zone = true;
    o.zone = ActivityZone{{6.45, 5.0}, 0.4, M_PI, BodyBehavior::kSit};
    world.objects.push_back(o);
  }
  {
    WorldObject o;
    o.name = "display_case";
    o.kind = ObjectKind::kExhibit;
    o.polygon = Rect(3.1, 2.9, 3.9, 3.7);
    o.has_zone = true;
    o.zone = ActivityZone{{3.5, 2.4}, 0.2, M_PI / 2, BodyBehavior::kStand};
    world.objects.push_back(o);
  }
  world.tour_path = {{4.6, 1.0}, {2.3, 1.2}, {2.3, 4.9}, {4.6, 4.9}, {4.6, 1.0}};
  world.robot_post = estimation::Pose2(4.6, 1.0, M_PI / 2);
  return world;
}

}  // namespace bcm::simulation
