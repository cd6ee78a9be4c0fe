#include "bcm/evaluation/mot/track_csv.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string_view>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"

namespace bcm::evaluation {
namespace {

std::vector<std::string_view> SplitCommas(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(begin));
      return cells;
    }
    cells.push_back(line.substr(begin, comma - begin));
    begin = comma + 1;
  }
}

std::string Quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

}  // namespace

const std::vector<std::string>& TrackStateColumns() {
  static const std::vector<std::string> kColumns = {"t",
                                                    "id",
                                                    "x",
                                                    "y",
                                                    "vx",
                                                    "vy",
                                                    "cov_xx",
                                                    "cov_xy",
                                                    "cov_yy",
                                                    "p_stand",
                                                    "p_sit",
                                                    "p_pickup"};
  return kColumns;
}

bool TrackCsv::HasStateColumns() const {
  for (const std::string& c : TrackStateColumns()) {
    if (std::find(columns.begin(), columns.end(), c) == columns.end()) return false;
  }
  return true;
}

std::vector<estimation::TrackState> TrackCsv::States() const {
  // Position among the extra cells of each state column after t,id,x,y.
  const std::vector<std::string>& names = TrackStateColumns();
  std::vector<std::size_t> at(names.size(), 0);
  for (std::size_t k = 4; k < names.size(); ++k) {
    const auto it = std::find(columns.begin(), columns.end(), names[k]);
    if (it == columns.end()) {
      throw ParseError(path,
                       0,
                       names[k],
                       "the header has no column " + Quoted(names[k]) +
                           " (the full tracks format needs all of t,id,x,y,vx,vy,cov_xx,"
                           "cov_xy,cov_yy,p_stand,p_sit,p_pickup)");
    }
    at[k] = static_cast<std::size_t>(it - columns.begin()) - 4;
  }
  std::vector<estimation::TrackState> out;
  out.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    double v[12];
    for (std::size_t k = 4; k < names.size(); ++k) {
      v[k] = ParseDouble(extra[i][at[k]], SourceLocation{path, lines[i], names[k]});
    }
    estimation::TrackState s;
    s.t = points[i].t;
    s.id = points[i].id;
    s.p_map = points[i].p;
    s.v_map = {v[4], v[5]};
    auto fail = [&](const std::string& column, const std::string& rule) {
      const std::size_t k =
          static_cast<std::size_t>(std::find(names.begin(), names.end(), column) - names.begin());
      throw ParseError(path, lines[i], column, column + " " + Quoted(extra[i][at[k]]) + " " + rule);
    };
    if (v[6] < 0.0) fail("cov_xx", "is negative (a variance must be >= 0)");
    if (v[8] < 0.0) fail("cov_yy", "is negative (a variance must be >= 0)");
    if (v[7] * v[7] > v[6] * v[8] * (1.0 + 1e-9)) {
      fail("cov_xy", "makes the covariance indefinite (need cov_xy^2 <= cov_xx cov_yy)");
    }
    s.covariance_map << v[6], v[7], v[7], v[8];
    for (std::size_t k = 9; k < 12; ++k) {
      if (v[k] < 0.0 || v[k] > 1.0) fail(names[k], "is not a probability (must be in [0, 1])");
    }
    s.body_probabilities = {v[9], v[10], v[11]};
    const double sum = (v[9] + v[10]) + v[11];
    if (std::abs(sum - 1.0) > 1e-3) {
      char buf[120];
      std::snprintf(buf,
                    sizeof(buf),
                    "with p_stand and p_sit sums to %.6g (the probabilities must sum to 1 "
                    "within 1e-3)",
                    sum);
      fail("p_pickup", buf);
    }
    out.push_back(s);
  }
  return out;
}

TrackCsv ReadTrackCsv(const std::string& path) {
  RequireRegularFile(path, "track CSV");
  LineReader reader(path);
  TrackCsv out;
  out.path = path;
  std::string line;
  if (!reader.Next(&line)) {
    throw ParseError(path, 0, "", "the file is empty (expected a header starting t,id,x,y)");
  }
  for (std::string_view name : SplitCommas(line)) out.columns.emplace_back(name);
  static const char* kFirst[] = {"t", "id", "x", "y"};
  for (std::size_t k = 0; k < 4; ++k) {
    if (out.columns.size() <= k || out.columns[k] != kFirst[k]) {
      throw ParseError(path,
                       1,
                       kFirst[k],
                       "header " + Quoted(line) + ": column " + std::to_string(k + 1) +
                           " must be '" + kFirst[k] + "' (the header must start t,id,x,y)");
    }
  }
  for (std::size_t k = 0; k < out.columns.size(); ++k) {
    if (out.columns[k].empty()) {
      throw ParseError(path,
                       1,
                       "",
                       "header " + Quoted(line) + ": column " + std::to_string(k + 1) +
                           " has no name (column names must be non-empty)");
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (out.columns[j] == out.columns[k]) {
        throw ParseError(path,
                         1,
                         out.columns[k],
                         "header " + Quoted(line) + ": column " + Quoted(out.columns[k]) +
                             " appears twice (column names must be unique)");
      }
    }
  }
  const std::size_t n = out.columns.size();
  while (reader.Next(&line)) {
    const std::vector<std::string_view> cells = SplitCommas(line);
    if (line.empty()) {
      throw ParseError(
          path, reader.line_number(), "", "blank line (every line after the header is a row)");
    }
    if (cells.size() != n) {
      throw ParseError(path,
                       reader.line_number(),
                       "",
                       "row has " + std::to_string(cells.size()) + " cells but the header has " +
                           std::to_string(n) + " columns");
    }
    TrackPoint p;
    p.t = ParseDouble(cells[0], reader.Where("t"));
    const long long id = ParseInt(cells[1], reader.Where("id"));
    if (id < INT_MIN || id > INT_MAX) {
      throw ParseError(
          path, reader.line_number(), "id", "id " + Quoted(cells[1]) + " is outside the int range");
    }
    p.id = static_cast<int>(id);
    p.p = {ParseDouble(cells[2], reader.Where("x")), ParseDouble(cells[3], reader.Where("y"))};
    out.points.push_back(p);
    out.lines.push_back(reader.line_number());
    out.extra.emplace_back(cells.begin() + 4, cells.end());
  }
  return out;
}

void WriteTracksCsv(const std::string& path, const std::vector<estimation::TrackState>& states) {
  for (std::size_t i = 0; i < states.size(); ++i) {
    const estimation::TrackState& s = states[i];
    if (!std::isfinite(s.t) || !s.p_map.allFinite() || !s.v_map.allFinite() ||
        !s.covariance_map.allFinite() ||
        !std::all_of(s.body_probabilities.begin(), s.body_probabilities.end(), [](double p) {
          return std::isfinite(p);
        })) {
      throw InputError("WriteTracksCsv: row " + std::to_string(i) + " (id " + std::to_string(s.id) +
                       ") for '" + path + "' has a non-finite value (all must be finite)");
    }
  }
  std::string content;
  const std::vector<std::string>& names = TrackStateColumns();
  for (std::size_t k = 0; k < names.size(); ++k) content += (k ? "," : "") + names[k];
  content += "\n";
  char buf[400];
  for (const estimation::TrackState& s : states) {
    std::snprintf(buf,
                  sizeof(buf),
                  "%.6f,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n",
                  s.t,
                  s.id,
                  s.p_map.x(),
                  s.p_map.y(),
                  s.v_map.x(),
                  s.v_map.y(),
                  s.covariance_map(0, 0),
                  0.5 * (s.covariance_map(0, 1) + s.covariance_map(1, 0)),
                  s.covariance_map(1, 1),
                  s.body_probabilities[0],
                  s.body_probabilities[1],
                  s.body_probabilities[2]);
    content += buf;
  }
  WriteFileAtomically(path, content);
}

void WriteMotChallengeCsv(const std::string& path,
                          const std::vector<TrackPoint>& points,
                          double time_tolerance_s) {
  if (!std::isfinite(time_tolerance_s) || time_tolerance_s < 0.0) {
    throw InputError("WriteMotChallengeCsv: time_tolerance_s " + std::to_string(time_tolerance_s) +
                     " must be finite and >= 0");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!std::isfinite(points[i].t) || !points[i].p.allFinite()) {
      throw InputError("WriteMotChallengeCsv: point " + std::to_string(i) + " (id " +
                       std::to_string(points[i].id) + ") for '" + path +
                       "' has a non-finite time or position");
    }
  }
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return points[a].t < points[b].t;
  });
  // Frame numbers: a new frame when the time moves past the tolerance from
  // the current frame's first time.
  std::vector<int> frame(points.size(), 0);
  int current = 0;
  double frame_t = 0.0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double t = points[order[k]].t;
    if (k == 0 || t - frame_t > time_tolerance_s) {
      ++current;
      frame_t = t;
    }
    frame[order[k]] = current;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return frame[a] != frame[b] ? frame[a] < frame[b] : points[a].id < points[b].id;
  });
  std::string content;
  char buf[200];
  for (std::size_t i : order) {
    std::snprintf(buf,
                  sizeof(buf),
                  "%d,%d,-1,-1,-1,-1,1,%.10g,%.10g,0\n",
                  frame[i],
                  points[i].id,
                  points[i].p.x(),
                  points[i].p.y());
    content += buf;
  }
  WriteFileAtomically(path, content);
}

}  // namespace bcm::evaluation
