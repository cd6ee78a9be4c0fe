// Readers for the leg_tracker data of Leigh et al. (ICRA 2015,
// angusleigh/leg_tracker, BSD-3) in ../shared/data/people/leg_tracker: real
// 2D laser scans of people walking (Hokuyo-class, about 10 Hz) and the
// automatically annotated leg centres of some of them. They feed the people
// detection of SLAMMOT (leg and leg-pair candidates from laser clusters),
// whose precision and recall are measured against the annotated legs.
//
//   bcm::evaluation::LegTrackerReader reader;
//   auto scans = reader.ReadScans(dir + "/positive_1_extracted_scans.txt");
//   auto legs = reader.ReadLegs(dir + "/positive_1_extracted_legs.txt");
//   bcm::evaluation::LegPairing pairs =
//       bcm::estimation::PairScansWithLegs(scans, legs);
//   for (const auto& s : pairs.scans) Detect(s.scan, s.legs_m);
//
// Scans file, one scan per line (a ROS sensor_msgs/estimation::LaserScan):
//
//   stamp frame angle_min angle_increment range_min range_max n r_0 .. r_{n-1}
//
// stamp in s (ROS time), frame the laser's frame id, beam i at angle_min +
// i * angle_increment (rad, counter-clockwise), ranges in m. "inf" is no
// return: stored as range_max (a no-return in the estimation::LaserScan) and counted.
// "nan" is an invalid measurement (ROS REP 117): an error unless
// Options::nan_as_invalid, which stores it as 0, below range_min (invalid,
// not a return), and counts it. "-inf" is "too close to measure" (REP 117):
// stored as 0, invalid, and counted (the positive_* files have 632). The demo file
// demo_stationary_simple_environment_scans.txt has 4413 "nan" readings in
// 1234 of its 1265 scans, so it needs nan_as_invalid. Readings below
// range_min (the positive_* files have many zeros) are invalid and counted;
// readings at or above range_max are no-returns and counted. Stamps must
// not decrease, and the geometry (frame, angle_min, angle_increment,
// range_min, range_max, n) must not change within a file.
//
// Legs file, one line per scan of the scans file, in the same order:
//
//   frame n x_1 y_1 .. x_n y_n
//
// the n >= 0 annotated leg centres (m) in the laser frame `frame`.
//
// Lines starting with '#' and blank lines are skipped and counted. A bad
// line throws ParseError (path, line, field) in strict mode, or is skipped
// and counted in lenient mode. A missing file, a directory, an empty file or
// a file without any record throw InputError/ParseError naming the path.
#ifndef BCM_EVALUATION_DATASETS_LEG_TRACKER_READER_H_
#define BCM_EVALUATION_DATASETS_LEG_TRACKER_READER_H_

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/laser_scan.h"

namespace bcm::evaluation {

struct LegTrackerScan {
  estimation::LaserScan scan;  // scan.t = stamp
  std::string frame;
  std::size_t line = 0;    // 1-based line in the file
  std::size_t record = 0;  // 0-based index among the data lines (skipped ones included)
};

struct LegTrackerLegs {
  std::string frame;
  std::vector<Eigen::Vector2d> legs_m;  // leg centres in the laser frame
  std::size_t line = 0;
  std::size_t record = 0;  // 0-based index among the data lines (skipped ones included)
};

enum class LegTrackerSkipReason {
  kWrongTokenCount,  // not 7 + n (scans) or 2 + 2n (legs) tokens
  kBadNumber,        // non-numeric or infinite value, NaN where not allowed
  kBadGeometry,      // n < 1, increment <= 0, range_min >= range_max, ...
  kGeometryChanged,  // frame, angles, range limits or n differ from the first scan
  kTimeBackwards,    // stamp earlier than the previous scan's
  kNegativeRange,    // a finite range below 0
};
inline constexpr int kNumLegTrackerSkipReasons = 6;
const char* ToString(LegTrackerSkipReason reason);
// Throws InputError for an unknown name.
LegTrackerSkipReason LegTrackerSkipReasonFromString(const std::string& name);

struct LegTrackerReadSummary {
  std::size_t lines = 0;
  std::size_t records = 0;  // data lines (kept + skipped)
  std::size_t kept = 0;     // scans or leg lines returned
  std::size_t comments = 0;
  std::size_t blank_lines = 0;
  std::array<std::size_t, kNumLegTrackerSkipReasons> skipped_by_reason{};
  std::vector<std::string> skip_messages;  // the first few, see Options
  // Scans only: beams of the kept scans.
  std::size_t inf_beams = 0;              // "inf": stored as range_max, no return
  std::size_t nan_beams = 0;              // "nan" with nan_as_invalid: stored as 0
  std::size_t minus_inf_beams = 0;        // "-inf" (too close): stored as 0, invalid
  std::size_t below_min_beams = 0;        // finite readings below range_min (invalid)
  std::size_t at_or_above_max_beams = 0;  // finite readings >= range_max (no return)
  // Legs only.
  std::size_t legs = 0;  // leg centres in the kept lines

  std::size_t skipped() const;
  std::size_t skipped(LegTrackerSkipReason reason) const {
    return skipped_by_reason[static_cast<int>(reason)];
  }
  std::string BriefReport() const;
};

struct LegTrackerScans {
  std::string path;
  std::vector<LegTrackerScan> scans;  // in file order
  LegTrackerReadSummary summary;
};

struct LegTrackerLegsFile {
  std::string path;
  std::vector<LegTrackerLegs> lines;  // in file order, one per scan
  LegTrackerReadSummary summary;
};

class LegTrackerReader {
 public:
  struct Options {
    // false: a bad line throws ParseError; true: skipped and counted.
    bool lenient = false;
    // Accept "nan" ranges as invalid readings (stored as 0, counted) instead
    // of refusing them. Needs range_min > 0 in the file (as "-inf" does).
    bool nan_as_invalid = false;
    // How many skip messages the summary keeps. >= 0.
    int max_skip_messages = 10;

    bool IsValid(std::string* why) const;
  };

  LegTrackerReader();
  // Throws std::invalid_argument if the options are invalid.
  explicit LegTrackerReader(Options options);

  // Throw InputError (missing file, directory), ParseError (empty file, no
  // record, a bad line in strict mode), IoError (unreadable).
  [[nodiscard]] LegTrackerScans ReadScans(const std::string& path) const;
  [[nodiscard]] LegTrackerLegsFile ReadLegs(const std::string& path) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

// A scan with its annotated legs.
struct LabeledLegScan {
  estimation::LaserScan scan;
  std::string frame;
  std::vector<Eigen::Vector2d> legs_m;
};

struct LegPairing {
  std::vector<LabeledLegScan> scans;  // in file order
  // Records present in one file but skipped (lenient) in the other.
  std::size_t unpaired = 0;
};

// Pairs scans and legs line by line (by data record, so lines skipped in
// lenient mode do not shift the pairing). Throws InputError naming both
// paths if the files have different numbers of data records, or if a pair's
// frames differ.
[[nodiscard]] LegPairing PairScansWithLegs(const LegTrackerScans& scans,
                                           const LegTrackerLegsFile& legs);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_DATASETS_LEG_TRACKER_READER_H_
