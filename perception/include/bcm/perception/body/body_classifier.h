// Streaming body behavior recognition for one person: fed frame by frame
// (5 fps), it keeps the last T frames (the window) and, once the window is
// full, classifies it with a trained BodyModel at every new frame (windows
// shifted by 1, as in training and evaluation).
//
// Pipeline: pose network / tracker -> Skeleton2D of one person per frame ->
// BodyBehaviorClassifier (here) -> body behavior probabilities -> the
// behavior cognitive map.
//
// Recurrence: the network was trained on windows whose recurrent state
// starts at zero, so each window is run from a zero state over its T frames
// (state carried across the window's steps); the state after the last step
// of the latest window is kept and readable (last_state). After the first
// call, Push reuses its buffers: the window is rotated in place and the
// network runs in a preallocated workspace. A GRU-DHN runs on the float
// inference path (body_gru_dhn_inference.h: the same probabilities to
// float rounding, about 1e-6, several times faster); the other kinds on
// BodyNetwork::Forward (double).
//
//   bcm::perception::BodyModel model;
//   bcm::perception::LoadBodyModel("body.model", &model);
//   bcm::perception::BodyBehaviorClassifier classifier(model);
//   for (const Skeleton2D& s : person_frames) {
//     if (classifier.Push(s) == BodyBehaviorClassifier::Status::kReady) {
//       classifier.probabilities();  // K values summing to 1
//       classifier.predicted_name();  // "sit"
//     }
//   }
#ifndef BCM_PERCEPTION_BODY_BODY_CLASSIFIER_H_
#define BCM_PERCEPTION_BODY_BODY_CLASSIFIER_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/perception/body/body_gru_dhn_inference.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/perception/skeleton.h"

namespace bcm::perception {

class BodyBehaviorClassifier {
 public:
  enum class Status {
    kFilling,          // fewer than T frames so far
    kReady,            // probabilities() is this window's
    kNotNormalisable,  // the window has no hip centre / torso (see body_window.h)
  };

  // Throws InputError when the model's class names do not match its network.
  explicit BodyBehaviorClassifier(const BodyModel& model);

  // Adds the newest frame. Throws InputError (classifier unchanged) for an
  // invalid skeleton (NaN coordinates, confidence outside [0, 1]).
  Status Push(const Skeleton2D& skeleton);
  // Forgets the window (a new person, a lost track).
  void Reset();

  // Of the latest kReady window (empty before the first).
  const Eigen::VectorXd& probabilities() const { return probabilities_; }
  int predicted_class() const;  // -1 before the first kReady
  std::string_view predicted_name() const;
  // GRU-DHN: the states [gru1 h; gru2 h] of every layer after the last step
  // of the latest window, one column per layer (n + m rows, padded with 0
  // for smaller n). Empty for the other kinds.
  const Eigen::MatrixXd& last_state() const { return last_state_; }

  int frames_pushed() const { return frames_pushed_; }
  int windows_classified() const { return windows_classified_; }
  int windows_not_normalisable() const { return windows_not_normalisable_; }
  const BodyModel& model() const { return model_; }

 private:
  BodyModel model_;
  std::vector<Skeleton2D> window_;  // oldest first
  int filled_ = 0;
  Eigen::MatrixXd encoded_;
  BodyNetwork::Workspace workspace_;
  std::optional<BodyGruDhnInference> fast_;  // GRU-DHN only
  Eigen::VectorXd probabilities_;
  Eigen::MatrixXd last_state_;
  int frames_pushed_ = 0;
  int windows_classified_ = 0;
  int windows_not_normalisable_ = 0;
};

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_BODY_BODY_CLASSIFIER_H_
