// The recorded logs `bcm smooth` and `bcm slam` read, told apart by their
// content (never by the file's name or extension; gzip'd files are read as
// every reader reads them, see core/line_reader.h), and converted into the
// project's log records (estimation/log/log.h).
//
//   const bcm::evaluation::LogFormat f = bcm::evaluation::DetectLogFormat(path);
//   bcm::evaluation::ConvertedLog in = bcm::evaluation::ReadRecordedLog(path);
//   bcm::estimation::Slammot slammot(in.log.header);
//   for (const auto& r : in.log.records) slammot.Add(r);
//
// The formats, decided by the first line that is neither blank nor a '#'
// comment:
//   - project: the project's JSON Lines log (docs/log-format.md); the line
//     starts with '{'.
//   - carmen: a CARMEN / Radish text log (carmen_reader.h); the line's
//     first token is a CARMEN message (FLASER, RLASER, ODOM, PARAM,
//     ROBOTLASER1, NEFF, ... : KnownCarmenMessages()).
//   - leg-tracker-scans: a leg_tracker scans file (leg_tracker_reader.h);
//     the line is `stamp frame angle_min angle_increment range_min
//     range_max n r_0 .. r_{n-1}`: a number, a word, five numbers, then
//     exactly n readings (numbers, inf, -inf or nan).
// Anything else is a ParseError naming the file, the beginning of its
// first line and the formats known; an empty file (or only blank and
// comment lines) is a ParseError too.
//
// Conversion into project records (ConvertedLog):
//   - carmen: the header's laser set-up from the FLASER scans (beams, angle
//     range, the reader's range limits, the scan rate), the laser at the
//     base (T_base_laser identity: CARMEN's odometry is the laser's); per
//     FLASER scan, an odometry record at the scan's time holding the raw
//     odometry odom_x odom_y odom_theta of the line (the standard CARMEN
//     meaning, what `bcm slam` uses), then the scan record. The FLASER
//     reference pose x y theta (the answer) is NOT converted. Scans whose
//     time does not increase over the previous kept scan (the Radish intel
//     clock steps back) are dropped and counted.
//   - leg-tracker-scans: the header's laser set-up from the scans' geometry,
//     the scan records; the file has no odometry, so none is converted
//     (ConvertedLog::has_odometry false). "nan" readings are invalid (as
//     LegTrackerReader::Options::nan_as_invalid).
//   - No camera, no ground truth, for either.
#ifndef BCM_EVALUATION_DATASETS_LOG_FORMATS_H_
#define BCM_EVALUATION_DATASETS_LOG_FORMATS_H_

#include <cstddef>
#include <string>
#include <vector>

#include "bcm/estimation/log/log.h"
#include "bcm/evaluation/datasets/carmen_reader.h"
#include "bcm/evaluation/datasets/leg_tracker_reader.h"

namespace bcm::evaluation {

enum class LogFormat { kProject, kCarmen, kLegTrackerScans };
// "project", "carmen", "leg-tracker-scans".
const char* ToString(LogFormat format);
// "project log (JSON Lines), CARMEN / Radish log, leg_tracker scans file".
std::string KnownLogFormats();
// The first tokens that make a line CARMEN: FLASER, RLASER, ODOM and
// IgnoredCarmenKinds().
const std::vector<std::string>& KnownCarmenMessages();

// The format of `line`, a log's first line that is neither blank nor a
// comment. Throws ParseError naming `path`, `line_number`, the line's
// beginning (at most 60 characters, control bytes shown as '?') and the
// formats known.
LogFormat DetectLogFormatOfLine(const std::string& line,
                                const std::string& path,
                                std::size_t line_number);
// The format of the file at `path` (plain or gzip'd). Throws InputError
// (missing file, directory), ParseError (empty, only comments, unknown).
LogFormat DetectLogFormat(const std::string& path);

struct ConvertedLog {
  LogFormat format = LogFormat::kProject;
  estimation::Log log;
  bool has_odometry = false;
  bool has_camera = false;
  std::size_t dropped_scans = 0;  // not after the previous scan (carmen)
  std::string read_report;        // the reader's summary, one line
  // "laser, odometry; no camera": the sensors the records hold.
  std::string SensorsReport() const;
};

// The project records of a CARMEN log (see above). Throws ParseError if no
// scan is left.
ConvertedLog ConvertCarmenLog(const CarmenLog& carmen);
// The project records of a leg_tracker scans file (see above).
ConvertedLog ConvertLegTrackerScans(const LegTrackerScans& scans);

// Detects the format and reads the whole log into project records: a
// project log as estimation::ReadLog reads it (strict), a CARMEN log with
// CarmenReader (time regressions allowed, then dropped), a leg_tracker
// scans file with LegTrackerReader (nan as invalid).
ConvertedLog ReadRecordedLog(const std::string& path);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_DATASETS_LOG_FORMATS_H_
