#include "bcm/evaluation/datasets/leg_tracker_reader.h"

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

struct LineFailure {
  LegTrackerSkipReason reason;
  ParseError error;
};

[[noreturn]] void Fail(LegTrackerSkipReason reason,
                       const LineReader& reader,
                       const std::string& field,
                       const std::string& message) {
  throw LineFailure{reason, ParseError(reader.path(), reader.line_number(), field, message)};
}

// A finite number; the field name is built only on failure.
template <typename FieldName>
double Number(std::string_view token, const LineReader& reader, const FieldName& field_name) {
  double value = 0.0;
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  if (result.ec == std::errc() && result.ptr == token.data() + token.size() &&
      std::isfinite(value)) {
    return value;
  }
  try {
    return ParseDouble(token, reader.Where(field_name()));
  } catch (const ParseError& e) {
    throw LineFailure{LegTrackerSkipReason::kBadNumber, e};
  }
}

double Number(std::string_view token, const LineReader& reader, const char* field) {
  return Number(token, reader, [field] { return std::string(field); });
}

long long Integer(std::string_view token, const LineReader& reader, const char* field) {
  try {
    return ParseInt(token, reader.Where(field));
  } catch (const ParseError& e) {
    throw LineFailure{LegTrackerSkipReason::kBadNumber, e};
  }
}

bool IsPlusInf(std::string_view t) {
  return t == "inf" || t == "+inf" || t == "Inf" || t == "INF" || t == "infinity";
}
bool IsMinusInf(std::string_view t) { return t == "-inf" || t == "-Inf" || t == "-INF"; }
bool IsNan(std::string_view t) {
  return t == "nan" || t == "-nan" || t == "NaN" || t == "NAN" || t == "+nan";
}

std::string Str(double v) {
  std::ostringstream out;
  out.precision(16);
  out << v;
  return out.str();
}

// Reads the data lines of `path`, calling parse(tokens, reader, record) for
// each; parse throws LineFailure for a bad line.
template <typename Parse>
void ReadRecords(const std::string& path,
                 const LegTrackerReader::Options& options,
                 const char* what,
                 LegTrackerReadSummary* summary,
                 const Parse& parse) {
  LineReader reader(path);
  std::string line;
  while (reader.Next(&line)) {
    ++summary->lines;
    const std::vector<std::string_view> tokens = SplitWhitespace(line);
    if (tokens.empty()) {
      ++summary->blank_lines;
      continue;
    }
    if (tokens[0].front() == '#') {
      ++summary->comments;
      continue;
    }
    const std::size_t record = summary->records++;
    try {
      parse(tokens, reader, record);
      ++summary->kept;
    } catch (const LineFailure& failure) {
      if (!options.lenient) throw failure.error;
      ++summary->skipped_by_reason[static_cast<int>(failure.reason)];
      if (static_cast<int>(summary->skip_messages.size()) < options.max_skip_messages) {
        summary->skip_messages.push_back(failure.error.what());
      }
    }
  }
  if (summary->lines == 0) throw ParseError(path, 0, "", std::string("empty file: no ") + what);
  if (summary->kept == 0) {
    throw ParseError(path,
                     0,
                     "",
                     std::string("no ") + what + " in " + std::to_string(summary->lines) +
                         " lines (" + std::to_string(summary->skipped()) + " skipped)");
  }
}

}  // namespace

const char* ToString(LegTrackerSkipReason reason) {
  switch (reason) {
    case LegTrackerSkipReason::kWrongTokenCount:
      return "wrong_token_count";
    case LegTrackerSkipReason::kBadNumber:
      return "bad_number";
    case LegTrackerSkipReason::kBadGeometry:
      return "bad_geometry";
    case LegTrackerSkipReason::kGeometryChanged:
      return "geometry_changed";
    case LegTrackerSkipReason::kTimeBackwards:
      return "time_backwards";
    case LegTrackerSkipReason::kNegativeRange:
      return "negative_range";
  }
  return "unknown";
}

LegTrackerSkipReason LegTrackerSkipReasonFromString(const std::string& name) {
  for (int i = 0; i < kNumLegTrackerSkipReasons; ++i) {
    const auto reason = static_cast<LegTrackerSkipReason>(i);
    if (name == ToString(reason)) return reason;
  }
  throw InputError("LegTrackerSkipReasonFromString: unknown reason '" + name + "'");
}

std::size_t LegTrackerReadSummary::skipped() const {
  std::size_t total = 0;
  for (const std::size_t n : skipped_by_reason) total += n;
  return total;
}

std::string LegTrackerReadSummary::BriefReport() const {
  std::ostringstream out;
  out << kept << " kept of " << records << " records, " << comments << " comments, " << lines
      << " lines; skipped " << skipped();
  for (int i = 0; i < kNumLegTrackerSkipReasons; ++i) {
    if (skipped_by_reason[i] > 0) {
      out << " " << ToString(static_cast<LegTrackerSkipReason>(i)) << " " << skipped_by_reason[i];
    }
  }
  out << "; beams: " << inf_beams << " inf, " << nan_beams << " nan, " << minus_inf_beams
      << " -inf, " << below_min_beams << " below min, " << at_or_above_max_beams
      << " at/above max; " << legs << " legs";
  return out.str();
}

bool LegTrackerReader::Options::IsValid(std::string* why) const {
  return OptionCheck(why, {"LegTrackerReader::Options: ", " = ", ": "})
      .AtLeast("max_skip_messages", max_skip_messages, 0)
      .ok();
}

LegTrackerReader::LegTrackerReader() : LegTrackerReader(Options()) {}

LegTrackerReader::LegTrackerReader(Options options) : options_(std::move(options)) {
  ThrowIfInvalid<std::invalid_argument>(options_, "");
}

namespace {

// The seven header tokens of a scan line (stamp frame angle_min
// angle_increment range_min range_max n), checked, and the beam count n,
// checked against the line's length.
LegTrackerScan ParseScanHeader(const std::vector<std::string_view>& tokens,
                               const LineReader& reader,
                               long long* num_beams) {
  if (tokens.size() < 7) {
    Fail(LegTrackerSkipReason::kWrongTokenCount,
         reader,
         "",
         "a scan line needs at least 7 tokens (stamp frame angle_min angle_increment "
         "range_min range_max n), found " +
             std::to_string(tokens.size()));
  }
  LegTrackerScan s;
  estimation::LaserScan& scan = s.scan;
  scan.t = Number(tokens[0], reader, "stamp");
  s.frame = std::string(tokens[1]);
  scan.angle_min_rad = Number(tokens[2], reader, "angle_min");
  scan.angle_increment_rad = Number(tokens[3], reader, "angle_increment");
  scan.range_min_m = Number(tokens[4], reader, "range_min");
  scan.range_max_m = Number(tokens[5], reader, "range_max");
  const long long n = Integer(tokens[6], reader, "n");
  if (n < 1) {
    Fail(LegTrackerSkipReason::kBadGeometry, reader, "n", "n = " + std::to_string(n) + " < 1");
  }
  if (!(scan.angle_increment_rad > 0.0)) {
    Fail(LegTrackerSkipReason::kBadGeometry,
         reader,
         "angle_increment",
         "angle_increment = " + Str(scan.angle_increment_rad) + " must be > 0");
  }
  if (!(scan.range_min_m >= 0.0) || !(scan.range_min_m < scan.range_max_m)) {
    Fail(LegTrackerSkipReason::kBadGeometry,
         reader,
         "range_min",
         "range limits [" + Str(scan.range_min_m) + ", " + Str(scan.range_max_m) +
             "] must satisfy 0 <= range_min < range_max");
  }
  if (tokens.size() != 7 + static_cast<std::size_t>(n)) {
    Fail(LegTrackerSkipReason::kWrongTokenCount,
         reader,
         "",
         "a scan with n = " + std::to_string(n) + " needs " + std::to_string(7 + n) +
             " tokens, found " + std::to_string(tokens.size()));
  }
  *num_beams = n;
  return s;
}

// A scan after the first must have the first's geometry and must not go
// back in time.
void CheckAgainstEarlierScans(const LegTrackerScan& s,
                              long long n,
                              const std::vector<LegTrackerScan>& scans,
                              const LineReader& reader) {
  if (scans.empty()) return;
  const estimation::LaserScan& scan = s.scan;
  const LegTrackerScan& first = scans.front();
  const estimation::LaserScan& f = first.scan;
  const char* changed = nullptr;
  if (s.frame != first.frame)
    changed = "frame";
  else if (scan.angle_min_rad != f.angle_min_rad)
    changed = "angle_min";
  else if (scan.angle_increment_rad != f.angle_increment_rad)
    changed = "angle_increment";
  else if (scan.range_min_m != f.range_min_m)
    changed = "range_min";
  else if (scan.range_max_m != f.range_max_m)
    changed = "range_max";
  else if (static_cast<std::size_t>(n) != f.ranges_m.size())
    changed = "n";
  if (changed != nullptr) {
    Fail(LegTrackerSkipReason::kGeometryChanged,
         reader,
         changed,
         std::string("the scan geometry changes mid-file: ") + changed +
             " differs from the first scan (line " + std::to_string(first.line) + ")");
  }
  const LegTrackerScan& previous = scans.back();
  if (scan.t < previous.scan.t) {
    Fail(LegTrackerSkipReason::kTimeBackwards,
         reader,
         "stamp",
         "time goes backwards: stamp " + Str(scan.t) + " is before " + Str(previous.scan.t) +
             " of the previous scan (line " + std::to_string(previous.line) + ")");
  }
}

// The beams of one scan by kind, added to the summary once the line is kept.
struct BeamCounts {
  std::size_t inf = 0, nan = 0, minus_inf = 0, below = 0, above = 0;
};

// The n ranges after the header into scan->ranges_m: +inf is no return
// (range_max), -inf (and NaN with nan_as_invalid) an invalid reading (0).
BeamCounts ParseRanges(const std::vector<std::string_view>& tokens,
                       long long n,
                       bool nan_as_invalid,
                       const LineReader& reader,
                       estimation::LaserScan* scan) {
  BeamCounts c;
  scan->ranges_m.resize(static_cast<std::size_t>(n));
  for (long long i = 0; i < n; ++i) {
    const std::string_view token = tokens[7 + i];
    double r = 0.0;
    auto field = [i] { return "r_" + std::to_string(i); };
    if (IsPlusInf(token)) {
      r = scan->range_max_m;
      ++c.inf;
    } else if (IsMinusInf(token) || (IsNan(token) && nan_as_invalid)) {
      if (!(scan->range_min_m > 0.0)) {
        Fail(LegTrackerSkipReason::kBadNumber,
             reader,
             field(),
             "value '" + std::string(token) +
                 "' cannot be stored as an invalid reading: range_min is 0");
      }
      r = 0.0;
      ++(IsNan(token) ? c.nan : c.minus_inf);
    } else if (IsNan(token)) {
      Fail(LegTrackerSkipReason::kBadNumber,
           reader,
           field(),
           "value '" + std::string(token) +
               "' is NaN (an invalid reading; Options::nan_as_invalid accepts it)");
    } else {
      r = Number(token, reader, field);
      if (r < 0.0) {
        Fail(LegTrackerSkipReason::kNegativeRange,
             reader,
             field(),
             "range " + Str(r) + " is negative");
      }
      if (r < scan->range_min_m) ++c.below;
      if (r >= scan->range_max_m) ++c.above;
    }
    scan->ranges_m[i] = r;
  }
  return c;
}

}  // namespace

LegTrackerScans LegTrackerReader::ReadScans(const std::string& path) const {
  LegTrackerScans out;
  out.path = path;
  LegTrackerReadSummary& summary = out.summary;
  auto parse = [&](const std::vector<std::string_view>& tokens,
                   const LineReader& reader,
                   std::size_t record) {
    long long n = 0;
    LegTrackerScan s = ParseScanHeader(tokens, reader, &n);
    CheckAgainstEarlierScans(s, n, out.scans, reader);
    const BeamCounts c = ParseRanges(tokens, n, options_.nan_as_invalid, reader, &s.scan);
    s.line = reader.line_number();
    s.record = record;
    out.scans.push_back(std::move(s));
    summary.inf_beams += c.inf;
    summary.nan_beams += c.nan;
    summary.minus_inf_beams += c.minus_inf;
    summary.below_min_beams += c.below;
    summary.at_or_above_max_beams += c.above;
  };
  ReadRecords(path, options_, "scans", &summary, parse);
  return out;
}

LegTrackerLegsFile LegTrackerReader::ReadLegs(const std::string& path) const {
  LegTrackerLegsFile out;
  out.path = path;
  LegTrackerReadSummary& summary = out.summary;
  auto parse = [&](const std::vector<std::string_view>& tokens,
                   const LineReader& reader,
                   std::size_t record) {
    if (tokens.size() < 2) {
      Fail(LegTrackerSkipReason::kWrongTokenCount,
           reader,
           "",
           "a legs line needs at least 2 tokens (frame n), found " + std::to_string(tokens.size()));
    }
    LegTrackerLegs legs;
    legs.frame = std::string(tokens[0]);
    const long long n = Integer(tokens[1], reader, "n");
    if (n < 0) {
      Fail(LegTrackerSkipReason::kBadGeometry, reader, "n", "n = " + std::to_string(n) + " < 0");
    }
    if (tokens.size() != 2 + 2 * static_cast<std::size_t>(n)) {
      Fail(LegTrackerSkipReason::kWrongTokenCount,
           reader,
           "",
           "a legs line with n = " + std::to_string(n) + " needs " + std::to_string(2 + 2 * n) +
               " tokens, found " + std::to_string(tokens.size()));
    }
    legs.legs_m.resize(static_cast<std::size_t>(n));
    for (long long i = 0; i < n; ++i) {
      legs.legs_m[i].x() =
          Number(tokens[2 + 2 * i], reader, [i] { return "x_" + std::to_string(i + 1); });
      legs.legs_m[i].y() =
          Number(tokens[3 + 2 * i], reader, [i] { return "y_" + std::to_string(i + 1); });
    }
    legs.line = reader.line_number();
    legs.record = record;
    summary.legs += legs.legs_m.size();
    out.lines.push_back(std::move(legs));
  };
  ReadRecords(path, options_, "leg lines", &summary, parse);
  return out;
}

LegPairing PairScansWithLegs(const LegTrackerScans& scans, const LegTrackerLegsFile& legs) {
  if (scans.summary.records != legs.summary.records) {
    throw InputError("PairScansWithLegs: '" + scans.path + "' has " +
                     std::to_string(scans.summary.records) + " scan lines but '" + legs.path +
                     "' has " + std::to_string(legs.summary.records) +
                     " leg lines; they must pair line by line");
  }
  LegPairing pairing;
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < scans.scans.size() && j < legs.lines.size()) {
    const LegTrackerScan& s = scans.scans[i];
    const LegTrackerLegs& l = legs.lines[j];
    if (s.record < l.record) {
      ++i;
    } else if (l.record < s.record) {
      ++j;
    } else {
      if (s.frame != l.frame) {
        throw InputError("PairScansWithLegs: frame '" + s.frame + "' of '" + scans.path +
                         "':" + std::to_string(s.line) + " differs from frame '" + l.frame +
                         "' of '" + legs.path + "':" + std::to_string(l.line));
      }
      pairing.scans.push_back(LabeledLegScan{s.scan, s.frame, l.legs_m});
      ++i;
      ++j;
    }
  }
  pairing.unpaired = scans.scans.size() + legs.lines.size() - 2 * pairing.scans.size();
  return pairing;
}

}  // namespace bcm::evaluation
