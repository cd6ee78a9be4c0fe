// Test worlds for the policy tests: an 8 m x 6 m room (5 cm cells) with
// 10 cm walls, and people in it.
#ifndef BCM_TESTS_POLICY_ROOM_H_
#define BCM_TESTS_POLICY_ROOM_H_

#include <Eigen/Core>

#include "bcm/policy/obstacle_map.h"
#include "bcm/policy/tracked_person.h"

namespace bcm::policy::testing {

// Walls occupy x in [0, 0.1] and [7.9, 8], y in [0, 0.1] and [5.9, 6].
inline ObstacleMap Room() {
  ObstacleMap map(160, 120, 0.05, Eigen::Vector2d::Zero());
  map.MarkBox({0.0, 0.0}, {8.0, 0.1});
  map.MarkBox({0.0, 5.9}, {8.0, 6.0});
  map.MarkBox({0.0, 0.0}, {0.1, 6.0});
  map.MarkBox({7.9, 0.0}, {8.0, 6.0});
  return map;
}

inline TrackedPerson Person(int id, double x, double y) {
  TrackedPerson p;
  p.id = id;
  p.p_map = {x, y};
  return p;
}

}  // namespace bcm::policy::testing

#endif  // BCM_TESTS_POLICY_ROOM_H_
