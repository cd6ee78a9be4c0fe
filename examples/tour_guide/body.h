// Body behavior in the tour guide: the trained GRU-DHN (perception/
// body_classifier.h) run per track on the camera skeletons that SLAMMOT
// associates with it (Slammot::SetBodyClassifier).
//
// The model is either loaded (--body-model FILE, `bcm body train --out`)
// or trained at start-up on the simulator's labelled body data
// (simulation/skeleton_dataset.h: stand / sit / pick up episodes rendered
// by the scenario's own camera model), the paper's protocol of Sec. 4.1 on
// simulated people. Training is deterministic per seed.
#ifndef BCM_EXAMPLES_TOUR_GUIDE_BODY_H_
#define BCM_EXAMPLES_TOUR_GUIDE_BODY_H_

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include "bcm/estimation/people/person_detection.h"
#include "bcm/perception/body/body_classifier.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/perception/hand/lma_features.h"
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

// One streaming classifier per track. A track's window restarts when its
// frames are more than `max_gap_s` apart (the person left the camera's view
// or was not associated): a window is always 5 consecutive camera frames.
// What a track is given is the mean of its last `mean_windows` windows'
// probabilities (the map's 1 s interval at 5 fps: 5 windows).
class TrackBodyClassifiers {
 public:
  // `hand_features`: also extract each track's LMA features (HandInterval).
  TrackBodyClassifiers(const perception::BodyModel& model,
                       double max_gap_s,
                       int mean_windows,
                       bool hand_features = false);

  // The mean probabilities of the track's recent windows, this frame's
  // included, or nullopt while the track's window fills up or cannot be
  // normalised.
  std::optional<perception::BodyProbabilities> Push(int track_id,
                                                    const perception::Skeleton2D& skeleton,
                                                    double t_s);
  // When the camera last saw the track: a skeleton associated with it (a
  // person, not a ghost of the laser), whether or not a window was
  // classified; nullopt: never.
  std::optional<double> LastSeen(int track_id) const;
  // Tracks that ever had a window classified.
  bool Classified(int track_id) const;
  // The time of the track's latest classified window (nullopt: none).
  std::optional<double> LastClassified(int track_id) const;
  // The track's hand features (the 22 LMA features, perception/
  // lma_features.h) over the 1 s interval ending at its latest frame, if
  // that frame is at most `max_age_s` before t_s and the frames cover the
  // interval; nullopt otherwise.
  std::optional<perception::LmaInterval> HandInterval(int track_id,
                                                      double t_s,
                                                      double max_age_s) const;
  int windows_classified() const { return windows_; }
  int tracks_classified() const;

 private:
  struct Track {
    perception::BodyBehaviorClassifier classifier;
    double last_t_s;
    double classified_t_s = 0.0;
    perception::LmaFeatureExtractor lma;
    std::deque<perception::LmaFrame> lma_frames;  // the last few, oldest first
    std::deque<perception::BodyProbabilities> recent;
    bool classified = false;
  };
  perception::BodyModel model_;
  double max_gap_s_;
  int mean_windows_;
  bool hand_features_;
  perception::IntervalRecorder recorder_;
  std::map<int, Track> tracks_;
  int windows_ = 0;
};

}  // namespace bcm::tour_guide

#endif  // BCM_EXAMPLES_TOUR_GUIDE_BODY_H_
