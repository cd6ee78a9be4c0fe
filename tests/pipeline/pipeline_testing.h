// Shared by the pipeline tests: a small untrained body model of the map's
// classes (or others), and the pipeline's options for a simulated world.
#ifndef BCM_TESTS_PIPELINE_PIPELINE_TESTING_H_
#define BCM_TESTS_PIPELINE_PIPELINE_TESTING_H_

#include <string>
#include <utility>
#include <vector>

#include "bcm/perception/body/body_network.h"
#include "bcm/pipeline/pipeline.h"

#include "testing/simulated_log.h"

namespace bcm::testing {

// A GRU-DHN of width 8 with random weights: what a track's windows give is
// arbitrary but valid.
inline perception::BodyModel RandomBodyModel(std::vector<std::string> classes = {
                                                 "stand", "sit", "pick_up"}) {
  perception::BodyNetworkConfig c;
  c.kind = perception::BodyNetworkKind::kGruDhn;
  c.width = 8;
  c.layers = 1;
  c.growing_units = {4};
  c.num_classes = static_cast<int>(classes.size());
  perception::BodyModel m;
  m.network = perception::BodyNetwork(c);
  m.network.InitializeRandom(5);
  m.class_names = std::move(classes);
  return m;
}

// The cognitive map over the world's extent, its tour path, learning until
// learn_until_s; no initial pose (the caller sets one).
inline pipeline::Pipeline::Options OptionsForWorld(const SimulatedLog& log, double learn_until_s) {
  pipeline::Pipeline::Options o;
  o.map.origin_x_m = log.world.extent_min.x();
  o.map.origin_y_m = log.world.extent_min.y();
  o.map.width_m = log.world.extent_max.x() - log.world.extent_min.x();
  o.map.height_m = log.world.extent_max.y() - log.world.extent_min.y();
  o.tour_path_m = log.world.tour_path;
  o.learn_until_s = learn_until_s;
  return o;
}

}  // namespace bcm::testing

#endif  // BCM_TESTS_PIPELINE_PIPELINE_TESTING_H_
