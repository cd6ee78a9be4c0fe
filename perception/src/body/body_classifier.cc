#include "bcm/perception/body/body_classifier.h"

#include <algorithm>

#include "bcm/core/error.h"

namespace bcm::perception {

BodyBehaviorClassifier::BodyBehaviorClassifier(const BodyModel& model) : model_(model) {
  ValidateBodyModel(model);
  window_.resize(model_.network.config().window_frames);
  encoded_.resize(model_.network.config().frame_features, model_.network.config().window_frames);
  const auto& c = model_.network.config();
  if (c.kind == BodyNetworkKind::kGruDhn) {
    const int n_max = *std::max_element(c.growing_units.begin(), c.growing_units.end());
    last_state_ = Eigen::MatrixXd::Zero(n_max + c.width, c.layers);
    fast_.emplace(model_.network);
    probabilities_.resize(0);
  }
}

void BodyBehaviorClassifier::Reset() {
  filled_ = 0;
  probabilities_.resize(0);
}

BodyBehaviorClassifier::Status BodyBehaviorClassifier::Push(const Skeleton2D& skeleton) {
  bool ok = true;
  for (const Keypoint2D& kp : skeleton.keypoints) {
    ok = ok && kp.p.allFinite() && kp.confidence >= 0.0 && kp.confidence <= 1.0;
  }
  if (!ok) ValidateSkeleton(skeleton, "BodyBehaviorClassifier::Push");
  const int T = static_cast<int>(window_.size());
  if (filled_ < T) {
    window_[filled_++] = skeleton;
  } else {
    std::rotate(window_.begin(), window_.begin() + 1, window_.end());
    window_.back() = skeleton;
  }
  ++frames_pushed_;
  if (filled_ < T) return Status::kFilling;
  if (!EncodeBodyWindow(window_, &encoded_)) {
    ++windows_not_normalisable_;
    return Status::kNotNormalisable;
  }
  if (fast_) {
    const Eigen::VectorXf& p = fast_->ClassifyWindow(encoded_);
    if (probabilities_.size() != p.size()) probabilities_.resize(p.size());
    probabilities_ = p.cast<double>();
    last_state_.setZero();
    for (int l = 0; l < model_.network.config().layers; ++l) {
      const auto s1 = fast_->WindowEndState(l, 1);
      const auto s2 = fast_->WindowEndState(l, 2);
      last_state_.col(l).head(s1.size()) = s1.cast<double>();
      last_state_.col(l).tail(s2.size()) = s2.cast<double>();
    }
  } else {
    model_.network.Forward(encoded_, &workspace_);
    if (probabilities_.size() != workspace_.probabilities.rows()) {
      probabilities_.resize(workspace_.probabilities.rows());
    }
    probabilities_ = workspace_.probabilities.col(0);
  }
  ++windows_classified_;
  return Status::kReady;
}

int BodyBehaviorClassifier::predicted_class() const {
  if (probabilities_.size() == 0) return -1;
  Eigen::Index top = 0;
  probabilities_.maxCoeff(&top);
  return static_cast<int>(top);
}

std::string_view BodyBehaviorClassifier::predicted_name() const {
  const int k = predicted_class();
  return k < 0 ? std::string_view() : std::string_view(model_.class_names[k]);
}

}  // namespace bcm::perception
