#include "bcm/estimation/people/people_detector.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::estimation {
namespace {

bool Finite(double v) { return std::isfinite(v); }

// The centroid of a visible half circle lies pi/4 of the radius in front of
// its centre (points uniform across the chord, depth sqrt(r^2 - y^2)).
constexpr double kHalfCircleCentroidOffset = M_PI / 4.0;

struct ClusterGeometry {
  Eigen::Vector2d centroid_laser = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_laser = Eigen::Matrix2d::Zero();
  double width_m = 0.0;
  double linearity_m = 0.0;
  double bulge_ratio = 0.0;
};

ClusterGeometry Measure(const std::vector<Eigen::Vector2d>& p) {
  ClusterGeometry g;
  const int n = static_cast<int>(p.size());
  for (const Eigen::Vector2d& q : p) g.centroid_laser += q;
  g.centroid_laser /= n;
  for (const Eigen::Vector2d& q : p) {
    const Eigen::Vector2d d = q - g.centroid_laser;
    g.covariance_laser += d * d.transpose();
  }
  g.covariance_laser /= n;
  // Principal line: the smallest eigenvalue of the scatter is the mean
  // squared distance to it.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(g.covariance_laser);
  g.linearity_m = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
  const Eigen::Vector2d chord = p.back() - p.front();
  g.width_m = chord.norm();
  if (g.width_m > 0.0) {
    // Unit normal of the chord pointing towards the sensor (the origin).
    Eigen::Vector2d normal(-chord.y(), chord.x());
    normal /= g.width_m;
    if (normal.dot(-p.front()) < 0.0) normal = -normal;
    double bulge = 0.0;
    for (const Eigen::Vector2d& q : p) bulge += normal.dot(q - p.front());
    g.bulge_ratio = bulge / n / g.width_m;
  }
  return g;
}

// The centre of the body a cluster is the visible side of: the centroid
// pushed back along the viewing ray (the laser at the origin).
Eigen::Vector2d CentreOf(const ClusterGeometry& g) {
  const double r = g.centroid_laser.norm();
  if (r <= 0.0) return g.centroid_laser;
  return g.centroid_laser * (1.0 + kHalfCircleCentroidOffset * 0.5 * g.width_m / r);
}

Eigen::Matrix2d Rotate(const Eigen::Matrix2d& R, const Eigen::Matrix2d& C) {
  return R * C * R.transpose();
}

void CheckOptions(const PeopleDetector::Options& o, const char* where) {
  ThrowIfInvalid<std::invalid_argument>(o, std::string(where) + ": ");
}

}  // namespace

StaticMap::StaticMap(const LikelihoodField& field)
    : distance_m_([&field](const Eigen::Vector2d& p_map) { return field.DistanceM(p_map); }) {}

StaticMap::StaticMap(DistanceFunction distance_m) : distance_m_(std::move(distance_m)) {
  if (!distance_m_) throw InputError("StaticMap: the distance function is empty");
}

bool PeopleDetector::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Positive("max_range_m", max_range_m);
  check.Positive("cluster_jump_m", cluster_jump_m);
  check.AtLeast("min_points", min_points, 2);
  check.Require(
      leg_min_width_m >= 0.0 && leg_min_width_m < leg_max_width_m && Finite(leg_max_width_m),
      "leg_min_width_m " + FormatNumber(leg_min_width_m) + " and leg_max_width_m " +
          FormatNumber(leg_max_width_m) +
          " must satisfy 0 <= leg_min_width_m < leg_max_width_m < inf");
  check.Positive("leg_pair_max_separation_m", leg_pair_max_separation_m);
  check.Require(torso_min_width_m >= leg_max_width_m && torso_min_width_m < torso_max_width_m &&
                    Finite(torso_max_width_m),
                "torso_min_width_m " + FormatNumber(torso_min_width_m) + " and torso_max_width_m " +
                    FormatNumber(torso_max_width_m) +
                    " must satisfy leg_max_width_m <= torso_min_width_m < torso_max_width_m < "
                    "inf (leg_max_width_m " +
                    FormatNumber(leg_max_width_m) + ")");
  check.InRightOpenRange("leg_min_bulge_ratio", leg_min_bulge_ratio, 0.0, 1.0, "[0, 1)");
  check.InRightOpenRange("torso_min_bulge_ratio", torso_min_bulge_ratio, 0.0, 1.0, "[0, 1)");
  check.Rule(merged_legs_max_width_m >= leg_max_width_m && Finite(merged_legs_max_width_m),
             "merged_legs_max_width_m",
             merged_legs_max_width_m,
             "must be finite and >= leg_max_width_m " + FormatNumber(leg_max_width_m));
  check.NonNegative("merged_legs_min_linearity_m", merged_legs_min_linearity_m);
  check.Positive("static_distance_m", static_distance_m);
  check.Positive("covariance_floor_m", covariance_floor_m);
  check.NonNegative("single_leg_sd_m", single_leg_sd_m);
  check.InLeftOpenRange("leg_pair_confidence", leg_pair_confidence, 0.0, 1.0, "(0, 1]");
  check.InLeftOpenRange("single_leg_confidence", single_leg_confidence, 0.0, 1.0, "(0, 1]");
  check.InLeftOpenRange("torso_confidence", torso_confidence, 0.0, 1.0, "(0, 1]");
  return check.ok();
}

std::string PeopleDetector::Result::BriefReport() const {
  std::size_t pairs = 0, singles = 0, torsos = 0;
  for (const PersonDetection& d : people) {
    if (d.source == DetectionSource::kLegPair) ++pairs;
    if (d.source == DetectionSource::kSingleLeg) ++singles;
    if (d.source == DetectionSource::kTorso) ++torsos;
  }
  std::ostringstream out;
  out << clusters << " clusters (" << rejected_clusters << " rejected), " << legs_base.size()
      << " legs, " << people.size() << " people (" << pairs << " leg pairs, " << singles
      << " single legs, " << torsos << " torsos); " << dynamic_beams << " dynamic, " << static_beams
      << " static returns";
  return out.str();
}

namespace {

// The clusters of the dynamic returns within max_range_m (laser frame, in
// beam order), each of at least min_points points, with its first and last
// beam.
struct ScanClusters {
  std::vector<std::vector<Eigen::Vector2d>> points;
  std::vector<std::pair<int, int>> beams;
};

// A leg centre and its covariance (base frame).
struct Leg {
  Eigen::Vector2d p_base;
  Eigen::Matrix2d covariance_base;
};

// Splits the returns within max_range_m into static ones (within
// static_distance_m of the static map, if there is one; marked in
// result->is_static) and clusters of the others, a static return or a jump
// of more than cluster_jump_m closing a cluster; counts both kinds of beam.
ScanClusters ClusterReturns(const LaserScan& scan,
                            const PeopleDetector::Options& o,
                            const StaticMap* static_map,
                            const Pose2& T_map_laser,
                            PeopleDetector::Result* result) {
  const int n = static_cast<int>(scan.ranges_m.size());
  ScanClusters clusters;
  std::vector<Eigen::Vector2d> current;
  int current_first = -1, current_last = -1;
  auto close_cluster = [&]() {
    if (static_cast<int>(current.size()) >= o.min_points) {
      clusters.points.push_back(current);
      clusters.beams.emplace_back(current_first, current_last);
    }
    current.clear();
  };
  for (int i = 0; i < n; ++i) {
    if (!scan.IsReturn(i) || scan.ranges_m[i] > o.max_range_m) continue;
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d p_laser(scan.ranges_m[i] * std::cos(a), scan.ranges_m[i] * std::sin(a));
    if (static_map != nullptr) {
      const double d = static_map->DistanceM(T_map_laser * p_laser);
      if (std::isnan(d)) {
        throw InputError("PeopleDetector::Detect: the static map distance at beam " +
                         std::to_string(i) + " is NaN");
      }
      if (d <= o.static_distance_m) {
        result->is_static[i] = 1;
        ++result->static_beams;
        close_cluster();  // a static return separates what lies on either side
        continue;
      }
    }
    ++result->dynamic_beams;
    if (!current.empty() && (p_laser - current.back()).norm() > o.cluster_jump_m) close_cluster();
    if (current.empty()) current_first = i;
    current.push_back(p_laser);
    current_last = i;
  }
  close_cluster();
  return clusters;
}

// Each cluster measured and classified (result->cluster_list): a leg, two
// merged legs (split at the widest gap), a torso (a person detection
// now), or rejected (counted). Returns the legs, in cluster order.
std::vector<Leg> ClassifyClusters(const LaserScan& scan,
                                  const PeopleDetector::Options& o,
                                  const Pose2& T_base_laser,
                                  const ScanClusters& clusters,
                                  const Eigen::Matrix2d& floor,
                                  PeopleDetector::Result* result) {
  using ClusterKind = PeopleDetector::ClusterKind;
  const Eigen::Matrix2d R_base_laser = T_base_laser.rotation();
  std::vector<Leg> legs;
  for (std::size_t k = 0; k < clusters.points.size(); ++k) {
    const ClusterGeometry g = Measure(clusters.points[k]);
    PeopleDetector::Cluster c;
    c.first_beam = clusters.beams[k].first;
    c.last_beam = clusters.beams[k].second;
    c.points = static_cast<int>(clusters.points[k].size());
    c.width_m = g.width_m;
    c.linearity_m = g.linearity_m;
    c.bulge_ratio = g.bulge_ratio;
    c.centre_base = T_base_laser * CentreOf(g);
    const Eigen::Matrix2d covariance_base = Rotate(R_base_laser, g.covariance_laser);
    const std::vector<Eigen::Vector2d>& points = clusters.points[k];
    if (g.width_m >= o.leg_min_width_m && g.width_m <= o.leg_max_width_m &&
        g.bulge_ratio >= o.leg_min_bulge_ratio) {
      c.kind = ClusterKind::kLeg;
      legs.push_back({c.centre_base, covariance_base});
      result->legs_base.push_back(c.centre_base);
    } else if (g.width_m > o.leg_max_width_m && g.width_m <= o.merged_legs_max_width_m &&
               !(g.width_m > o.torso_min_width_m && g.bulge_ratio >= o.torso_min_bulge_ratio) &&
               g.linearity_m >= o.merged_legs_min_linearity_m && points.size() >= 4) {
      // Split at the largest gap between consecutive points.
      std::size_t split = 1;
      double widest = -1.0;
      for (std::size_t i = 1; i < points.size(); ++i) {
        const double gap = (points[i] - points[i - 1]).norm();
        if (gap > widest) {
          widest = gap;
          split = i;
        }
      }
      const std::vector<Eigen::Vector2d> first(points.begin(), points.begin() + split);
      const std::vector<Eigen::Vector2d> second(points.begin() + split, points.end());
      if (first.size() >= 2 && second.size() >= 2) {
        const ClusterGeometry g1 = Measure(first), g2 = Measure(second);
        if (g1.width_m <= o.leg_max_width_m && g2.width_m <= o.leg_max_width_m) {
          c.kind = ClusterKind::kMergedLegs;
          for (const ClusterGeometry* h : {&g1, &g2}) {
            const Eigen::Vector2d p_base = T_base_laser * CentreOf(*h);
            legs.push_back({p_base, Rotate(R_base_laser, h->covariance_laser)});
            result->legs_base.push_back(p_base);
          }
        }
      }
      if (c.kind == ClusterKind::kRejected) ++result->rejected_clusters;
    } else if (g.width_m > o.torso_min_width_m && g.width_m <= o.torso_max_width_m &&
               g.bulge_ratio >= o.torso_min_bulge_ratio) {
      c.kind = ClusterKind::kTorso;
      PersonDetection d;
      d.t = scan.t;
      d.p_base = c.centre_base;
      d.covariance_base = covariance_base + floor;
      d.confidence = o.torso_confidence;
      d.source = DetectionSource::kTorso;
      result->people.push_back(d);
    } else {
      ++result->rejected_clusters;
    }
    result->cluster_list.push_back(c);
  }
  return legs;
}

// The legs as people at time t: pairs within leg_pair_max_separation_m,
// closest first (greedy matching on the pair distances), then each leg
// left as a single leg.
void PairLegs(const std::vector<Leg>& legs,
              const PeopleDetector::Options& o,
              double t,
              const Eigen::Matrix2d& floor,
              PeopleDetector::Result* result) {
  std::vector<std::pair<double, std::pair<int, int>>> candidates;
  for (int i = 0; i < static_cast<int>(legs.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(legs.size()); ++j) {
      const double d = (legs[i].p_base - legs[j].p_base).norm();
      if (d <= o.leg_pair_max_separation_m) candidates.push_back({d, {i, j}});
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> used(legs.size(), 0);
  for (const auto& [distance, ij] : candidates) {
    const auto [i, j] = ij;
    if (used[i] || used[j]) continue;
    used[i] = used[j] = 1;
    const Eigen::Vector2d between = legs[i].p_base - legs[j].p_base;
    PersonDetection d;
    d.t = t;
    d.p_base = 0.5 * (legs[i].p_base + legs[j].p_base);
    // The centre lies somewhere along the step: uniform over it (L^2 / 12).
    d.covariance_base = 0.25 * (legs[i].covariance_base + legs[j].covariance_base) +
                        between * between.transpose() / 12.0 + floor;
    d.confidence = o.leg_pair_confidence;
    d.source = DetectionSource::kLegPair;
    result->people.push_back(d);
  }
  const double single_var = o.single_leg_sd_m * o.single_leg_sd_m;
  for (std::size_t i = 0; i < legs.size(); ++i) {
    if (used[i]) continue;
    PersonDetection d;
    d.t = t;
    d.p_base = legs[i].p_base;
    d.covariance_base = legs[i].covariance_base + floor + single_var * Eigen::Matrix2d::Identity();
    d.confidence = o.single_leg_confidence;
    d.source = DetectionSource::kSingleLeg;
    result->people.push_back(d);
  }
}

}  // namespace

PeopleDetector::PeopleDetector() : PeopleDetector(Options()) {}

PeopleDetector::PeopleDetector(const Options& options) : options_(options) {
  CheckOptions(options_, "PeopleDetector::Options");
}

PeopleDetector::Result PeopleDetector::Detect(const LaserScan& scan,
                                              const Pose2& T_base_laser,
                                              const StaticMap* static_map,
                                              const Pose2& T_map_base) const {
  ValidateScan(scan, "PeopleDetector::Detect");
  if (!T_base_laser.IsFinite())
    throw InputError("PeopleDetector::Detect: T_base_laser is not finite");
  if (static_map != nullptr && !T_map_base.IsFinite()) {
    throw InputError("PeopleDetector::Detect: T_map_base is not finite");
  }
  const Options& o = options_;
  const int n = static_cast<int>(scan.ranges_m.size());
  const Pose2 T_map_laser = T_map_base * T_base_laser;

  Result result;
  if (static_map != nullptr) result.is_static.assign(n, 0);

  // 1-2. Static split and clustering in one pass over the beams.
  const ScanClusters clusters = ClusterReturns(scan, o, static_map, T_map_laser, &result);
  result.clusters = clusters.points.size();

  // 3-4. Features and classification.
  const Eigen::Matrix2d floor =
      o.covariance_floor_m * o.covariance_floor_m * Eigen::Matrix2d::Identity();
  const std::vector<Leg> legs = ClassifyClusters(scan, o, T_base_laser, clusters, floor, &result);

  PairLegs(legs, o, scan.t, floor, &result);
  for (const PersonDetection& d : result.people) {
    const std::string why = ValidateDetection(d);
    BCM_CHECK(why.empty(), "PeopleDetector produced an invalid detection: " << why);
  }
  return result;
}

// ---------------------------------------------------------------------------
// Camera.

bool CameraDetectionOptions::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.InRange("min_keypoints", min_keypoints, 1, perception::kNumCoco18, "[1, 18]");
  check.Positive("laser_bearing_gate_rad", laser_bearing_gate_rad);
  check.Positive("neck_to_ankle_m", neck_to_ankle_m);
  check.Positive("neck_to_hip_m", neck_to_hip_m);
  check.Positive("min_pixel_height_px", min_pixel_height_px);
  check.Positive("bearing_sd_rad", bearing_sd_rad);
  check.Positive("laser_range_sd_m", laser_range_sd_m);
  check.Positive("size_range_relative_sd", size_range_relative_sd);
  check.InLeftOpenRange("confidence", confidence, 0.0, 1.0, "(0, 1]");
  check.Nested(laser, "laser.");
  return check.ok();
}

namespace {

void CheckCamera(const CameraSetup& c) {
  std::ostringstream out;
  if (!(c.width_px > 0 && c.height_px > 0)) {
    out << "image size " << c.width_px << " x " << c.height_px << " must be positive";
  } else if (!(c.fx_px > 0.0 && Finite(c.fx_px) && c.fy_px > 0.0 && Finite(c.fy_px))) {
    out << "focal lengths fx_px " << c.fx_px << ", fy_px " << c.fy_px << " must be finite and > 0";
  } else if (!Finite(c.cx_px) || !Finite(c.cy_px)) {
    out << "principal point (" << c.cx_px << ", " << c.cy_px << ") must be finite";
  } else if (!c.T_base_camera.IsFinite()) {
    out << "T_base_camera is not finite";
  } else {
    return;
  }
  throw InputError("DetectFromSkeleton: camera " + out.str());
}

// Mean pixel (and mean confidence) of the present keypoints among `ks`.
bool MeanOf(const perception::Skeleton2D& s,
            std::initializer_list<perception::Coco18> ks,
            Eigen::Vector2d* mean,
            double* confidence) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double c = 0.0;
  int count = 0;
  for (perception::Coco18 k : ks) {
    if (!s.IsPresent(k)) continue;
    sum += s[k].p;
    c += s[k].confidence;
    ++count;
  }
  if (count == 0) return false;
  *mean = sum / count;
  if (confidence != nullptr) *confidence = c / count;
  return true;
}

// The bearing's pixel: the body's trunk (the limbs swing and point away
// from it), else the mean of all present keypoints. Returns the mean
// confidence of the keypoints used.
double TrunkCentre(const perception::Skeleton2D& skeleton, Eigen::Vector2d* centre_px) {
  using perception::Coco18;
  double keypoint_confidence = 0.0;
  if (!MeanOf(skeleton,
              {Coco18::kNeck, Coco18::kRShoulder, Coco18::kLShoulder, Coco18::kRHip, Coco18::kLHip},
              centre_px,
              &keypoint_confidence)) {
    const int present = skeleton.NumPresent();
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double c = 0.0;
    for (const perception::Keypoint2D& k : skeleton.keypoints) {
      if (!k.IsPresent()) continue;
      sum += k.p;
      c += k.confidence;
    }
    *centre_px = sum / present;
    keypoint_confidence = c / present;
  }
  return keypoint_confidence;
}

// Range from the laser: of the scan's person candidates, the one nearest
// to the bearing (base frame, seen from the camera at p_camera_base)
// within laser_bearing_gate_rad; nullopt if none.
std::optional<double> LaserRange(const LaserScan& scan,
                                 const Pose2& T_base_laser,
                                 const CameraDetectionOptions& options,
                                 const Eigen::Vector2d& p_camera_base,
                                 double bearing_base) {
  std::optional<double> range_m;
  const PeopleDetector detector(options.laser);
  const PeopleDetector::Result r = detector.Detect(scan, T_base_laser);
  double best = options.laser_bearing_gate_rad;
  for (const PersonDetection& d : r.people) {
    const Eigen::Vector2d v = d.p_base - p_camera_base;
    if (v.norm() < 1e-6) continue;
    const double off = std::abs(WrapAngle(std::atan2(v.y(), v.x()) - bearing_base));
    if (off <= best) {
      best = off;
      range_m = v.norm();
    }
  }
  return range_m;
}

// Range from size: a standing person's neck-to-ankle (or neck-to-hip)
// height at depth z spans fy * height / z pixels. nullopt, with the reason
// in *why, without those keypoints or below min_pixel_height_px.
std::optional<double> SizeRange(const perception::Skeleton2D& skeleton,
                                const CameraSetup& camera,
                                const CameraDetectionOptions& options,
                                double bearing_camera,
                                std::string* why) {
  using perception::Coco18;
  Eigen::Vector2d neck, low;
  double height_m = 0.0;
  bool have = MeanOf(skeleton, {Coco18::kNeck}, &neck, nullptr) ||
              MeanOf(skeleton, {Coco18::kRShoulder, Coco18::kLShoulder}, &neck, nullptr);
  if (have && MeanOf(skeleton, {Coco18::kRAnkle, Coco18::kLAnkle}, &low, nullptr)) {
    height_m = options.neck_to_ankle_m;
  } else if (have && MeanOf(skeleton, {Coco18::kRHip, Coco18::kLHip}, &low, nullptr)) {
    height_m = options.neck_to_hip_m;
  } else {
    have = false;
  }
  const double pixels = have ? low.y() - neck.y() : 0.0;
  if (!have || pixels < options.min_pixel_height_px) {
    *why = have ? "pixel height " + std::to_string(pixels) +
                      " px below min_pixel_height_px and no laser range"
                : "no neck-to-ankle or neck-to-hip keypoints and no laser range";
    return std::nullopt;
  }
  const double depth_m = camera.fy_px * height_m / pixels;
  return depth_m / std::cos(bearing_camera);
}

std::optional<PersonDetection> NoDetection(std::string* why_not, const std::string& why) {
  if (why_not != nullptr) *why_not = why;
  return std::nullopt;
}

}  // namespace

std::optional<PersonDetection> DetectFromSkeleton(const perception::Skeleton2D& skeleton,
                                                  const CameraSetup& camera,
                                                  double t,
                                                  const LaserScan* scan,
                                                  const Pose2& T_base_laser,
                                                  const CameraDetectionOptions& options,
                                                  std::string* why_not) {
  std::string options_why;
  if (!options.IsValid(&options_why)) {
    throw std::invalid_argument("CameraDetectionOptions: " + options_why);
  }
  if (!Finite(t)) throw InputError("DetectFromSkeleton: t is not finite");
  perception::ValidateSkeleton(skeleton, "DetectFromSkeleton: skeleton");
  CheckCamera(camera);
  if (scan != nullptr) ValidateScan(*scan, "DetectFromSkeleton: scan");
  if (!T_base_laser.IsFinite()) throw InputError("DetectFromSkeleton: T_base_laser is not finite");

  const int present = skeleton.NumPresent();
  if (present < options.min_keypoints) {
    return NoDetection(why_not,
                       std::to_string(present) + " keypoints present, fewer than min_keypoints " +
                           std::to_string(options.min_keypoints));
  }
  Eigen::Vector2d centre_px;
  const double keypoint_confidence = TrunkCentre(skeleton, &centre_px);
  // Camera frame x right, z forward: the bearing in the camera's yaw frame
  // (x forward, y left) is atan2(-x, z).
  const double bearing_camera = std::atan2(-(centre_px.x() - camera.cx_px), camera.fx_px);
  const double bearing_base = camera.T_base_camera.theta() + bearing_camera;
  const Eigen::Vector2d p_camera_base = camera.T_base_camera.translation();
  const Eigen::Vector2d direction(std::cos(bearing_base), std::sin(bearing_base));

  std::optional<double> range_m;
  double range_sd_m = 0.0;
  if (scan != nullptr) {
    range_m = LaserRange(*scan, T_base_laser, options, p_camera_base, bearing_base);
    if (range_m) range_sd_m = options.laser_range_sd_m;
  }
  if (!range_m) {
    std::string why;
    range_m = SizeRange(skeleton, camera, options, bearing_camera, &why);
    if (!range_m) return NoDetection(why_not, why);
    range_sd_m = options.size_range_relative_sd * *range_m;
  }

  PersonDetection d;
  d.t = t;
  d.p_base = p_camera_base + *range_m * direction;
  const Eigen::Vector2d across(-direction.y(), direction.x());
  const double lateral_sd = *range_m * options.bearing_sd_rad;
  d.covariance_base = range_sd_m * range_sd_m * direction * direction.transpose() +
                      lateral_sd * lateral_sd * across * across.transpose();
  // Keep it positive definite at a zero range.
  const double floor_m = options.laser.covariance_floor_m;
  d.covariance_base += floor_m * floor_m * Eigen::Matrix2d::Identity();
  d.confidence = options.confidence * keypoint_confidence;  // both in (0, 1]
  d.source = DetectionSource::kCamera;
  const std::string why = ValidateDetection(d);
  BCM_CHECK(why.empty(), "DetectFromSkeleton produced an invalid detection: " << why);
  return d;
}

}  // namespace bcm::estimation
