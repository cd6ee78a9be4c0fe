// The project's log: everything a run of the robot records, in time order.
// Written by the simulator (and by robot code), read by `bcm smooth`, the
// SLAM front end and the tour guide. The file format is JSON Lines, one
// record per line, specified in docs/log-format.md; this header holds the
// records and the streaming reader and writer.
//
//   bcm::estimation::LogWriter writer("run.jsonl", header);
//   writer.Write(bcm::estimation::OdometryRecord{t, pose, v, omega});
//   writer.Close();
//
//   bcm::estimation::LogReader reader("run.jsonl");
//   while (auto record = reader.Next()) {
//     if (auto* scan = std::get_if<bcm::estimation::ScanRecord>(&*record)) ...
//   }
#ifndef BCM_ESTIMATION_LOG_LOG_H_
#define BCM_ESTIMATION_LOG_LOG_H_

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/log/sensor_setup.h"
#include "bcm/estimation/pose2.h"
#include "bcm/perception/behavior.h"
#include "bcm/perception/skeleton.h"

namespace bcm::estimation {

inline constexpr int kLogFormatVersion = 1;

struct LogHeader {
  int version = kLogFormatVersion;
  std::string source;  // free text: "bcm simulate --builtin exhibition --seed 1"
  std::optional<LaserSetup> laser;
  std::optional<CameraSetup> camera;
  bool operator==(const LogHeader& o) const;
};

// Coordinates in a log and at the library's inputs (odometry, ground-truth
// and set-up poses, positions) are at most this far from the origin along
// x and y (m): 1000 km, beyond any building a robot maps, and far inside
// what the grids' 64-bit cell indices and a double's resolution hold
// (a 1e19 m pose overflowed a voxel index). Larger values are refused.
inline constexpr double kMaxCoordinateM = 1e6;

// True when |x| and |y| are finite and at most kMaxCoordinateM.
bool WithinCoordinateLimit(double x, double y);

// Wheel odometry: the robot pose in the odometry frame (drifts), and the
// commanded or measured velocities.
struct OdometryRecord {
  double t = 0.0;
  Pose2 T_odom_base;
  double v_mps = 0.0;
  double omega_radps = 0.0;
  bool operator==(const OdometryRecord& o) const;
};

struct ScanRecord {
  LaserScan scan;  // scan.t is the record's time
  bool operator==(const ScanRecord& o) const { return scan == o.scan; }
};

// The people one camera frame shows, as 2D skeletons in image pixels.
struct CameraRecord {
  double t = 0.0;
  std::vector<perception::Skeleton2D> people;
  bool operator==(const CameraRecord& o) const;
};

// One person's true state (simulator or annotation), map frame.
struct PersonTruth {
  int id = 0;
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();  // m
  Eigen::Vector2d v_map = Eigen::Vector2d::Zero();  // m/s
  double heading_rad = 0.0;
  perception::BodyBehavior body = perception::BodyBehavior::kStand;
  perception::HandBehavior hand = perception::HandBehavior::kNone;
  bool walking = false;  // a pedestrian: not recorded in the cognitive map
  bool operator==(const PersonTruth& o) const;
};

struct GroundTruthRecord {
  double t = 0.0;
  Pose2 T_map_base;
  std::vector<PersonTruth> people;
  bool operator==(const GroundTruthRecord& o) const;
};

using LogRecord = std::variant<OdometryRecord, ScanRecord, CameraRecord, GroundTruthRecord>;

// The time of any record.
double RecordTime(const LogRecord& record);

struct Log {
  LogHeader header;
  std::vector<LogRecord> records;
  bool operator==(const Log& o) const { return header == o.header && records == o.records; }
};

struct LogReadOptions {
  // false (default): the first malformed record throws ParseError naming
  // file, line and field. true: malformed records are skipped and counted in
  // LogReadSummary (each kind separately), never silently.
  bool lenient = false;
  bool IsValid(std::string* why) const;
};

struct LogReadSummary {
  std::size_t lines = 0;
  std::size_t records = 0;
  std::size_t skipped_malformed = 0;     // not JSON, unknown type or field, bad value
  std::size_t skipped_out_of_order = 0;  // time earlier than the previous record's
  std::size_t skipped_blank = 0;         // empty lines (always allowed)
  std::string BriefReport() const;
};

// Streaming reader: the header is read and validated by the constructor.
class LogReader {
 public:
  explicit LogReader(const std::string& path, const LogReadOptions& options = {});
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  const LogHeader& header() const;
  // The next record, or nullopt at the end of the file.
  std::optional<LogRecord> Next();
  const LogReadSummary& summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads a whole log; `summary` (optional) receives the counts.
Log ReadLog(const std::string& path,
            const LogReadOptions& options = {},
            LogReadSummary* summary = nullptr);

// Streaming writer. Records must come in non-decreasing time and valid
// (InputError otherwise, nothing written). Each record is one line; lines
// are flushed to the OS every `flush_every` records and on Close(), so a
// crash loses at most the unflushed tail, never a written line.
class LogWriter {
 public:
  LogWriter(const std::string& path, const LogHeader& header, int flush_every = 64);
  ~LogWriter();  // closes; errors on close in the destructor are swallowed
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  void Write(const LogRecord& record);
  void Close();  // flushes and fsyncs; throws IoError on failure
  std::size_t records_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

void WriteLog(const std::string& path, const Log& log);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_LOG_LOG_H_
