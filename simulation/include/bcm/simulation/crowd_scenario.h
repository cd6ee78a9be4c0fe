// The crowd benchmark's scenario: real ETH/UCY pedestrian trajectories
// (an obsmat.txt, eth_ucy_reader.h) replayed around a patrolling robot with
// a simulated laser and camera. The world is built from the trajectories
// themselves: boundary walls at a margin around their extent, a few static
// structures (pillars, benches, kiosks) in places nobody walks through so
// that the laser has fixed structure to localise against, and a patrol
// loop (an axis-aligned rectangle inset in the extent) chosen where people
// rarely stand still, so that the robot's safety stop does not hold it for
// long, and where many walk by, so that the laser sees them. The same rule for what counts as
// "observable" (>= 3 unoccluded laser beams, Simulator::Options::min_observable_beams) holds for
// every tracker evaluated on it: docs/crowd-benchmark.md.
//
// Pipeline: obsmat.txt -> BuiltinCrowdScenario() -> Simulator -> log.jsonl
// and people_gt.csv (`bcm simulate --builtin crowd --trajectories PATH`).
//
//   bcm::simulation::CrowdOptions options;
//   options.loops = 2;  // the file replayed twice, one copy after the other
//   bcm::simulation::Scenario s = bcm::simulation::BuiltinCrowdScenario(
//       ".../eth_ucy/ETH/seq_eth/obsmat.txt", options);
//   bcm::simulation::Simulator sim({}, s, /*seed=*/1);
#ifndef BCM_SIMULATION_CROWD_SCENARIO_H_
#define BCM_SIMULATION_CROWD_SCENARIO_H_

#include <string>

#include "bcm/simulation/eth_ucy_reader.h"
#include "bcm/simulation/scenario.h"

namespace bcm::simulation {

struct CrowdOptions {
  // The area the people use is the bounding box of all samples, grown to at
  // least this size on each axis (around its centre), m; in [2, 1000].
  double min_area_size_m = 6.0;
  // Boundary walls this far outside the area (a closed rectangle), m; in
  // [0.5, 20]. Structures may stand in this band.
  double wall_margin_m = 2.0;
  // Cell size of the coarse grid on which walked paths and standing people
  // are accumulated, m; in [0.05, 2].
  double grid_cell_m = 0.25;
  // Static structures keep this distance from every walked path (the
  // trajectories' samples and the straight segments between them) and
  // from the patrol route's footprint, m; in [0, 5].
  double structure_clearance_m = 0.4;
  // How many structures to place (fewer if there is no room); in [0, 100].
  int num_structures = 8;
  // Patrol choice: among the candidate loops whose blocking score
  // (CrowdLayout::route_standing_people) is within this of the best one,
  // the one with the most people ahead (CrowdLayout::route_people_ahead)
  // is taken. People (time-averaged), in [0, 10]; 0.02: at the loop's
  // worst point someone stands in the way for at most 2 % of the sequence
  // more than on the best loop.
  double route_score_tolerance = 0.02;
  // Patrol speed limit (Robot::Options::max_v_mps), m/s; in (0, 2].
  double robot_speed_mps = 0.6;
  // The laser's maximum range, m; in (1, 80]. 12 m: beyond 8 m (the
  // exhibition's) because the scenes are 10-20 m across.
  double laser_range_m = 12.0;
  // The file replayed this many times one after the other (copy k shifted
  // by k times the sequence's span plus one frame period, person ids by k
  // times (largest id + 1)), for logs longer than one sequence; in [1, 100].
  int loops = 1;
  // A denser crowd on the same paths: each copy above is replayed this many
  // times at once, copy j (0 <= j < density) shifted by j x span / density
  // and wrapped (the part of it that would fall after the copy's end is
  // replayed shifted by one copy period less, so that it fills the start),
  // each with its own ids (replay r: ids + r x (largest id + 1)); about
  // density times as many people at any time. In [1, 20]; 1: the file as it is.
  int density = 1;
  bool IsValid(std::string* why) const;
};

// What BuiltinCrowdScenario decided, for reports and tests.
struct CrowdLayout {
  EthUcyData data;                                     // the trajectories read
  Eigen::Vector2d area_min = Eigen::Vector2d::Zero();  // the people's area
  Eigen::Vector2d area_max = Eigen::Vector2d::Zero();
  // The chosen route's blocking score: at its worst point (the route is
  // checked at every grid cell along it), the number of standing people
  // (< 0.25 m/s) within the robot's radius + stop distance + 0.2 m (a
  // person's radius), averaged over the sequence's span; 1 = someone
  // stands in the robot's way there the whole time.
  double route_standing_people = 0.0;
  // The chosen route's view score: the people (time-averaged) within the
  // laser's range ahead of the robot (the half-plane in front), occlusion
  // ignored, averaged over its points (every 2 m).
  double route_people_ahead = 0.0;
  int structures_placed = 0;
  double span_s = 0.0;  // one copy's time span (the data's duration), s
};

// Reads `obsmat_path` (ReadEthUcy: InputError for a missing file, ParseError
// for an empty or malformed one) and builds the scenario described above:
// - walls: a closed rectangle wall_margin_m outside the area;
// - structures: `num_structures` objects (kind obstacle; pillars 0.4 m x
//   0.4 m, benches 1.6 m x 0.5 m, kiosks 1.2 m x 1.0 m in turn), each kept
//   structure_clearance_m from every walked path and from the route, spread
//   by farthest-point selection;
// - route: among axis-aligned rectangles with each side inset by 10 %, 15
//   %, ..., 45 % of the area (sides >= 1.5 m), the ones whose worst point
//   is nearly as rarely near a standing person as the best's
//   (route_score_tolerance), the one with the most people within laser
//   range ahead along it (route_people_ahead); the robot
//   starts at its first corner facing along it, loops it at robot_speed_mps;
// - sensors: the exhibition's laser (180 deg, 0.5 deg, 361 beams, 1 cm
//   noise, 10 Hz, 0.2 m ahead and 0.3 m high) with laser_range_m, and its
//   camera (640 x 480, 5 Hz, 0.8 m high, looking forward);
// - people: the file as a replay (identity T_map_data: the map frame is the
//   data's ground plane), `loops` copies, each `density` times with time
//   shifts; no random or scripted visitors;
// - duration: loops x span + (loops - 1) x frame period (the last copy's
//   last sample).
// Throws std::invalid_argument for invalid options (nothing is read);
// InputError for a file spanning a single frame (duration 0), and from
// Scenario::Validate() if the result were invalid (it is checked before it
// is returned).
Scenario BuiltinCrowdScenario(const std::string& obsmat_path, const CrowdOptions& options = {});
// The same, also returning what was decided.
Scenario BuiltinCrowdScenario(const std::string& obsmat_path,
                              const CrowdOptions& options,
                              CrowdLayout* layout);

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_CROWD_SCENARIO_H_
