#include "bcm/evaluation/datasets/log_formats.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>
#include <variant>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"

namespace bcm::evaluation {
namespace {

namespace est = bcm::estimation;

bool IsNumber(std::string_view token) {
  if (token.empty()) return false;
  double value = 0.0;
  const char* begin = token.data();
  if (*begin == '+') ++begin;
  const auto [end, ec] = std::from_chars(begin, token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size() && std::isfinite(value);
}

// A leg_tracker reading: a number, or inf, -inf, nan (ROS REP 117).
bool IsReading(std::string_view token) {
  return IsNumber(token) || token == "inf" || token == "-inf" || token == "nan";
}

bool IsLegTrackerScanLine(const std::vector<std::string_view>& t) {
  if (t.size() < 8 || !IsNumber(t[0]) || IsNumber(t[1])) return false;
  for (std::size_t i = 2; i < 7; ++i) {
    if (!IsNumber(t[i])) return false;
  }
  long long n = 0;
  const auto [end, ec] = std::from_chars(t[6].data(), t[6].data() + t[6].size(), n);
  if (ec != std::errc() || end != t[6].data() + t[6].size() || n < 1) return false;
  if (t.size() != 7 + static_cast<std::size_t>(n)) return false;
  return std::all_of(t.begin() + 7, t.end(), IsReading);
}

// The beginning of a line for an error message: at most 60 characters,
// bytes outside printable ASCII as '?'.
std::string LineBeginning(const std::string& line) {
  constexpr std::size_t kMax = 60;
  std::string out;
  for (std::size_t i = 0; i < line.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (line.size() > kMax) out += "...";
  return out;
}

// The median time between consecutive scans (s), or 0 if fewer than two.
double MedianInterval(const std::vector<double>& t) {
  std::vector<double> dt;
  for (std::size_t i = 1; i < t.size(); ++i) dt.push_back(t[i] - t[i - 1]);
  if (dt.empty()) return 0.0;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return dt[dt.size() / 2];
}

// The laser set-up a scan's geometry gives (mounted at the base), with
// the rate from the scan times.
est::LaserSetup SetupOf(const est::LaserScan& scan, const std::vector<double>& times) {
  est::LaserSetup laser;
  laser.angle_min_rad = scan.angle_min_rad;
  laser.angle_increment_rad = scan.angle_increment_rad;
  laser.num_beams = static_cast<int>(scan.ranges_m.size());
  laser.range_min_m = scan.range_min_m;
  laser.range_max_m = scan.range_max_m;
  const double dt = MedianInterval(times);
  if (dt > 0.0) laser.rate_hz = 1.0 / dt;
  laser.T_base_laser = est::Pose2();
  return laser;
}

}  // namespace

const char* ToString(LogFormat format) {
  switch (format) {
    case LogFormat::kProject:
      return "project";
    case LogFormat::kCarmen:
      return "carmen";
    case LogFormat::kLegTrackerScans:
      return "leg-tracker-scans";
  }
  return "?";
}

std::string KnownLogFormats() {
  return "project log (JSON Lines, a line starting with '{'), CARMEN / Radish log (a line "
         "starting with FLASER, ROBOTLASER1, ODOM, PARAM, ...), leg_tracker scans file (`stamp "
         "frame angle_min angle_increment range_min range_max n r_0..r_n-1`)";
}

const std::vector<std::string>& KnownCarmenMessages() {
  static const std::vector<std::string> kinds = [] {
    std::vector<std::string> k = {"FLASER", "RLASER", "ODOM"};
    for (const std::string& s : IgnoredCarmenKinds()) k.push_back(s);
    return k;
  }();
  return kinds;
}

LogFormat DetectLogFormatOfLine(const std::string& line,
                                const std::string& path,
                                std::size_t line_number) {
  const std::vector<std::string_view> tokens = SplitWhitespace(line);
  if (!tokens.empty() && tokens[0][0] == '{') return LogFormat::kProject;
  if (!tokens.empty()) {
    const auto& carmen = KnownCarmenMessages();
    if (std::find(carmen.begin(), carmen.end(), tokens[0]) != carmen.end()) {
      return LogFormat::kCarmen;
    }
    if (IsLegTrackerScanLine(tokens)) return LogFormat::kLegTrackerScans;
  }
  throw ParseError(path,
                   line_number,
                   "",
                   "not a log format bcm reads: the line begins '" + LineBeginning(line) +
                       "'; known formats: " + KnownLogFormats());
}

LogFormat DetectLogFormat(const std::string& path) {
  LineReader reader(path);
  std::string line;
  std::size_t comments = 0;
  while (reader.Next(&line)) {
    const std::vector<std::string_view> tokens = SplitWhitespace(line);
    if (tokens.empty()) continue;
    if (tokens[0][0] == '#') {
      ++comments;
      continue;
    }
    return DetectLogFormatOfLine(line, path, reader.line_number());
  }
  if (comments > 0) {
    throw ParseError(path,
                     0,
                     "",
                     "the log has only comment lines (" + std::to_string(comments) +
                         "), no record; known formats: " + KnownLogFormats());
  }
  throw ParseError(path, 0, "", "the log is empty; known formats: " + KnownLogFormats());
}

std::string ConvertedLog::SensorsReport() const {
  std::string out = "laser";
  if (has_odometry) out += ", odometry";
  if (has_camera) out += ", camera";
  std::string missing;
  if (!has_odometry) missing += "no odometry";
  if (!has_camera) missing += std::string(missing.empty() ? "" : ", ") + "no camera";
  if (!missing.empty()) out += "; " + missing;
  return out;
}

ConvertedLog ConvertCarmenLog(const CarmenLog& carmen) {
  ConvertedLog out;
  out.format = LogFormat::kCarmen;
  out.has_odometry = true;
  out.log.header.source = "CARMEN log " + carmen.path + " (FLASER scans, raw odometry)";
  std::vector<double> times;
  double last_t = -std::numeric_limits<double>::infinity();
  for (const CarmenScan& s : carmen.scans) {
    if (!(s.scan.t > last_t)) {
      ++out.dropped_scans;
      continue;
    }
    const double prev_t = last_t;
    last_t = s.scan.t;
    times.push_back(s.scan.t);
    est::OdometryRecord odom{s.scan.t, s.T_odom_base, 0.0, 0.0};
    // The velocities from the previous kept scan's odometry (informative:
    // the record is at the scan's time, so no extrapolation uses them).
    if (out.log.records.size() >= 2) {
      const auto& prev = std::get<est::OdometryRecord>(out.log.records[out.log.records.size() - 2]);
      const est::Pose2 d = prev.T_odom_base.between(s.T_odom_base);
      const double dt = s.scan.t - prev_t;
      odom.v_mps = d.translation().norm() / dt * (d.x() < 0.0 ? -1.0 : 1.0);
      odom.omega_radps = d.theta() / dt;
    }
    out.log.records.emplace_back(odom);
    out.log.records.emplace_back(est::ScanRecord{s.scan});
  }
  if (times.empty()) throw ParseError(carmen.path, 0, "", "no FLASER scan in the log");
  const est::LaserScan& first = std::get<est::ScanRecord>(out.log.records[1]).scan;
  out.log.header.laser = SetupOf(first, times);
  out.read_report = carmen.summary.BriefReport();
  if (out.dropped_scans > 0) {
    out.read_report += "; " + std::to_string(out.dropped_scans) +
                       " scans dropped (time not after the previous scan)";
  }
  return out;
}

ConvertedLog ConvertLegTrackerScans(const LegTrackerScans& scans) {
  if (scans.scans.empty()) throw ParseError(scans.path, 0, "", "no scan in the file");
  ConvertedLog out;
  out.format = LogFormat::kLegTrackerScans;
  out.log.header.source =
      "leg_tracker scans " + scans.path + " (frame " + scans.scans.front().frame + ", no odometry)";
  std::vector<double> times;
  for (const LegTrackerScan& s : scans.scans) {
    times.push_back(s.scan.t);
    out.log.records.emplace_back(est::ScanRecord{s.scan});
  }
  out.log.header.laser = SetupOf(scans.scans.front().scan, times);
  out.read_report = scans.summary.BriefReport();
  return out;
}

ConvertedLog ReadRecordedLog(const std::string& path) {
  switch (DetectLogFormat(path)) {
    case LogFormat::kCarmen: {
      CarmenReader::Options o;
      o.allow_time_regressions = true;  // counted; the conversion drops them
      return ConvertCarmenLog(CarmenReader(o).Read(path));
    }
    case LogFormat::kLegTrackerScans: {
      LegTrackerReader::Options o;
      o.nan_as_invalid = true;
      return ConvertLegTrackerScans(LegTrackerReader(o).ReadScans(path));
    }
    case LogFormat::kProject:
      break;
  }
  ConvertedLog out;
  out.format = LogFormat::kProject;
  est::LogReadSummary summary;
  out.log = est::ReadLog(path, {}, &summary);
  for (const est::LogRecord& r : out.log.records) {
    out.has_odometry = out.has_odometry || std::holds_alternative<est::OdometryRecord>(r);
    out.has_camera = out.has_camera || std::holds_alternative<est::CameraRecord>(r);
  }
  out.read_report = summary.BriefReport();
  return out;
}

}  // namespace bcm::evaluation
