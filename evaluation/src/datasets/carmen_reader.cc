#include "bcm/evaluation/datasets/carmen_reader.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"

namespace bcm::evaluation {
namespace {

// A bad line: the error it would be in strict mode and its skip reason.
struct LineFailure {
  CarmenSkipReason reason;
  ParseError error;
};

[[noreturn]] void Fail(CarmenSkipReason reason,
                       const std::string& path,
                       std::size_t line,
                       const std::string& field,
                       const std::string& message) {
  throw LineFailure{reason, ParseError(path, line, field, message)};
}

// Parses one number of line `line`; the field name is built only on failure.
template <typename FieldName>
double Number(std::string_view token,
              const std::string& path,
              std::size_t line,
              const FieldName& field_name) {
  double value = 0.0;
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  if (result.ec == std::errc() && result.ptr == token.data() + token.size() &&
      std::isfinite(value)) {
    return value;
  }
  try {
    // Refuses NaN, inf, and non-numbers with the standard message; accepts
    // what from_chars does not ("+1.5").
    return ParseDouble(token, SourceLocation{path, line, field_name()});
  } catch (const ParseError& e) {
    throw LineFailure{CarmenSkipReason::kBadNumber, e};
  }
}

double Number(std::string_view token,
              const std::string& path,
              std::size_t line,
              const char* field) {
  return Number(token, path, line, [field] { return std::string(field); });
}

bool IsSupportedBeamCount(long long n) { return n == 180 || n == 181 || n == 360 || n == 361; }

std::string CountMismatch(std::string_view kind,
                          std::size_t expected,
                          std::size_t found,
                          const std::string& detail) {
  std::ostringstream out;
  out << kind << detail << " needs " << expected << " tokens, found " << found;
  return out.str();
}

struct StreamClock {
  bool started = false;
  double last_t = 0.0;
  std::size_t last_line = 0;
};

// Checks t against the stream's clock; returns true if it steps back (and
// that is allowed). Does not update the clock.
bool CheckTime(const StreamClock& clock,
               double t,
               std::string_view kind,
               bool allow_regressions,
               const std::string& path,
               std::size_t line) {
  if (!clock.started || t >= clock.last_t) return false;
  if (allow_regressions) return true;
  std::ostringstream out;
  out.precision(16);
  out << "time goes backwards: " << kind << " t = " << t << " is before t = " << clock.last_t
      << " of the previous " << kind << " (line " << clock.last_line
      << "); timestamps of each stream must not decrease";
  Fail(CarmenSkipReason::kTimeBackwards, path, line, "t", out.str());
}

struct LaserState {
  int num_beams = 0;  // 0 until the first scan of this laser
  std::size_t first_line = 0;
  StreamClock clock;
};

}  // namespace

const char* ToString(CarmenSkipReason reason) {
  switch (reason) {
    case CarmenSkipReason::kWrongTokenCount:
      return "wrong_token_count";
    case CarmenSkipReason::kUnsupportedBeamCount:
      return "unsupported_beam_count";
    case CarmenSkipReason::kBeamCountChanged:
      return "beam_count_changed";
    case CarmenSkipReason::kBadNumber:
      return "bad_number";
    case CarmenSkipReason::kNegativeRange:
      return "negative_range";
    case CarmenSkipReason::kTimeBackwards:
      return "time_backwards";
    case CarmenSkipReason::kTruncatedLastLine:
      return "truncated_last_line";
    case CarmenSkipReason::kUnknownKind:
      return "unknown_kind";
  }
  return "unknown";
}

CarmenSkipReason CarmenSkipReasonFromString(const std::string& name) {
  for (int i = 0; i < kNumCarmenSkipReasons; ++i) {
    const auto reason = static_cast<CarmenSkipReason>(i);
    if (name == ToString(reason)) return reason;
  }
  throw InputError("CarmenSkipReasonFromString: unknown reason '" + name + "'");
}

const std::vector<std::string>& IgnoredCarmenKinds() {
  static const std::vector<std::string> kinds = {"NEFF",
                                                 "PARAM",
                                                 "SYNC",
                                                 "TRUEPOS",
                                                 "RAWLASER1",
                                                 "RAWLASER2",
                                                 "RAWLASER3",
                                                 "RAWLASER4",
                                                 "ROBOTLASER0",
                                                 "ROBOTLASER1",
                                                 "LASER3",
                                                 "LASER4",
                                                 "GPSNMEA",
                                                 "GPSGGA",
                                                 "SONAR",
                                                 "BUMPER",
                                                 "SCANMARK",
                                                 "POSITIONLASER"};
  return kinds;
}

double CarmenBeamIncrement(int num_beams) {
  if (num_beams == 180 || num_beams == 360) return M_PI / num_beams;
  if (num_beams == 181 || num_beams == 361) return M_PI / (num_beams - 1);
  throw InputError("CarmenBeamIncrement: num_beams " + std::to_string(num_beams) +
                   " is not one of 180, 181, 360, 361");
}

std::size_t CarmenReadSummary::skipped() const {
  std::size_t total = 0;
  for (const std::size_t n : skipped_by_reason) total += n;
  return total;
}

std::string CarmenReadSummary::BriefReport() const {
  std::ostringstream out;
  out << scans << " scans (" << beams_per_scan << " beams), " << rear_scans << " rear scans, "
      << odometry << " odometry, " << comments << " comments, " << lines << " lines; ignored";
  if (ignored_by_kind.empty()) out << " none";
  for (const auto& [kind, n] : ignored_by_kind) out << " " << kind << " " << n;
  out << "; skipped " << skipped();
  for (int i = 0; i < kNumCarmenSkipReasons; ++i) {
    if (skipped_by_reason[i] > 0) {
      out << " " << ToString(static_cast<CarmenSkipReason>(i)) << " " << skipped_by_reason[i];
    }
  }
  out << "; time regressions kept: scans " << scan_time_regressions << ", odometry "
      << odometry_time_regressions << "; beams: " << no_return_beams << " no return, "
      << invalid_beams << " invalid, max reading " << max_reading_m << " m";
  return out.str();
}

bool CarmenReader::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"CarmenReader::Options: ", " = ", ": "});
  check.NonNegative("min_range_m", min_range_m);
  check.Rule(std::isfinite(max_range_m) && max_range_m > min_range_m,
             "max_range_m",
             max_range_m,
             "must be finite and > min_range_m (" + FormatNumber(min_range_m) + ")");
  check.AtLeast("max_skip_messages", max_skip_messages, 0);
  return check.ok();
}

CarmenReader::CarmenReader() : CarmenReader(Options()) {}

CarmenReader::CarmenReader(Options options) : options_(std::move(options)) {
  ThrowIfInvalid<std::invalid_argument>(options_, "");
}

namespace {

// One non-blank, non-comment line of a log.
struct LogLine {
  const std::vector<std::string_view>& tokens;
  std::size_t number;
  bool is_last;  // the last line of the file (a short one may be truncated)
};

// Fills a CarmenLog line by line: the state of one Read (each laser's beam
// count and clock, the odometry clock). A bad line throws LineFailure
// before it changes anything.
class CarmenLogBuilder {
 public:
  CarmenLogBuilder(const std::string& path, const CarmenReader::Options& options, CarmenLog* log)
      : path_(path), options_(options), log_(log) {}

  // A FLASER line, or an RLASER line when the rear laser is read.
  void AddLaser(const LogLine& l) {
    const std::string_view kind = l.tokens[0];
    CarmenReadSummary& summary = log_->summary;
    const bool is_front = kind == "FLASER";
    LaserState& state = is_front ? front_ : rear_;
    CarmenScan scan;
    ParseLaser(l, state, &scan);
    const bool regression =
        CheckTime(state.clock, scan.scan.t, kind, options_.allow_time_regressions, path_, l.number);
    // Commit.
    if (state.num_beams == 0) {
      state.num_beams = static_cast<int>(scan.scan.ranges_m.size());
      state.first_line = l.number;
    }
    state.clock = StreamClock{true, scan.scan.t, l.number};
    scan.odometry_before = log_->odometry.size();
    for (const double r : scan.scan.ranges_m) {
      if (r >= options_.max_range_m) ++summary.no_return_beams;
      if (r < options_.min_range_m) ++summary.invalid_beams;
      if (r > summary.max_reading_m) summary.max_reading_m = r;
    }
    if (is_front) {
      if (regression) ++summary.scan_time_regressions;
      summary.beams_per_scan = state.num_beams;
      log_->scans.push_back(std::move(scan));
      ++summary.scans;
    } else {
      log_->rear_scans.push_back(std::move(scan));
      ++summary.rear_scans;
    }
  }

  void AddOdometry(const LogLine& l) {
    const std::string_view kind = l.tokens[0];
    const auto& tokens = l.tokens;
    constexpr std::size_t kOdomTokens = 10;
    if (tokens.size() != kOdomTokens) {
      const bool truncated = l.is_last && tokens.size() < kOdomTokens;
      Fail(truncated ? CarmenSkipReason::kTruncatedLastLine : CarmenSkipReason::kWrongTokenCount,
           path_,
           l.number,
           "",
           CountMismatch(kind, kOdomTokens, tokens.size(), "") +
               (truncated ? " (the last line of the file is truncated)" : ""));
    }
    CarmenOdometry odom;
    const double x = Number(tokens[1], path_, l.number, "x");
    const double y = Number(tokens[2], path_, l.number, "y");
    const double theta = Number(tokens[3], path_, l.number, "theta");
    odom.T_odom_base = estimation::Pose2(x, y, theta);
    odom.tv_mps = Number(tokens[4], path_, l.number, "tv");
    odom.rv_radps = Number(tokens[5], path_, l.number, "rv");
    odom.accel_mps2 = Number(tokens[6], path_, l.number, "accel");
    odom.t = Number(tokens[7], path_, l.number, "t");
    odom.host = std::string(tokens[8]);
    odom.logger_t_s = Number(tokens[9], path_, l.number, "t_log");
    odom.line = l.number;
    const bool regression =
        CheckTime(odom_clock_, odom.t, kind, options_.allow_time_regressions, path_, l.number);
    if (regression) ++log_->summary.odometry_time_regressions;
    odom_clock_ = StreamClock{true, odom.t, l.number};
    log_->odometry.push_back(std::move(odom));
    ++log_->summary.odometry;
  }

  // Any other kind: counted when CARMEN's (or RLASER when the rear laser is
  // not read), else an unknown kind.
  void AddOther(const LogLine& l) {
    const std::string_view kind = l.tokens[0];
    bool ignored = kind == "RLASER";  // here only when !read_rear_laser
    for (const std::string& k : IgnoredCarmenKinds()) ignored = ignored || kind == k;
    if (!ignored) {
      Fail(CarmenSkipReason::kUnknownKind,
           path_,
           l.number,
           "kind",
           "unknown message kind '" + std::string(kind) +
               "': expected FLASER, RLASER, ODOM, a comment or an ignored CARMEN kind" +
               (l.is_last ? " (or the last line of the file is truncated)" : ""));
    }
    ++log_->summary.ignored_by_kind[std::string(kind)];
  }

 private:
  // The beam count n of a laser line, checked against the line's length and
  // the laser's earlier lines.
  long long BeamCount(const LogLine& l, const LaserState& state) const {
    const std::string_view kind = l.tokens[0];
    if (l.tokens.size() < 2) {
      Fail(l.is_last ? CarmenSkipReason::kTruncatedLastLine : CarmenSkipReason::kWrongTokenCount,
           path_,
           l.number,
           "n",
           std::string(kind) + " line has no beam count n" +
               (l.is_last ? " (the last line of the file is truncated)" : ""));
    }
    long long n = 0;
    try {
      n = ParseInt(l.tokens[1], SourceLocation{path_, l.number, "n"});
    } catch (const ParseError& e) {
      throw LineFailure{CarmenSkipReason::kBadNumber, e};
    }
    if (!IsSupportedBeamCount(n)) {
      Fail(CarmenSkipReason::kUnsupportedBeamCount,
           path_,
           l.number,
           "n",
           "beam count " + std::to_string(n) + " is not one of 180, 181, 360, 361");
    }
    const std::size_t expected = static_cast<std::size_t>(n) + 11;
    if (l.tokens.size() != expected) {
      const bool truncated = l.is_last && l.tokens.size() < expected;
      Fail(truncated ? CarmenSkipReason::kTruncatedLastLine : CarmenSkipReason::kWrongTokenCount,
           path_,
           l.number,
           "",
           CountMismatch(kind, expected, l.tokens.size(), " with n = " + std::to_string(n)) +
               (truncated ? " (the last line of the file is truncated)" : ""));
    }
    if (state.num_beams != 0 && n != state.num_beams) {
      Fail(CarmenSkipReason::kBeamCountChanged,
           path_,
           l.number,
           "n",
           "beam count changes mid-log: n = " + std::to_string(n) + ", but the first " +
               std::string(kind) + " (line " + std::to_string(state.first_line) + ") has " +
               std::to_string(state.num_beams));
    }
    return n;
  }

  // Parses a FLASER/RLASER line into *out; throws LineFailure.
  void ParseLaser(const LogLine& l, const LaserState& state, CarmenScan* out) const {
    const long long n = BeamCount(l, state);
    const auto& tokens = l.tokens;
    const std::size_t line_no = l.number;
    estimation::LaserScan& scan = out->scan;
    scan.ranges_m.resize(static_cast<std::size_t>(n));
    for (long long i = 0; i < n; ++i) {
      const double r =
          Number(tokens[2 + i], path_, line_no, [i] { return "r_" + std::to_string(i + 1); });
      if (r < 0.0) {
        std::ostringstream message;
        message << "range " << r << " is negative";
        Fail(CarmenSkipReason::kNegativeRange,
             path_,
             line_no,
             "r_" + std::to_string(i + 1),
             message.str());
      }
      scan.ranges_m[i] = r;
    }
    const std::size_t p = 2 + static_cast<std::size_t>(n);
    const double x = Number(tokens[p], path_, line_no, "x");
    const double y = Number(tokens[p + 1], path_, line_no, "y");
    const double theta = Number(tokens[p + 2], path_, line_no, "theta");
    const double odom_x = Number(tokens[p + 3], path_, line_no, "odom_x");
    const double odom_y = Number(tokens[p + 4], path_, line_no, "odom_y");
    const double odom_theta = Number(tokens[p + 5], path_, line_no, "odom_theta");
    scan.t = Number(tokens[p + 6], path_, line_no, "t");
    out->host = std::string(tokens[p + 7]);
    out->logger_t_s = Number(tokens[p + 8], path_, line_no, "t_log");
    scan.angle_min_rad = -M_PI / 2.0;
    scan.angle_increment_rad = CarmenBeamIncrement(static_cast<int>(n));
    scan.range_min_m = options_.min_range_m;
    scan.range_max_m = options_.max_range_m;
    out->reference_T_world_base = estimation::Pose2(x, y, theta);
    out->T_odom_base = estimation::Pose2(odom_x, odom_y, odom_theta);
    out->line = line_no;
  }

  const std::string& path_;
  const CarmenReader::Options& options_;
  CarmenLog* log_;
  LaserState front_;
  LaserState rear_;
  StreamClock odom_clock_;
};

}  // namespace

CarmenLog CarmenReader::Read(const std::string& path) const {
  LineReader reader(path);  // InputError: missing file, directory
  CarmenLog log;
  log.path = path;
  CarmenReadSummary& summary = log.summary;

  std::string line;
  std::string next;
  bool have_next = reader.Next(&next);
  if (!have_next) throw ParseError(path, 0, "", "empty file: a CARMEN log needs at least one scan");

  CarmenLogBuilder builder(path, options_, &log);
  while (have_next) {
    line.swap(next);
    const std::size_t line_no = reader.line_number();
    have_next = reader.Next(&next);  // look ahead: is this the last line?
    ++summary.lines;
    const std::vector<std::string_view> tokens = SplitWhitespace(line);
    if (tokens.empty()) {
      ++summary.blank_lines;
      continue;
    }
    if (tokens[0].front() == '#') {
      ++summary.comments;
      const std::size_t hash = line.find('#');
      log.comments.push_back(line.substr(hash + 1));
      if (log.comments.back().find("synthetic clock") != std::string::npos) {
        log.synthetic_clock = true;
      }
      continue;
    }
    const std::string_view kind = tokens[0];
    const LogLine l{tokens, line_no, !have_next};
    try {
      if (kind == "FLASER" || (kind == "RLASER" && options_.read_rear_laser)) {
        builder.AddLaser(l);
      } else if (kind == "ODOM") {
        builder.AddOdometry(l);
      } else {
        builder.AddOther(l);
      }
    } catch (const LineFailure& failure) {
      if (!options_.lenient) throw failure.error;
      ++summary.skipped_by_reason[static_cast<int>(failure.reason)];
      if (static_cast<int>(summary.skip_messages.size()) < options_.max_skip_messages) {
        summary.skip_messages.push_back(failure.error.what());
      }
    }
  }
  if (log.scans.empty() && log.rear_scans.empty()) {
    throw ParseError(path,
                     0,
                     "",
                     "no FLASER or RLASER scan in " + std::to_string(summary.lines) + " lines (" +
                         std::to_string(summary.skipped()) + " skipped)");
  }
  return log;
}

}  // namespace bcm::evaluation
