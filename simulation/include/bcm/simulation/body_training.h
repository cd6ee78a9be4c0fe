// A body model for the cognitive map's layers (stand / sit / pick up)
// trained on the simulator's labelled body data (skeleton_dataset.h:
// episodes rendered by a scenario's own camera model, seen from a moving
// robot), the paper's protocol of Sec. 4.1 on simulated people. The tour
// guide trains one at start-up; `bcm body train --simulated --out FILE`
// saves one for `--body-model` and for a robot's pipeline. Training is
// deterministic per seed.
#ifndef BCM_SIMULATION_BODY_TRAINING_H_
#define BCM_SIMULATION_BODY_TRAINING_H_

#include <cstdint>

#include "bcm/perception/body/body_network.h"
#include "bcm/simulation/scenario.h"

namespace bcm::simulation {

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
perception::BodyModel TrainSimulatedBodyModel(const CameraSensor& camera,
                                              double max_speed_mps,
                                              double max_turn_rad_s,
                                              double scale,
                                              std::uint64_t seed,
                                              BodyTrainingReport* report);

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_BODY_TRAINING_H_
