// PeopleDetector on the real leg_tracker scans (Leigh et al., ICRA 2015) in
// ../shared/data/people/leg_tracker, against their annotated legs
// (docs/people-detection.md).
//
// What the annotations are: leg_tracker's extract_positive_training_clusters
// took, in each scan, every cluster (0.13 m Euclidean jumps, >= 3 points)
// whose centroid lies in an arc in front of the laser (bearing in
// (-15, 15) deg, (-15, 10) deg for positive_4; distance < 5 m; the
// repository's launch/training file), where one person walked; scans with
// no such cluster were dropped. So the annotations cover that arc only:
// recall is measured over all annotated legs, precision over the detected
// legs inside the same arc (detections outside it have no ground truth).
// Matching: per scan, optimal assignment (SolveAssignment) of detected to
// annotated legs, pairs farther than 0.3 m forbidden.
//
// The floors asserted are a little below the figures measured (see the
// doc), so that small changes pass but a broken detector does not.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/people/assignment.h"
#include "bcm/estimation/people/people_detector.h"
#include "bcm/estimation/slam/likelihood_field.h"
#include "bcm/estimation/slam/occupancy_grid.h"
#include "bcm/evaluation/datasets/leg_tracker_reader.h"

#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

constexpr double kMatchM = 0.3;

struct Arc {
  double min_deg = -15.0;
  double max_deg = 15.0;
  double max_dist_m = 5.0;
  bool Contains(const Eigen::Vector2d& p) const {
    const double a = std::atan2(p.y(), p.x()) * 180.0 / M_PI;
    return a > min_deg && a < max_deg && p.norm() < max_dist_m;
  }
};

struct Counts {
  std::size_t scans = 0;
  std::size_t annotated = 0;
  std::size_t detected_in_arc = 0;
  std::size_t detected_total = 0;
  std::size_t matched = 0;
  double matched_error_sum_m = 0.0;
  // Person level: the scan's person (mean of the annotated legs, scans with
  // one or two) found by a people detection within 0.5 m.
  std::size_t person_scans = 0;
  std::size_t person_found = 0;
  void Add(const Counts& o) {
    scans += o.scans;
    annotated += o.annotated;
    detected_in_arc += o.detected_in_arc;
    detected_total += o.detected_total;
    matched += o.matched;
    matched_error_sum_m += o.matched_error_sum_m;
    person_scans += o.person_scans;
    person_found += o.person_found;
  }
  double Recall() const { return annotated ? double(matched) / annotated : 0.0; }
  double Precision() const { return detected_in_arc ? double(matched) / detected_in_arc : 0.0; }
  std::string Report() const {
    char buffer[320];
    std::snprintf(buffer,
                  sizeof(buffer),
                  "%zu scans, %zu annotated legs, %zu detected in the arc (%zu in all), %zu "
                  "matched: recall %.3f precision %.3f, mean error %.3f m; person found in "
                  "%zu / %zu scans (%.3f)",
                  scans,
                  annotated,
                  detected_in_arc,
                  detected_total,
                  matched,
                  Recall(),
                  Precision(),
                  matched ? matched_error_sum_m / matched : 0.0,
                  person_found,
                  person_scans,
                  person_scans ? double(person_found) / person_scans : 0.0);
    return buffer;
  }
};

Counts Evaluate(const PeopleDetector& detector, const std::string& name, const Arc& arc) {
  const std::string dir = testing::SharedData("people/leg_tracker/");
  evaluation::LegTrackerReader reader;
  const evaluation::LegTrackerScans scans = reader.ReadScans(dir + name + "_scans.txt");
  const evaluation::LegTrackerLegsFile legs = reader.ReadLegs(dir + name + "_legs.txt");
  const evaluation::LegPairing pairs = PairScansWithLegs(scans, legs);
  Counts c;
  for (const evaluation::LabeledLegScan& s : pairs.scans) {
    const PeopleDetector::Result r = detector.Detect(s.scan, Pose2());
    std::vector<Eigen::Vector2d> detected;
    for (const Eigen::Vector2d& p : r.legs_base) {
      if (arc.Contains(p)) detected.push_back(p);
    }
    ++c.scans;
    c.annotated += s.legs_m.size();
    c.detected_in_arc += detected.size();
    c.detected_total += r.legs_base.size();
    Eigen::MatrixXd cost(detected.size(), s.legs_m.size());
    for (std::size_t i = 0; i < detected.size(); ++i) {
      for (std::size_t j = 0; j < s.legs_m.size(); ++j) {
        const double d = (detected[i] - s.legs_m[j]).norm();
        cost(i, j) = d <= kMatchM ? d : kForbidden;
      }
    }
    const std::vector<int> assigned = SolveAssignment(cost);
    for (std::size_t i = 0; i < assigned.size(); ++i) {
      if (assigned[i] < 0) continue;
      ++c.matched;
      c.matched_error_sum_m += cost(i, assigned[i]);
    }
    if (!s.legs_m.empty() && s.legs_m.size() <= 2) {
      Eigen::Vector2d person = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& p : s.legs_m) person += p;
      person /= static_cast<double>(s.legs_m.size());
      ++c.person_scans;
      for (const PersonDetection& d : r.people) {
        if ((d.p_base - person).norm() <= 0.5) {
          ++c.person_found;
          break;
        }
      }
    }
  }
  return c;
}

Counts EvaluateAll(const PeopleDetector& detector, bool print) {
  Counts all;
  for (int k = 1; k <= 4; ++k) {
    Arc arc;
    if (k == 4) arc.max_deg = 10.0;
    const std::string name = "positive_" + std::to_string(k) + "_extracted";
    const Counts c = Evaluate(detector, name, arc);
    if (print) std::cout << name << ": " << c.Report() << "\n";
    EXPECT_GT(c.annotated, 0u);
    all.Add(c);
  }
  return all;
}

TEST(PeopleDetectorLegTracker, LegRecallAndPrecisionOnThePositiveFiles) {
  const Counts all = EvaluateAll(PeopleDetector(), true);
  std::cout << "all positive files: " << all.Report() << "\n";
  EXPECT_EQ(all.scans, 750u);
  EXPECT_EQ(all.annotated, 1164u);
  // Measured (docs/people-detection.md): recall 0.795, precision 0.885,
  // person found in 0.856 of the scans.
  EXPECT_GE(all.Recall(), 0.77);
  EXPECT_GE(all.Precision(), 0.86);
  EXPECT_GE(double(all.person_found) / all.person_scans, 0.83);
  EXPECT_LT(all.matched_error_sum_m / all.matched, 0.08);
}

// The trade-off of the one shape threshold that matters most on these real
// legs (many look flat at 0.35 deg resolution): recall against the clutter
// outside the annotated arc.
TEST(PeopleDetectorLegTracker, BulgeThresholdTradeOff) {
  double previous_recall = 2.0;
  for (double bulge : {0.0, 0.01, 0.02, 0.05}) {
    PeopleDetector::Options o;
    o.leg_min_bulge_ratio = bulge;
    const Counts all = EvaluateAll(PeopleDetector(o), false);
    std::printf("leg_min_bulge_ratio %.2f: %s; %.2f legs per scan in all\n",
                bulge,
                all.Report().c_str(),
                double(all.detected_total) / all.scans);
    // A stricter shape test can only remove legs.
    EXPECT_LE(all.Recall(), previous_recall);
    previous_recall = all.Recall();
  }
}

// The unlabelled demo file (a still sensor, people walking past): people
// and legs per scan without a map, and with the static map the SLAM stage
// would give, here an occupancy grid of the same scans at the identity pose
// (the passers-by are cleared by the many beams that later pass through
// their cells) and its likelihood field.
TEST(PeopleDetectorLegTracker, DemoFileWithAndWithoutTheStaticMap) {
  evaluation::LegTrackerReader::Options read;
  read.nan_as_invalid = true;
  const evaluation::LegTrackerScans file = evaluation::LegTrackerReader(read).ReadScans(
      testing::SharedData("people/leg_tracker/demo_stationary_simple_environment_scans.txt"));
  ASSERT_EQ(file.scans.size(), 1265u);
  std::vector<LaserScan> scans;
  for (const evaluation::LegTrackerScan& s : file.scans) scans.push_back(s.scan);
  OccupancyGrid grid;
  const OccupancyGridSummary built = grid.Build(scans, std::vector<Pose2>(scans.size()));
  const LikelihoodField field(grid);
  const StaticMap map(field);

  const PeopleDetector detector;
  std::size_t people_free = 0, legs_free = 0, people_map = 0, legs_map = 0;
  std::size_t static_beams = 0, dynamic_beams = 0, scans_with_people = 0;
  std::vector<std::size_t> histogram(6, 0);
  for (const LaserScan& scan : scans) {
    const PeopleDetector::Result a = detector.Detect(scan, Pose2());
    const PeopleDetector::Result b = detector.Detect(scan, Pose2(), &map, Pose2());
    people_free += a.people.size();
    legs_free += a.legs_base.size();
    people_map += b.people.size();
    legs_map += b.legs_base.size();
    static_beams += b.static_beams;
    dynamic_beams += b.dynamic_beams;
    scans_with_people += !b.people.empty();
    ++histogram[std::min<std::size_t>(b.people.size(), 5)];
  }
  const double n = static_cast<double>(scans.size());
  std::printf(
      "demo: %zu scans; map %s\n  no map: %.2f people, %.2f legs per scan\n  with map: %.2f "
      "people, %.2f legs per scan; %.3f of the returns static; scans with 0..5+ people:",
      scans.size(),
      built.BriefReport().c_str(),
      people_free / n,
      legs_free / n,
      people_map / n,
      legs_map / n,
      double(static_beams) / double(static_beams + dynamic_beams));
  for (std::size_t h : histogram) std::printf(" %zu", h);
  std::printf("\n");
  EXPECT_GT(double(static_beams) / double(static_beams + dynamic_beams), 0.5);
  EXPECT_LT(people_map, people_free);
  EXPECT_GT(scans_with_people, scans.size() / 4);
}

}  // namespace
}  // namespace bcm::estimation
