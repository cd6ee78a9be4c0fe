// The online static map and scan-to-map localisation of SLAMMOT: each scan
// is localised against the static map built so far (ScanMatcher, from a
// prediction), its beams are split into static (within static_distance_m of
// the map) and dynamic (candidates for people), and after the smoother has
// placed the scan it is inserted into the map without the beams the caller
// marks as people. The map is a voxel set in the map frame; a voxel counts as
// static once min_hits scans have hit it, so people walking through leave no
// trace, and people standing still stay out because the caller excludes the
// beams on tracked people. Memory is bounded by the mapped area (max_voxels):
// voxels are kept in dense tiles of 32 x 32, a tile allocated when its first
// voxel is hit and freed when its last is cleared.
//
//   OnlineMapper mapper;
//   auto loc = mapper.Localize(scan, T_base_laser, T_map_base_predicted);
//   // ... people from the dynamic beams, smoothing ...
//   mapper.Insert(scan, T_base_laser, T_map_base_smoothed, person_beams);
//
// Paper Eq. (14), the static half: p(z^m_t | R_t, M) becomes an absolute
// pose observation of the current robot pose against the map M.
#ifndef BCM_ESTIMATION_SLAM_ONLINE_MAPPER_H_
#define BCM_ESTIMATION_SLAM_ONLINE_MAPPER_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/scan_matcher.h"

namespace bcm::estimation {

class OnlineMapper {
 public:
  struct Options {
    ScanFilterOptions filter;  // of the points matched against the map
    // Matching from a prediction one scan old: a narrow window.
    ScanMatcher::Options matcher = [] {
      ScanMatcher::Options m;
      m.resolution_m = 0.1;
      m.sigma_m = 0.1;
      m.search_window_m = 0.1;
      m.search_window_rad = 0.05;
      m.angular_step_rad = 0.01;
      return m;
    }();
    // Voxel edge of the static map (m). > 0.
    double voxel_m = 0.05;
    // A voxel is static once min_hits scans have hit it and
    // min_static_span_s (s) has passed since the first: a walking person's
    // foot stands still for about half a second per step, structure stays
    // (and structure seen at a grazing angle is hit by few scans). >= 1; >= 0.
    int min_hits = 2;
    double min_static_span_s = 1.0;
    // A return within this distance of a static voxel is static (m). > 0.
    double static_distance_m = 0.12;
    // Until the first voxel is static (the first min_static_span_s of a
    // run), match against every voxel inserted so far: the first scans,
    // placed from the initial pose, anchor the map. Without it the scans of
    // that time are placed by odometry alone and its heading error (0.11
    // rad after one turn of 0.8 rad in one simulated run) stays in the map.
    // For a start in an empty place (the tour guide sets it); off by
    // default: among walkers the first scans' voxels are partly people, and
    // on the crowd sequences it cost 0.005 MOTA and 0.009 IDF1 on average
    // (docs/slammot.md).
    bool bootstrap_from_unconfirmed = false;
    // Mean field score to accept a match (in [0, 1]).
    double min_match_score = 0.35;
    // Floor of the match covariance's standard deviations (m, rad): the
    // matcher's Laplace covariance is optimistic. > 0.
    double min_match_sigma_m = 0.02;
    double min_match_sigma_rad = 0.005;
    // The match covariance's standard deviations (m, rad) when the
    // matcher's Hessian is not positive definite
    // (ScanMatchSummary::covariance_from_hessian false: its Laplace
    // covariance then has a direction at the matcher's 1e6 m^2 cap, which
    // took the map out of that direction of the robot pose). As
    // LaserSlam's match_sigma_*. > 0. 552 of 590 matches of a 60 s
    // exhibition log had such a direction; on the crowd sequences these
    // sigmas took the robot ATE from 0.0286 to 0.0204 m (15 logs,
    // docs/slammot.md).
    double fallback_match_sigma_m = 0.03;
    double fallback_match_sigma_rad = 0.01;
    // Free-space clearing: a voxel a beam passes through, farther than
    // clear_margin_m (m, >= 0) before the beam's end, loses a hit and is
    // removed at none.
    bool clear_free_space = true;
    double clear_margin_m = 0.15;
    // Static-map size bound; beyond it new voxels are refused (counted). >= 1.
    std::size_t max_voxels = 4'000'000;
    bool IsValid(std::string* why) const;
  };

  struct Summary {
    std::size_t scans_localized = 0;
    std::size_t matched = 0;
    std::size_t match_failed = 0;  // too few points, or score below min_match_score
    std::size_t scans_inserted = 0;
    std::size_t beams_excluded = 0;  // marked as people by the caller
    std::size_t voxels = 0;          // all voxels hit at least once
    std::size_t static_voxels = 0;   // hit by at least min_hits scans
    std::size_t voxels_refused = 0;  // beyond max_voxels
    std::size_t voxels_cleared = 0;  // removed by free space
    std::size_t tiles = 0;           // storage tiles allocated (32 x 32 voxels each)
    std::string BriefReport() const;
  };

  struct Localization {
    bool matched = false;  // false: the prediction is all there is (no or too small a map)
    Pose2 T_map_base;      // the matched pose (or the prediction)
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 1e6;  // of (x, y, theta)
    double score = 0.0;
    std::string message;  // why not matched
    // Per beam: 1 if its return lies within static_distance_m of the static
    // map at the matched pose, else 0 (no-return beams: 0).
    std::vector<char> is_static;
    std::size_t static_beams = 0;
    std::size_t dynamic_beams = 0;
    // Static points given to the matcher: those near the scan's points at
    // the prediction (all a searched pose can reach, see Localize).
    std::size_t reference_points = 0;
    // True when matched against unconfirmed voxels (bootstrap_from_unconfirmed).
    bool bootstrap = false;
  };

  OnlineMapper();
  // std::invalid_argument if the options are invalid.
  explicit OnlineMapper(const Options& options);

  // Localises `scan` (laser mounted at T_base_laser) from the prediction.
  // The matcher gets only the static points near the scan's points at the
  // prediction (within the reach of every pose it evaluates, so the result
  // is that of matching against the whole map up to the field's sampling):
  // the cost follows the scan, not the size of the map. InputError for an
  // invalid scan or a non-finite pose; the map is not changed (const).
  Localization Localize(const LaserScan& scan,
                        const Pose2& T_base_laser,
                        const Pose2& T_map_base_predicted) const;
  // Counts one localisation in the summary (Localize is const).
  void CountLocalization(const Localization& l);

  // Adds the returns of `scan` at T_map_base, except beams with
  // exclude_beam[i] != 0 (empty: none excluded; otherwise one entry per
  // beam, InputError if not).
  void Insert(const LaserScan& scan,
              const Pose2& T_base_laser,
              const Pose2& T_map_base,
              const std::vector<char>& exclude_beam = {});

  // Distance from p_map to the nearest static voxel centre, if one is within
  // max_distance_m (<= 4 voxels is fast), else +infinity.
  double DistanceToStatic(const Eigen::Vector2d& p_map, double max_distance_m) const;
  // The static voxels' centres (map frame).
  std::vector<Eigen::Vector2d> StaticPoints() const;
  bool empty() const { return summary_.static_voxels == 0; }

  const Options& options() const { return options_; }
  const Summary& summary() const { return summary_; }

 private:
  struct Voxel {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();  // of the points inserted
    int points = 0;                                 // 0: the cell holds no voxel
    int hits = 0;                                   // scans that hit it
    std::uint32_t last_scan = 0;                    // 1-based index of the last scan that hit it
    double first_t = 0.0;                           // time of the first scan that hit it
    std::uint32_t last_miss_scan = 0;               // the last scan whose beam passed through it
    bool is_static = false;
  };
  // The map is stored in square tiles of kTileCells x kTileCells voxels, a
  // dense array each, found by a hash of the tile index: a ray or a
  // neighbourhood visits one tile for many voxels, and memory follows the
  // area seen (a tile goes when its last voxel is cleared).
  static constexpr int kTileBits = 5;
  static constexpr int kTileCells = 1 << kTileBits;  // 32 voxels a side
  struct Tile {
    Voxel cells[kTileCells * kTileCells];
    int used = 0;                             // cells holding a voxel
    std::vector<std::uint16_t> static_cells;  // indices of the static ones
  };
  // The two indices packed into one key (unsigned shift: defined for
  // negative indices).
  static std::int64_t Key(std::int64_t ix, std::int64_t iy) {
    return static_cast<std::int64_t>((static_cast<std::uint64_t>(ix) << 32) ^
                                     (static_cast<std::uint64_t>(iy) & 0xffffffffu));
  }
  // Voxel index of a coordinate, and the tile / in-tile index of a voxel.
  std::int64_t Cell(double x) const;
  static std::int64_t TileOf(std::int64_t i) { return i >> kTileBits; }  // floor division
  static int InTile(std::int64_t ix, std::int64_t iy) {
    return static_cast<int>(((iy & (kTileCells - 1)) << kTileBits) | (ix & (kTileCells - 1)));
  }
  // The voxel at cell (ix, iy) if the cell holds one (cache: the last tile
  // looked up, reused while the cells stay in it).
  struct TileCache {
    std::int64_t key = 0;
    const Tile* tile = nullptr;
    bool valid = false;
  };
  const Voxel* Find(std::int64_t ix, std::int64_t iy, TileCache* cache) const;
  Eigen::Vector2d Centre(const Voxel& v) const { return v.sum / v.points; }
  void RemoveVoxel(std::int64_t tile_key, Tile* tile, int cell);
  // The stages of Insert, for the scan with 1-based index `index`: voxels
  // the beams pass through lose a hit; the endpoints (but the excluded
  // beams) are added; pending voxels old enough at time t become static.
  void ClearFreeSpace(const LaserScan& scan, const Pose2& T_map_laser, std::uint32_t index);
  void AddEndpoints(const LaserScan& scan,
                    const Pose2& T_map_laser,
                    const std::vector<char>& exclude_beam,
                    std::uint32_t index);
  void PromoteStatic(double t);
  // Static voxel centres of the tiles that hold a cell within reach_m of one
  // of the points (map frame): a superset of the static points within reach_m.
  // With unconfirmed_too, every voxel's centre (static or not).
  std::vector<Eigen::Vector2d> StaticPointsNearPoints(const std::vector<Eigen::Vector2d>& points,
                                                      double reach_m,
                                                      bool unconfirmed_too = false) const;

  Options options_;
  std::unordered_map<std::int64_t, std::unique_ptr<Tile>> tiles_;
  std::multimap<double, std::pair<std::int64_t, std::int64_t>> pending_;  // first_t -> (ix, iy)
                                                                          // with min_hits
  std::uint32_t scans_inserted_ = 0;
  Summary summary_;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_ONLINE_MAPPER_H_
