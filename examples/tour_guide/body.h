// The tour guide's body model when none is loaded (--body-model FILE,
// `bcm body train --out`): a GRU-DHN trained at start-up on the simulator's
// labelled body data
// (simulation/skeleton_dataset.h: stand / sit / pick up episodes rendered
// by the scenario's own camera model), the paper's protocol of Sec. 4.1 on
// simulated people. Training is deterministic per seed.
#ifndef BCM_EXAMPLES_TOUR_GUIDE_BODY_H_
#define BCM_EXAMPLES_TOUR_GUIDE_BODY_H_

#include <cstdint>

#include "bcm/perception/body/body_network.h"
#include "bcm/simulation/scenario.h"

namespace bcm::tour_guide {

struct BodyTrainingReport {
  int windows = 0;             // encoded training windows
  int validation_windows = 0;  // held out for early stopping
  double validation_accuracy = 0.0;
  int epochs = 0;
  double seconds = 0.0;  // data generation + training, wall
};

// Trains a GRU-DHN (width 32, 2 layers, growing units 8 -> 32) on
// `scale` x the paper's Table 2 window counts of simulated people seen by
// `camera` anywhere in its range and field of view, from a robot driving at
// up to `max_speed_mps` and turning at up to `max_turn_rad_s`. InputError
// when `scale` is not in (0, 10].
perception::BodyModel TrainSimulatedBodyModel(const simulation::CameraSensor& camera,
                                              double max_speed_mps,
                                              double max_turn_rad_s,
                                              double scale,
                                              std::uint64_t seed,
                                              BodyTrainingReport* report);

}  // namespace bcm::tour_guide

#endif  // BCM_EXAMPLES_TOUR_GUIDE_BODY_H_
