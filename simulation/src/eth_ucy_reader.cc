#include "bcm/simulation/eth_ucy_reader.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"

namespace bcm::simulation {
namespace {

long long ParseIntegral(std::string_view token, const SourceLocation& where) {
  const double value = ParseDouble(token, where);
  if (value != std::floor(value) || value < 0.0 || value > 1e15) {
    throw ParseError(where.path,
                     where.line,
                     where.field,
                     "value '" + std::string(token) + "' is not a non-negative integer");
  }
  return static_cast<long long>(value);
}

// Index of the interpolating segment for t (samples[i] <= t <= samples[i+1]).
std::size_t SegmentIndex(const Trajectory& trajectory, double t) {
  const auto& s = trajectory.samples;
  if (!(t >= s.front().t && t <= s.back().t)) {
    std::ostringstream m;
    m << "trajectory of person " << trajectory.id << ": time " << t << " s is outside ["
      << s.front().t << ", " << s.back().t << "]";
    throw InputError(m.str());
  }
  if (s.size() == 1) return 0;
  auto it = std::upper_bound(
      s.begin(), s.end(), t, [](double value, const TrajectorySample& x) { return value < x.t; });
  std::size_t i = static_cast<std::size_t>(it - s.begin());
  if (i == 0) return 0;
  return std::min(i - 1, s.size() - 2);
}

}  // namespace

Eigen::Vector2d Trajectory::PositionAt(double t) const {
  const std::size_t i = SegmentIndex(*this, t);
  if (samples.size() == 1) return samples[0].p;
  const TrajectorySample& a = samples[i];
  const TrajectorySample& b = samples[i + 1];
  const double u = (t - a.t) / (b.t - a.t);
  return a.p + u * (b.p - a.p);
}

Eigen::Vector2d Trajectory::VelocityAt(double t) const {
  const std::size_t i = SegmentIndex(*this, t);
  if (samples.size() == 1) return Eigen::Vector2d::Zero();
  const TrajectorySample& a = samples[i];
  const TrajectorySample& b = samples[i + 1];
  return (b.p - a.p) / (b.t - a.t);
}

double EthUcyData::duration_s() const {
  double end = 0.0;
  for (const Trajectory& person : people) end = std::max(end, person.end_t());
  return end;
}

bool EthUcyReadOptions::IsValid(std::string* why) const {
  return OptionCheck(why, {"", " = "}).Positive("frame_period_s", frame_period_s).ok();
}

EthUcyData ReadEthUcy(const std::string& path, const EthUcyReadOptions& options) {
  ThrowIfInvalid(options, "EthUcyReadOptions: ");
  RequireRegularFile(path, "ETH/UCY obsmat file");
  LineReader reader(path);
  struct Row {
    long long frame;
    Eigen::Vector2d p, v;
    std::size_t line;
  };
  std::map<int, std::vector<Row>> rows_by_id;
  static const char* kFields[8] = {"frame", "ped_id", "x", "z", "y", "vx", "vz", "vy"};
  EthUcyData data;
  data.path = path;
  data.frame_period_s = options.frame_period_s;
  std::string line;
  std::vector<long long> frames;
  while (reader.Next(&line)) {
    const auto tokens = SplitWhitespace(line);
    if (tokens.empty()) continue;  // blank lines carry nothing
    if (tokens.size() != 8) {
      throw ParseError(path,
                       reader.line_number(),
                       "",
                       "expected 8 columns (frame ped_id x z y vx vz vy), found " +
                           std::to_string(tokens.size()));
    }
    double values[8];
    for (int i = 0; i < 8; ++i) values[i] = ParseDouble(tokens[i], reader.Where(kFields[i]));
    Row row;
    row.frame = ParseIntegral(tokens[0], reader.Where("frame"));
    const long long id = ParseIntegral(tokens[1], reader.Where("ped_id"));
    if (id > 2147483647LL) {
      throw ParseError(path, reader.line_number(), "ped_id", "id too large for an int");
    }
    row.p = {values[2], values[4]};
    row.v = {values[5], values[7]};
    row.line = reader.line_number();
    auto& person_rows = rows_by_id[static_cast<int>(id)];
    if (!person_rows.empty() && row.frame <= person_rows.back().frame) {
      throw ParseError(path,
                       reader.line_number(),
                       "frame",
                       "frame " + std::to_string(row.frame) + " of person " + std::to_string(id) +
                           " is not after its previous frame " +
                           std::to_string(person_rows.back().frame) + " (line " +
                           std::to_string(person_rows.back().line) + ")");
    }
    person_rows.push_back(row);
    frames.push_back(row.frame);
    ++data.rows;
  }
  if (data.rows == 0) throw ParseError(path, 0, "", "no rows (empty file)");
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  data.first_frame = frames.front();
  // The step is the most common gap between consecutive annotated frames
  // (not their gcd: seq_eth has a few frames off its 6-frame grid).
  std::map<long long, std::size_t> gaps;
  for (std::size_t i = 1; i < frames.size(); ++i) ++gaps[frames[i] - frames[i - 1]];
  data.frame_step = 1;
  std::size_t best = 0;
  for (const auto& [gap, count] : gaps) {
    if (count > best) {
      best = count;
      data.frame_step = gap;
    }
  }

  bool first = true;
  for (auto& [id, rows] : rows_by_id) {
    Trajectory trajectory;
    trajectory.id = id;
    for (const Row& row : rows) {
      TrajectorySample sample;
      sample.frame = row.frame;
      sample.t = static_cast<double>(row.frame - data.first_frame) /
                 static_cast<double>(data.frame_step) * data.frame_period_s;
      sample.p = row.p;
      sample.v = row.v;
      trajectory.samples.push_back(sample);
      if (first) {
        data.min_p = data.max_p = row.p;
        first = false;
      }
      data.min_p = data.min_p.cwiseMin(row.p);
      data.max_p = data.max_p.cwiseMax(row.p);
    }
    data.people.push_back(std::move(trajectory));
  }
  return data;
}

}  // namespace bcm::simulation
