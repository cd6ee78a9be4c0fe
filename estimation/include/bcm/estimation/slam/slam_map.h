// A saved laser map: the keyframe scans of a SLAM run at their optimised
// poses, the constraints between them and the laser's geometry, in a
// versioned binary file. It is what the SLAM run (laser_slam.h) leaves for
// later runs: the relocaliser (relocalizer.h) finds a scan in it with no
// initial pose and tracks the robot in it without changing it.
//
//   SlamMap map = MakeSlamMap(scans, slam_result.T_world_scan, "intel.log");
//   SaveSlamMap(map, "intel.bcmslam");         // atomic; refuses an invalid map
//   SlamMap again = LoadSlamMap("intel.bcmslam");  // ParseError if damaged
//   CheckScanFitsMap(again, new_scan, "relocalise");  // InputError if another laser
//
// File layout (little-endian; docs/slam.md, "Saved maps and relocalisation"):
//   "BCMSLAM1" | u32 version (1) | u64 payload size | payload | u32 CRC32 of the payload
//   payload: the sensor (u32 beams, f64 angle_min_rad, angle_increment_rad,
//   range_min_m, range_max_m), the source (u64 length + bytes), u64 keyframe
//   count, per keyframe f64 x, y, theta, i32 submap, f64 t and `beams` f64
//   ranges; u64 constraint count, per constraint i64 from, to, f64 x, y,
//   theta, 9 f64 information (row-major), u8 kind.
#ifndef BCM_ESTIMATION_SLAM_SLAM_MAP_H_
#define BCM_ESTIMATION_SLAM_SLAM_MAP_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/pose_graph.h"

namespace bcm::estimation {

// The laser geometry every keyframe scan of a map shares.
struct SlamMapSensor {
  int beams = 0;  // >= 1
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;  // > 0
  double range_min_m = 0.0;          // >= 0
  double range_max_m = 0.0;          // > range_min_m, finite
  bool operator==(const SlamMapSensor& o) const;
};

// The geometry of `scan`.
SlamMapSensor SensorOf(const LaserScan& scan);

struct SlamMapKeyframe {
  Pose2 T_world_scan;  // the laser's pose in the map frame
  LaserScan scan;
  int submap = 0;  // the submap (or trajectory part) it belongs to; >= 0
  bool operator==(const SlamMapKeyframe& o) const;
};

struct SlamMapConstraint {
  std::int64_t from = 0, to = 0;  // keyframe indices
  Pose2 T_from_to;                // the measured pose of `to` in `from`'s frame
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // of (x, y, theta)
  ConstraintKind kind = ConstraintKind::kScanMatch;
  bool operator==(const SlamMapConstraint& o) const;
};

struct SlamMap {
  SlamMapSensor sensor;
  std::vector<SlamMapKeyframe> keyframes;
  std::vector<SlamMapConstraint> constraints;
  std::string source;  // free text, e.g. the log it was made from
  bool operator==(const SlamMap& o) const;
};

// A map of `scans` at `T_world_scan` (one pose each, submap 0, no
// constraints), the sensor taken from the first scan. Throws InputError if
// the sizes differ or the result is invalid (ValidateSlamMap).
SlamMap MakeSlamMap(const std::vector<LaserScan>& scans,
                    const std::vector<Pose2>& T_world_scan,
                    std::string source);

// The map without keyframes first .. last (inclusive, clipped to the map)
// and the constraints that name them; the other constraints renumbered.
// For leave-out experiments: a scan against the map made without it and its
// neighbours. Throws InputError if first > last or nothing would be left.
SlamMap SlamMapWithout(const SlamMap& map, std::size_t first, std::size_t last);

// Throws InputError naming `where`, the keyframe or constraint, the value
// and the rule if: there is no keyframe; the sensor is invalid; a pose is
// not finite; a scan is invalid (ValidateScan) or its geometry differs from
// the sensor's; a submap is negative; a constraint names a keyframe that
// does not exist (or both ends the same), has a non-finite pose or
// information, or an unknown kind.
void ValidateSlamMap(const SlamMap& map, const std::string& where);

// Throws InputError naming `where` if the scan's beam count, angle_min_rad,
// angle_increment_rad or range_max_m differ from the map's sensor (by more
// than 1e-9), with both values.
void CheckScanFitsMap(const SlamMap& map, const LaserScan& scan, const std::string& where);

// The file's bytes (the layout above). Throws InputError for an invalid map.
std::string SerializeSlamMap(const SlamMap& map);
// Parses the bytes of a map file named `path` (for the messages). Throws
// ParseError naming the path, the field and the rule for another magic or
// version, a truncated or corrupt file (size, checksum), a count larger
// than the bytes left can hold (checked before anything is allocated) or an
// invalid value; nothing half-parsed is returned.
SlamMap DeserializeSlamMap(std::string_view bytes, const std::string& path);

// Writes the map to `path` atomically (WriteFileAtomically): the previous
// file, if any, stays intact when the map is refused (InputError, before
// anything is written) or the write fails (IoError).
void SaveSlamMap(const SlamMap& map, const std::string& path);
// Reads a map written by SaveSlamMap. Throws InputError if the file is
// missing or not a regular file, ParseError as DeserializeSlamMap.
SlamMap LoadSlamMap(const std::string& path);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_SLAM_MAP_H_
