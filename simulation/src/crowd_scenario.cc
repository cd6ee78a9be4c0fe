#include "bcm/simulation/crowd_scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/simulation/geometry.h"

namespace bcm::simulation {
namespace {

using Eigen::Vector2d;
using estimation::Pose2;

constexpr double kStandingSpeedMps = 0.25;  // slower than this counts as standing
constexpr double kPersonRadiusM = 0.2;
constexpr double kStructureWallGapM = 0.3;  // structures stand off the boundary walls
constexpr double kStructureGapM = 1.0;      // and off each other
constexpr double kMinLoopSideM = 1.5;       // the patrol loop's shortest side

// A coarse grid of values over an axis-aligned rectangle.
class Grid {
 public:
  Grid(const Vector2d& min, const Vector2d& max, double cell_m)
      : min_(min),
        cell_(cell_m),
        nx_(std::max(1, static_cast<int>(std::ceil((max.x() - min.x()) / cell_m)))),
        ny_(std::max(1, static_cast<int>(std::ceil((max.y() - min.y()) / cell_m)))),
        values_(static_cast<std::size_t>(nx_) * ny_, 0.0) {}

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cell() const { return cell_; }
  int Ix(double x) const {
    return std::clamp(static_cast<int>((x - min_.x()) / cell_), 0, nx_ - 1);
  }
  int Iy(double y) const {
    return std::clamp(static_cast<int>((y - min_.y()) / cell_), 0, ny_ - 1);
  }
  Vector2d Center(int ix, int iy) const { return min_ + cell_ * Vector2d(ix + 0.5, iy + 0.5); }
  double& At(int ix, int iy) { return values_[static_cast<std::size_t>(iy) * nx_ + ix]; }
  double At(int ix, int iy) const { return values_[static_cast<std::size_t>(iy) * nx_ + ix]; }
  double& At(const Vector2d& p) { return At(Ix(p.x()), Iy(p.y())); }
  double At(const Vector2d& p) const { return At(Ix(p.x()), Iy(p.y())); }

  // True if any cell overlapping the box [lo, hi] holds a value > 0.
  bool AnyIn(const Vector2d& lo, const Vector2d& hi) const {
    for (int iy = Iy(lo.y()); iy <= Iy(hi.y()); ++iy) {
      for (int ix = Ix(lo.x()); ix <= Ix(hi.x()); ++ix) {
        if (At(ix, iy) > 0.0) return true;
      }
    }
    return false;
  }

 private:
  Vector2d min_;
  double cell_;
  int nx_, ny_;
  std::vector<double> values_;
};

// Distance from p to the closed polyline `route`.
double DistanceToRoute(const Vector2d& p, const std::vector<Vector2d>& route) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    d = std::min(d, DistanceToSegment(p, route[i], route[i + 1]));
  }
  return d;
}

// Distance from p to an axis-aligned box (0 inside).
double DistanceToBox(const Vector2d& p, const Vector2d& lo, const Vector2d& hi) {
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  return std::hypot(dx, dy);
}

std::vector<Vector2d> Rectangle(const Vector2d& lo, const Vector2d& hi) {
  // Counter-clockwise from the south-west corner, closed.
  return {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}, lo};
}

struct StructureKind {
  const char* name;
  Vector2d half_size;  // as placed; benches and kiosks are also tried turned
};

}  // namespace

bool CrowdOptions::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.InRange("min_area_size_m", min_area_size_m, 2.0, 1000.0, "[2, 1000]");
  check.InRange("wall_margin_m", wall_margin_m, 0.5, 20.0, "[0.5, 20]");
  check.InRange("grid_cell_m", grid_cell_m, 0.05, 2.0, "[0.05, 2]");
  check.InRange("structure_clearance_m", structure_clearance_m, 0.0, 5.0, "[0, 5]");
  check.InRange("num_structures", num_structures, 0, 100, "[0, 100]");
  check.InRange("route_score_tolerance", route_score_tolerance, 0.0, 10.0, "[0, 10]");
  check.InLeftOpenRange("robot_speed_mps", robot_speed_mps, 0.0, 2.0, "(0, 2]");
  check.InLeftOpenRange("laser_range_m", laser_range_m, 1.0, 80.0, "(1, 80]");
  check.InRange("loops", loops, 1, 100, "[1, 100]");
  check.InRange("density", density, 1, 20, "[1, 20]");
  return check.ok();
}

Scenario BuiltinCrowdScenario(const std::string& obsmat_path, const CrowdOptions& options) {
  return BuiltinCrowdScenario(obsmat_path, options, nullptr);
}

Scenario BuiltinCrowdScenario(const std::string& obsmat_path,
                              const CrowdOptions& options,
                              CrowdLayout* layout) {
  ThrowIfInvalid<std::invalid_argument>(options, "CrowdOptions: ");
  EthUcyData data = ReadEthUcy(obsmat_path);
  const double span_s = data.duration_s();
  if (!(span_s > 0.0)) {
    throw InputError("crowd scenario: '" + obsmat_path + "' spans " + FormatNumber(span_s) +
                     " s (a single annotated frame); the replay needs at least two frames");
  }
  const double period_s = EthUcyReadOptions{}.frame_period_s;

  // The people's area, grown to the minimum size.
  Vector2d area_min = data.min_p;
  Vector2d area_max = data.max_p;
  for (int axis = 0; axis < 2; ++axis) {
    const double size = area_max[axis] - area_min[axis];
    if (size < options.min_area_size_m) {
      const double grow = 0.5 * (options.min_area_size_m - size);
      area_min[axis] -= grow;
      area_max[axis] += grow;
    }
  }
  const Vector2d wall_min = area_min - Vector2d::Constant(options.wall_margin_m);
  const Vector2d wall_max = area_max + Vector2d::Constant(options.wall_margin_m);

  // Walked cells (any path point) and standing person-seconds per cell.
  Grid walked(wall_min, wall_max, options.grid_cell_m);
  Grid standing(wall_min, wall_max, options.grid_cell_m);
  // Person-seconds per 1 m cell, for how many people a loop has in view.
  Grid presence(wall_min, wall_max, 1.0);
  const double step_m = std::min(0.05, options.grid_cell_m / 4.0);
  for (const Trajectory& person : data.people) {
    walked.At(person.samples.front().p) = 1.0;
    for (std::size_t i = 0; i + 1 < person.samples.size(); ++i) {
      const TrajectorySample& a = person.samples[i];
      const TrajectorySample& b = person.samples[i + 1];
      const double d = (b.p - a.p).norm();
      const int n = std::max(1, static_cast<int>(std::ceil(d / step_m)));
      for (int k = 1; k <= n; ++k) walked.At(a.p + (b.p - a.p) * (double(k) / n)) = 1.0;
      const double dt = b.t - a.t;
      presence.At(0.5 * (a.p + b.p)) += dt;
      if (dt > 0.0 && d / dt < kStandingSpeedMps) standing.At(0.5 * (a.p + b.p)) += dt;
    }
  }

  // Standing people near each cell: the sum over the robot's stop zone.
  Robot::Options robot_options;
  robot_options.max_v_mps = options.robot_speed_mps;
  const double stop_zone_m =
      robot_options.radius_m + robot_options.stop_distance_m + kPersonRadiusM;
  Grid near_standing(wall_min, wall_max, options.grid_cell_m);
  const int reach = static_cast<int>(std::ceil(stop_zone_m / options.grid_cell_m));
  for (int iy = 0; iy < standing.ny(); ++iy) {
    for (int ix = 0; ix < standing.nx(); ++ix) {
      if (standing.At(ix, iy) <= 0.0) continue;
      const Vector2d c = standing.Center(ix, iy);
      for (int jy = std::max(0, iy - reach); jy <= std::min(standing.ny() - 1, iy + reach); ++jy) {
        for (int jx = std::max(0, ix - reach); jx <= std::min(standing.nx() - 1, ix + reach);
             ++jx) {
          if ((standing.Center(jx, jy) - c).norm() <= stop_zone_m) {
            near_standing.At(jx, jy) += standing.At(ix, iy);
          }
        }
      }
    }
  }

  // The route: inset rectangles, scored by the standing people near them.
  struct Candidate {
    std::vector<Vector2d> route;
    double score = 0.0;    // standing people near the route's worst point, time-averaged
    double in_view = 0.0;  // people within laser range ahead, time-averaged, no occlusion
  };
  std::vector<Candidate> candidates;
  const Vector2d size = area_max - area_min;
  // Each side inset by 10 %, 15 %, ..., 45 % of the area independently,
  // each side of the loop at least kMinLoopSideM long.
  constexpr int kInsets = 8;
  auto inset = [](int i) { return 0.10 + 0.05 * i; };
  for (int index = 0; index < kInsets * kInsets * kInsets * kInsets; ++index) {
    const int west = index % kInsets, east = index / kInsets % kInsets;
    const int south = index / (kInsets * kInsets) % kInsets;
    const int north = index / (kInsets * kInsets * kInsets);
    const Vector2d lo(area_min.x() + inset(west) * size.x(),
                      area_min.y() + inset(south) * size.y());
    const Vector2d hi(area_max.x() - inset(east) * size.x(),
                      area_max.y() - inset(north) * size.y());
    if ((hi - lo).minCoeff() < kMinLoopSideM) continue;
    Candidate c;
    c.route = Rectangle(lo, hi);
    double worst = 0.0;
    for (std::size_t s = 0; s + 1 < c.route.size(); ++s) {
      const Vector2d a = c.route[s];
      const Vector2d b = c.route[s + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / walked.cell())));
      for (int k = 0; k < n; ++k) {
        worst = std::max(worst, near_standing.At(a + (b - a) * (double(k) / n)));
      }
    }
    c.score = worst / span_s;
    // People ahead within the laser's range, every 2 m of the loop.
    double seen = 0.0;
    int points = 0;
    for (std::size_t s = 0; s + 1 < c.route.size(); ++s) {
      const Vector2d a = c.route[s];
      const Vector2d b = c.route[s + 1];
      const Vector2d forward = (b - a).normalized();
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 2.0)));
      for (int k = 0; k < n; ++k, ++points) {
        const Vector2d p = a + (b - a) * (double(k) / n);
        for (int iy = 0; iy < presence.ny(); ++iy) {
          for (int ix = 0; ix < presence.nx(); ++ix) {
            const Vector2d d = presence.Center(ix, iy) - p;
            if (d.dot(forward) > 0.0 && d.norm() <= options.laser_range_m) {
              seen += presence.At(ix, iy);
            }
          }
        }
      }
    }
    c.in_view = seen / points / span_s;
    candidates.push_back(std::move(c));
  }
  double best_score = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) best_score = std::min(best_score, c.score);
  const Candidate* chosen = nullptr;
  for (const Candidate& c : candidates) {
    if (c.score <= best_score + options.route_score_tolerance &&
        (!chosen || c.in_view > chosen->in_view)) {
      chosen = &c;
    }
  }
  if (!chosen) {  // unreachable: the 10 % insets of a >= 2 m area leave 1.6 m
    throw InputError("crowd scenario: '" + obsmat_path + "': no patrol loop fits the area");
  }
  const std::vector<Vector2d> route = chosen->route;

  World world;
  {
    const std::string sequence = std::filesystem::path(obsmat_path).parent_path().filename();
    world.name = "crowd " + (sequence.empty() ? obsmat_path : sequence);
  }
  world.walls.push_back(Rectangle(wall_min, wall_max));
  world.extent_min = wall_min - Vector2d::Constant(0.5);
  world.extent_max = wall_max + Vector2d::Constant(0.5);
  world.tour_path = route;
  world.robot_post = Pose2(route[0].x(), route[0].y(), 0.0);  // the first side runs east
  world.door_inside = route[0];                               // nobody arrives: no door is used
  world.door_outside = route[0];

  // Structures: farthest-point selection over free placements.
  const StructureKind kinds[] = {
      {"pillar", {0.2, 0.2}}, {"bench", {0.8, 0.25}}, {"kiosk", {0.6, 0.5}}};
  std::vector<Vector2d> centres = {0.5 * (route[0] + route[2])};
  std::vector<std::pair<Vector2d, Vector2d>> boxes;
  int count[3] = {0, 0, 0};
  const double pad = options.structure_clearance_m + step_m;
  const double route_gap = robot_options.radius_m + options.structure_clearance_m;
  auto fits = [&](const Vector2d& c, const Vector2d& half) {
    const Vector2d lo = c - half;
    const Vector2d hi = c + half;
    if ((lo - wall_min).minCoeff() < kStructureWallGapM ||
        (wall_max - hi).minCoeff() < kStructureWallGapM) {
      return false;
    }
    // Within the laser's reach from the patrol, or it is no use for localisation.
    if (DistanceToRoute(c, route) > 0.75 * options.laser_range_m) return false;
    if (walked.AnyIn(lo - Vector2d::Constant(pad), hi + Vector2d::Constant(pad))) return false;
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
      // The box against the route's footprint: the nearest point of each
      // segment to the box, sampled finely enough for axis-aligned sides.
      const Vector2d a = route[i];
      const Vector2d b = route[i + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.05)));
      for (int k = 0; k <= n; ++k) {
        if (DistanceToBox(a + (b - a) * (double(k) / n), lo, hi) < route_gap) return false;
      }
    }
    for (const auto& [blo, bhi] : boxes) {
      const double dx = std::max({blo.x() - hi.x(), lo.x() - bhi.x(), 0.0});
      const double dy = std::max({blo.y() - hi.y(), lo.y() - bhi.y(), 0.0});
      if (std::hypot(dx, dy) < kStructureGapM) return false;
    }
    return true;
  };
  const double spacing = 0.5;
  for (int placed = 0; placed < options.num_structures; ++placed) {
    bool done = false;
    for (int attempt = 0; attempt < 3 && !done; ++attempt) {
      const int kind = (placed + attempt) % 3;
      double best = -1.0;
      Vector2d best_c, best_half;
      for (int turn = 0; turn < 2; ++turn) {
        const Vector2d half = turn == 0
                                  ? kinds[kind].half_size
                                  : Vector2d(kinds[kind].half_size.y(), kinds[kind].half_size.x());
        for (double y = wall_min.y() + spacing; y < wall_max.y(); y += spacing) {
          for (double x = wall_min.x() + spacing; x < wall_max.x(); x += spacing) {
            const Vector2d c(x, y);
            double d = std::numeric_limits<double>::infinity();
            for (const Vector2d& o : centres) d = std::min(d, (c - o).norm());
            if (d <= best || !fits(c, half)) continue;
            best = d;
            best_c = c;
            best_half = half;
          }
        }
      }
      if (best < 0.0) continue;
      WorldObject object;
      object.name = std::string(kinds[kind].name) + "_" + std::to_string(++count[kind]);
      object.kind = ObjectKind::kObstacle;
      object.polygon = {best_c - best_half,
                        {best_c.x() + best_half.x(), best_c.y() - best_half.y()},
                        best_c + best_half,
                        {best_c.x() - best_half.x(), best_c.y() + best_half.y()}};
      world.objects.push_back(object);
      centres.push_back(best_c);
      boxes.emplace_back(best_c - best_half, best_c + best_half);
      done = true;
    }
    if (!done) break;  // no kind fits anywhere any more
  }

  Scenario s;
  s.name = world.name;
  s.world = std::move(world);
  s.robot.start = s.world.robot_post;
  s.robot.route = route;
  s.robot.loop = true;
  s.robot.options = robot_options;
  LaserSensor laser;
  laser.setup.range_max_m = options.laser_range_m;
  laser.setup.T_base_laser = Pose2(0.2, 0.0, 0.0);
  laser.setup.height_m = 0.3;
  s.laser = laser;
  CameraSensor camera;
  camera.setup.T_base_camera = Pose2(0.1, 0.0, 0.0);
  camera.setup.height_m = 0.8;
  s.camera = camera;
  s.arrivals.rate_per_min = 0.0;
  int max_id = 0;
  for (const Trajectory& person : data.people) max_id = std::max(max_id, person.id);
  // Copy j of loop k starts j x span / density late; its tail, past the
  // next loop's start, is what the next loop's copy j would have replayed
  // there, so only the first loop needs its wrapped part (one loop period
  // earlier, ending before the log's start plus the shift).
  auto add_replay = [&](double offset_s) {
    ReplaySource replay;
    replay.path = obsmat_path;
    replay.time_offset_s = offset_s;
    replay.id_offset = static_cast<int>(s.replays.size()) * (max_id + 1);
    s.replays.push_back(replay);
  };
  const double loop_period_s = span_s + period_s;
  for (int k = 0; k < options.loops; ++k) {
    for (int j = 0; j < options.density; ++j) {
      add_replay(k * loop_period_s + j * span_s / options.density);
    }
  }
  for (int j = 1; j < options.density; ++j) {
    add_replay(j * span_s / options.density - loop_period_s);
  }
  s.duration_s = options.loops * span_s + (options.loops - 1) * period_s;
  s.Validate();

  if (layout) {
    layout->area_min = area_min;
    layout->area_max = area_max;
    layout->route_standing_people = chosen->score;
    layout->route_people_ahead = chosen->in_view;
    layout->structures_placed = static_cast<int>(s.world.objects.size());
    layout->span_s = span_s;
    layout->data = std::move(data);
  }
  return s;
}

}  // namespace bcm::simulation
