// People from the laser returns the static map does not explain: once a
// scan is localised against the map (OnlineMapper::Localize gives which
// beams are static), the dynamic returns are grouped into person-sized
// groups, each a person detection in the robot's base frame. Slammot runs
// it on every localised scan, before the association (slammot.h); the leg
// detector (people_detector.h) is its fallback where there is no map.
//
//   const OnlineMapper::Localization loc = mapper.Localize(scan, T_base_laser, predicted);
//   const auto people = DetectDynamicPeople(scan, loc.is_static, T_base_laser, {});
//   if (people) for (const PersonDetection& d : *people) ...  // nullopt: too much unmapped
#ifndef BCM_ESTIMATION_PEOPLE_DYNAMIC_PEOPLE_DETECTOR_H_
#define BCM_ESTIMATION_PEOPLE_DYNAMIC_PEOPLE_DETECTOR_H_

#include <optional>
#include <string>
#include <vector>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/people/person_detection.h"
#include "bcm/estimation/pose2.h"

namespace bcm::estimation {

// People as person-sized groups of the returns the static map does not
// explain (DetectDynamicPeople). Once a scan is localised against the map,
// what is left is people (and structure not mapped yet), so this needs no
// leg shape: it finds people at ranges where a leg has one or two beams,
// which the leg detector (people_detector.h) cannot.
struct DynamicPeopleOptions {
  // Dynamic returns closer than this (m) are one group: a person's two legs
  // in mid-stride (up to about 0.6 m apart; closer links split walkers into
  // duplicate detections, docs/slammot.md). > 0.
  double link_distance_m = 0.6;
  // Fewer returns: no person. >= 1.
  int min_points = 2;
  // Groups wider than this (m) are split in two (two people walking side by
  // side); wider than twice this, rejected (a piece of unmapped structure). > 0.
  double max_extent_m = 0.8;
  // Returns farther than this are ignored (m). > 0.
  double max_range_m = 15.0;
  // Returns within this of the scan's range_max_m are ignored too (m; >= 0):
  // where the range circle cuts a wall not mapped yet, its newest returns
  // are dynamic, and as the robot moves they slide along the wall like a
  // walker (most false tracks on the crowd benchmark, docs/slammot.md).
  // A person that far has too few beams on the legs to be "observable".
  double range_edge_margin_m = 0.7;
  // The person's centre lies this far behind the visible surface (m). >= 0.
  double surface_offset_m = 0.08;
  // Position standard deviation floor (m), and the part of the group's
  // extent added to it. > 0, >= 0.
  double sigma_floor_m = 0.06;
  double sigma_per_extent = 0.25;
  double confidence = 0.8;  // in (0, 1]
  // A dynamic return within attached_beams beams of a static return whose
  // range differs by at most attached_range_m continues the mapped surface
  // (structure seen a little farther than before) and is left out. >= 0.
  int attached_beams = 2;
  double attached_range_m = 0.15;
  // More dynamic returns than this (an unmapped area): the leg detector is
  // used instead. >= 1.
  int max_dynamic_points = 600;
  bool IsValid(std::string* why) const;
};

// The dynamic returns of `scan` (is_static[i] == 0, a return within range)
// as person detections in the base frame. `is_static` has one entry per beam
// (InputError otherwise). nullopt if there are more than max_dynamic_points.
std::optional<std::vector<PersonDetection>> DetectDynamicPeople(
    const LaserScan& scan,
    const std::vector<char>& is_static,
    const Pose2& T_base_laser,
    const DynamicPeopleOptions& options);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_PEOPLE_DYNAMIC_PEOPLE_DETECTOR_H_
