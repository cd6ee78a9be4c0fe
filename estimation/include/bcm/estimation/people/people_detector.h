// People detection from one 2D laser scan (legs, leg pairs, torsos) and from
// one camera skeleton: the first stage of SLAMMOT (paper Eq. 14, the moving
// half). Each candidate is a PersonDetection in the robot base frame
// (person_detection.h) that data association and the smoother consume.
//
// Laser (PeopleDetector::Detect), a clean geometric detector:
//  1. static/dynamic split: with a static map (the SLAM map's distance
//     field, StaticMap) and the robot pose guess T_map_base, a return whose
//     end point lies within static_distance_m of a mapped obstacle is
//     static; static returns never form people and break clusters. Without
//     a map every return is dynamic.
//  2. clustering: consecutive dynamic returns (in beam order, skipping
//     no-returns) whose end points are closer than cluster_jump_m form one
//     cluster; clusters with fewer than min_points points are dropped.
//  3. features per cluster: width (first to last point), the RMS distance
//     of the points to their principal line (linearity) and the mean bulge
//     of the points towards the sensor from the chord between the end
//     points (a leg or a body is convex towards the sensor, a wall is flat).
//  4. classification: leg-sized, not flat clusters are legs (centre: the
//     centroid pushed back along the viewing ray by pi/4 of the half width,
//     the centroid offset of a visible half circle); legs whose centres are
//     within leg_pair_max_separation_m pair up (closest first) into a
//     kLegPair at their midpoint; unpaired legs are kSingleLeg (lower
//     confidence, larger covariance: the other leg is hidden somewhere within
//     a step); wider convex clusters are kTorso (a seated person, a person
//     close to the sensor); clusters a little wider than a leg that are
//     neither torso nor straight are two merged legs, split at their
//     largest gap.
// Covariance: the spread of the cluster points (or of the two legs) plus
// covariance_floor_m^2 on each axis.
//
//   PeopleDetector detector;
//   LikelihoodField field(grid);
//   StaticMap map(field);
//   PeopleDetector::Result r = detector.Detect(scan, laser.T_base_laser, &map, T_map_base);
//   for (const PersonDetection& d : r.people) tracker.Add(d);
//
// Camera (DetectFromSkeleton): the bearing of a skeleton's body keypoints
// through the pinhole model of CameraSetup (log.h), with the range of the
// laser candidate nearest to that bearing if one is within the gate, else
// the range from the skeleton's pixel height and an assumed body height.
#ifndef BCM_ESTIMATION_PEOPLE_PEOPLE_DETECTOR_H_
#define BCM_ESTIMATION_PEOPLE_PEOPLE_DETECTOR_H_

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/log/log.h"
#include "bcm/estimation/people/person_detection.h"
#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/likelihood_field.h"
#include "bcm/perception/skeleton.h"

namespace bcm::estimation {

// The static map as a distance field: the distance (m) from a map-frame
// point to the nearest static obstacle. Wraps a LikelihoodField (which must
// outlive it) or any function (a test's analytic walls).
class StaticMap {
 public:
  using DistanceFunction = std::function<double(const Eigen::Vector2d& p_map)>;

  explicit StaticMap(const LikelihoodField& field);
  // Throws InputError for an empty function.
  explicit StaticMap(DistanceFunction distance_m);

  double DistanceM(const Eigen::Vector2d& p_map) const { return distance_m_(p_map); }

 private:
  DistanceFunction distance_m_;
};

class PeopleDetector {
 public:
  struct Options {
    // Returns farther than this are ignored (m): legs there have too few
    // beams to be told from clutter. > 0.
    double max_range_m = 8.0;
    // Consecutive end points closer than this belong to one cluster (m). > 0.
    double cluster_jump_m = 0.13;
    // Clusters with fewer points are dropped. >= 2.
    int min_points = 3;
    // Width (first to last point) of a leg cluster (m): a shin or trouser
    // leg seen from one side, up to two legs seen as one.
    // 0 <= leg_min_width_m < leg_max_width_m.
    double leg_min_width_m = 0.03;
    double leg_max_width_m = 0.30;
    // Two legs whose centres are at most this far apart are one person (m):
    // a walking step seen in the scan plane. > 0.
    double leg_pair_max_separation_m = 0.6;
    // Width of a torso cluster (a seated person, or a person close enough
    // that the legs merge with the body) (m).
    // leg_max_width_m <= torso_min_width_m < torso_max_width_m.
    double torso_min_width_m = 0.30;
    double torso_max_width_m = 0.70;
    // A leg or torso is convex towards the sensor: the mean distance of its
    // points in front of the chord between its end points, as a fraction
    // of the width, must be at least this (a flat wall piece gives ~0, a
    // dense half circle pi/8 = 0.39, a sampled leg ~0.18; real legs at
    // 0.35 deg often look nearly flat, docs/people-detection.md). In [0, 1).
    double leg_min_bulge_ratio = 0.01;
    double torso_min_bulge_ratio = 0.10;
    // Two legs seen as one cluster (one partly behind the other): a cluster
    // wider than a leg, up to merged_legs_max_width_m, not a torso, that
    // deviates from a straight line by at least merged_legs_min_linearity_m
    // (RMS; flat walls stay within the range noise) is split at its largest
    // gap between consecutive points into two legs.
    // merged_legs_max_width_m >= leg_max_width_m (equal: never split);
    // merged_legs_min_linearity_m >= 0.
    double merged_legs_max_width_m = 0.50;
    double merged_legs_min_linearity_m = 0.015;
    // Returns within this distance of the static map are static (m). > 0.
    double static_distance_m = 0.15;
    // Standard deviation added on each axis of every covariance (m). > 0.
    double covariance_floor_m = 0.05;
    // A single leg stands for a person whose centre is within about half a
    // step of it: this standard deviation is added on each axis (m). >= 0.
    double single_leg_sd_m = 0.15;
    // Detection confidence per source, in (0, 1].
    double leg_pair_confidence = 0.9;
    double single_leg_confidence = 0.5;
    double torso_confidence = 0.6;

    bool IsValid(std::string* why) const;
  };

  // What a cluster was taken for.
  enum class ClusterKind { kRejected, kLeg, kTorso, kMergedLegs };

  // One cluster of dynamic returns and its features.
  struct Cluster {
    int first_beam = 0;  // beam indices of the first and last point
    int last_beam = 0;
    int points = 0;
    double width_m = 0.0;      // first to last point
    double linearity_m = 0.0;  // RMS distance of the points to their principal line
    double bulge_ratio = 0.0;  // mean bulge towards the sensor / width
    Eigen::Vector2d centre_base = Eigen::Vector2d::Zero();  // pushed back along the ray
    ClusterKind kind = ClusterKind::kRejected;
  };

  struct Result {
    // Person candidates, base frame, each valid by ValidateDetection, t =
    // scan.t.
    std::vector<PersonDetection> people;
    // Leg centres, base frame: leg clusters and both halves of merged-leg
    // clusters (for evaluation against leg annotations, for leg trackers).
    std::vector<Eigen::Vector2d> legs_base;
    // Per beam: 1 if explained by the static map; empty without a map.
    std::vector<char> is_static;
    // The clusters with at least min_points points, in beam order.
    std::vector<Cluster> cluster_list;
    // Clusters with at least min_points points.
    std::size_t clusters = 0;
    // Returns within max_range_m: static (only with a map) and dynamic.
    std::size_t static_beams = 0;
    std::size_t dynamic_beams = 0;
    // Clusters rejected as neither leg nor torso (wrong size or shape).
    std::size_t rejected_clusters = 0;
    // "12 clusters (9 rejected), 3 legs, 2 people (1 leg pairs, 1 single
    // legs, 0 torsos); 300 dynamic, 50 static returns".
    std::string BriefReport() const;
  };

  PeopleDetector();
  // Throws std::invalid_argument if the options are invalid.
  explicit PeopleDetector(const Options& options);

  // Segments, clusters and classifies one scan. `static_map` (may be null):
  // the distance field of the static map, queried at the end points in the
  // map frame with the robot at T_map_base. Throws InputError for an
  // invalid scan (ValidateScan), a non-finite pose, or a map distance that
  // is NaN.
  [[nodiscard]] Result Detect(const LaserScan& scan,
                              const Pose2& T_base_laser,
                              const StaticMap* static_map = nullptr,
                              const Pose2& T_map_base = {}) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

struct CameraDetectionOptions {
  // Fewer present keypoints: no detection. In [1, 18].
  int min_keypoints = 3;
  // Laser candidates (PeopleDetector on the scan) within this angle of the
  // skeleton's bearing, seen from the camera, give the range (rad). > 0.
  double laser_bearing_gate_rad = 0.1;
  // Assumed body proportions for the range from size (m): neck (shoulder
  // line, 0.818 H) to ankle (0.039 H) and neck to hip joint (0.530 H) for a
  // standing adult of H = 1.70 m (Drillis & Contini). > 0.
  double neck_to_ankle_m = 1.324;
  double neck_to_hip_m = 0.490;
  // Smallest pixel height accepted for a size range (px). > 0.
  double min_pixel_height_px = 10.0;
  // Bearing standard deviation (rad): keypoint noise and the body's width. > 0.
  double bearing_sd_rad = 0.03;
  // Range standard deviation with a laser range (m): the person's centre
  // behind the legs. > 0.
  double laser_range_sd_m = 0.15;
  // Relative range standard deviation from size: body height varies by
  // about 10%, posture (sitting, bending) more. > 0.
  double size_range_relative_sd = 0.25;
  // Confidence of a camera detection, multiplied by the mean confidence of
  // the keypoints that gave the bearing. In (0, 1].
  double confidence = 0.8;
  // The laser detector used for the range.
  PeopleDetector::Options laser;

  bool IsValid(std::string* why) const;
};

// A skeleton (COCO-18 pixels of `camera`) as a person detection in the base
// frame at time t: bearing from the mean column of the body keypoints (neck,
// shoulders, hips; all present keypoints if none of these), range from the
// laser candidate nearest to that bearing within the gate (when `scan` is
// given and has one), else from the pixel height neck-to-ankle (or
// neck-to-hip) and the assumed body size. Covariance from the bearing and
// range variances. Returns nullopt, with the reason in `why_not`, when the
// skeleton has fewer than min_keypoints keypoints, no usable bearing or no
// range. Throws InputError for an invalid skeleton, scan, camera setup,
// pose or t, std::invalid_argument for invalid options.
std::optional<PersonDetection> DetectFromSkeleton(const perception::Skeleton2D& skeleton,
                                                  const CameraSetup& camera,
                                                  double t,
                                                  const LaserScan* scan,
                                                  const Pose2& T_base_laser,
                                                  const CameraDetectionOptions& options,
                                                  std::string* why_not = nullptr);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_PEOPLE_PEOPLE_DETECTOR_H_
