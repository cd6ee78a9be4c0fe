// Behavior as part of each track: per person track, the GRU-DHN run on the
// camera skeletons SLAMMOT associates with it, a discrete Bayes filter over
// stand / sit / pick up fed by the network's window outputs, and the LMA
// hand features of the track's latest 1 s interval.
//
//   bcm::pipeline::TrackBehaviors behaviors(model, options);
//   slammot.SetBodyClassifier([&](int id, const Skeleton2D& s, double t) {
//     return behaviors.Push(id, s, t);  // the filtered belief
//   });
//   const TrackBehaviors::Track* tr = behaviors.Find(id);
//
// The filter. A person keeps a behavior for seconds, not frames: between
// two classified windows dt apart, the behavior jumps with rate
// switch_rate_hz to any of the K = 3 behaviors (itself included), so
//   P(stay) = e + (1 - e) / K,  P(to another) = (1 - e) / K,  e = exp(-rate dt);
// then the window's output q (the softmax of the network) is the evidence:
//   belief_k  proportional to  predicted_k * q_k ^ evidence_exponent.
// Consecutive windows share all but one of their frames, so they are not
// independent looks: with evidence_exponent 1 / window frames (0.2 for the
// 5-frame window) a window's frames count once over the windows that hold
// them. q_k is floored at 1e-12 before the power (a float softmax can
// underflow to 0, which would rule a behavior out for ever); the floor is
// below any output the network gives for a class it does not rule out.
// The belief starts uniform, and restarts when a track's frames are more
// than max_gap_s apart (the person left the camera's view).
//
// Smoothing (batch). The filter is the forward pass of a hidden Markov
// model: states stand / sit / pick up, transition A(dt) above, emission
// L_t(k) = max(q_t,k, 1e-12) ^ evidence_exponent. Online that is all there
// is; over a recorded log the belief at a window can also use the later
// windows: SmoothBodyBeliefs runs the backward pass of the same model,
//   beta_T = 1,  beta_t(i) = sum_j A(dt_t+1)(i, j) L_t+1(j) beta_t+1(j),
//   smoothed_t  proportional to  filtered_t * beta_t,
// each beta normalised (only its ratios matter), so a long track neither
// underflows nor overflows. A restart (a gap) cuts the chain: the windows
// before it and after it are independent segments, each smoothed on its
// own. With Options::keep_history the windows of each track are kept
// (BodyWindow: 72 bytes each, for the life of the object, also
// after Forget) for Smoothed().
//
// Bad input: the model's class set must be the map's layers (stand, sit,
// pick_up, in that order): InputError naming both sets otherwise (a
// UTKinect transition model, sitDown / standUp / pickUp, is refused, not
// read as stand); InputError for a non-finite or repeated/earlier frame
// time of a track (the track unchanged).
#ifndef BCM_PIPELINE_TRACK_BEHAVIOR_H_
#define BCM_PIPELINE_TRACK_BEHAVIOR_H_

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bcm/perception/behavior.h"
#include "bcm/perception/body/body_classifier.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/perception/hand/lma_features.h"
#include "bcm/perception/skeleton.h"

namespace bcm::pipeline {

// Throws InputError naming both sets when the model's class names are not
// the map's layers ("stand", "sit", "pick_up" in BodyBehavior's order);
// `where` names the model (a file, "the start-up model").
void CheckBodyModelClasses(const perception::BodyModel& model, const std::string& where);

// One step of the filter (see the header comment): `belief` dt_s after the
// previous window, updated by the window's output `q` (K values, >= 0).
// InputError for a non-finite or negative dt_s or q of the wrong size or
// with a negative or non-finite value, or all zero.
perception::BodyProbabilities FilterBodyBelief(const perception::BodyProbabilities& belief,
                                               const Eigen::VectorXd& q,
                                               double dt_s,
                                               double switch_rate_hz,
                                               double evidence_exponent);

// One classified window of a track, as the filter took it.
struct BodyWindow {
  double t_s = 0.0;   // the window's last frame
  double dt_s = 0.0;  // since the segment's previous window (0 at a restart)
  // The belief restarted (uniform) before this window: the first window of
  // the track, or the first after a gap longer than max_gap_s.
  bool restart = false;
  perception::BodyProbabilities q{};         // the network's output (softmax)
  perception::BodyProbabilities filtered{};  // the belief after this window
};

// One window's belief from the windows up to it (filtered) and from all
// the windows of its segment (smoothed).
struct BodyBeliefStep {
  double t_s = 0.0;
  perception::BodyProbabilities filtered{};
  perception::BodyProbabilities smoothed{};
};

// The forward-backward smoother over `windows` (oldest first; see the
// header comment): per window its time, the filtered belief (recomputed
// from q and dt, the same as FilterBodyBelief gave online) and the
// smoothed one. windows[0] starts a segment whatever its restart flag; the
// last window of each segment has smoothed == filtered. InputError naming
// the window, the field, the value and the rule for a t_s that is not
// finite, a dt_s that is not finite and >= 0, a q with a value that is
// not finite or negative, or all zero; std::invalid_argument for a
// switch_rate_hz or evidence_exponent TrackBehaviors::Options refuses.
std::vector<BodyBeliefStep> SmoothBodyBeliefs(const std::vector<BodyWindow>& windows,
                                              double switch_rate_hz,
                                              double evidence_exponent);

class TrackBehaviors {
 public:
  struct Options {
    // A track's window restarts (and its belief with it) when its frames are
    // more than this apart (s). Finite, > 0.
    double max_gap_s = 0.3;
    // Rate of behavior changes of a person (1/s): a mean dwell of 20 s.
    // Finite, >= 0.
    double switch_rate_hz = 0.05;
    // Weight of one window's output (see the header comment). In (0, 1].
    double evidence_exponent = 0.2;
    // Extract the LMA hand features of each track's frames.
    bool hand_features = true;
    // Keep every classified window of every track (history(), Smoothed()),
    // forgotten tracks' too: memory grows with the windows, 72 bytes each
    // (docs/pipeline.md, "Smoothing a recorded log").
    bool keep_history = false;
    perception::IntervalRecorder::Options hand_interval;
    bool IsValid(std::string* why) const;
  };

  struct Track {
    perception::BodyProbabilities belief{1.0 / 3, 1.0 / 3, 1.0 / 3};
    double last_seen_s = 0.0;            // the latest skeleton associated
    std::optional<double> classified_s;  // the latest window classified (the belief's time)
    int windows = 0;                     // classified since the belief last restarted
  };

  // Throws InputError for a model that fails ValidateBodyModel or
  // CheckBodyModelClasses; std::invalid_argument for invalid options.
  TrackBehaviors(const perception::BodyModel& model, const Options& options);

  // Adds the track's newest skeleton at t_s; returns the filtered belief
  // when this frame completed a window, nullopt while the window fills up
  // (or the skeleton cannot be normalised).
  std::optional<perception::BodyProbabilities> Push(int track_id,
                                                    const perception::Skeleton2D& skeleton,
                                                    double t_s);
  // nullptr for a track never seen by the camera.
  const Track* Find(int track_id) const;
  // The track's hand features over the interval ending at its latest frame,
  // if that frame is at most max_age_s before t_s and the frames cover the
  // interval; nullopt otherwise (or with hand_features off).
  std::optional<perception::LmaInterval> HandInterval(int track_id,
                                                      double t_s,
                                                      double max_age_s) const;
  // Forgets the tracks last seen before t_s - keep_s (tracks that ended);
  // their windows stay in the history (keep_history).
  void Forget(double t_s, double keep_s);

  // With keep_history: every track's classified windows, oldest first (a
  // forgotten track's too). InputError without keep_history.
  const std::map<int, std::vector<BodyWindow>>& history() const;
  // SmoothBodyBeliefs over one track's windows; InputError without
  // keep_history or for a track with no window classified.
  std::vector<BodyBeliefStep> Smoothed(int track_id) const;
  // The same for every track with a window, by track id.
  std::map<int, std::vector<BodyBeliefStep>> Smoothed() const;

  const Options& options() const { return options_; }
  long windows_classified() const { return windows_; }
  // Tracks that ever had a window classified (also those forgotten since).
  int tracks_classified() const { return tracks_classified_; }

 private:
  struct State {
    Track public_part;
    perception::BodyBehaviorClassifier classifier;
    perception::LmaFeatureExtractor lma;
    std::deque<perception::LmaFrame> lma_frames;  // the last few, oldest first
    bool ever_classified = false;                 // not reset by a gap
  };

  perception::BodyModel model_;
  Options options_;
  perception::IntervalRecorder recorder_;
  std::map<int, State> tracks_;
  std::map<int, std::vector<BodyWindow>> history_;  // keep_history
  long windows_ = 0;
  int tracks_classified_ = 0;
};

}  // namespace bcm::pipeline

#endif  // BCM_PIPELINE_TRACK_BEHAVIOR_H_
