// Training of the body behavior networks (body_network.h): mean
// cross-entropy, backpropagation through time by hand (BodyNetwork::
// Backward), Adam with decoupled weight decay, shuffled mini-batches,
// augmentation (body_window.h), early stopping on a validation split, and
// the dynamic growth of the DHN's growing units (paper Sec. 2.2). All
// randomness comes from one seed: two runs with the same options and data
// give bit-identical weights on one machine.
//
// Growth rule: every `growth.every_epochs` epochs each layer still growing
// looks at the gates T1 = sig(b_T1) of its newest units (at first: all its
// starting units). If their mean is above `growth.gate_threshold` the units
// are being used, and `growth.step` more are added (function-preserving:
// zero outgoing weights); otherwise, or once `growth.max_units` is reached,
// the layer stops growing. The final n per layer is in the summary.
//
// Validation split: whole groups (BodySample::group, e.g. one labelled
// interval: its windows overlap and are nearly copies of each other) go to
// validation until `validation_fraction` of the samples is reached; samples
// with group -1 are their own group. The returned network is the one of
// the best validation epoch (accuracy, ties broken by lower loss).
//
//   bcm::perception::BodyNetwork net(config);
//   net.InitializeRandom(1);
//   bcm::perception::BodyTrainerOptions options;
//   auto summary = bcm::perception::TrainBodyNetwork(options, samples, &net);
//   std::cout << summary.BriefReport();
#ifndef BCM_PERCEPTION_BODY_BODY_TRAINER_H_
#define BCM_PERCEPTION_BODY_BODY_TRAINER_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/perception/body/body_network.h"
#include "bcm/perception/body/body_window.h"

namespace bcm::perception {

// One labelled window, encoded (EncodeBodyWindow): D x T.
struct BodySample {
  Eigen::MatrixXd window;
  int label = 0;   // class index in [0, K)
  int group = -1;  // samples of one group go to the same split; -1 = alone
};

struct BodyTrainerOptions {
  int max_epochs = 60;          // >= 1
  int batch_size = 32;          // >= 1
  double learning_rate = 3e-3;  // Adam step, > 0
  double beta1 = 0.9;           // Adam moment decays, in [0, 1)
  double beta2 = 0.999;
  double epsilon = 1e-8;       // > 0
  double weight_decay = 1e-4;  // decoupled, weights only (not biases), >= 0
  // Fraction of the samples held out for early stopping, in [0, 0.9]; 0 =
  // no validation: all epochs run and the last network is returned.
  double validation_fraction = 0.2;
  int patience = 15;  // epochs without a better validation result, >= 1
  std::uint64_t seed = 1;
  bool augment = true;
  BodyAugmentation augmentation;
  struct Growth {
    bool enabled = true;          // only for the DHN kinds
    int every_epochs = 5;         // >= 1
    int step = 4;                 // units added at once, >= 1
    int max_units = 64;           // n never exceeds this, >= 1
    double gate_threshold = 0.5;  // in (0, 1)
  } growth;
  bool IsValid(std::string* why) const;
};

struct BodyEpochRecord {
  int epoch = 0;  // 1-based
  double train_loss = 0.0;
  double train_accuracy = 0.0;  // on the augmented batches
  double validation_loss = 0.0;
  double validation_accuracy = 0.0;  // 0 without validation
  std::vector<int> growing_units;    // n per layer during this epoch
};

struct BodyTrainingSummary {
  int train_samples = 0;
  int validation_samples = 0;
  std::vector<BodyEpochRecord> epochs;
  int best_epoch = 0;  // 1-based epoch of the returned network
  bool early_stopped = false;
  std::vector<int> growing_units;   // n per layer of the returned network
  std::vector<std::string> growth;  // one line per growth decision
  std::string BriefReport() const;
};

// Trains `network` in place (it must be initialised; its config gives the
// kind and the starting n). Throws std::invalid_argument for invalid
// options; InputError, before touching `network`, for no samples, a window
// of the wrong shape or with a non-finite value, a label outside [0, K),
// or a class without training samples; InputError, with `network` as it
// was, when the training diverges (a non-finite training or validation
// loss: learning_rate too large). `progress` is called after each epoch.
[[nodiscard]] BodyTrainingSummary TrainBodyNetwork(
    const BodyTrainerOptions& options,
    const std::vector<BodySample>& samples,
    BodyNetwork* network,
    const std::function<void(const BodyEpochRecord&)>& progress = {});

// Class probabilities (K x N) of the samples' windows, batched.
Eigen::MatrixXd PredictBodyProbabilities(const BodyNetwork& network,
                                         const std::vector<BodySample>& samples);
// The most probable class of each sample.
std::vector<int> PredictBodyClasses(const BodyNetwork& network,
                                    const std::vector<BodySample>& samples);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_BODY_BODY_TRAINER_H_
