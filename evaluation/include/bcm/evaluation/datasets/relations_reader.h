// Reader for the ground-truth relations of Kuemmerle et al. 2009 ("On
// measuring the accuracy of SLAM algorithms", Autonomous Robots 27(4)), and
// the matching of their timestamps to the scans of a log. It sits at the end
// of the SLAM pipeline: the evaluation (`bcm eval slam --relations`) scores
// an estimated trajectory by comparing its relative poses with these.
//
//   bcm::evaluation::RelationsFile relations =
//       bcm::evaluation::RelationsReader().Read("intel.relations");
//   std::vector<double> scan_times = ...;  // one per scan of the log
//   bcm::evaluation::RelationMatching m =
//       bcm::estimation::MatchRelationsToScans(relations.relations, scan_times);
//   for (const auto& match : m.matched) {
//     estimation::Pose2 T_1_2 = relations.relations[match.relation].T_1_2;  // truth
//     // compare with estimate[match.scan1].between(estimate[match.scan2])
//   }
//
// Format: one relation per line, 8 blank-separated numbers
//
//   t1 t2 dx dy dz droll dpitch dyaw
//
// the pose at time t2 expressed in the frame of the pose at time t1 (m,
// rad): T_1_2 = (dx, dy, dyaw) in the plane. The 3D fields dz, droll, dpitch
// must be 0 for a 2D log: a relation with |dz|, |droll| or |dpitch| above
// Options::max_out_of_plane is refused (or skipped in lenient mode), because
// dropping a real out-of-plane component would score the planar part of a
// 3D motion as if it were the whole. t1 may be after t2 (the intel file has
// 6 such relations); t1 == t2 is refused. Lines starting with '#' and blank
// lines are skipped and counted.
#ifndef BCM_EVALUATION_DATASETS_RELATIONS_READER_H_
#define BCM_EVALUATION_DATASETS_RELATIONS_READER_H_

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "bcm/estimation/pose2.h"

namespace bcm::evaluation {

struct Relation {
  double t1_s = 0.0;
  double t2_s = 0.0;
  estimation::Pose2 T_1_2;  // (dx, dy, dyaw): the pose at t2 in the frame of the pose at t1
  std::size_t line = 0;     // 1-based line in the file
};

enum class RelationSkipReason {
  kWrongTokenCount,  // not 8 tokens
  kBadNumber,        // non-numeric, NaN or infinite
  kOutOfPlane,       // |dz|, |droll| or |dpitch| above max_out_of_plane
  kSameTime,         // t1 == t2
};
inline constexpr int kNumRelationSkipReasons = 4;
const char* ToString(RelationSkipReason reason);
// Throws InputError for an unknown name.
RelationSkipReason RelationSkipReasonFromString(const std::string& name);

struct RelationsReadSummary {
  std::size_t lines = 0;
  std::size_t relations = 0;
  std::size_t comments = 0;
  std::size_t blank_lines = 0;
  std::array<std::size_t, kNumRelationSkipReasons> skipped_by_reason{};
  std::vector<std::string> skip_messages;  // the first few, see Options

  std::size_t skipped() const;
  std::size_t skipped(RelationSkipReason reason) const {
    return skipped_by_reason[static_cast<int>(reason)];
  }
  std::string BriefReport() const;
};

struct RelationsFile {
  std::string path;
  std::vector<Relation> relations;  // in file order
  RelationsReadSummary summary;
};

class RelationsReader {
 public:
  struct Options {
    // Largest |dz| (m), |droll| and |dpitch| (rad) accepted as planar. >= 0.
    double max_out_of_plane = 1e-6;
    // false: a bad line throws ParseError; true: skipped and counted.
    bool lenient = false;
    // How many skip messages the summary keeps. >= 0.
    int max_skip_messages = 10;

    bool IsValid(std::string* why) const;
  };

  RelationsReader();
  // Throws std::invalid_argument if the options are invalid.
  explicit RelationsReader(Options options);

  // Throws InputError (missing file, directory), ParseError (empty file, no
  // relation, a bad line in strict mode), IoError (unreadable).
  [[nodiscard]] RelationsFile Read(const std::string& path) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

// A relation whose two ends were both found among the scans.
struct RelationMatch {
  std::size_t relation = 0;  // index into the relations
  std::size_t scan1 = 0;     // index of the scan at t1
  std::size_t scan2 = 0;     // index of the scan at t2
};

struct RelationMatching {
  std::vector<RelationMatch> matched;  // in relation order
  std::size_t unmatched = 0;           // relations with at least one end not found
  std::size_t unmatched_t1 = 0;        // ... whose t1 has no scan
  std::size_t unmatched_t2 = 0;        // ... whose t2 has no scan
  std::string BriefReport() const;
};

// Finds for each relation end the scan whose time is nearest, if it is
// within tolerance_s (|t_scan - t| <= tolerance_s). scan_times_s need not be
// sorted (file order is fine; logs whose clock steps back exist). A relation
// is matched when both its ends are. No match at all is a normal result
// (matched empty, unmatched = all), for the caller to report. Throws
// InputError if tolerance_s is not finite and > 0 or a scan time is not
// finite.
[[nodiscard]] RelationMatching MatchRelationsToScans(const std::vector<Relation>& relations,
                                                     const std::vector<double>& scan_times_s,
                                                     double tolerance_s = 1e-3);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_DATASETS_RELATIONS_READER_H_
