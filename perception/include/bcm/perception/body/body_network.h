// The body behavior classifiers of the paper (Sec. 2.2): the GRU-based
// dynamic highway network (GRU-DHN) and, as baselines, the plain DHN and a
// highway network, built from body_layers.h; and their model file.
//
// Pipeline: encoded windows (body_window.h, 54 x 5 per window) ->
// BodyNetwork (here) -> class probabilities; trained by TrainBodyNetwork
// (body_trainer.h), run frame by frame by BodyBehaviorClassifier
// (body_classifier.h).
//
// Architecture (m = width, n_l = growing units of layer l, T = frames):
//   kGruDhn:  X0_t = W_in x_t + b_in (each frame projected to R^m), then L
//             GRU-DHN layers over the T steps (state carried across the
//             window, zero at its start), softmax(W_out y_T + b_out) on the
//             last step.
//   kDhn:     no recurrence: X0 = W_in [x_1; ...; x_T] + b_in (the window
//             concatenated), L DHN layers (10)-(11), softmax.
//   kHighway: as kDhn with L highway layers (9).
// Input of Forward: D x (T * B) frames, time-major (column t * B + b is
// frame t of window b), D = frame_features.
//
// Model file (text, version 1; SaveBodyModel writes it atomically):
//   bcm-body-model 1
//   kind gru_dhn|dhn|highway
//   window_frames 5
//   frame_features 54
//   input_layout coco18_xy_mask
//   normalisation window_hip_centre_torso
//   width 32
//   layers 2
//   growing_units 8 12            (DHN kinds; one value per layer)
//   classes 3 stand sit pick_up
//   tensor <name> <rows> <cols>   then <rows> lines of <cols> numbers, for
//   ...                            every tensor in layout order
//   end
// Numbers are written with 17 significant digits (exact round trip).
// LoadBodyModel checks every line (keyword, count, name and shape against
// the layout the header implies, finite numbers, nothing after `end`) and
// throws ParseError with the line and field; the model passed in is left
// unchanged.
//
//   bcm::perception::BodyNetworkConfig config;  // GRU-DHN, 5 x 54 -> 3
//   bcm::perception::BodyNetwork net(config);
//   net.InitializeRandom(7);
//   bcm::perception::BodyNetwork::Workspace ws;
//   net.Forward(frames, &ws);        // ws.probabilities: 3 x B
#ifndef BCM_PERCEPTION_BODY_BODY_NETWORK_H_
#define BCM_PERCEPTION_BODY_BODY_NETWORK_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/perception/body/body_layers.h"
#include "bcm/perception/body/body_window.h"

namespace bcm::perception {

enum class BodyNetworkKind : int { kGruDhn = 0, kDhn = 1, kHighway = 2 };
// "gru_dhn", "dhn", "highway"; FromString throws InputError listing them.
std::string_view ToString(BodyNetworkKind kind);
BodyNetworkKind BodyNetworkKindFromString(std::string_view name);

struct BodyNetworkConfig {
  BodyNetworkKind kind = BodyNetworkKind::kGruDhn;
  int window_frames = kBodyWindowFrames;    // T, >= 1
  int frame_features = kBodyFrameFeatures;  // D, >= 1
  int width = 32;                           // m, pass units, >= 1
  int layers = 2;                           // L, >= 1
  // n per layer for the DHN kinds (size == layers, each >= 1); empty for
  // kHighway.
  std::vector<int> growing_units = {8, 8};
  int num_classes = 3;  // >= 2
  bool IsValid(std::string* why) const;
  bool operator==(const BodyNetworkConfig& o) const;
};

// Every tensor of a network. Unused vectors stay empty (highway for the
// DHN kinds, and so on).
struct BodyNetworkParams {
  Eigen::MatrixXd w_in, b_in;
  std::vector<HighwayParams> highway;
  std::vector<DhnParams> dhn;
  std::vector<GruDhnParams> gru_dhn;
  Eigen::MatrixXd w_out, b_out;
  // Calls f(name, tensor) for every tensor in the model file's order;
  // names are "w_in", "layer0.gru1.w_x", ..., "w_out", "b_out".
  template <class Self, class F>
  static void ForEach(Self& self, const std::string& prefix, F&& f) {
    f(prefix + "w_in", self.w_in);
    f(prefix + "b_in", self.b_in);
    for (std::size_t l = 0; l < self.highway.size(); ++l)
      HighwayParams::ForEach(self.highway[l], prefix + "layer" + std::to_string(l) + ".", f);
    for (std::size_t l = 0; l < self.dhn.size(); ++l)
      DhnParams::ForEach(self.dhn[l], prefix + "layer" + std::to_string(l) + ".", f);
    for (std::size_t l = 0; l < self.gru_dhn.size(); ++l)
      GruDhnParams::ForEach(self.gru_dhn[l], prefix + "layer" + std::to_string(l) + ".", f);
    f(prefix + "w_out", self.w_out);
    f(prefix + "b_out", self.b_out);
  }
};

class BodyNetwork {
 public:
  // Forward results and the intermediate values Backward needs. Reused for
  // batches of the same size, it does not allocate.
  struct Workspace {
    int batch = 0;
    Eigen::MatrixXd concat, x0, logits, probabilities;  // probabilities: K x B
    std::vector<HighwayCache> highway;
    std::vector<DhnCache> dhn;
    std::vector<GruDhnCache> gru_dhn;
    Eigen::MatrixXd d_top, d_x;  // backward scratch
  };

  // All tensors zero. Throws std::invalid_argument for an invalid config.
  explicit BodyNetwork(const BodyNetworkConfig& config);

  const BodyNetworkConfig& config() const { return config_; }
  const BodyNetworkParams& params() const { return params_; }
  BodyNetworkParams& mutable_params() { return params_; }
  int NumParameters() const;

  // Weights uniform in +-1/sqrt(fan in), biases 0, except the gate biases:
  // b_T1 = 0 (T1 = 0.5, the growth rule's reference) and b_T2, b_T =
  // -1 (the carry path dominates at first, as usual for highway nets).
  void InitializeRandom(std::uint64_t seed);

  // frames: D x (T * B), B >= 1. Throws InputError for a wrong row count,
  // a column count that is not a multiple of T, or a non-finite value.
  void Forward(const Eigen::MatrixXd& frames, Workspace* ws) const;
  // Mean cross-entropy of the last Forward against `labels` (size B, each
  // in [0, K)); adds its gradient to `grad` (shaped like params(), e.g.
  // from ZeroGradient()). Throws InputError for bad labels.
  double Backward(Workspace* ws, const std::vector<int>& labels, BodyNetworkParams* grad) const;
  BodyNetworkParams ZeroGradient() const;

  // The growing-unit gates T1 = sig(b_T1) of a DHN-kind layer.
  Eigen::VectorXd GrowingGates(int layer) const;
  // Adds `added` growing units to `layer` (DHN kinds): their incoming
  // weights random (seeded), their outgoing weights zero (the network's
  // output is unchanged), b_T1 = 0. `moments`, when given (Adam state
  // shaped like params()), grows with zeros. Throws InputError for a bad
  // layer, `added` < 1 or the highway kind.
  void GrowUnits(int layer,
                 int added,
                 std::uint64_t seed,
                 std::vector<BodyNetworkParams*> moments = {});

 private:
  BodyNetworkConfig config_;
  BodyNetworkParams params_;
};

// A trained network with what is needed to feed it.
struct BodyModel {
  BodyNetwork network{BodyNetworkConfig{}};
  std::vector<std::string> class_names = {"stand", "sit", "pick_up"};  // size K, unique, no spaces
  std::string input_layout{kBodyInputLayout};
  std::string normalisation{kBodyNormalisation};
};

// Throws InputError for class names that do not match the network (count,
// empty, whitespace, duplicates) or an unknown input layout or normalisation.
void ValidateBodyModel(const BodyModel& model);
// ValidateBodyModel, then writes; IoError when the file cannot be written.
void SaveBodyModel(const BodyModel& model, const std::string& path);
std::string BodyModelToString(const BodyModel& model);
// Throws InputError for a missing file, ParseError for any defect; `*model`
// is only assigned after the whole file was read and checked.
void LoadBodyModel(const std::string& path, BodyModel* model);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_BODY_BODY_NETWORK_H_
