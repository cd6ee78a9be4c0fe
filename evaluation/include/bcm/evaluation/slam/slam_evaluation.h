// The Kuemmerle et al. 2009 relations metric ("On measuring the accuracy of
// SLAM algorithms", Autonomous Robots 27(4)): the error of an estimated
// trajectory on a set of ground-truth relative poses. It sits at the end of
// the SLAM pipeline (`bcm eval slam`, the benchmark): after a SLAM run gives
// one pose per scan, the relations read by relations_reader.h and matched to
// the scans are scored here.
//
//   RelationMatching m = MatchRelationsToScans(file.relations, scan_times);
//   RelationsScore s = ScoreRelations(file.relations, m.matched, T_world_scan);
//   std::cout << s.BriefReport();  // "97 relations: 0.031 +- 0.02 m, 0.5 +- 0.4 deg"
//
// For a relation (i, j) with true relative pose D* = T_i_j (pose j in the
// frame of pose i) and estimate D = T_world_i^-1 T_world_j, the error is
//   E = D*^-1 D   (Kuemmerle's D (-) D*, the estimate seen from the truth)
// with translational error |E.t| (m) and rotational error |E.theta| (rad,
// wrapped to (-pi, pi], reported in degrees). The score is the mean and the
// standard deviation (population: divided by n) of each over the relations,
// the absolute errors the paper's tables report.
#ifndef BCM_EVALUATION_SLAM_SLAM_EVALUATION_H_
#define BCM_EVALUATION_SLAM_SLAM_EVALUATION_H_

#include <cstddef>
#include <string>
#include <vector>

#include "bcm/estimation/pose2.h"
#include "bcm/evaluation/datasets/relations_reader.h"

namespace bcm::evaluation {

struct RelationsScore {
  std::size_t n = 0;
  double trans_mean_m = 0.0;
  double trans_std_m = 0.0;
  double rot_mean_deg = 0.0;
  double rot_std_deg = 0.0;
  // Per relation, in the order of the matches.
  std::vector<double> trans_error_m;
  std::vector<double> rot_error_deg;
  // "97 relations: trans 0.0310 +- 0.0260 m, rot 0.500 +- 0.400 deg".
  std::string BriefReport() const;
};

// Scores T_world_scan (one pose per scan, indexed as the matches' scan1 and
// scan2) on the matched relations. No match gives n = 0 and zeros. Throws
// InputError, before computing anything, for a match whose relation or scan
// index is out of range or a non-finite pose used by a match.
RelationsScore ScoreRelations(const std::vector<Relation>& relations,
                              const std::vector<RelationMatch>& matches,
                              const std::vector<estimation::Pose2>& T_world_scan);

// Relations sampled from a reference trajectory, for logs that come with a
// corrected trajectory instead of a relations file (the Radish logs: their
// FLASER x y theta; reading them is right here, for scoring only). For each
// distance d in distances_m and each pose i, j is the first pose after i at
// which the path length along the reference (the sum of the position steps)
// from i reaches d; the relation is T_1_2 = T_world_i^-1 T_world_j, stamped
// (t_s[i], t_s[j]), matched to scans (i, j). Poses too near the end for d
// give no relation at that d. Kuemmerle et al. 2009 pick relations between
// poses a chosen distance apart; using every i at each d is our choice (it
// weights all parts of the trajectory equally).
struct SampledRelations {
  std::vector<Relation> relations;        // grouped by distance, then by i
  std::vector<RelationMatch> matches;     // matches[k].relation == k
  std::vector<std::size_t> per_distance;  // relations at each distance
};

// Throws InputError for mismatched sizes, non-finite times or poses, or a
// distance that is not finite and > 0.
SampledRelations SampleRelations(const std::vector<double>& t_s,
                                 const std::vector<estimation::Pose2>& T_world_reference,
                                 const std::vector<double>& distances_m);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_SLAM_SLAM_EVALUATION_H_
