// The behavior vocabularies of the project.
//
// Body behaviors are the layers of the cognitive map (paper Sec. 3): stand,
// sit and pick up exclude each other. Hand behaviors are those the
// simulator scripts and the hand identifier learns (paper Sec. 2.3, Table 4:
// waving, throwing, eating, punching, phone call; plus clapping). Walking
// people (pedestrians) carry a body behavior too but are not recorded in
// the map; the simulator's ground truth marks them separately.
#ifndef BCM_PERCEPTION_BEHAVIOR_H_
#define BCM_PERCEPTION_BEHAVIOR_H_

#include <array>
#include <string_view>

namespace bcm::perception {

enum class BodyBehavior : int { kStand = 0, kSit = 1, kPickUp = 2 };
inline constexpr int kNumBodyBehaviors = 3;

// P(stand), P(sit), P(pick up), indexed by BodyBehavior: the one type of a
// body-behavior belief across the library (a classifier's output, a
// detection's and a track's evidence, a cognitive-map interval).
using BodyProbabilities = std::array<double, kNumBodyBehaviors>;

enum class HandBehavior : int {
  kNone = 0,
  kWave = 1,
  kThrow = 2,
  kEat = 3,
  kPunch = 4,
  kPhone = 5,
  kClap = 6,
};
inline constexpr int kNumHandBehaviors = 7;

// "stand", "sit", "pick_up"; "none", "wave", "throw", "eat", "punch",
// "phone", "clap". FromString throws InputError for an unknown name, listing
// the known ones.
std::string_view ToString(BodyBehavior b);
std::string_view ToString(HandBehavior h);
BodyBehavior BodyBehaviorFromString(std::string_view name);
HandBehavior HandBehaviorFromString(std::string_view name);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_BEHAVIOR_H_
