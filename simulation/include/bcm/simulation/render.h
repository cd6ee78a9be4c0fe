// A picture of a simulated world and what happened in it: walls, objects
// colored by kind and labelled, activity zones, the door, the tour path
// (dashed), the robot's post and path, each person's ground-truth path in
// its own color (a dot where it started, a ring where it ended) and a
// scale bar in metres. `bcm simulate` writes it as world.png.
//
//   bcm::Image image = bcm::simulation::RenderWorld(
//       sim.world(), sim.person_paths(), sim.robot_path(), {});
//   bcm::WritePng(image, "world.png");
#ifndef BCM_SIMULATION_RENDER_H_
#define BCM_SIMULATION_RENDER_H_

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/core/image.h"
#include "bcm/simulation/world.h"

namespace bcm::simulation {

struct RenderOptions {
  double pixels_per_m = 90.0;  // scale; in [10, 500]
  int margin_px = 30;          // blank border around the world's extent; in [0, 500]
  std::string title;           // drawn at the top when not empty
  bool IsValid(std::string* why) const;
};

// The color of person `id`'s path (a fixed palette, cycling).
Rgb PersonColor(int id);

// Throws std::invalid_argument for invalid options, InputError for
// non-finite path points.
Image RenderWorld(const World& world,
                  const std::map<int, std::vector<Eigen::Vector2d>>& person_paths,
                  const std::vector<Eigen::Vector2d>& robot_path,
                  const RenderOptions& options = {});

}  // namespace bcm::simulation

#endif  // BCM_SIMULATION_RENDER_H_
