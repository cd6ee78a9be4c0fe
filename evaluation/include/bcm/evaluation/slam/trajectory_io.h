// Trajectories on disk in the TUM RGB-D format, and the absolute trajectory
// error (ATE) of an estimate after the best rigid SE(2) alignment. It sits at
// the output of LaserSlam (laser_slam.h) and feeds `bcm eval slam`.
//
// TUM format: one pose a line, "t x y z qx qy qz qw" (t in s, position in
// m, unit quaternion); '#' starts a comment. A planar pose is written with
// z = 0 and the rotation about z (qx = qy = 0, qz = sin(theta/2),
// qw = cos(theta/2)), t with 6 decimals (microseconds).
//
//   WriteTumTrajectory("out/trajectory.tum", times_s, result.T_world_scan);
//   TumTrajectory est = ReadTumTrajectory("out/trajectory.tum");
//   AteResult ate = AbsoluteTrajectoryError(reference, est.T_world_base);
//   // ate.rmse_m, ate.T_reference_estimate
#ifndef BCM_EVALUATION_SLAM_TRAJECTORY_IO_H_
#define BCM_EVALUATION_SLAM_TRAJECTORY_IO_H_

#include <cstddef>
#include <string>
#include <vector>

#include "bcm/estimation/pose2.h"

namespace bcm::evaluation {

struct TumTrajectory {
  std::string path;
  std::vector<double> t_s;
  std::vector<estimation::Pose2> T_world_base;
  std::vector<std::size_t> line;  // 1-based line of each pose
  // Poses whose time is before the previous pose's: kept in file order and
  // counted (logs whose clock steps back exist, e.g. Radish intel's FLASER).
  std::size_t time_regressions = 0;
};

// Poses in the given order (a log's scan order; times need not increase).
// Throws InputError (before opening the file) if the sizes differ or a time
// or pose is not finite; IoError if the file cannot be written (written
// atomically: a temporary file, then rename).
void WriteTumTrajectory(const std::string& path,
                        const std::vector<double>& t_s,
                        const std::vector<estimation::Pose2>& T_world_base);

// Reads a planar TUM trajectory. Throws InputError for a missing file,
// ParseError naming path, line and field for: not 8 tokens, a bad or
// non-finite number, a quaternion whose norm is not 1 within 1e-3, a pose
// out of the plane (|z| > 1e-6 m, or |qx|, |qy| > 1e-6); and for a file with
// no pose. Times going backwards are counted (time_regressions).
TumTrajectory ReadTumTrajectory(const std::string& path);

struct AteResult {
  std::size_t n = 0;
  // The rigid transform applied to the estimate: T_reference_estimate *
  // T_estimate_i is compared with T_reference_i (closed form, Umeyama 1991
  // without scale, in 2D).
  estimation::Pose2 T_reference_estimate;
  double rmse_m = 0.0;  // of the aligned position errors
  double mean_m = 0.0;
  double max_m = 0.0;
  double rot_rmse_deg = 0.0;  // of the aligned heading errors
};

// Positions of `estimate` aligned to `reference` (same size, >= 2, the
// i-th poses corresponding). Throws InputError for mismatched sizes, fewer
// than 2 poses or non-finite poses.
AteResult AbsoluteTrajectoryError(const std::vector<estimation::Pose2>& reference,
                                  const std::vector<estimation::Pose2>& estimate);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_SLAM_TRAJECTORY_IO_H_
