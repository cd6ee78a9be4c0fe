// Fast single-person inference of a trained GRU-DHN (body_network.h) in
// single precision: the weights are copied to float once, the gate
// T1 = sig(b_T1) is folded into the second GRU's input matrix, the input
// part of all three gates of a GRU is one product (for a window: one
// matrix product over all T steps), the recurrent part one product for the
// z and r gates and one for c, and every buffer is allocated in the
// constructor (ClassifyWindow and Step do not allocate).
//
// Pipeline: encoded window (body_window.h, D x T) or one encoded frame ->
// BodyGruDhnInference (here) -> K class probabilities. Training and the
// gradient checks stay in double (BodyNetwork); this class only reads a
// trained network. Its probabilities agree with BodyNetwork::Forward to
// float rounding (about 1e-6, tested).
//
// Two modes:
//   ClassifyWindow(window): the trained semantics; the recurrent state
//     starts at zero and is carried across the window's T frames; the
//     probabilities of the last step. Same result as BodyNetwork::Forward.
//   Step(frame): continuous recurrence; one new frame advances the state
//     carried from the previous Step (zero after ResetState) and gives the
//     probabilities at this step. After ResetState and T Steps over the
//     frames of a window the result equals ClassifyWindow of that window.
//
//   bcm::perception::BodyGruDhnInference fast(model.network);
//   const Eigen::VectorXf& p = fast.ClassifyWindow(encoded);  // K values
#ifndef BCM_PERCEPTION_BODY_BODY_GRU_DHN_INFERENCE_H_
#define BCM_PERCEPTION_BODY_BODY_GRU_DHN_INFERENCE_H_

#include <vector>

#include <Eigen/Core>

#include "bcm/perception/body/body_network.h"

namespace bcm::perception {

class BodyGruDhnInference {
 public:
  // Copies the network's weights. Throws InputError when the network is not
  // of kind kGruDhn.
  explicit BodyGruDhnInference(const BodyNetwork& network);

  // window: D x T (the network's frame_features x window_frames). Throws
  // InputError for another shape or a non-finite value (nothing changed).
  // The reference stays valid until the next call.
  const Eigen::VectorXf& ClassifyWindow(const Eigen::MatrixXd& window);

  // One frame (D values) with the carried state. Throws InputError for
  // another size or a non-finite value (state unchanged).
  const Eigen::VectorXf& Step(const Eigen::VectorXd& frame);
  void ResetState();
  int steps_since_reset() const { return steps_; }

  // After ClassifyWindow: the state of GRU `gru` (1 or 2) of `layer` after
  // the window's last step (a view, valid until the next call).
  Eigen::Ref<const Eigen::VectorXf> WindowEndState(int layer, int gru) const {
    const Gru& g = gru == 1 ? layers_[layer].gru1 : layers_[layer].gru2;
    return g.h.col(window_frames_ - 1);
  }

  int frame_features() const { return frame_features_; }
  int window_frames() const { return window_frames_; }
  int num_classes() const { return static_cast<int>(b_out_.size()); }
  // Multiply-adds x 2 of the matrix products of one window of T frames (the
  // figure the benchmarks divide by time; element-wise work not counted).
  double FlopsPerWindow() const;
  // The same for one Step with a carried (non-zero) state.
  double FlopsPerStep() const;

 private:
  struct Gru {
    Eigen::MatrixXf w_x;   // 3h x k (for gru2: columns scaled by sig(b_T1))
    Eigen::VectorXf b;     // 3h
    Eigen::MatrixXf u_zr;  // 2h x h
    Eigen::MatrixXf u_c;   // h x h
    // Scratch and state.
    Eigen::MatrixXf pre;  // 3h x T, input part of the gates
    Eigen::MatrixXf h;    // h x T, the states of a window
    Eigen::VectorXf zr, c, q, state;
  };
  struct Layer {
    Gru gru1, gru2;
    Eigen::VectorXf g2, one_minus_g2;  // sig(b_T2), 1 - sig(b_T2)
  };
  // x: rows x cols, column-major.
  void CheckInput(const double* x,
                  Eigen::Index rows,
                  Eigen::Index cols,
                  const char* what,
                  int expected_cols) const;
  // One GRU step: pre = input part (3h), h_prev (nullptr = zero state),
  // writes h_out (may alias nothing else).
  static void GruStep(Gru* g,
                      const Eigen::Ref<const Eigen::VectorXf>& pre,
                      const float* h_prev,
                      Eigen::Ref<Eigen::VectorXf> h_out);
  void Softmax();

  int frame_features_ = 0;
  int window_frames_ = 0;
  int width_ = 0;
  Eigen::MatrixXf w_in_;  // m x D
  Eigen::VectorXf b_in_;
  std::vector<Layer> layers_;
  Eigen::MatrixXf w_out_;  // K x m
  Eigen::VectorXf b_out_;
  Eigen::MatrixXf input_;    // D x T, the window in float
  Eigen::MatrixXf x_, y_;    // m x T, layer input and output
  Eigen::VectorXf xs_, ys_;  // m, the same for Step
  Eigen::VectorXf probabilities_;
  int steps_ = 0;
};

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_BODY_BODY_GRU_DHN_INFERENCE_H_
