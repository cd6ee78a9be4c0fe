#include "bcm/estimation/online_mapper.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"

namespace bcm::estimation {

bool OnlineMapper::Options::IsValid(std::string* why) const {
  std::ostringstream out;
  std::string sub;
  if (!filter.IsValid(&sub)) {
    out << "filter: " << sub;
  } else if (!matcher.IsValid(&sub)) {
    out << "matcher: " << sub;
  } else if (!(voxel_m > 0.0) || !std::isfinite(voxel_m)) {
    out << "voxel_m " << voxel_m << " must be finite and > 0";
  } else if (min_hits < 1) {
    out << "min_hits " << min_hits << " must be >= 1";
  } else if (!(min_static_span_s >= 0.0) || !std::isfinite(min_static_span_s)) {
    out << "min_static_span_s " << min_static_span_s << " must be finite and >= 0";
  } else if (!(static_distance_m > 0.0) || !std::isfinite(static_distance_m)) {
    out << "static_distance_m " << static_distance_m << " must be finite and > 0";
  } else if (!(min_match_score >= 0.0 && min_match_score <= 1.0)) {
    out << "min_match_score " << min_match_score << " must be in [0, 1]";
  } else if (!(min_match_sigma_m > 0.0) || !std::isfinite(min_match_sigma_m)) {
    out << "min_match_sigma_m " << min_match_sigma_m << " must be finite and > 0";
  } else if (!(min_match_sigma_rad > 0.0) || !std::isfinite(min_match_sigma_rad)) {
    out << "min_match_sigma_rad " << min_match_sigma_rad << " must be finite and > 0";
  } else if (!(clear_margin_m >= 0.0) || !std::isfinite(clear_margin_m)) {
    out << "clear_margin_m " << clear_margin_m << " must be finite and >= 0";
  } else if (max_voxels < 1) {
    out << "max_voxels must be >= 1";
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

std::string OnlineMapper::Summary::BriefReport() const {
  std::ostringstream out;
  out << "OnlineMapper: " << scans_localized << " scans localised (" << matched << " matched, "
      << match_failed << " not), " << scans_inserted << " inserted, " << beams_excluded
      << " beams excluded as people, " << static_voxels << " static of " << voxels << " voxels, "
      << voxels_cleared << " cleared by free space";
  if (voxels_refused > 0) out << ", " << voxels_refused << " voxels refused (max_voxels)";
  return out.str();
}

OnlineMapper::OnlineMapper() : OnlineMapper(Options()) {}

OnlineMapper::OnlineMapper(const Options& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("OnlineMapper::Options: " + why);
  tile_m_ = std::max(2.0, 8.0 * options_.voxel_m);
}

std::int64_t OnlineMapper::KeyOf(const Eigen::Vector2d& p) const {
  return Key(static_cast<std::int64_t>(std::floor(p.x() / options_.voxel_m)),
             static_cast<std::int64_t>(std::floor(p.y() / options_.voxel_m)));
}

double OnlineMapper::DistanceToStatic(const Eigen::Vector2d& p_map, double max_distance_m) const {
  const double v = options_.voxel_m;
  const auto cx = static_cast<std::int64_t>(std::floor(p_map.x() / v));
  const auto cy = static_cast<std::int64_t>(std::floor(p_map.y() / v));
  const auto reach = static_cast<std::int64_t>(std::ceil(max_distance_m / v));
  double best2 = max_distance_m * max_distance_m;
  bool found = false;
  for (std::int64_t iy = cy - reach; iy <= cy + reach; ++iy) {
    for (std::int64_t ix = cx - reach; ix <= cx + reach; ++ix) {
      const auto it = voxels_.find(Key(ix, iy));
      if (it == voxels_.end() || !it->second.is_static) continue;
      const Eigen::Vector2d c = it->second.sum / it->second.points;
      const double d2 = (c - p_map).squaredNorm();
      if (d2 <= best2) {
        best2 = d2;
        found = true;
      }
    }
  }
  return found ? std::sqrt(best2) : std::numeric_limits<double>::infinity();
}

std::vector<Eigen::Vector2d> OnlineMapper::StaticPointsNear(const Eigen::Vector2d& center,
                                                            double radius) const {
  std::vector<Eigen::Vector2d> out;
  const auto tx0 = static_cast<std::int64_t>(std::floor((center.x() - radius) / tile_m_));
  const auto tx1 = static_cast<std::int64_t>(std::floor((center.x() + radius) / tile_m_));
  const auto ty0 = static_cast<std::int64_t>(std::floor((center.y() - radius) / tile_m_));
  const auto ty1 = static_cast<std::int64_t>(std::floor((center.y() + radius) / tile_m_));
  const double r2 = radius * radius;
  for (std::int64_t ty = ty0; ty <= ty1; ++ty) {
    for (std::int64_t tx = tx0; tx <= tx1; ++tx) {
      const auto tile = tiles_.find(Key(tx, ty));
      if (tile == tiles_.end()) continue;
      for (const std::int64_t key : tile->second) {
        const Voxel& voxel = voxels_.at(key);
        const Eigen::Vector2d c = voxel.sum / voxel.points;
        if ((c - center).squaredNorm() <= r2) out.push_back(c);
      }
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> OnlineMapper::StaticPoints() const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(summary_.static_voxels);
  for (const auto& [key, tile] : tiles_) {
    for (const std::int64_t k : tile) {
      const Voxel& voxel = voxels_.at(k);
      out.push_back(voxel.sum / voxel.points);
    }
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
  Localization out;
  out.T_map_base = T_map_base_predicted;
  const PreprocessedScan points = PreprocessScan(scan, options_.filter);
  double reach = 0.0;
  for (const auto& p : points.points) reach = std::max(reach, p.norm());
  reach += options_.matcher.search_window_m + 1.0;
  const Pose2 T_map_laser_guess = T_map_base_predicted * T_base_laser;
  const std::vector<Eigen::Vector2d> reference =
      StaticPointsNear(T_map_laser_guess.translation(), reach);
  if (reference.size() < static_cast<std::size_t>(options_.matcher.min_points)) {
    out.message = "static map has " + std::to_string(reference.size()) +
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
      out.covariance = J * m.covariance * J.transpose();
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
  if (!exclude_beam.empty() && exclude_beam.size() != scan.ranges_m.size()) {
    throw InputError("OnlineMapper::Insert: exclude_beam has " +
                     std::to_string(exclude_beam.size()) + " entries, the scan " +
                     std::to_string(scan.ranges_m.size()) + " beams");
  }
  const std::uint32_t index = ++scans_inserted_;
  ++summary_.scans_inserted;
  const Pose2 T_map_laser = T_map_base * T_base_laser;
  // Free space first: voxels a beam passes through (up to clear_margin_m
  // before its end) lose a hit, and go when they have none: people who
  // walked there, or stood and left, do not stay in the map.
  if (options_.clear_free_space) {
    const double step = options_.voxel_m;
    for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
      const double r = scan.IsReturn(i) ? scan.ranges_m[i] : scan.range_max_m;
      const double end = std::min(r, options_.filter.max_range_m) - options_.clear_margin_m;
      if (end <= options_.filter.min_range_m) continue;
      const double a = scan.BeamAngle(i);
      const Eigen::Vector2d o = T_map_laser.translation();
      const Eigen::Vector2d d = T_map_laser.rotation() * Eigen::Vector2d(std::cos(a), std::sin(a));
      std::int64_t last_key = std::numeric_limits<std::int64_t>::min();
      for (double s = options_.filter.min_range_m; s < end; s += step) {
        const std::int64_t key = KeyOf(o + s * d);
        if (key == last_key) continue;
        last_key = key;
        const auto it = voxels_.find(key);
        if (it == voxels_.end() || it->second.last_miss_scan == index) continue;
        it->second.last_miss_scan = index;
        if (--it->second.hits > 0) continue;
        if (it->second.is_static) {
          const Eigen::Vector2d c = it->second.sum / it->second.points;
          auto& tile = tiles_[Key(static_cast<std::int64_t>(std::floor(c.x() / tile_m_)),
                                  static_cast<std::int64_t>(std::floor(c.y() / tile_m_)))];
          const auto t = std::find(tile.begin(), tile.end(), key);
          if (t != tile.end()) {
            *t = tile.back();
            tile.pop_back();
          }
          --summary_.static_voxels;
        }
        voxels_.erase(it);
        --summary_.voxels;
        ++summary_.voxels_cleared;
      }
    }
  }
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
    const std::int64_t key = KeyOf(p);
    auto it = voxels_.find(key);
    if (it == voxels_.end()) {
      if (voxels_.size() >= options_.max_voxels) {
        ++summary_.voxels_refused;
        continue;
      }
      it = voxels_.emplace(key, Voxel{}).first;
      ++summary_.voxels;
    }
    Voxel& voxel = it->second;
    voxel.sum += p;
    ++voxel.points;
    if (voxel.last_scan != index) {
      if (voxel.hits == 0) voxel.first_t = scan.t;
      voxel.last_scan = index;
      ++voxel.hits;
      if (voxel.hits == options_.min_hits && !voxel.is_static) pending_.emplace(voxel.first_t, key);
    }
  }
  // Voxels with min_hits hits become static once min_static_span_s has
  // passed since their first hit.
  while (!pending_.empty() && scan.t - pending_.begin()->first >= options_.min_static_span_s) {
    const std::int64_t key = pending_.begin()->second;
    pending_.erase(pending_.begin());
    const auto it = voxels_.find(key);
    if (it == voxels_.end() || it->second.is_static || it->second.hits < options_.min_hits) {
      continue;  // cleared meanwhile (it is pending again when hit enough)
    }
    Voxel& voxel = it->second;
    voxel.is_static = true;
    const Eigen::Vector2d c = voxel.sum / voxel.points;
    const auto tx = static_cast<std::int64_t>(std::floor(c.x() / tile_m_));
    const auto ty = static_cast<std::int64_t>(std::floor(c.y() / tile_m_));
    tiles_[Key(tx, ty)].push_back(key);
    ++summary_.static_voxels;
  }
}

}  // namespace bcm::estimation
