#include "bcm/evaluation/datasets/relations_reader.h"

#include <algorithm>
#include <cmath>
#include <numeric>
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
  RelationSkipReason reason;
  ParseError error;
};

constexpr const char* kFields[] = {"t1", "t2", "dx", "dy", "dz", "droll", "dpitch", "dyaw"};
constexpr std::size_t kNumFields = 8;

}  // namespace

const char* ToString(RelationSkipReason reason) {
  switch (reason) {
    case RelationSkipReason::kWrongTokenCount:
      return "wrong_token_count";
    case RelationSkipReason::kBadNumber:
      return "bad_number";
    case RelationSkipReason::kOutOfPlane:
      return "out_of_plane";
    case RelationSkipReason::kSameTime:
      return "same_time";
  }
  return "unknown";
}

RelationSkipReason RelationSkipReasonFromString(const std::string& name) {
  for (int i = 0; i < kNumRelationSkipReasons; ++i) {
    const auto reason = static_cast<RelationSkipReason>(i);
    if (name == ToString(reason)) return reason;
  }
  throw InputError("RelationSkipReasonFromString: unknown reason '" + name + "'");
}

std::size_t RelationsReadSummary::skipped() const {
  std::size_t total = 0;
  for (const std::size_t n : skipped_by_reason) total += n;
  return total;
}

std::string RelationsReadSummary::BriefReport() const {
  std::ostringstream out;
  out << relations << " relations, " << comments << " comments, " << lines << " lines; skipped "
      << skipped();
  for (int i = 0; i < kNumRelationSkipReasons; ++i) {
    if (skipped_by_reason[i] > 0) {
      out << " " << ToString(static_cast<RelationSkipReason>(i)) << " " << skipped_by_reason[i];
    }
  }
  return out.str();
}

bool RelationsReader::Options::IsValid(std::string* why) const {
  return OptionCheck(why, {"RelationsReader::Options: ", " = ", ": "})
      .NonNegative("max_out_of_plane", max_out_of_plane)
      .AtLeast("max_skip_messages", max_skip_messages, 0)
      .ok();
}

RelationsReader::RelationsReader() : RelationsReader(Options()) {}

RelationsReader::RelationsReader(Options options) : options_(std::move(options)) {
  ThrowIfInvalid<std::invalid_argument>(options_, "");
}

RelationsFile RelationsReader::Read(const std::string& path) const {
  LineReader reader(path);
  RelationsFile file;
  file.path = path;
  RelationsReadSummary& summary = file.summary;
  std::string line;
  while (reader.Next(&line)) {
    ++summary.lines;
    const std::vector<std::string_view> tokens = SplitWhitespace(line);
    if (tokens.empty()) {
      ++summary.blank_lines;
      continue;
    }
    if (tokens[0].front() == '#') {
      ++summary.comments;
      continue;
    }
    try {
      if (tokens.size() != kNumFields) {
        throw LineFailure{RelationSkipReason::kWrongTokenCount,
                          ParseError(path,
                                     reader.line_number(),
                                     "",
                                     "a relation needs 8 numbers (t1 t2 dx dy dz droll dpitch "
                                     "dyaw), found " +
                                         std::to_string(tokens.size()) + " tokens")};
      }
      double v[kNumFields];
      for (std::size_t i = 0; i < kNumFields; ++i) {
        try {
          v[i] = ParseDouble(tokens[i], reader.Where(kFields[i]));
        } catch (const ParseError& e) {
          throw LineFailure{RelationSkipReason::kBadNumber, e};
        }
      }
      for (std::size_t i = 4; i < 7; ++i) {
        if (std::abs(v[i]) > options_.max_out_of_plane) {
          std::ostringstream message;
          message << "value " << v[i] << " is not 0: a 2D relation has no " << kFields[i]
                  << " (|value| must be <= max_out_of_plane = " << options_.max_out_of_plane << ")";
          throw LineFailure{RelationSkipReason::kOutOfPlane,
                            ParseError(path, reader.line_number(), kFields[i], message.str())};
        }
      }
      if (v[0] == v[1]) {
        std::ostringstream message;
        message.precision(16);
        message << "t1 = t2 = " << v[0] << ": a relation needs two different times";
        throw LineFailure{RelationSkipReason::kSameTime,
                          ParseError(path, reader.line_number(), "t2", message.str())};
      }
      file.relations.push_back(
          Relation{v[0], v[1], estimation::Pose2(v[2], v[3], v[7]), reader.line_number()});
      ++summary.relations;
    } catch (const LineFailure& failure) {
      if (!options_.lenient) throw failure.error;
      ++summary.skipped_by_reason[static_cast<int>(failure.reason)];
      if (static_cast<int>(summary.skip_messages.size()) < options_.max_skip_messages) {
        summary.skip_messages.push_back(failure.error.what());
      }
    }
  }
  if (summary.lines == 0) throw ParseError(path, 0, "", "empty file: no relations");
  if (file.relations.empty()) {
    throw ParseError(path,
                     0,
                     "",
                     "no relation in " + std::to_string(summary.lines) + " lines (" +
                         std::to_string(summary.skipped()) + " skipped)");
  }
  return file;
}

std::string RelationMatching::BriefReport() const {
  std::ostringstream out;
  out << matched.size() << " relations matched, " << unmatched << " unmatched (t1 missing "
      << unmatched_t1 << ", t2 missing " << unmatched_t2 << ")";
  return out.str();
}

RelationMatching MatchRelationsToScans(const std::vector<Relation>& relations,
                                       const std::vector<double>& scan_times_s,
                                       double tolerance_s) {
  if (!std::isfinite(tolerance_s) || !(tolerance_s > 0.0)) {
    std::ostringstream out;
    out << "MatchRelationsToScans: tolerance_s = " << tolerance_s << " must be finite and > 0";
    throw InputError(out.str());
  }
  for (std::size_t i = 0; i < scan_times_s.size(); ++i) {
    if (!std::isfinite(scan_times_s[i])) {
      std::ostringstream out;
      out << "MatchRelationsToScans: scan_times_s[" << i << "] = " << scan_times_s[i]
          << " is not finite";
      throw InputError(out.str());
    }
  }
  // Scan indices sorted by time (stable: equal times keep file order).
  std::vector<std::size_t> order(scan_times_s.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scan_times_s[a] < scan_times_s[b];
  });
  // The nearest scan within tolerance, or npos.
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  auto find = [&](double t) {
    const auto it = std::lower_bound(order.begin(), order.end(), t, [&](std::size_t i, double v) {
      return scan_times_s[i] < v;
    });
    std::size_t best = kNone;
    double best_error = tolerance_s;
    if (it != order.end() && std::abs(scan_times_s[*it] - t) <= best_error) {
      best = *it;
      best_error = std::abs(scan_times_s[*it] - t);
    }
    if (it != order.begin()) {
      const std::size_t before = *(it - 1);
      const double error = std::abs(scan_times_s[before] - t);
      if (error <= tolerance_s && (best == kNone || error < best_error)) best = before;
    }
    return best;
  };
  RelationMatching matching;
  for (std::size_t r = 0; r < relations.size(); ++r) {
    const std::size_t scan1 = find(relations[r].t1_s);
    const std::size_t scan2 = find(relations[r].t2_s);
    if (scan1 == kNone) ++matching.unmatched_t1;
    if (scan2 == kNone) ++matching.unmatched_t2;
    if (scan1 == kNone || scan2 == kNone) {
      ++matching.unmatched;
    } else {
      matching.matched.push_back(RelationMatch{r, scan1, scan2});
    }
  }
  return matching;
}

}  // namespace bcm::evaluation
