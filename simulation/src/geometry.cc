#include "bcm/simulation/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "bcm/core/error.h"
#include "bcm/core/format.h"

namespace bcm::simulation {
namespace {

bool IsFinite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

std::string Str(const Eigen::Vector2d& p) { return FormatPoint(p); }

void CheckPoint(const char* where, const char* what, const Eigen::Vector2d& p) {
  if (!IsFinite(p)) {
    throw InputError(std::string(where) + ": " + what + " " + Str(p) + " must be finite");
  }
}

void CheckId(const char* where, int id) {
  if (id < 0) {
    throw InputError(std::string(where) + ": id " + std::to_string(id) + " must be >= 0");
  }
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Smallest s in (0, max_s] with origin + s * unit_dir on the segment, or
// infinity.
double RaySegment(const Eigen::Vector2d& origin,
                  const Eigen::Vector2d& unit_dir,
                  const Segment& seg,
                  double max_s) {
  const Eigen::Vector2d e = seg.b - seg.a;
  const double denom = Cross(unit_dir, e);
  const Eigen::Vector2d w = seg.a - origin;
  if (std::abs(denom) < 1e-15) {
    // Parallel. A collinear segment wholly ahead is met at its nearer end;
    // a ray starting on the segment only grazes it (no hit, as s > 0 needs
    // the ray to arrive from outside).
    if (std::abs(Cross(w, unit_dir)) > 1e-12) return std::numeric_limits<double>::infinity();
    const double sa = w.dot(unit_dir);
    const double sb = (seg.b - origin).dot(unit_dir);
    if (sa <= 0.0 || sb <= 0.0) return std::numeric_limits<double>::infinity();
    const double s = std::min(sa, sb);
    return s <= max_s ? s : std::numeric_limits<double>::infinity();
  }
  const double s = Cross(w, e) / denom;
  const double u = Cross(w, unit_dir) / denom;
  if (s <= 0.0 || s > max_s || u < 0.0 || u > 1.0) return std::numeric_limits<double>::infinity();
  return s;
}

// Smallest s in (0, max_s] with origin + s * unit_dir on the circle, or
// infinity. From inside the circle this is the exit point.
double RayCircle(const Eigen::Vector2d& origin,
                 const Eigen::Vector2d& unit_dir,
                 const Circle& c,
                 double max_s) {
  const Eigen::Vector2d m = origin - c.center;
  const double b = m.dot(unit_dir);
  const double cc = m.squaredNorm() - c.radius_m * c.radius_m;
  if (cc > 0.0 && b > 0.0)
    return std::numeric_limits<double>::infinity();  // outside, pointing away
  const double disc = b * b - cc;
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  const double root = std::sqrt(disc);
  double s = -b - root;
  if (s <= 0.0) s = -b + root;
  if (s <= 0.0 || s > max_s) return std::numeric_limits<double>::infinity();
  return s;
}

// Whether the closed segments [p, q] and [a, b] share a point.
bool SegmentsIntersect(const Eigen::Vector2d& p,
                       const Eigen::Vector2d& q,
                       const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const double d1 = Cross(q - p, a - p);
  const double d2 = Cross(q - p, b - p);
  const double d3 = Cross(b - a, p - a);
  const double d4 = Cross(b - a, q - a);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  // Touching or collinear cases.
  constexpr double kEps = 1e-12;
  return DistanceToSegment(a, p, q) < kEps || DistanceToSegment(b, p, q) < kEps ||
         DistanceToSegment(p, a, b) < kEps || DistanceToSegment(q, a, b) < kEps;
}

}  // namespace

void Scene::AddSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int id) {
  CheckPoint("Scene::AddSegment", "end a", a);
  CheckPoint("Scene::AddSegment", "end b", b);
  CheckId("Scene::AddSegment", id);
  if ((b - a).norm() <= 0.0) {
    throw InputError("Scene::AddSegment: segment " + Str(a) + "-" + Str(b) +
                     " has zero length; the ends must differ");
  }
  segments_.push_back(Segment{a, b, id});
}

void Scene::AddCircle(const Eigen::Vector2d& center, double radius_m, int id) {
  CheckPoint("Scene::AddCircle", "center", center);
  CheckId("Scene::AddCircle", id);
  if (!std::isfinite(radius_m) || radius_m <= 0.0) {
    std::ostringstream s;
    s << "Scene::AddCircle: radius_m " << radius_m << " must be finite and > 0";
    throw InputError(s.str());
  }
  circles_.push_back(Circle{center, radius_m, id});
}

void Scene::AddPolygon(const std::vector<Eigen::Vector2d>& vertices, int id) {
  if (vertices.size() < 3) {
    throw InputError("Scene::AddPolygon: " + std::to_string(vertices.size()) +
                     " vertices; a polygon needs at least 3");
  }
  CheckId("Scene::AddPolygon", id);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    CheckPoint("Scene::AddPolygon", ("vertex " + std::to_string(i)).c_str(), vertices[i]);
    const Eigen::Vector2d& next = vertices[(i + 1) % vertices.size()];
    if ((next - vertices[i]).norm() <= 0.0) {
      throw InputError("Scene::AddPolygon: vertices " + std::to_string(i) + " and " +
                       std::to_string((i + 1) % vertices.size()) + " coincide at " +
                       Str(vertices[i]) + "; edges must have non-zero length");
    }
  }
  // Checked in full above, so the scene is unchanged on error.
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    segments_.push_back(Segment{vertices[i], vertices[(i + 1) % vertices.size()], id});
  }
}

void Scene::Clear() {
  segments_.clear();
  circles_.clear();
}

RayHit Scene::CastRay(const Eigen::Vector2d& origin,
                      const Eigen::Vector2d& direction,
                      double max_range_m) const {
  CheckPoint("Scene::CastRay", "origin", origin);
  CheckPoint("Scene::CastRay", "direction", direction);
  const double norm = direction.norm();
  if (!(norm > 0.0)) throw InputError("Scene::CastRay: direction must be non-zero");
  if (!std::isfinite(max_range_m) || max_range_m <= 0.0) {
    std::ostringstream s;
    s << "Scene::CastRay: max_range_m " << max_range_m << " must be finite and > 0";
    throw InputError(s.str());
  }
  const Eigen::Vector2d unit = direction / norm;
  RayHit hit;
  hit.range_m = max_range_m;
  // The nearest hit so far bounds the search; divisions and square roots
  // only happen for shapes that can still be nearer.
  double best = std::numeric_limits<double>::infinity();
  double bound = max_range_m;
  for (const Segment& seg : segments_) {
    const Eigen::Vector2d e = seg.b - seg.a;
    const Eigen::Vector2d w = seg.a - origin;
    double denom = Cross(unit, e);
    double s_num = Cross(w, e);
    double u_num = Cross(w, unit);
    if (std::abs(denom) < 1e-15) {
      const double s = RaySegment(origin, unit, seg, bound);
      if (s < best) {
        best = bound = s;
        hit.id = seg.id;
      }
      continue;
    }
    if (denom < 0.0) {
      denom = -denom;
      s_num = -s_num;
      u_num = -u_num;
    }
    // s = s_num / denom in (0, bound], u = u_num / denom in [0, 1].
    if (s_num <= 0.0 || s_num > bound * denom || u_num < 0.0 || u_num > denom) continue;
    const double s = s_num / denom;
    if (s < best) {
      best = bound = s;
      hit.id = seg.id;
    }
  }
  for (const Circle& c : circles_) {
    const Eigen::Vector2d m = origin - c.center;
    const double b = m.dot(unit);
    // The near intersection is at least -b - r along the ray.
    if (-b - c.radius_m > bound) continue;
    const double s = RayCircle(origin, unit, c, bound);
    if (s < best) {
      best = bound = s;
      hit.id = c.id;
    }
  }
  if (std::isfinite(best)) {
    hit.hit = true;
    hit.range_m = best;
  } else {
    hit.id = -1;
  }
  return hit;
}

bool Scene::LineOfSight(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int ignore_id) const {
  CheckPoint("Scene::LineOfSight", "end a", a);
  CheckPoint("Scene::LineOfSight", "end b", b);
  for (const Segment& seg : segments_) {
    if (seg.id == ignore_id && ignore_id >= 0) continue;
    if (SegmentsIntersect(a, b, seg.a, seg.b)) return false;
  }
  for (const Circle& c : circles_) {
    if (c.id == ignore_id && ignore_id >= 0) continue;
    if (DistanceToSegment(c.center, a, b) <= c.radius_m) return false;
  }
  return true;
}

double DistanceToSegment(const Eigen::Vector2d& p,
                         const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double len2 = e.squaredNorm();
  if (len2 <= 0.0) return (p - a).norm();
  const double u = std::clamp((p - a).dot(e) / len2, 0.0, 1.0);
  return (p - (a + u * e)).norm();
}

bool PolygonContains(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  if (polygon.size() < 3) {
    throw InputError("PolygonContains: " + std::to_string(polygon.size()) +
                     " vertices; a polygon needs at least 3");
  }
  CheckPoint("PolygonContains", "point", p);
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& vi = polygon[i];
    const Eigen::Vector2d& vj = polygon[j];
    if (DistanceToSegment(p, vj, vi) < 1e-12) return true;  // on the boundary
    if ((vi.y() > p.y()) != (vj.y() > p.y())) {
      const double x_cross = vj.x() + (p.y() - vj.y()) * (vi.x() - vj.x()) / (vi.y() - vj.y());
      if (p.x() < x_cross) inside = !inside;
    }
  }
  return inside;
}

}  // namespace bcm::simulation
