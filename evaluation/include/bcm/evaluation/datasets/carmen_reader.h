// Reader for CARMEN text logs (plain or gzip-compressed): the 2D laser logs
// of the Radish repository and ../shared/data/slam. It sits at the very
// start of the SLAM pipeline: a log becomes laser scans with the raw
// odometry at each scan, which the SLAM front end (scan matching, keyframes)
// turns into a pose graph.
//
//   bcm::evaluation::CarmenReader reader;  // strict, max range 50 m
//   bcm::evaluation::CarmenLog log = reader.Read("intel-corrected.log.gz");
//   for (const auto& s : log.scans) {
//     UseScan(s.scan, s.T_odom_base);  // never s.reference_T_world_base
//   }
//   std::cout << log.summary.BriefReport() << "\n";
//
// Format (one record per line, tokens separated by blanks; times in s,
// lengths in m, angles in rad):
//
//   ODOM x y theta tv rv accel t host t_log
//     raw wheel odometry: pose (x, y, theta) of the robot base in the
//     odometry frame, translational velocity tv (m/s), rotational velocity
//     rv (rad/s), acceleration accel (m/s^2), timestamp t, host name,
//     logger timestamp t_log.
//   FLASER n r_1 .. r_n x y theta odom_x odom_y odom_theta t host t_log
//     front laser: n ranges over 180 degrees, the first beam at -90 degrees,
//     counter-clockwise; n = 180 or 360 beams step 180/n degrees, n = 181 or
//     361 beams step 180/(n-1) degrees (so 181 and 361 end at +90 degrees).
//     (x, y, theta) is the REFERENCE pose (in the Radish logs a corrected,
//     GMapping-quality trajectory), (odom_x, odom_y, odom_theta) the raw
//     odometry at the scan (the standard CARMEN meaning).
//   RLASER ...: rear laser, same layout as FLASER.
//   NEFF, PARAM, SYNC, TRUEPOS, RAWLASER1-4, ROBOTLASER0/1, LASER3/4, ...
//     other CARMEN messages: ignored, counted by kind (IgnoredCarmenKinds()).
//     Any other first token is an error (kUnknownKind).
//   # ...: a comment, kept in CarmenLog::comments. The project's cleaned
//     logs with a synthetic clock say so in their first comment line
//     ("synthetic clock"), which sets CarmenLog::synthetic_clock.
//
// The reference pose is the answer a SLAM run is scored against. It is kept
// apart as CarmenScan::reference_T_world_base; a SLAM front end must never
// read it (only evaluation and plotting may).
//
// Max-range readings: CARMEN prints "no return" as the sensor's maximum
// (81.83 or 81.91 in the SICK logs, 50 in aces). Every reading at or above
// Options::max_range_m is a no-return in the estimation::LaserScan (its range_max_m is
// max_range_m; the reading is kept as printed, not clamped) and counted. The
// default, 50 m, marks the maximum of every log in ../shared/data/slam as no
// return. It also marks 18 readings of freiburg-101 between 50 and 74 m and
// the 4684 readings of infinite-corridor in [50, 51.16] m (3720 of them
// exactly 51.06, which looks like the sensor saturating, not a wall).
//
// Time: each stream (FLASER, RLASER, ODOM) must have non-decreasing
// timestamps; a step back is an error (strict), a skipped line (lenient), or,
// with allow_time_regressions, kept in file order and counted. The Radish
// intel log needs allow_time_regressions: its FLASER clock steps back 4
// times (by up to 0.86 s) and its ODOM clock 629 times (up to 0.9 s).
// Records are always returned in file order, and each scan says how many ODOM
// records precede it in the file (CarmenScan::odometry_before), which pairs
// odometry with scans where timestamps are coarse or repeat. In every log of
// ../shared/data/slam/radish a scan's odom_* equals the last ODOM record
// before it.
//
// Errors: a missing file, a directory, an empty file or a log without any
// scan throw (InputError / ParseError naming the path). A bad line throws
// ParseError with path, line and field in strict mode; in lenient mode it is
// skipped and counted by CarmenSkipReason in the summary.
#ifndef BCM_EVALUATION_DATASETS_CARMEN_READER_H_
#define BCM_EVALUATION_DATASETS_CARMEN_READER_H_

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/pose2.h"

namespace bcm::evaluation {

// One FLASER (or RLASER) line.
struct CarmenScan {
  // The ranges with their geometry; scan.t is the line's timestamp t.
  estimation::LaserScan scan;
  // Raw odometry at the scan: (odom_x, odom_y, odom_theta).
  estimation::Pose2 T_odom_base;
  // THE ANSWER: the reference (corrected) pose (x, y, theta) of the line.
  // For evaluation only; a SLAM run must never read it.
  estimation::Pose2 reference_T_world_base;
  double logger_t_s = 0.0;  // t_log
  std::string host;
  std::size_t line = 0;  // 1-based line in the file
  // Number of ODOM records before this scan in file order: the odometry
  // records odometry[0 .. odometry_before) came before it.
  std::size_t odometry_before = 0;
};

// One ODOM line.
struct CarmenOdometry {
  double t = 0.0;
  estimation::Pose2 T_odom_base;  // (x, y, theta)
  double tv_mps = 0.0;
  double rv_radps = 0.0;
  double accel_mps2 = 0.0;
  double logger_t_s = 0.0;
  std::string host;
  std::size_t line = 0;
};

// Why a line was skipped in lenient mode (or the error kind in strict mode).
enum class CarmenSkipReason {
  kWrongTokenCount,       // not the number of tokens the message needs
  kUnsupportedBeamCount,  // n not 180, 181, 360 or 361
  kBeamCountChanged,      // n differs from the first scan of that laser
  kBadNumber,             // non-numeric, NaN or infinite token
  kNegativeRange,         // a range below 0
  kTimeBackwards,         // t earlier than the previous record of its stream
  kTruncatedLastLine,     // the last line of the file ends early
  kUnknownKind,           // a first token that is no CARMEN message
};
inline constexpr int kNumCarmenSkipReasons = 8;
const char* ToString(CarmenSkipReason reason);
// Throws InputError for an unknown name.
CarmenSkipReason CarmenSkipReasonFromString(const std::string& name);

// CARMEN messages that are recognised and ignored (counted by kind): NEFF,
// PARAM, SYNC, TRUEPOS, RAWLASER1-4, ROBOTLASER0-1, LASER3-4, GPSNMEA,
// GPSGGA, SONAR, BUMPER, SCANMARK, POSITIONLASER (and RLASER when
// Options::read_rear_laser is false).
const std::vector<std::string>& IgnoredCarmenKinds();

struct CarmenReadSummary {
  std::size_t lines = 0;  // lines read, all kinds
  std::size_t scans = 0;  // FLASER records kept
  std::size_t rear_scans = 0;
  std::size_t odometry = 0;
  std::size_t comments = 0;
  std::size_t blank_lines = 0;
  std::map<std::string, std::size_t> ignored_by_kind;  // "NEFF" -> 440
  std::array<std::size_t, kNumCarmenSkipReasons> skipped_by_reason{};
  // The first messages of the skipped lines (at most Options::max_skip_messages).
  std::vector<std::string> skip_messages;
  // Accepted steps back in time (only with allow_time_regressions).
  std::size_t scan_time_regressions = 0;
  std::size_t odometry_time_regressions = 0;
  // Beams of the kept scans: at or above max_range_m (no return), below
  // min_range_m (invalid), and the largest reading seen.
  std::size_t no_return_beams = 0;
  std::size_t invalid_beams = 0;
  double max_reading_m = 0.0;
  int beams_per_scan = 0;  // n of the FLASER scans

  std::size_t skipped() const;
  std::size_t skipped(CarmenSkipReason reason) const {
    return skipped_by_reason[static_cast<int>(reason)];
  }
  // One line: "910 scans (180 beams), 13631 odom, 0 rear; skipped 0; ...".
  std::string BriefReport() const;
};

struct CarmenLog {
  std::string path;
  std::vector<CarmenScan> scans;         // FLASER, in file order
  std::vector<CarmenScan> rear_scans;    // RLASER, in file order
  std::vector<CarmenOdometry> odometry;  // ODOM, in file order
  std::vector<std::string> comments;     // '#' lines, without the '#'
  bool synthetic_clock = false;          // a comment mentions "synthetic clock"
  CarmenReadSummary summary;
};

class CarmenReader {
 public:
  struct Options {
    // Readings at or above this are "no return" (m). Finite, > min_range_m.
    double max_range_m = 50.0;
    // Readings below this are invalid, not returns (CARMEN writes 0 for
    // some failed readings) (m). >= 0.
    double min_range_m = 0.01;
    // false: the first bad line throws ParseError. true: bad lines are
    // skipped and counted in the summary.
    bool lenient = false;
    // Keep records whose time steps back within their stream (file order
    // stays the order) and count them instead of failing/skipping.
    bool allow_time_regressions = false;
    // Read RLASER lines into CarmenLog::rear_scans (else ignore and count).
    bool read_rear_laser = true;
    // How many skip messages the summary keeps. >= 0.
    int max_skip_messages = 10;

    // True if valid; otherwise false with the field, value and rule in *why.
    bool IsValid(std::string* why) const;
  };

  // Default options (strict, max range 50 m).
  CarmenReader();
  // Throws std::invalid_argument if the options are invalid.
  explicit CarmenReader(Options options);

  // Reads the whole log. Throws InputError (missing file, directory),
  // ParseError (empty file, no scans, a bad line in strict mode, a corrupt
  // .gz), IoError (unreadable).
  [[nodiscard]] CarmenLog Read(const std::string& path) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

// The beam increment of an n-beam CARMEN scan over 180 degrees (rad);
// throws InputError unless n is 180, 181, 360 or 361.
double CarmenBeamIncrement(int num_beams);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_DATASETS_CARMEN_READER_H_
