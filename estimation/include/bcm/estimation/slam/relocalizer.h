// Global relocalisation and tracking in a saved laser map (slam_map.h): where
// is the robot, with no initial pose, given one scan? And, once known, where
// is it now, without changing the map? It sits after a SLAM run (the map it
// saved) and before anything that needs the robot's pose in that map.
//
// Method (Cartographer's fast correlative scan matcher, Hess et al. 2016,
// "Real-time loop closure in 2D LIDAR SLAM", Sec. V.C, on a likelihood field):
//  1. Once, in the constructor: every keyframe scan, preprocessed
//     (PreprocessScan), at its pose gives the map's points; from them two
//     likelihood fields exp(-d^2 / 2 sigma^2) (d the distance to the nearest
//     map point): a search field (Options::search_resolution_m) and a fine
//     field (Options::resolution_m). From the search field, the
//     branch-and-bound stack: level k holds, for each cell, the maximum of
//     the field over the 2^k x 2^k cells from it (k = 0 .. depth), so the
//     mean over the scan points of level k is an upper bound of the score of
//     every translation of a 2^k x 2^k block.
//  2. Relocalize: every angle of the full turn, at the step at which the
//     scan's farthest point moves by one search cell (acos(1 - r^2 / 2 d^2),
//     as Cartographer), times every translation whose origin lies in the
//     map's box, searched best-first: the blocks with the highest bound are
//     split into four first, and the first single pose taken from the queue
//     is the global optimum of the grid. The search goes on, skipping the
//     poses near that optimum (within min_separation_m and
//     min_separation_rad), for the best pose elsewhere, and so on
//     (Options::peaks). Each peak is refined on the fine field: a
//     correlative search in a narrow window and the Ceres refinement of the
//     scan matcher (scan_matcher.h, stages 1 and 2), and checked against
//     the map's free space (an occupancy grid of the keyframe scans): the
//     fraction of the scan's beams that pass through a cell the map saw
//     occupied, and of its points that end where the map's rays saw free
//     space, are subtracted from the mean field value (the verified score,
//     RelocalizationPeak). The best verified peak is the answer; it is
//     refused if it scores below min_score or the next scores within
//     ambiguity_ratio of it (ambiguous).
//     (The branch and bound is shared with the laser-only keyframe search
//     of OnlineLaserSlam: estimation/src/slam/branch_and_bound.h.)
//  3. Track: the same fine correlative search and refinement in a window
//     around a guess (the scan matcher against the map, which stays as it is).
//
//   const SlamMap map = LoadSlamMap("intel.bcmslam");
//   const Relocalizer relocalizer(map);  // builds the fields once
//   const RelocalizationResult r = relocalizer.Relocalize(scan);
//   if (r.ok) {
//     Pose2 T_world_scan = r.T_world_scan;
//     LocalizationResult next = relocalizer.Track(next_scan, T_world_scan * odometry_step);
//   } else {
//     std::cerr << r.reason;  // wrong laser, too few points, low score, ambiguous
//   }
//
// Measured (docs/slam.md, "Saved maps and relocalisation"): Intel map, 100
// scans each against the map without it and its 5 neighbours on each side:
// 94 % within 0.1 m / 2 deg of the SLAM pose (seed 1; seeds 2 and 3: 96 %
// and 94 %; with LaserSlam's 5-keyframe loop submap of before, whose map
// was 0.1-0.2 m off in one stretch, 90, 95 and 92 %), 5 % refused, 1 %
// accepted wrong; 99 % of ACES and 100 % of Infinite Corridor scans
// refused; 0.35 s per relocalisation on the loaded 2-core machine (with the
// map of before). Most misses are places that the map without the scan's
// own pass hardly has, and twin rooms. On the sparser ACES map 58 % are
// localised (37 % without the free-space check; most refusals: repeated
// corridors, unmapped surroundings), its other buildings still refused
// (Intel 97 %, Infinite Corridor 95 %).
#ifndef BCM_ESTIMATION_SLAM_RELOCALIZER_H_
#define BCM_ESTIMATION_SLAM_RELOCALIZER_H_

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/scan_matcher.h"
#include "bcm/estimation/slam/slam_map.h"

namespace bcm::estimation {

// One refined peak of Relocalize's search (RelocalizationResult::peaks).
struct RelocalizationPeak {
  Pose2 T_world_scan;         // after the refinement
  double search_score = 0.0;  // mean search-field value at the grid pose
  double score = 0.0;         // mean fine-field value at T_world_scan, in [0, 1]
  // The free-space check at T_world_scan against the map's occupancy grid
  // (Options::free_space_*), fractions of the scan points in [0, 1]:
  // see_through, the beams that cross a cell the map saw occupied before
  // free_space_margin_m of their end (the scan sees through a wall of the
  // map); unexpected, the points ending in a cell that the map saw free, with
  // its 8 neighbours (the scan sees an obstacle where the map's rays passed).
  double see_through = 0.0;
  double unexpected = 0.0;
  // score - see_through_weight * see_through - unexpected_weight *
  // unexpected, at least 0: what the peaks are ranked and compared by.
  double verified = 0.0;
};

struct RelocalizationResult {
  bool ok = false;     // a pose was found; false: `reason` says why, T_world_scan is unset
  Pose2 T_world_scan;  // the scan's pose in the map (only when ok)
  // The verified score of the answer (RelocalizationPeak::verified: the
  // mean fine-field value of the scan points at T_world_scan less the
  // free-space fractions), in [0, 1] (0 when refused before the search).
  double score = 0.0;
  // The second peak: of the search's peaks (Options::peaks: the optimum,
  // then the best pose farther than min_separation_m or turned more than
  // min_separation_rad from every earlier peak, ...), all refined and
  // verified, the second best; its verified score, or 0 when the search
  // found no other peak above second_peak_floor_ratio times the optimum.
  double second_score = 0.0;
  // Mean search-field value at the answer's grid pose, and at the second
  // peak's (with no second peak, the bound the search stopped at), in [0, 1].
  double search_score = 0.0;
  double second_search_score = 0.0;
  // How much better the pose fits than any other place of the map, in
  // [0, 1]: (1 - rho) / (1 - f), clamped, with rho = second_score / score
  // (f when no second peak was found) and f =
  // Options::second_peak_floor_ratio. 1: no other place scores even f times
  // the best; 0: one scores as well. An accepted result has confidence >=
  // (1 - ambiguity_ratio) / (1 - f). 0 when refused.
  double confidence = 0.0;
  std::string reason;                 // why refused, or "localised"
  std::size_t points = 0;             // scan points used (after PreprocessScan)
  std::size_t candidates_scored = 0;  // search nodes scored, every level
  // Every refined peak, in the search's order (the grid optimum first);
  // empty when refused before the search or when no pose reached
  // min_search_score.
  std::vector<RelocalizationPeak> peaks;
  std::string BriefReport() const;
};

struct LocalizationResult {
  bool ok = false;     // false: `reason` says why
  Pose2 T_world_scan;  // the scan's pose in the map (only when ok)
  double score = 0.0;  // mean fine-field value at T_world_scan, in [0, 1]
  std::string reason;  // why refused, or "tracked"
  std::size_t points = 0;
  std::size_t candidates_scored = 0;  // poses scored by the correlative search
  std::string BriefReport() const;
};

class Relocalizer {
 public:
  struct Options {
    // Preprocessing of the map's keyframe scans and of every query scan.
    ScanFilterOptions filter;
    // The branch-and-bound search field: cell (m, > 0), field width sigma
    // (m, > 0), and the voxel the query points are thinned to for the search
    // (m, >= 0, 0 = no further thinning).
    double search_resolution_m = 0.1;
    double search_sigma_m = 0.1;
    double search_voxel_m = 0.1;
    // Levels of the branch-and-bound stack above the field: the top blocks
    // are 2^depth cells wide. In [1, 12].
    int branch_and_bound_depth = 6;
    // The search's angular step is the one at which a point at this range
    // moves by one search cell, or at the scan's farthest point if nearer
    // (m, >= 0; 0 = always the farthest point, as Cartographer).
    double angular_step_range_m = 0.0;
    // The fine field of the refinement and of Track: cell and sigma (m, > 0).
    double resolution_m = 0.05;
    double sigma_m = 0.05;
    // Refinement of the search optimum: a correlative search on the fine
    // field in this window (m >= 0, rad in [0, pi]), then the Ceres
    // refinement. The angular step (rad, > 0) of that search and of Track's.
    double refine_window_m = 0.2;
    double refine_window_rad = 0.05;
    double fine_angular_step_rad = 0.005;
    // Track's window around the guess (m >= 0, rad in [0, pi]).
    double track_window_m = 0.5;
    double track_window_rad = 0.35;
    // A scan with fewer points than this after preprocessing is refused. >= 3.
    int min_points = 20;
    // Relocalize refuses a scan when no pose reaches min_search_score in the
    // search field (the search drops every block whose bound is below it,
    // as Cartographer's min_score), or when its best verified score
    // (RelocalizationPeak::verified) is below min_score; Track when its
    // score (the mean fine-field value) is below track_min_score. In [0, 1].
    double min_search_score = 0.7;
    double min_score = 0.6;
    double track_min_score = 0.5;
    // Relocalize refuses when the second peak (RelocalizationResult),
    // farther than min_separation_m (> 0) or turned by more than
    // min_separation_rad (in (0, pi]) from the optimum, has a verified score
    // at least ambiguity_ratio times the best's. In (0, 1].
    double min_separation_m = 1.0;
    double min_separation_rad = 0.35;
    double ambiguity_ratio = 0.9;
    // Peaks the search collects (the optimum, then the best pose away from
    // every earlier one, ...), all refined and verified; the best verified
    // is the answer and the next the second peak. >= 2.
    int peaks = 6;
    // The free-space check of every refined peak (RelocalizationPeak): the
    // map's occupancy grid (OccupancyGrid, every keyframe scan at its pose,
    // returns up to filter.max_range_m) has cells of free_space_resolution_m
    // (m, > 0); the last free_space_margin_m (m, >= 0) of each beam is not
    // checked for an occupied cell (a beam that grazes a wall runs along its
    // cells before it ends on it). The weights (>= 0; 0 and 0: the mean field
    // value alone, as without the check) turn the two fractions into
    // RelocalizationPeak::verified; 1 and 1: a point that contradicts the
    // map's free space counts against the pose as much as a point on the
    // map counts for it.
    double free_space_resolution_m = 0.05;
    double free_space_margin_m = 0.4;
    double see_through_weight = 1.0;
    double unexpected_weight = 1.0;
    // The search for the second peak stops at this fraction of the
    // optimum's score (f in RelocalizationResult::confidence): below it the
    // second peak cannot make the result ambiguous, and the nodes the search
    // would still split grow fast as it falls. In [0, ambiguity_ratio).
    double second_peak_floor_ratio = 0.85;

    bool IsValid(std::string* why) const;
  };

  struct Summary {
    std::size_t keyframes = 0;
    std::size_t map_points = 0;               // after preprocessing, every keyframe
    int search_width = 0, search_height = 0;  // search field cells
    int fine_width = 0, fine_height = 0;      // fine field cells
    int levels = 0;                           // branch-and-bound levels (depth + 1)
    std::string BriefReport() const;
  };

  // Throws std::invalid_argument for invalid options, InputError for an
  // invalid map (ValidateSlamMap) or one whose scans leave no point after
  // preprocessing. Keeps the map's sensor (for CheckScanFitsMap), not its scans.
  explicit Relocalizer(const SlamMap& map);
  Relocalizer(const SlamMap& map, Options options);
  ~Relocalizer();
  Relocalizer(Relocalizer&&) noexcept;
  Relocalizer& operator=(Relocalizer&&) noexcept;
  Relocalizer(const Relocalizer&) = delete;
  Relocalizer& operator=(const Relocalizer&) = delete;

  // The scan's pose in the map with no initial guess (method above). Refuses
  // (ok false, reason says why) a scan that does not fit the map's laser
  // (CheckScanFitsMap) or is invalid (ValidateScan), one with fewer than
  // min_points points, a best verified score below min_score, and an ambiguous
  // optimum (a second peak within ambiguity_ratio).
  RelocalizationResult Relocalize(const LaserScan& scan) const;

  // The scan's pose near T_world_scan_guess (window Options::track_*), the
  // map unchanged. Refuses like Relocalize a scan of another laser, too few
  // points or a score below track_min_score. Throws InputError for a
  // non-finite guess.
  LocalizationResult Track(const LaserScan& scan, const Pose2& T_world_scan_guess) const;
  // The same in the window +-window_m, +-window_rad (InputError for a
  // negative or non-finite window, or an angle above pi).
  LocalizationResult Track(const LaserScan& scan,
                           const Pose2& T_world_scan_guess,
                           double window_m,
                           double window_rad) const;

  const Options& options() const;
  const Summary& summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_RELOCALIZER_H_
