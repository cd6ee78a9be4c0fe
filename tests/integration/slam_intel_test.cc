// LaserSlam on the full Intel 910-scan log, scored on the 97 Kuemmerle
// relations with both ends present (docs/slam.md), and the occupancy map
// rebuilt from its poses. A looser bound than the figure docs/slam.md
// reports (0.023 m / 0.45 deg), so that small numeric differences pass but
// a broken front end, loop closure or back end does not (raw odometry
// scores 3.25 m / 17.1 deg).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/estimation/slam/laser_slam.h"
#include "bcm/estimation/slam/occupancy_grid.h"
#include "bcm/evaluation/datasets/carmen_reader.h"
#include "bcm/evaluation/datasets/relations_reader.h"
#include "bcm/evaluation/slam/slam_evaluation.h"

#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

TEST(SlamIntel, FullLogMeetsTheRelationsBoundAndGivesACleanMap) {
  const evaluation::CarmenLog log = evaluation::CarmenReader().Read(
      testing::SharedData("slam/intel/intel_910_flaser_abs_time.log"));
  ASSERT_EQ(log.scans.size(), 910u);
  std::vector<SlamScan> input;
  std::vector<double> times;
  std::vector<LaserScan> scans;
  for (const evaluation::CarmenScan& s : log.scans) {
    input.push_back({s.scan, s.T_odom_base});  // never the reference pose
    times.push_back(s.scan.t);
    scans.push_back(s.scan);
  }
  const LaserSlamResult r = LaserSlam().Run(input);
  ASSERT_EQ(r.T_world_scan.size(), 910u);
  EXPECT_GT(r.summary.loops_accepted, 100u) << r.summary.BriefReport();

  const evaluation::RelationsFile rel =
      evaluation::RelationsReader().Read(testing::SharedData("slam/intel/intel.relations"));
  const evaluation::RelationMatching m = MatchRelationsToScans(rel.relations, times);
  ASSERT_EQ(m.matched.size(), 97u) << m.BriefReport();
  const evaluation::RelationsScore score = ScoreRelations(rel.relations, m.matched, r.T_world_scan);
  std::cout << "intel: " << score.BriefReport() << "; " << r.summary.BriefReport() << "\n";
  EXPECT_LT(score.trans_mean_m, 0.05);
  EXPECT_LT(score.rot_mean_deg, 1.0);

  // The map: walls are thin, so free cells far outnumber occupied ones
  // (14158 occupied, 189718 free at 5 cm when measured, docs/slam.md); a
  // doubled (misaligned) map smears walls over the free space.
  OccupancyGrid grid;
  const OccupancyGridSummary map = grid.Build(scans, r.T_world_scan);
  std::cout << "intel map: " << map.BriefReport() << "\n";
  EXPECT_GT(map.free_cells, 10 * map.occupied_cells);
}

}  // namespace
}  // namespace bcm::estimation
