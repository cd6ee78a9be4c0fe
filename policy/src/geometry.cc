#include "bcm/policy/geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Geometry>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::policy {
namespace {

constexpr double kStaticHeight = 20.0;  // boxes and people: z in [-10, 10]
constexpr double kRobotHeight = 1.0;    // footprint prisms: z in [-0.5, 0.5]

using Shape = std::shared_ptr<fcl::CollisionGeometryd>;
using Object = fcl::CollisionObjectd;

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Counter-clockwise convex hull (Andrew's monotone chain), no collinear points.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// A vertical prism over a counter-clockwise convex polygon, z in [-h/2, h/2].
Shape Prism(const std::vector<Eigen::Vector2d>& polygon, double height) {
  const int n = static_cast<int>(polygon.size());
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const auto& v : polygon) vertices->emplace_back(v.x(), v.y(), -0.5 * height);
  for (const auto& v : polygon) vertices->emplace_back(v.x(), v.y(), 0.5 * height);
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(n);  // top, normal +z: counter-clockwise from above
  for (int i = 0; i < n; ++i) faces->push_back(n + i);
  faces->push_back(n);  // bottom, normal -z
  for (int i = n - 1; i >= 0; --i) faces->push_back(i);
  for (int i = 0; i < n; ++i) {  // sides, counter-clockwise seen from outside
    const int j = (i + 1) % n;
    faces->insert(faces->end(), {4, i, j, n + j, n + i});
  }
  return std::make_shared<fcl::Convexd>(vertices, n + 2, faces);
}

fcl::Transform3d Planar(double x, double y, double theta) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tf.translation() = Eigen::Vector3d(x, y, 0.0);
  return tf;
}

bool IsConvexCcw(const std::vector<Eigen::Vector2d>& p) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e1 = p[(i + 1) % n] - p[i];
    const Eigen::Vector2d e2 = p[(i + 2) % n] - p[(i + 1) % n];
    if (!(Cross(e1, e2) > 0.0)) return false;
  }
  return true;
}

// Pushes each edge of a convex CCW polygon out by c (vertices along the bisectors).
std::vector<Eigen::Vector2d> Inflate(const std::vector<Eigen::Vector2d>& p, double c) {
  const std::size_t n = p.size();
  std::vector<Eigen::Vector2d> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e_in = (p[i] - p[(i + n - 1) % n]).normalized();
    const Eigen::Vector2d e_out = (p[(i + 1) % n] - p[i]).normalized();
    const Eigen::Vector2d n1(e_in.y(), -e_in.x());  // outward for a CCW polygon
    const Eigen::Vector2d n2(e_out.y(), -e_out.x());
    out[i] = p[i] + c * (n1 + n2) / (1.0 + n1.dot(n2));
  }
  return out;
}

void CheckPath(const std::vector<Eigen::Vector2d>& path, const char* where) {
  if (path.size() < 2) {
    std::ostringstream os;
    os << where << ": path_m has " << path.size() << " points, must have >= 2";
    throw InputError(os.str());
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!path[i].allFinite()) {
      std::ostringstream os;
      os << where << ": path_m[" << i << "] (" << path[i].x() << ", " << path[i].y()
         << ") must be finite";
      throw InputError(os.str());
    }
  }
}

void CheckPeople(const std::vector<TrackedPerson>& people, const char* where) {
  for (std::size_t i = 0; i < people.size(); ++i) {
    ValidateTrackedPerson(people[i], std::string(where) + " people[" + std::to_string(i) + "]");
  }
}

void CheckPose(const estimation::Pose2& T, const char* where) {
  if (!T.IsFinite()) {
    std::ostringstream os;
    os << where << ": T_map_robot (" << T.x() << ", " << T.y() << ", " << T.theta()
       << ") must be finite";
    throw InputError(os.str());
  }
}

}  // namespace

std::string_view ToString(ProxemicZone zone) {
  switch (zone) {
    case ProxemicZone::kIntimate:
      return "intimate";
    case ProxemicZone::kPersonal:
      return "personal";
    case ProxemicZone::kSocial:
      return "social";
  }
  return "unknown";
}

ProxemicZone ProxemicZoneFromString(std::string_view name) {
  for (ProxemicZone z : {ProxemicZone::kIntimate, ProxemicZone::kPersonal, ProxemicZone::kSocial}) {
    if (ToString(z) == name) return z;
  }
  throw InputError("ProxemicZoneFromString: unknown zone '" + std::string(name) +
                   "' (known: intimate, personal, social)");
}

double ProxemicZones::OuterRadius(ProxemicZone zone) const {
  switch (zone) {
    case ProxemicZone::kIntimate:
      return intimate_m;
    case ProxemicZone::kPersonal:
      return personal_m;
    case ProxemicZone::kSocial:
      return social_m;
  }
  return personal_m;
}

std::string_view ToString(ApproachFailure failure) {
  switch (failure) {
    case ApproachFailure::kNone:
      return "none";
    case ApproachFailure::kPersonOutsideMap:
      return "person_outside_map";
    case ApproachFailure::kPersonInObstacle:
      return "person_in_obstacle";
    case ApproachFailure::kNoFreePose:
      return "no_free_pose";
    case ApproachFailure::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

std::string SweepSummary::BriefReport() const {
  std::ostringstream os;
  if (!collides) {
    os << "path free over " << path_length_m << " m";
  } else if (person_id >= 0) {
    os << "collides with person " << person_id << " at s = " << s_m << " m of " << path_length_m
       << " m";
  } else {
    os << "collides with the static obstacle at cell (" << cell_ix << ", " << cell_iy
       << ") at s = " << s_m << " m of " << path_length_m << " m";
  }
  return os.str();
}

std::string ApproachSummary::BriefReport() const {
  std::ostringstream os;
  if (pose) {
    os << "approach pose (" << pose->x() << ", " << pose->y() << ", " << pose->theta()
       << " rad) at " << distance_m << " m, path " << path_length_m << " m; ";
  } else {
    os << "no approach pose (" << ToString(failure) << "): ";
  }
  os << message << "; " << candidates << " candidates, " << colliding << " colliding, " << occluded
     << " occluded, " << unreachable << " unreachable";
  return os.str();
}

bool PolicyGeometry::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"PolicyGeometry::Options: "});
  check.InLeftOpenRange("footprint_radius_m", footprint_radius_m, 0.0, 5.0, "(0, 5]");
  if (!footprint_polygon.empty()) {
    check.Require(footprint_polygon.size() >= 3,
                  "footprint_polygon has " + std::to_string(footprint_polygon.size()) +
                      " vertices, must have >= 3 (or none for the circle)");
    for (std::size_t i = 0; i < footprint_polygon.size(); ++i) {
      const Eigen::Vector2d& v = footprint_polygon[i];
      check.Rule(v.allFinite() && !(v.norm() > 5.0),
                 "footprint_polygon[" + std::to_string(i) + "]",
                 "(" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ")",
                 "must be finite and within 5 m of the origin");
    }
    if (check.ok()) {
      check.Require(IsConvexCcw(footprint_polygon),
                    "footprint_polygon must be strictly convex and counter-clockwise");
    }
  }
  check.InRange("clearance_m", clearance_m, 0.0, 2.0, "[0, 2]");
  check.InLeftOpenRange("person_radius_m", person_radius_m, 0.0, 2.0, "(0, 2]");
  check.InRange("person_sigma", person_sigma, 0.0, 5.0, "[0, 5]");
  check.InLeftOpenRange("corridor_half_width_m", corridor_half_width_m, 0.0, 10.0, "(0, 10]");
  check.Positive("zones.intimate_m", zones.intimate_m);
  check.Rule(std::isfinite(zones.personal_m) && zones.personal_m > zones.intimate_m,
             "zones.personal_m",
             zones.personal_m,
             "must be finite and > zones.intimate_m " + FormatNumber(zones.intimate_m));
  check.Rule(std::isfinite(zones.social_m) && zones.social_m > zones.personal_m,
             "zones.social_m",
             zones.social_m,
             "must be finite and > zones.personal_m " + FormatNumber(zones.personal_m));
  check.Rule(static_cast<int>(keep_out_zone) >= 0 && static_cast<int>(keep_out_zone) <= 2,
             "keep_out_zone",
             static_cast<int>(keep_out_zone),
             "is not a zone");
  check.InRange("approach_candidates", approach_candidates, 4, 720, "[4, 720]");
  check.NonNegative("path_weight_per_m", path_weight_per_m);
  check.InLeftOpenRange("turn_step_rad", turn_step_rad, 0.0, M_PI, "(0, pi]");
  check.AtLeast("max_expansions", max_expansions, std::size_t{1});
  return check.ok();
}

PathObstruction ClosestOnPath(const std::vector<Eigen::Vector2d>& path_m,
                              const Eigen::Vector2d& p_m) {
  BCM_CHECK(!path_m.empty(), "ClosestOnPath needs a point");
  PathObstruction best;
  best.p_path_m = path_m[0];
  best.distance_m = (p_m - path_m[0]).norm();
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < path_m.size(); ++i) {
    const Eigen::Vector2d a = path_m[i], d = path_m[i + 1] - path_m[i];
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p_m - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + t * d;
    const double dist = (p_m - q).norm();
    if (dist < best.distance_m) {
      best.distance_m = dist;
      best.p_path_m = q;
      best.segment = static_cast<int>(i);
      best.s_m = s + t * std::sqrt(len2);
    }
    s += std::sqrt(len2);
  }
  return best;
}

struct PolicyGeometry::Impl {
  struct Run {  // consecutive occupied cells of one row
    int iy = 0;
    int ix0 = 0;
    int ix1 = 0;
  };
  struct Hit {
    bool hit = false;
    int run = -1;
    int person_id = -1;
  };

  Impl(ObstacleMap m, const Options& o, std::vector<Eigen::Vector2d> fp, double radius)
      : options(o),
        map(std::move(m)),
        planner(map, GridPlanner::Options{radius, o.max_expansions}),
        footprint(std::move(fp)),
        inflated_radius(radius) {
    if (footprint.empty()) {
      footprint_shape =
          std::make_shared<fcl::Cylinderd>(o.footprint_radius_m + o.clearance_m, kRobotHeight);
    } else {
      footprint_shape = Prism(footprint, kRobotHeight);
    }
    const double res = map.resolution_m();
    for (int iy = 0; iy < map.height(); ++iy) {
      for (int ix = 0; ix < map.width();) {
        if (!map.Occupied(ix, iy)) {
          ++ix;
          continue;
        }
        Run run{iy, ix, ix};
        while (run.ix1 + 1 < map.width() && map.Occupied(run.ix1 + 1, iy)) ++run.ix1;
        ix = run.ix1 + 1;
        const double len = (run.ix1 - run.ix0 + 1) * res;
        const Eigen::Vector2d c =
            map.origin_m() + Eigen::Vector2d(run.ix0 * res + 0.5 * len, (iy + 0.5) * res);
        auto box = std::make_shared<fcl::Boxd>(len, res, kStaticHeight);
        auto object = std::make_unique<Object>(box, Planar(c.x(), c.y(), 0.0));
        object->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(runs.size() + 1)));
        runs.push_back(run);
        statics.push_back(std::move(object));
      }
    }
    std::vector<Object*> raw;
    raw.reserve(statics.size());
    for (auto& s : statics) raw.push_back(s.get());
    manager.registerObjects(raw);
    manager.setup();
  }

  double PersonRadius(const TrackedPerson& p) const {
    return options.person_radius_m + options.person_sigma * MajorSigma(p);
  }

  Object PersonObject(const TrackedPerson& p, double radius) const {
    return Object(std::make_shared<fcl::Cylinderd>(radius, kStaticHeight),
                  Planar(p.p_map.x(), p.p_map.y(), 0.0));
  }

  Object FootprintAt(double x, double y, double theta) const {
    return Object(footprint_shape, Planar(x, y, theta));
  }

  // The inflated footprint moved from a to b with heading theta.
  // With radius_m > 0: a capsule of that radius instead of the footprint.
  Object Swept(const Eigen::Vector2d& a,
               const Eigen::Vector2d& b,
               double theta,
               double radius_m = 0.0) const {
    const Eigen::Vector2d d = b - a;
    const double len = d.norm();
    if (len < 1e-9 && radius_m > 0.0) {
      return Object(std::make_shared<fcl::Sphered>(radius_m), Planar(a.x(), a.y(), 0.0));
    }
    if (len < 1e-9) return FootprintAt(a.x(), a.y(), theta);
    if (footprint.empty() || radius_m > 0.0) {
      const double r = radius_m > 0.0 ? radius_m : options.footprint_radius_m + options.clearance_m;
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      tf.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(),
                                                       Eigen::Vector3d(d.x(), d.y(), 0.0))
                        .toRotationMatrix();
      const Eigen::Vector2d m = 0.5 * (a + b);
      tf.translation() = Eigen::Vector3d(m.x(), m.y(), 0.0);
      return Object(std::make_shared<fcl::Capsuled>(r, len), tf);
    }
    std::vector<Eigen::Vector2d> pts;
    const Eigen::Matrix2d R = estimation::Pose2(0, 0, theta).rotation();
    for (const auto& v : footprint) {
      pts.push_back(a + R * v);
      pts.push_back(b + R * v);
    }
    return Object(Prism(ConvexHull(pts), kRobotHeight), fcl::Transform3d::Identity());
  }

  int StaticHit(Object* query) const {
    struct Data {
      fcl::CollisionRequestd request;
      int run = -1;
    } data;
    manager.collide(query, &data, [](Object* o1, Object* o2, void* p) -> bool {
      auto* d = static_cast<Data*>(p);
      if (d->run >= 0) return true;
      fcl::CollisionResultd result;
      fcl::collide(o1, o2, d->request, result);
      if (result.isCollision()) {
        const auto id1 = reinterpret_cast<std::intptr_t>(o1->getUserData());
        const auto id2 = reinterpret_cast<std::intptr_t>(o2->getUserData());
        d->run = static_cast<int>((id1 != 0 ? id1 : id2) - 1);
      }
      return d->run >= 0;
    });
    return data.run;
  }

  Hit Collide(Object& query, const std::vector<TrackedPerson>& people, int exclude_id) const {
    Hit hit;
    query.computeAABB();
    hit.run = StaticHit(&query);
    if (hit.run >= 0) {
      hit.hit = true;
      return hit;
    }
    const fcl::CollisionRequestd request;
    for (const auto& p : people) {
      if (p.id == exclude_id) continue;
      Object person = PersonObject(p, PersonRadius(p));
      fcl::CollisionResultd result;
      fcl::collide(&query, &person, request, result);
      if (result.isCollision()) {
        hit.hit = true;
        hit.person_id = p.id;
        return hit;
      }
    }
    return hit;
  }

  bool InsideMap(const Eigen::Vector2d& p) const {
    int ix = 0, iy = 0;
    return map.CellOf(p, &ix, &iy);
  }

  Options options;
  ObstacleMap map;
  GridPlanner planner;
  std::vector<Eigen::Vector2d> footprint;  // inflated polygon (robot frame); empty = circle
  double inflated_radius;
  Shape footprint_shape;
  std::vector<Run> runs;
  std::vector<std::unique_ptr<Object>> statics;
  mutable fcl::DynamicAABBTreeCollisionManagerd manager;
};

namespace {

// The inflated footprint polygon (empty for the circle) and its circumscribed radius.
std::pair<std::vector<Eigen::Vector2d>, double> InflatedFootprint(
    const PolicyGeometry::Options& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "");
  std::vector<Eigen::Vector2d> footprint;
  double radius = options.footprint_radius_m + options.clearance_m;
  if (!options.footprint_polygon.empty()) {
    footprint = Inflate(options.footprint_polygon, options.clearance_m);
    radius = 0.0;
    for (const auto& v : footprint) radius = std::max(radius, v.norm());
  }
  return {std::move(footprint), radius};
}

}  // namespace

PolicyGeometry::PolicyGeometry(ObstacleMap map) : PolicyGeometry(std::move(map), Options()) {}
PolicyGeometry::PolicyGeometry(ObstacleMap map, const Options& options) {
  auto [footprint, radius] = InflatedFootprint(options);
  impl_ = std::make_unique<Impl>(std::move(map), options, std::move(footprint), radius);
}
PolicyGeometry::~PolicyGeometry() = default;
PolicyGeometry::PolicyGeometry(PolicyGeometry&&) noexcept = default;
PolicyGeometry& PolicyGeometry::operator=(PolicyGeometry&&) noexcept = default;

const PolicyGeometry::Options& PolicyGeometry::options() const { return impl_->options; }
const ObstacleMap& PolicyGeometry::map() const { return impl_->map; }
const GridPlanner& PolicyGeometry::planner() const { return impl_->planner; }
double PolicyGeometry::InflatedRadius() const { return impl_->inflated_radius; }
double PolicyGeometry::PersonRadius(const TrackedPerson& person) const {
  return impl_->PersonRadius(person);
}
double PolicyGeometry::ApproachDistance() const {
  return impl_->options.zones.OuterRadius(impl_->options.keep_out_zone);
}

std::vector<PathObstruction> PolicyGeometry::PathObstructions(
    const std::vector<Eigen::Vector2d>& path_m, const std::vector<TrackedPerson>& people) const {
  CheckPath(path_m, "PolicyGeometry::PathObstructions");
  CheckPeople(people, "PolicyGeometry::PathObstructions");
  std::vector<PathObstruction> out;
  for (const auto& p : people) {
    PathObstruction o = ClosestOnPath(path_m, p.p_map);
    if (o.distance_m - PersonRadius(p) < impl_->options.corridor_half_width_m) {
      o.person_id = p.id;
      out.push_back(o);
    }
  }
  std::sort(out.begin(), out.end(), [](const PathObstruction& a, const PathObstruction& b) {
    return a.s_m != b.s_m ? a.s_m < b.s_m : a.person_id < b.person_id;
  });
  return out;
}

bool PolicyGeometry::PathObstructed(const std::vector<Eigen::Vector2d>& path_m,
                                    const std::vector<TrackedPerson>& people) const {
  return !PathObstructions(path_m, people).empty();
}

bool PolicyGeometry::PoseFree(const estimation::Pose2& T_map_robot,
                              const std::vector<TrackedPerson>& people,
                              int exclude_id) const {
  CheckPose(T_map_robot, "PolicyGeometry::PoseFree");
  CheckPeople(people, "PolicyGeometry::PoseFree");
  if (!impl_->InsideMap(T_map_robot.translation())) return false;
  Object fp = impl_->FootprintAt(T_map_robot.x(), T_map_robot.y(), T_map_robot.theta());
  return !impl_->Collide(fp, people, exclude_id).hit;
}

bool PolicyGeometry::PersonInObstacle(const TrackedPerson& person) const {
  ValidateTrackedPerson(person, "PolicyGeometry::PersonInObstacle");
  int ix = 0, iy = 0;
  if (impl_->map.CellOf(person.p_map, &ix, &iy) && impl_->map.Occupied(ix, iy)) return true;
  Object body = impl_->PersonObject(person, impl_->options.person_radius_m);
  body.computeAABB();
  return impl_->StaticHit(&body) >= 0;
}

SweepSummary PolicyGeometry::SweepPath(const std::vector<Eigen::Vector2d>& path_m,
                                       const std::vector<TrackedPerson>& people) const {
  CheckPath(path_m, "PolicyGeometry::SweepPath");
  CheckPeople(people, "PolicyGeometry::SweepPath");
  SweepSummary out;
  for (std::size_t i = 0; i + 1 < path_m.size(); ++i) {
    out.path_length_m += (path_m[i + 1] - path_m[i]).norm();
  }
  const auto record = [&](const Impl::Hit& hit, double s) {
    out.collides = true;
    out.s_m = s;
    out.person_id = hit.person_id;
    if (hit.run >= 0) {
      out.cell_ix = impl_->runs[hit.run].ix0;
      out.cell_iy = impl_->runs[hit.run].iy;
    }
  };
  double s = 0.0;
  std::optional<double> heading;
  for (std::size_t i = 0; i + 1 < path_m.size(); ++i) {
    const Eigen::Vector2d a = path_m[i], b = path_m[i + 1];
    const double len = (b - a).norm();
    if (len < 1e-9) continue;
    const double theta = std::atan2(b.y() - a.y(), b.x() - a.x());
    if (heading && !impl_->footprint.empty()) {
      // Turning in place at vertex i from the previous heading.
      const double turn = estimation::WrapAngle(theta - *heading);
      const int steps = static_cast<int>(std::ceil(std::abs(turn) / impl_->options.turn_step_rad));
      for (int k = 1; k <= steps; ++k) {
        Object fp = impl_->FootprintAt(a.x(), a.y(), *heading + turn * k / steps);
        const Impl::Hit hit = impl_->Collide(fp, people, -1);
        if (hit.hit) {
          record(hit, s);
          return out;
        }
      }
    }
    heading = theta;
    Object whole = impl_->Swept(a, b, theta);
    Impl::Hit hit = impl_->Collide(whole, people, -1);
    if (hit.hit) {
      // The prefix sweeps are nested: bisect for the first colliding length.
      double lo = 0.0, hi = 1.0;
      Object start = impl_->FootprintAt(a.x(), a.y(), theta);
      const Impl::Hit at_start = impl_->Collide(start, people, -1);
      if (at_start.hit) {
        record(at_start, s);
        return out;
      }
      while ((hi - lo) * len > 1e-3) {
        const double mid = 0.5 * (lo + hi);
        Object part = impl_->Swept(a, a + mid * (b - a), theta);
        const Impl::Hit h = impl_->Collide(part, people, -1);
        if (h.hit) {
          hi = mid;
          hit = h;
        } else {
          lo = mid;
        }
      }
      record(hit, s + hi * len);
      return out;
    }
    s += len;
  }
  if (!heading) {  // every segment of zero length: the footprint at the point
    Object fp = impl_->FootprintAt(path_m[0].x(), path_m[0].y(), 0.0);
    const Impl::Hit hit = impl_->Collide(fp, people, -1);
    if (hit.hit) record(hit, 0.0);
  }
  return out;
}

bool PolicyGeometry::SegmentFree(const Eigen::Vector2d& a_m,
                                 const Eigen::Vector2d& b_m,
                                 const std::vector<TrackedPerson>& people) const {
  if (!a_m.allFinite() || !b_m.allFinite()) {
    std::ostringstream os;
    os << "PolicyGeometry::SegmentFree: a (" << a_m.x() << ", " << a_m.y() << ") and b (" << b_m.x()
       << ", " << b_m.y() << ") must be finite";
    throw InputError(os.str());
  }
  CheckPeople(people, "PolicyGeometry::SegmentFree");
  const Eigen::Vector2d d = b_m - a_m;
  const double theta = d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : 0.0;
  Object swept = impl_->Swept(a_m, b_m, theta);
  return !impl_->Collide(swept, people, -1).hit;
}

PlanSummary PolicyGeometry::ShortestPath(const Eigen::Vector2d& start_m,
                                         const Eigen::Vector2d& goal_m) const {
  return impl_->planner.ShortestPath(start_m, goal_m);
}

ApproachSummary PolicyGeometry::ApproachPose(const TrackedPerson& person,
                                             const estimation::Pose2& T_map_robot,
                                             const std::vector<TrackedPerson>& people,
                                             const std::vector<Eigen::Vector2d>& path_m) const {
  ValidateTrackedPerson(person, "PolicyGeometry::ApproachPose person");
  CheckPose(T_map_robot, "PolicyGeometry::ApproachPose");
  CheckPeople(people, "PolicyGeometry::ApproachPose");
  for (std::size_t i = 0; i < path_m.size(); ++i) {
    if (!path_m[i].allFinite()) {
      std::ostringstream os;
      os << "PolicyGeometry::ApproachPose: path_m[" << i << "] must be finite";
      throw InputError(os.str());
    }
  }
  const Impl& m = *impl_;
  ApproachSummary out;
  out.distance_m = ApproachDistance();
  std::ostringstream msg;
  int pix = 0, piy = 0;
  if (!m.map.CellOf(person.p_map, &pix, &piy)) {
    out.failure = ApproachFailure::kPersonOutsideMap;
    msg << "person " << person.id << " at (" << person.p_map.x() << ", " << person.p_map.y()
        << ") is outside the map";
    out.message = msg.str();
    return out;
  }
  if (PersonInObstacle(person)) {
    out.failure = ApproachFailure::kPersonInObstacle;
    msg << "person " << person.id << " at (" << person.p_map.x() << ", " << person.p_map.y()
        << "), cell (" << pix << ", " << piy << "), lies inside a static obstacle";
    out.message = msg.str();
    return out;
  }
  // Everyone, with the target in it exactly once.
  std::vector<TrackedPerson> all;
  for (const auto& p : people) {
    if (p.id != person.id) all.push_back(p);
  }
  all.push_back(person);

  const Eigen::Vector2d to_robot = T_map_robot.translation() - person.p_map;
  const double phi_robot = to_robot.norm() > 1e-9 ? std::atan2(to_robot.y(), to_robot.x()) : 0.0;
  struct Candidate {
    double cost;
    double phi;
    Eigen::Vector2d p;
  };
  std::vector<Candidate> candidates;
  const int n = m.options.approach_candidates;
  for (int k = 0; k < n; ++k) {
    const double phi = phi_robot + 2.0 * M_PI * k / n;
    const Eigen::Vector2d p =
        person.p_map + out.distance_m * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    double cost = std::abs(estimation::WrapAngle(phi - phi_robot));
    if (path_m.size() >= 1)
      cost += m.options.path_weight_per_m * ClosestOnPath(path_m, p).distance_m;
    candidates.push_back({cost, phi, p});
  }
  std::stable_sort(candidates.begin(),
                   candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
  out.candidates = n;
  std::vector<const Candidate*> free;
  for (const auto& c : candidates) {
    const estimation::Pose2 pose(c.p, c.phi + M_PI);
    if (!m.InsideMap(c.p)) {
      ++out.colliding;
      continue;
    }
    Object fp = m.FootprintAt(pose.x(), pose.y(), pose.theta());
    if (m.Collide(fp, all, -1).hit) {
      ++out.colliding;
      continue;
    }
    // Line of sight: a thin capsule from the pose to the person's centre.
    Object sight = m.Swept(c.p, person.p_map, 0.0, 0.005);
    sight.computeAABB();
    if (m.StaticHit(&sight) >= 0) {
      ++out.occluded;
      continue;
    }
    free.push_back(&c);
  }
  if (free.empty()) {
    out.failure = ApproachFailure::kNoFreePose;
    msg << "no pose at " << out.distance_m << " m around person " << person.id << " at ("
        << person.p_map.x() << ", " << person.p_map.y() << ") is free of obstacles and people "
        << "with clearance " << m.options.clearance_m << " m and in sight of the person ("
        << out.colliding << " colliding, " << out.occluded << " occluded)";
    out.message = msg.str();
    return out;
  }
  // The robot's free region (the start cell allowed even if inflated): one
  // flood instead of an A* per candidate; A* for the chosen one's length.
  const int w = m.map.width(), h = m.map.height();
  std::vector<std::uint8_t> reach(static_cast<std::size_t>(w) * h, 0);
  int sx = 0, sy = 0;
  if (m.map.CellOf(T_map_robot.translation(), &sx, &sy)) {
    std::deque<int> queue{sy * w + sx};
    reach[sy * w + sx] = 1;
    static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
    static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    while (!queue.empty()) {
      const int c = queue.front();
      queue.pop_front();
      const int cx = c % w, cy = c / w;
      for (int k = 0; k < 8; ++k) {
        const int x = cx + kDx[k], y = cy + kDy[k];
        if (!m.planner.CellFree(x, y) || reach[y * w + x]) continue;
        if (k >= 4 &&
            (!m.planner.CellFree(cx + kDx[k], cy) || !m.planner.CellFree(cx, cy + kDy[k])))
          continue;
        reach[y * w + x] = 1;
        queue.push_back(y * w + x);
      }
    }
  }
  for (const Candidate* c : free) {
    int ix = 0, iy = 0;
    m.map.CellOf(c->p, &ix, &iy);
    if (!reach[iy * w + ix]) {
      ++out.unreachable;
      continue;
    }
    const PlanSummary plan = m.planner.ShortestPath(T_map_robot.translation(), c->p);
    if (!plan.found) {
      ++out.unreachable;
      continue;
    }
    out.pose = estimation::Pose2(c->p, c->phi + M_PI);
    out.path_length_m = plan.length_m;
    msg << "facing person " << person.id << " from " << estimation::WrapAngle(c->phi) * 180.0 / M_PI
        << " deg, cost " << c->cost;
    out.message = msg.str();
    return out;
  }
  out.failure = ApproachFailure::kUnreachable;
  msg << free.size() << " free poses around person " << person.id << " at (" << person.p_map.x()
      << ", " << person.p_map.y() << ") but none reachable from the robot at (" << T_map_robot.x()
      << ", " << T_map_robot.y() << ")";
  out.message = msg.str();
  return out;
}

}  // namespace bcm::policy
