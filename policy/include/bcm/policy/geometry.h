// The policy's geometry: the robot footprint, the people and the static map
// as collision shapes (FCL, private to this module: this header shows only
// std, Eigen and bcm types). It answers the questions the decision policy
// (policy.h) asks before it commands anything:
//  - who is in the corridor around the tour path, and where along it
//    (PathObstructions / PathObstructed);
//  - does the footprint, swept along a path, hit a person or a static
//    obstacle, and where first (SweepPath); is a straight segment free
//    (SegmentFree); is there a shortest path at all (ShortestPath, A* over
//    the inflated grid, grid_planner.h);
//  - where to stand to talk to someone (ApproachPose): at the edge of the
//    person's personal zone (1.2 m by default), facing the person,
//    collision-free with clearance, reachable, preferring the side towards
//    the robot and the path; nullopt with the reason when there is none.
//
//   bcm::policy::PolicyGeometry geometry(obstacles);  // ObstacleMap
//   auto hits = geometry.PathObstructions(tour_path, people);
//   auto approach = geometry.ApproachPose(people[0], T_map_robot, people, tour_path);
//   if (approach.pose) go_to(*approach.pose); else log(approach.message);
//
// Shapes. Everything is a vertical prism in 3D (FCL is 3D): static obstacles
// are boxes of one cell's width (a row's consecutive occupied cells merged
// into one box), 20 m tall, centred on z = 0; people are cylinders of radius
// person_radius_m + person_sigma * (the major standard deviation of their
// covariance); the robot is a cylinder (circle footprint) or a convex prism
// (polygon footprint), 1 m tall, inflated by clearance_m (a polygon's edges
// are pushed out by clearance_m, its vertices along the bisectors: a polygon
// that contains the rounded offset). Two prisms crossing z = 0 intersect iff
// their 2D sections do, so the 3D answer is the 2D one. Straight motion with
// a fixed heading sweeps the footprint into the convex hull of its two end
// copies (exact for a convex footprint): a capsule lying in z = 0 for a
// circle, a convex prism for a polygon; turning in place at a path vertex is
// checked every turn_step_rad. The static boxes sit in a dynamic AABB tree
// (FCL's broadphase), built once; people are few and tested one by one.
#ifndef BCM_POLICY_GEOMETRY_H_
#define BCM_POLICY_GEOMETRY_H_

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/pose2.h"
#include "bcm/policy/grid_planner.h"
#include "bcm/policy/obstacle_map.h"
#include "bcm/policy/tracked_person.h"

namespace bcm::policy {

// Hall's proxemic zones around a person, by their outer radius.
enum class ProxemicZone : int { kIntimate = 0, kPersonal = 1, kSocial = 2 };
// "intimate", "personal", "social"; FromString throws InputError otherwise.
std::string_view ToString(ProxemicZone zone);
ProxemicZone ProxemicZoneFromString(std::string_view name);

struct ProxemicZones {
  double intimate_m = 0.45;  // outer radius of the intimate zone; > 0
  double personal_m = 1.2;   // outer radius of the personal zone; > intimate_m
  double social_m = 3.6;     // outer radius of the social zone; > personal_m
  double OuterRadius(ProxemicZone zone) const;
};

// A person whose disc comes within the corridor around the path.
struct PathObstruction {
  int person_id = 0;
  double s_m = 0.0;         // arc length of the closest path point from the path's start
  double distance_m = 0.0;  // person centre to the path
  int segment = 0;          // index of the path segment holding the closest point
  Eigen::Vector2d p_path_m = Eigen::Vector2d::Zero();  // the closest path point
};

// What a swept footprint hit first along a path.
struct SweepSummary {
  bool collides = false;
  double s_m = 0.0;    // arc length of the first colliding footprint position
  int person_id = -1;  // the person hit, -1 for a static obstacle
  // The static obstacle hit: the first cell of the box (a row run of cells).
  int cell_ix = -1;
  int cell_iy = -1;
  double path_length_m = 0.0;
  std::string BriefReport() const;
};

enum class ApproachFailure : int {
  kNone = 0,
  kPersonOutsideMap = 1,
  kPersonInObstacle = 2,
  kNoFreePose = 3,   // every candidate collides, lies outside the map or has no line of sight
  kUnreachable = 4,  // free candidates exist but no path leads to any
};
std::string_view ToString(ApproachFailure failure);

struct ApproachSummary {
  std::optional<estimation::Pose2> pose;  // T_map_robot to command (faces the person)
  ApproachFailure failure = ApproachFailure::kNone;
  std::string message;         // why none, or which candidate was chosen
  int candidates = 0;          // poses tried on the circle
  int colliding = 0;           // of them, colliding (or outside the map)
  int occluded = 0;            // free, but a static obstacle between the pose and the person
  int unreachable = 0;         // free but without a path from the robot
  double distance_m = 0.0;     // from the person's centre (the zone's outer radius)
  double path_length_m = 0.0;  // the A* path from the robot to the pose
  std::string BriefReport() const;
};

class PolicyGeometry {
 public:
  struct Options {
    // Circle footprint radius, used when footprint_polygon is empty (m); in (0, 5].
    double footprint_radius_m = 0.3;
    // Polygon footprint in the robot frame (x forward), convex,
    // counter-clockwise, >= 3 vertices, within 5 m of the origin; empty =
    // the circle.
    std::vector<Eigen::Vector2d> footprint_polygon;
    // Extra distance kept from people and obstacles (m); in [0, 2].
    double clearance_m = 0.1;
    // Body radius of a person (m); in (0, 2].
    double person_radius_m = 0.25;
    // A person's disc grows by this many standard deviations of its position; in [0, 5].
    double person_sigma = 1.0;
    // A person's disc coming within this distance of the path obstructs it
    // (m); in (0, 10]. The default is the inflated robot radius (0.3 + 0.1):
    // the robot following the path would touch them.
    double corridor_half_width_m = 0.4;
    ProxemicZones zones;
    // The robot stops at the outer edge of this zone (default: 1.2 m, the
    // boundary between personal and social distance).
    ProxemicZone keep_out_zone = ProxemicZone::kPersonal;
    // Poses tried on the circle around the person; in [4, 720].
    int approach_candidates = 72;
    // Candidate cost = |angle from the person-robot direction| (rad) +
    // path_weight_per_m * (distance to the path, m); finite, >= 0.
    double path_weight_per_m = 0.5;
    // Heading step when turning in place at a path vertex (rad); in (0, pi].
    double turn_step_rad = 0.2;
    // A* budget (grid_planner.h); >= 1.
    std::size_t max_expansions = 4000000;
    bool IsValid(std::string* why) const;
  };

  // Throws std::invalid_argument for invalid options.
  explicit PolicyGeometry(ObstacleMap map);
  PolicyGeometry(ObstacleMap map, const Options& options);
  ~PolicyGeometry();
  PolicyGeometry(PolicyGeometry&&) noexcept;
  PolicyGeometry& operator=(PolicyGeometry&&) noexcept;

  const Options& options() const;
  const ObstacleMap& map() const;
  const GridPlanner& planner() const;
  // The radius of the smallest origin-centred disc holding the inflated
  // footprint (the planner's inflation radius).
  double InflatedRadius() const;
  // The radius a person's cylinder gets (body + sigma).
  double PersonRadius(const TrackedPerson& person) const;
  // The approach distance (the keep-out zone's outer radius).
  double ApproachDistance() const;

  // People within the corridor, sorted by s_m then id. Throws InputError for
  // a path with < 2 points or a non-finite point, or an invalid person.
  std::vector<PathObstruction> PathObstructions(const std::vector<Eigen::Vector2d>& path_m,
                                                const std::vector<TrackedPerson>& people) const;
  bool PathObstructed(const std::vector<Eigen::Vector2d>& path_m,
                      const std::vector<TrackedPerson>& people) const;

  // The inflated footprint at T_map_robot against the static obstacles and
  // the people (all but exclude_id). False also when the pose's centre is
  // outside the map. InputError for a non-finite pose or an invalid person.
  bool PoseFree(const estimation::Pose2& T_map_robot,
                const std::vector<TrackedPerson>& people,
                int exclude_id = -1) const;
  // True if the person's body disc (person_radius_m, no sigma, no
  // clearance) overlaps a static obstacle.
  bool PersonInObstacle(const TrackedPerson& person) const;

  // The inflated footprint swept along the path (heading along each
  // segment, turning in place at the vertices) against the static obstacles
  // and the people: the first hit, s_m found by bisection to 1 mm. InputError
  // as PathObstructions.
  [[nodiscard]] SweepSummary SweepPath(const std::vector<Eigen::Vector2d>& path_m,
                                       const std::vector<TrackedPerson>& people = {}) const;
  // The straight segment a -> b (heading along it) against the static map
  // (and the people given). InputError for non-finite points.
  bool SegmentFree(const Eigen::Vector2d& a_m,
                   const Eigen::Vector2d& b_m,
                   const std::vector<TrackedPerson>& people = {}) const;
  // A* over the inflated grid (static obstacles only).
  [[nodiscard]] PlanSummary ShortestPath(const Eigen::Vector2d& start_m,
                                         const Eigen::Vector2d& goal_m) const;

  // A pose at ApproachDistance() from `person`, facing it, free with
  // clearance of the static map and of `people` (the target included, by its
  // id; it may be listed or not), with a clear line of sight to the person
  // (no static obstacle on the segment; nobody is spoken to through a
  // wall), reachable by A* from the robot. Among the
  // free and reachable candidates the one of least cost (see Options) wins.
  // InputError for an invalid person or pose, a path point that is not finite.
  [[nodiscard]] ApproachSummary ApproachPose(const TrackedPerson& person,
                                             const estimation::Pose2& T_map_robot,
                                             const std::vector<TrackedPerson>& people,
                                             const std::vector<Eigen::Vector2d>& path_m = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Closest point of a polyline to p: arc length, distance, segment, point.
// The polyline must have >= 1 point (one point: that point).
PathObstruction ClosestOnPath(const std::vector<Eigen::Vector2d>& path_m,
                              const Eigen::Vector2d& p_m);

}  // namespace bcm::policy

#endif  // BCM_POLICY_GEOMETRY_H_
