// The cognitive map's exhibition experiment (`bcm map eval`): the
// simulator's exhibition scenario runs for `minutes`; person intervals are
// built from its ground truth (1 s means of the true positions plus a
// tracking error, an isotropic covariance of tracking_sigma_m, body
// probabilities from the true class with a random confusion, LMA hand
// features drawn around a per-hand-behavior prototype) and recorded, and
// the robot's view cone records seen-but-empty cells. The experiment so
// isolates the map from perception and tracking errors, which the tour
// guide measures end to end.
//
// Phase A (`minutes`): learning; in its last third every stationary
// interval is judged before it is recorded, and three scripted abnormal
// visitors come (sitting on the floor of the tour path, punching at a
// poster, standing in the path). Phase B (`minutes` more, a second simulator
// continuing the same map): the guidebook table and the bench swap places;
// the map's change detection runs every change_period_s, and the normal
// visitors' false alarms are counted per relearn_window_s window.
//
// Policy: an interval judged abnormal is recorded provisional (recent
// evidence only, hands not learnt: PersonInterval::provisional), so a
// scripted abnormal episode cannot make itself normal while it lasts, and
// a moved exhibit is learnt when change detection sees repeated visits
// (change_min_visits within change_window_s).
//
//   bcm::evaluation::MapExperimentOptions o;
//   o.seed = 1;
//   o.minutes = 30;
//   bcm::evaluation::MapExperimentResult r = bcm::evaluation::RunMapExperiment(o);
#ifndef BCM_EVALUATION_MAP_MAP_EXPERIMENT_H_
#define BCM_EVALUATION_MAP_MAP_EXPERIMENT_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "bcm/cognition/cognitive_map.h"

namespace bcm::evaluation {

struct MapExperimentOptions {
  std::uint64_t seed = 1;
  double minutes = 30.0;              // phase A, and phase B again; > 0
  double tracking_sigma_m = 0.10;     // position error sd and covariance; > 0
  double min_true_probability = 0.6;  // true class probability in [min, 0.95]; in (1/3, 0.95]
  double view_range_m = 5.0;          // seen-but-empty: cells this close ahead of the robot
  double change_period_s = 10.0;      // DetectChanges period in phase B; > 0
  double relearn_window_s = 300.0;    // false-alarm windows in phase B; > 0
  double false_alarm_bound = 0.05;    // a window at or above this is "not re-learnt"
  // The map's options: the defaults but occupancy_threshold 0.01 (in this
  // room an exhibit's cell holds someone 1-8 % of the time it is observed,
  // the tour path under 0.2 %: the default 0.05 calls the exhibits empty)
  // and change detection on 30 s of recent evidence with a contradiction
  // share of 0.5 (a bench is used about 13 s per minute: the default 120 s
  // is never reached in a block).
  cognition::CognitiveMap::Options map = DefaultMapOptions();
  static cognition::CognitiveMap::Options DefaultMapOptions();
  bool IsValid(std::string* why) const;
};

struct MapExperimentResult {
  std::size_t normal_intervals = 0;      // judged, phase A evaluation third
  std::size_t normal_judged_normal = 0;  // of them not abnormal (normal or unseen)
  std::size_t normal_unseen = 0;         // of them unseen
  // Normal intervals judged abnormal, by the part below the threshold (an
  // interval can count in several).
  std::size_t false_alarms_body = 0;
  std::size_t false_alarms_occupancy = 0;
  std::size_t false_alarms_hand = 0;
  std::size_t abnormal_intervals = 0;  // scripted abnormal, during their act
  std::size_t abnormal_judged_abnormal = 0;
  // Per scripted abnormal visitor id: (intervals judged, judged abnormal),
  // and the visitors' labels.
  std::map<int, std::pair<std::size_t, std::size_t>> abnormal_by_visitor;
  std::map<int, std::string> labels;
  std::string most_likely_table;    // most likely behavior at the zone's cell
  std::string most_likely_posters;  // the majority over the posters' zones
  std::string most_likely_bench;
  double relearn_s = 0.0;  // end of the last window at or above the bound, from the move
  std::size_t intervals_after_relearn = 0;  // normal intervals judged after relearn_s
  std::size_t false_alarms_after_relearn = 0;
  std::size_t cells_relearnt = 0;  // by change detection in phase B
  double simulated_s = 0.0;
  cognition::CognitiveMap map;  // the final map

  double NormalFraction() const;
  double AbnormalFraction() const;
  double FalseAlarmFraction() const;
  // {"normal_judged_normal":..,"abnormal_judged_abnormal":..,"most_likely":
  // {"table":..,"posters":..,"bench":..},"relearn_s":..,
  // "false_alarms_after_relearn":..}, then the counts.
  std::string ToJson() const;
};

// Throws std::invalid_argument for invalid options.
MapExperimentResult RunMapExperiment(const MapExperimentOptions& options);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_MAP_MAP_EXPERIMENT_H_
