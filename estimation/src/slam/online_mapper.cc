#include "bcm/estimation/slam/online_mapper.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/log/log.h"

namespace bcm::estimation {

bool OnlineMapper::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Nested(filter, "filter: ").Nested(matcher, "matcher: ");
  check.Positive("voxel_m", voxel_m);
  check.AtLeast("min_hits", min_hits, 1);
  check.NonNegative("min_static_span_s", min_static_span_s);
  check.Positive("static_distance_m", static_distance_m);
  check.InRange("min_match_score", min_match_score, 0.0, 1.0, "[0, 1]");
  check.Positive("min_match_sigma_m", min_match_sigma_m);
  check.Positive("min_match_sigma_rad", min_match_sigma_rad);
  check.Positive("fallback_match_sigma_m", fallback_match_sigma_m);
  check.Positive("fallback_match_sigma_rad", fallback_match_sigma_rad);
  check.NonNegative("clear_margin_m", clear_margin_m);
  check.Require(max_voxels >= 1, "max_voxels must be >= 1");
  return check.ok();
}

std::string OnlineMapper::Summary::BriefReport() const {
  std::ostringstream out;
  out << "OnlineMapper: " << scans_localized << " scans localised (" << matched << " matched, "
      << match_failed << " not), " << scans_inserted << " inserted, " << beams_excluded
      << " beams excluded as people, " << static_voxels << " static of " << voxels << " voxels, "
      << voxels_cleared << " cleared by free space, " << tiles << " tiles";
  if (voxels_refused > 0) out << ", " << voxels_refused << " voxels refused (max_voxels)";
  return out.str();
}

OnlineMapper::OnlineMapper() : OnlineMapper(Options()) {}

OnlineMapper::OnlineMapper(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "OnlineMapper::Options: ");
}

namespace {

// A pose beyond kMaxCoordinateM would overflow the voxel indices.
void CheckWithinLimit(const Pose2& T, const std::string& what) {
  if (!WithinCoordinateLimit(T.x(), T.y())) {
    throw InputError(what + " (" + FormatNumber(T.x()) + ", " + FormatNumber(T.y()) +
                     ") m is beyond the coordinate limit of +-" + FormatNumber(kMaxCoordinateM) +
                     " m (kMaxCoordinateM)");
  }
}

}  // namespace

std::int64_t OnlineMapper::Cell(double x) const {
  return static_cast<std::int64_t>(std::floor(x / options_.voxel_m));
}

const OnlineMapper::Voxel* OnlineMapper::Find(std::int64_t ix,
                                              std::int64_t iy,
                                              TileCache* cache) const {
  const std::int64_t key = Key(TileOf(ix), TileOf(iy));
  if (!cache->valid || cache->key != key) {
    const auto it = tiles_.find(key);
    cache->key = key;
    cache->tile = it == tiles_.end() ? nullptr : it->second.get();
    cache->valid = true;
  }
  if (cache->tile == nullptr) return nullptr;
  const Voxel& v = cache->tile->cells[InTile(ix, iy)];
  return v.points > 0 ? &v : nullptr;
}

void OnlineMapper::RemoveVoxel(std::int64_t tile_key, Tile* tile, int cell) {
  Voxel& v = tile->cells[cell];
  if (v.is_static) {
    auto& list = tile->static_cells;
    const auto t = std::find(list.begin(), list.end(), static_cast<std::uint16_t>(cell));
    if (t != list.end()) {
      *t = list.back();
      list.pop_back();
    }
    --summary_.static_voxels;
  }
  v = Voxel{};
  --summary_.voxels;
  if (--tile->used == 0) {
    tiles_.erase(tile_key);
    --summary_.tiles;
  }
}

double OnlineMapper::DistanceToStatic(const Eigen::Vector2d& p_map, double max_distance_m) const {
  const double v = options_.voxel_m;
  const auto cx = static_cast<std::int64_t>(std::floor(p_map.x() / v));
  const auto cy = static_cast<std::int64_t>(std::floor(p_map.y() / v));
  const auto reach = static_cast<std::int64_t>(std::ceil(max_distance_m / v));
  double best2 = max_distance_m * max_distance_m;
  bool found = false;
  TileCache cache;
  for (std::int64_t iy = cy - reach; iy <= cy + reach; ++iy) {
    for (std::int64_t ix = cx - reach; ix <= cx + reach; ++ix) {
      const Voxel* voxel = Find(ix, iy, &cache);
      if (voxel == nullptr || !voxel->is_static) continue;
      const double d2 = (Centre(*voxel) - p_map).squaredNorm();
      if (d2 <= best2) {
        best2 = d2;
        found = true;
      }
    }
  }
  return found ? std::sqrt(best2) : std::numeric_limits<double>::infinity();
}

std::vector<Eigen::Vector2d> OnlineMapper::StaticPointsNearPoints(
    const std::vector<Eigen::Vector2d>& points, double reach_m, bool unconfirmed_too) const {
  const double tile_m = kTileCells * options_.voxel_m;
  std::vector<std::int64_t> keys;
  for (const Eigen::Vector2d& p : points) {
    const auto tx0 = static_cast<std::int64_t>(std::floor((p.x() - reach_m) / tile_m));
    const auto tx1 = static_cast<std::int64_t>(std::floor((p.x() + reach_m) / tile_m));
    const auto ty0 = static_cast<std::int64_t>(std::floor((p.y() - reach_m) / tile_m));
    const auto ty1 = static_cast<std::int64_t>(std::floor((p.y() + reach_m) / tile_m));
    for (std::int64_t ty = ty0; ty <= ty1; ++ty) {
      for (std::int64_t tx = tx0; tx <= tx1; ++tx) keys.push_back(Key(tx, ty));
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<Eigen::Vector2d> out;
  for (const std::int64_t key : keys) {
    const auto it = tiles_.find(key);
    if (it == tiles_.end()) continue;
    const Tile& tile = *it->second;
    if (unconfirmed_too) {
      for (const Voxel& v : tile.cells) {
        if (v.points > 0) out.push_back(Centre(v));
      }
    } else {
      for (const std::uint16_t c : tile.static_cells) out.push_back(Centre(tile.cells[c]));
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> OnlineMapper::StaticPoints() const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(summary_.static_voxels);
  for (const auto& [key, tile] : tiles_) {
    for (const std::uint16_t c : tile->static_cells) out.push_back(Centre(tile->cells[c]));
  }
  return out;
}

OnlineMapper::Localization OnlineMapper::Localize(const LaserScan& scan,
                                                  const Pose2& T_base_laser,
                                                  const Pose2& T_map_base_predicted) const {
  ValidateScan(scan, "OnlineMapper::Localize");
  if (!T_base_laser.IsFinite() || !T_map_base_predicted.IsFinite()) {
    throw InputError("OnlineMapper::Localize: non-finite pose (T_base_laser or prediction)");
  }
  CheckWithinLimit(T_map_base_predicted, "OnlineMapper::Localize: the predicted pose");
  Localization out;
  out.T_map_base = T_map_base_predicted;
  const PreprocessedScan points = PreprocessScan(scan, options_.filter);
  const Pose2 T_map_laser_guess = T_map_base_predicted * T_base_laser;
  // The reference: the static points that can shape a field cell the
  // matcher reads, i.e. near a scan point at some pose it evaluates. A scan
  // point at range r moves from its place at the guess by at most the
  // search window (window_m, window_rad * r), the refinement's allowance
  // (2 cells, 2 angular steps) and the covariance's difference steps
  // (sigma, 2 angular steps); the bicubic refinement reads 2 cells around
  // it; a field cell holds the points within ceil(3 sigma / res) + 0.5
  // cells. One cell more for rounding. The rest of the map (behind the
  // laser, beyond walls) only made the matcher's field larger.
  const ScanMatcher::Options& m = options_.matcher;
  double max_range = 0.0;
  for (const auto& p : points.points) max_range = std::max(max_range, p.norm());
  const double field_cells = std::ceil(3.0 * m.sigma_m / m.resolution_m) + 0.5;
  const double reach = m.search_window_m + 2.0 * m.resolution_m + m.sigma_m +
                       (m.search_window_rad + 4.0 * m.angular_step_rad) * max_range +
                       (2.0 + field_cells + 1.0) * m.resolution_m;
  std::vector<Eigen::Vector2d> scan_at_guess;
  scan_at_guess.reserve(points.points.size());
  for (const auto& p : points.points) scan_at_guess.push_back(T_map_laser_guess * p);
  // Bootstrap: until a voxel is static, the voxels inserted so far (the
  // first scans, from the initial pose on) are the reference.
  const bool bootstrap = options_.bootstrap_from_unconfirmed && summary_.static_voxels == 0;
  const std::vector<Eigen::Vector2d> reference =
      StaticPointsNearPoints(scan_at_guess, reach, bootstrap);
  out.reference_points = reference.size();
  out.bootstrap = bootstrap;
  if (reference.size() < static_cast<std::size_t>(options_.matcher.min_points)) {
    out.message = std::string(bootstrap ? "map (bootstrap, unconfirmed voxels)" : "static map") +
                  " has " + std::to_string(reference.size()) +
                  " points within reach, matcher needs " +
                  std::to_string(options_.matcher.min_points);
  } else {
    const ScanMatcher matcher(options_.matcher);
    const ScanMatchSummary m = matcher.Match(reference, points.points, T_map_laser_guess);
    if (!m.ok) {
      out.message = m.message;
    } else if (m.score < options_.min_match_score) {
      std::ostringstream why;
      why << "match score " << m.score << " below min_match_score " << options_.min_match_score;
      out.message = why.str();
      out.score = m.score;
    } else {
      out.matched = true;
      out.score = m.score;
      out.T_map_base = m.T_ref_scan * T_base_laser.inverse();
      // T_map_base = T_map_laser * T_laser_base: the base position is
      // t_laser + R(theta) t_lb, so d/dtheta = R'(theta) t_lb.
      const Eigen::Vector2d t_lb = T_base_laser.inverse().translation();
      const double th = m.T_ref_scan.theta();
      Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
      J(0, 2) = -std::sin(th) * t_lb.x() - std::cos(th) * t_lb.y();
      J(1, 2) = std::cos(th) * t_lb.x() - std::sin(th) * t_lb.y();
      if (m.covariance_from_hessian) {
        out.covariance = J * m.covariance * J.transpose();
      } else {
        const double sm = options_.fallback_match_sigma_m, sr = options_.fallback_match_sigma_rad;
        out.covariance = Eigen::Vector3d(sm * sm, sm * sm, sr * sr).asDiagonal();
      }
      out.covariance(0, 0) += options_.min_match_sigma_m * options_.min_match_sigma_m;
      out.covariance(1, 1) += options_.min_match_sigma_m * options_.min_match_sigma_m;
      out.covariance(2, 2) += options_.min_match_sigma_rad * options_.min_match_sigma_rad;
    }
  }
  const Pose2 T_map_laser = out.T_map_base * T_base_laser;
  out.is_static.assign(scan.ranges_m.size(), 0);
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
    if (!scan.IsReturn(i)) continue;
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d p = T_map_laser * Eigen::Vector2d(scan.ranges_m[i] * std::cos(a),
                                                            scan.ranges_m[i] * std::sin(a));
    if (std::isfinite(DistanceToStatic(p, options_.static_distance_m))) {
      out.is_static[i] = 1;
      ++out.static_beams;
    } else {
      ++out.dynamic_beams;
    }
  }
  return out;
}

void OnlineMapper::CountLocalization(const Localization& l) {
  ++summary_.scans_localized;
  if (l.matched) {
    ++summary_.matched;
  } else {
    ++summary_.match_failed;
  }
}

void OnlineMapper::Insert(const LaserScan& scan,
                          const Pose2& T_base_laser,
                          const Pose2& T_map_base,
                          const std::vector<char>& exclude_beam) {
  ValidateScan(scan, "OnlineMapper::Insert");
  if (!T_base_laser.IsFinite() || !T_map_base.IsFinite()) {
    throw InputError("OnlineMapper::Insert: non-finite pose");
  }
  CheckWithinLimit(T_map_base, "OnlineMapper::Insert: T_map_base");
  if (!exclude_beam.empty() && exclude_beam.size() != scan.ranges_m.size()) {
    throw InputError("OnlineMapper::Insert: exclude_beam has " +
                     std::to_string(exclude_beam.size()) + " entries, the scan " +
                     std::to_string(scan.ranges_m.size()) + " beams");
  }
  const std::uint32_t index = ++scans_inserted_;
  ++summary_.scans_inserted;
  const Pose2 T_map_laser = T_map_base * T_base_laser;
  // Free space first, then the endpoints of this scan.
  if (options_.clear_free_space) ClearFreeSpace(scan, T_map_laser, index);
  AddEndpoints(scan, T_map_laser, exclude_beam, index);
  PromoteStatic(scan.t);
}

// Voxels a beam passes through (up to clear_margin_m before its end) lose
// a hit, and go when they have none: people who walked there, or stood and
// left, do not stay in the map.
void OnlineMapper::ClearFreeSpace(const LaserScan& scan,
                                  const Pose2& T_map_laser,
                                  std::uint32_t index) {
  const double step = options_.voxel_m;
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
    const double r = scan.IsReturn(i) ? scan.ranges_m[i] : scan.range_max_m;
    const double end = std::min(r, options_.filter.max_range_m) - options_.clear_margin_m;
    if (end <= options_.filter.min_range_m) continue;
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d o = T_map_laser.translation();
    const Eigen::Vector2d d = T_map_laser.rotation() * Eigen::Vector2d(std::cos(a), std::sin(a));
    std::int64_t last_ix = std::numeric_limits<std::int64_t>::min(), last_iy = 0;
    std::int64_t tile_key = 0;
    Tile* tile = nullptr;
    bool tile_valid = false;
    for (double s = options_.filter.min_range_m; s < end; s += step) {
      const Eigen::Vector2d q = o + s * d;
      const std::int64_t ix = Cell(q.x()), iy = Cell(q.y());
      if (ix == last_ix && iy == last_iy) continue;
      last_ix = ix;
      last_iy = iy;
      const std::int64_t key = Key(TileOf(ix), TileOf(iy));
      if (!tile_valid || key != tile_key) {
        const auto it = tiles_.find(key);
        tile = it == tiles_.end() ? nullptr : it->second.get();
        tile_key = key;
        tile_valid = true;
      }
      if (tile == nullptr) continue;
      const int cell = InTile(ix, iy);
      Voxel& voxel = tile->cells[cell];
      if (voxel.points == 0 || voxel.last_miss_scan == index) continue;
      voxel.last_miss_scan = index;
      if (--voxel.hits > 0) continue;
      const bool last_in_tile = tile->used == 1;
      RemoveVoxel(tile_key, tile, cell);
      if (last_in_tile) tile = nullptr;  // the tile is gone
      ++summary_.voxels_cleared;
    }
  }
}

void OnlineMapper::AddEndpoints(const LaserScan& scan,
                                const Pose2& T_map_laser,
                                const std::vector<char>& exclude_beam,
                                std::uint32_t index) {
  std::int64_t tile_key = 0;
  Tile* tile = nullptr;
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
    if (!scan.IsReturn(i)) continue;
    const double r = scan.ranges_m[i];
    if (r < options_.filter.min_range_m || r >= options_.filter.max_range_m) continue;
    if (!exclude_beam.empty() && exclude_beam[i] != 0) {
      ++summary_.beams_excluded;
      continue;
    }
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d p = T_map_laser * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
    const std::int64_t ix = Cell(p.x()), iy = Cell(p.y());
    const std::int64_t key = Key(TileOf(ix), TileOf(iy));
    if (tile == nullptr || key != tile_key) {
      const auto it = tiles_.find(key);
      tile = it == tiles_.end() ? nullptr : it->second.get();
      tile_key = key;
    }
    Voxel* voxel = tile == nullptr ? nullptr : &tile->cells[InTile(ix, iy)];
    if (voxel == nullptr || voxel->points == 0) {
      if (summary_.voxels >= options_.max_voxels) {
        ++summary_.voxels_refused;
        continue;
      }
      if (tile == nullptr) {
        tile = tiles_.emplace(key, std::make_unique<Tile>()).first->second.get();
        ++summary_.tiles;
      }
      voxel = &tile->cells[InTile(ix, iy)];
      ++tile->used;
      ++summary_.voxels;
    }
    voxel->sum += p;
    ++voxel->points;
    if (voxel->last_scan != index) {
      if (voxel->hits == 0) voxel->first_t = scan.t;
      voxel->last_scan = index;
      ++voxel->hits;
      if (voxel->hits == options_.min_hits && !voxel->is_static) {
        pending_.emplace(voxel->first_t, std::make_pair(ix, iy));
      }
    }
  }
}

// Voxels with min_hits hits become static once min_static_span_s has
// passed since their first hit.
void OnlineMapper::PromoteStatic(double t) {
  while (!pending_.empty() && t - pending_.begin()->first >= options_.min_static_span_s) {
    const auto [ix, iy] = pending_.begin()->second;
    pending_.erase(pending_.begin());
    const std::int64_t key = Key(TileOf(ix), TileOf(iy));
    const auto it = tiles_.find(key);
    if (it == tiles_.end()) continue;  // cleared meanwhile
    const int cell = InTile(ix, iy);
    Voxel& voxel = it->second->cells[cell];
    if (voxel.points == 0 || voxel.is_static || voxel.hits < options_.min_hits) {
      continue;  // cleared meanwhile (it is pending again when hit enough)
    }
    voxel.is_static = true;
    it->second->static_cells.push_back(static_cast<std::uint16_t>(cell));
    ++summary_.static_voxels;
  }
}

}  // namespace bcm::estimation
