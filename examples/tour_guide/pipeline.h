// The tour guide's per-second stages after SLAMMOT: tracks -> people
// (camera-seen tracks with their GRU-DHN body probabilities) -> cognitive
// map (learning: record, seen-but-empty cells; use: judge, response
// accumulators) -> policy -> commands. The same for the closed simulator
// loop and for a recorded log (main.cc).
#ifndef BCM_EXAMPLES_TOUR_GUIDE_PIPELINE_H_
#define BCM_EXAMPLES_TOUR_GUIDE_PIPELINE_H_

#include <array>
#include <cmath>
#include <vector>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/cognition/response_accumulator.h"
#include "bcm/estimation/log/log.h"
#include "bcm/estimation/slammot/slammot.h"
#include "bcm/perception/behavior.h"
#include "bcm/policy/obstacle_map.h"
#include "bcm/policy/policy.h"
#include "bcm/simulation/world.h"

#include "body.h"

namespace bcm::tour_guide {

// The world's walls and objects rasterised at 5 cm over its extent: a cell
// is occupied when a disc of half a cell at its centre touches something.
policy::ObstacleMap Obstacles(const simulation::World& world);

// The time a stage took, accumulated: wall clock and this thread's CPU
// time (the run is one thread; on a machine shared with other work the CPU
// time is its cost on one core, the wall time includes the waits).
struct StageTime {
  double wall_s = 0.0;
  double cpu_s = 0.0;
  StageTime& operator+=(const StageTime& o);
  StageTime operator-(const StageTime& o) const;
};
// Now, as a StageTime since an arbitrary origin (differences are durations).
StageTime StageNow();

struct PipelineOptions {
  double learn_s = 1200.0;          // learning phase: [0, learn_s] of the run's time
  double response_threshold = 3.0;  // ResponseAccumulators::Options::threshold
  // Seen but empty, in learning: the cells within seen_range_m of the
  // camera (at T_base_camera on the robot) and within seen_half_fov_rad of
  // its axis with no track near: the sensor whose observations the map
  // learns people from (body_fresh_s) must also be the one that says a
  // place is empty, or places the camera rarely sees occupied (an exhibit
  // beside the route) look emptier than they are.
  double seen_range_m = 5.0;
  double seen_half_fov_rad = M_PI / 2;
  estimation::Pose2 T_base_camera;
  // Learning records a person's second only when the camera classified a
  // body window of theirs this recently (the behavior was observed, not
  // carried over from an earlier look).
  double body_fresh_s = 1.0;
  // A person is seen by the camera (TrackedPerson::seen_by_camera) when a
  // skeleton was associated with their track this recently.
  double seen_recent_s = 1.0;
  // Hand features (LMA intervals of the camera skeletons) recorded and
  // judged by the map.
  bool hand_features = false;
};

class Pipeline {
 public:
  // The map covers the world's extent; the policy plans on its obstacles
  // and tour path.
  Pipeline(const simulation::World& world,
           const PipelineOptions& options,
           const TrackBodyClassifiers* classifiers);

  // One second at time t: learning phase, record; use phase, judge and run
  // the policy; returns its commands (none while learning). `truth`, the
  // true people now, only feeds the body-accuracy figure (may be empty).
  std::vector<policy::Command> Tick(double t,
                                    const estimation::Slammot& slammot,
                                    const std::vector<estimation::PersonTruth>& truth);

  bool learning(double t) const { return t <= options_.learn_s; }
  // The people of the last tick (camera-seen tracks).
  const std::vector<policy::TrackedPerson>& people() const { return people_; }
  const cognition::CognitiveMap& map() const { return map_; }
  const policy::Policy& policy() const { return policy_; }
  const policy::ObstacleMap& obstacles() const { return obstacles_; }
  // Rows: the true body behavior of the person at a camera-seen track
  // (within 0.5 m, not walking); columns: the GRU-DHN's most likely one.
  using Confusion =
      std::array<std::array<long, perception::kNumBodyBehaviors>, perception::kNumBodyBehaviors>;
  const Confusion& body_confusion() const { return confusion_; }
  const StageTime& map_time() const { return map_time_; }        // the map stage
  const StageTime& policy_time() const { return policy_time_; }  // the policy

 private:
  PipelineOptions options_;
  const TrackBodyClassifiers* classifiers_;
  policy::ObstacleMap obstacles_;
  cognition::CognitiveMap map_;
  cognition::ResponseAccumulators accumulators_;
  policy::Policy policy_;
  std::vector<policy::TrackedPerson> people_;
  Confusion confusion_{};
  StageTime map_time_, policy_time_;
};

}  // namespace bcm::tour_guide

#endif  // BCM_EXAMPLES_TOUR_GUIDE_PIPELINE_H_
