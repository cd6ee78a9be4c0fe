// Evaluation of body behavior recognition (paper Sec. 4.1, Table 3):
// labelled sliding windows from the UTKinect-Action3D skeletons (5 frames
// shifted by 1 at 5 fps, projected to 2D), classification metrics
// (accuracy, per-class precision / recall / F1, confusion matrix) and a
// simple baseline, the nearest class mean of the encoded windows.
//
// Pipeline: LoadUtkinect (utkinect_reader.h) -> MakeUtkinectWindows (here:
// KinectProjector, perception::EncodeBodyWindow) -> TrainBodyNetwork / Predict ->
// ComputeClassificationMetrics.
//
// UTKinect windows. Each sequence is resampled to 5 fps and projected
// (kinect_projection.h). A window of T consecutive frames is labelled with
// the protocol's action whose interval contains all its frame times
// (body-3: sitDown, standUp, pickUp; all-10: the ten actions); windows in
// no such interval are counted as `outside`, windows inside two as
// `ambiguous`, windows that cannot be normalised as `not_normalisable`;
// none of them is a sample. The class index is the action's position in
// ProtocolActions(protocol). `phases` > 1 adds copies resampled on shifted
// 5 fps grids (offsets k / (5 * phases) s), a training-time augmentation;
// evaluation uses phases = 1. The samples' group is the labelled interval
// (sequence, action), so that a validation split never shares an interval
// with training.
//
//   auto data = bcm::evaluation::LoadUtkinect(dir, {{"s04", "s05"}});
//   auto test = bcm::evaluation::MakeUtkinectWindows(data, UtkinectProtocol::kBody3, {});
//   auto predicted = bcm::perception::PredictBodyClasses(net, test.samples);
//   auto metrics = bcm::evaluation::ComputeClassificationMetrics(
//       test.Labels(), predicted, test.class_names);
//   std::cout << metrics.ToJson();
#ifndef BCM_EVALUATION_BODY_BODY_EVALUATION_H_
#define BCM_EVALUATION_BODY_BODY_EVALUATION_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/evaluation/datasets/kinect_projection.h"
#include "bcm/evaluation/datasets/utkinect_reader.h"
#include "bcm/perception/body/body_trainer.h"

namespace bcm::evaluation {

struct ClassificationMetrics {
  std::vector<std::string> class_names;
  Eigen::MatrixXi confusion;  // K x K, row = true class, column = predicted
  int windows = 0;
  double accuracy = 0.0;
  // Per class. A class never predicted has precision 0; a class without
  // windows has recall 0; F1 is 0 when precision + recall is 0.
  std::vector<double> precision, recall, f1;
  std::vector<int> support;  // windows per true class
  // {"accuracy":...,"per_class":{"name":{"precision":...,"recall":...,
  //  "f1":...,"support":...}},"confusion":[[...]],"windows":N}
  std::string ToJson() const;
  // A Table 3 style text table.
  std::string ToTable() const;
};

// Throws InputError for different sizes, no windows, fewer than 2 classes
// or a label outside [0, K).
ClassificationMetrics ComputeClassificationMetrics(const std::vector<int>& truth,
                                                   const std::vector<int>& predicted,
                                                   const std::vector<std::string>& class_names);

// Nearest class mean of the encoded windows (Euclidean over all D * T
// values, mask included): the simple baseline.
class NearestClassMean {
 public:
  // Throws InputError for no samples, windows of different shapes, a label
  // outside [0, num_classes) or a class without samples.
  void Fit(const std::vector<perception::BodySample>& samples, int num_classes);
  // Throws InputError before Fit or for a window of another shape.
  int Predict(const Eigen::MatrixXd& window) const;
  std::vector<int> Predict(const std::vector<perception::BodySample>& samples) const;
  const std::vector<Eigen::MatrixXd>& means() const { return means_; }

 private:
  std::vector<Eigen::MatrixXd> means_;
};

struct UtkinectWindowOptions {
  KinectProjector::Options projector;                 // 640 x 480, f = 525, 5 fps
  int window_frames = perception::kBodyWindowFrames;  // >= 1
  int phases = 1;                                     // resampling grids, >= 1
  bool IsValid(std::string* why) const;
};

struct UtkinectWindowSummary {
  int sequences = 0;
  int frames = 0;   // projected frames (all phases)
  int windows = 0;  // samples made
  int outside = 0;
  int ambiguous = 0;
  int not_normalisable = 0;
  std::vector<int> per_class;
  std::string BriefReport() const;
};

struct LabelledBodyWindows {
  std::vector<perception::BodySample> samples;
  std::vector<std::string> class_names;  // ToString of the protocol's actions
  std::vector<std::string> sources;      // per sample: "s01_e01 t=12.40s phase 0"
  UtkinectWindowSummary summary;
  std::vector<int> Labels() const;
};

// Throws std::invalid_argument for invalid options; InputError from the
// projection for an invalid sequence.
LabelledBodyWindows MakeUtkinectWindows(const UtkinectDataset& data,
                                        UtkinectProtocol protocol,
                                        const UtkinectWindowOptions& options);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_BODY_BODY_EVALUATION_H_
