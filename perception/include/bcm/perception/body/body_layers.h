// The layers of the body behavior networks (paper Sec. 2.2, Eqs. 9-11),
// forward and backward, written by hand on Eigen matrices: the highway
// layer (9), the dynamic highway network (DHN) layer (10)-(11) and its
// GRU-based form, in which both sublayers are GRU cells whose state is
// carried across the time steps of a window.
//
// Pipeline: normalised 5-frame windows (body_window.h) -> BodyNetwork
// (body_network.h, built from these layers) -> body behavior probabilities.
//
// Conventions. Every tensor is a column-major Eigen::MatrixXd; a bias is a
// one-column matrix. A batch of B samples is B columns. A sequence of T
// steps of a batch is one matrix of T * B columns, time-major: column
// t * B + b is step t of sample b, so that the input part of every gate is
// one matrix product for all steps and samples. Backward functions ADD
// their parameter gradients to `grad` (zero it first) and write the
// gradient with respect to the layer input to `dx`.
//
// Equations (sig = logistic sigmoid, . = element-wise product):
//   highway (9):  y = relu(W_H x + b_H) . sig(W_T x + b_T) + x . (1 - sig(W_T x + b_T))
//   DHN (10):     d = sig(b_T1) . relu(W_H1 X + b_H1)                 d in R^n
//       (11):     y = sig(b_T2) . relu(W_H2 d + b_H2) + (1 - sig(b_T2)) . X   X, y in R^m
//   GRU cell (Cho et al. 2014), input a_t, state h_{t-1} (h_{-1} = 0):
//     z = sig(W_z a + U_z h + b_z), r = sig(W_r a + U_r h + b_r),
//     c = tanh(W_c a + U_c (r . h) + b_c), h_t = (1 - z) . h + z . c
//   GRU-DHN: s1_t = GRU1(X_t, s1_{t-1}) in R^n, d_t = sig(b_T1) . s1_t,
//            s2_t = GRU2(d_t, s2_{t-1}) in R^m,
//            y_t = sig(b_T2) . s2_t + (1 - sig(b_T2)) . X_t.
//   The recurrent state is the GRU's own (ungated) h; the bias-only gates
//   T1, T2 act on what a sublayer passes on, exactly as in (10)-(11).
//
//   bcm::perception::DhnParams p = ...;  // w_h1: n x m, w_h2: m x n, ...
//   bcm::perception::DhnCache cache;
//   bcm::perception::DhnForward(p, x, &cache);          // cache.y: m x B
//   bcm::perception::DhnParams grad = ZeroLike(p);
//   Eigen::MatrixXd dx;
//   bcm::perception::DhnBackward(p, cache, dy, &grad, &dx);
#ifndef BCM_PERCEPTION_BODY_BODY_LAYERS_H_
#define BCM_PERCEPTION_BODY_BODY_LAYERS_H_

#include <string>

#include <Eigen/Core>

namespace bcm::perception {

// Highway layer (9): x, y in R^m. w_h, w_t: m x m; b_h, b_t: m x 1.
struct HighwayParams {
  Eigen::MatrixXd w_h, b_h, w_t, b_t;
  template <class Self, class F>
  static void ForEach(Self& self, const std::string& prefix, F&& f) {
    f(prefix + "w_h", self.w_h);
    f(prefix + "b_h", self.b_h);
    f(prefix + "w_t", self.w_t);
    f(prefix + "b_t", self.b_t);
  }
};

// DHN layer (10)-(11): m pass units, n growing units. w_h1: n x m,
// b_h1: n x 1, b_t1: n x 1, w_h2: m x n, b_h2: m x 1, b_t2: m x 1.
struct DhnParams {
  Eigen::MatrixXd w_h1, b_h1, b_t1, w_h2, b_h2, b_t2;
  int growing_units() const { return static_cast<int>(b_t1.rows()); }
  template <class Self, class F>
  static void ForEach(Self& self, const std::string& prefix, F&& f) {
    f(prefix + "w_h1", self.w_h1);
    f(prefix + "b_h1", self.b_h1);
    f(prefix + "b_t1", self.b_t1);
    f(prefix + "w_h2", self.w_h2);
    f(prefix + "b_h2", self.b_h2);
    f(prefix + "b_t2", self.b_t2);
  }
};

// A GRU cell with k inputs and h units: the three gates stacked in the
// order z, r, c. w_x: 3h x k, u: 3h x h, b: 3h x 1.
struct GruParams {
  Eigen::MatrixXd w_x, u, b;
  int units() const { return static_cast<int>(u.cols()); }
  template <class Self, class F>
  static void ForEach(Self& self, const std::string& prefix, F&& f) {
    f(prefix + "w_x", self.w_x);
    f(prefix + "u", self.u);
    f(prefix + "b", self.b);
  }
};

// GRU-DHN layer: gru1 (m inputs, n units), gru2 (n inputs, m units),
// b_t1: n x 1, b_t2: m x 1.
struct GruDhnParams {
  GruParams gru1, gru2;
  Eigen::MatrixXd b_t1, b_t2;
  int growing_units() const { return static_cast<int>(b_t1.rows()); }
  template <class Self, class F>
  static void ForEach(Self& self, const std::string& prefix, F&& f) {
    GruParams::ForEach(self.gru1, prefix + "gru1.", f);
    f(prefix + "b_t1", self.b_t1);
    GruParams::ForEach(self.gru2, prefix + "gru2.", f);
    f(prefix + "b_t2", self.b_t2);
  }
};

// A copy of `p` with every tensor set to zero (same shapes).
template <class P>
P ZeroLike(const P& p) {
  P z = p;
  P::ForEach(z, "", [](const std::string&, Eigen::MatrixXd& t) { t.setZero(); });
  return z;
}

// Intermediate values kept by the forward passes for the backward passes.
// Reusing a cache for inputs of the same size does not allocate.
struct HighwayCache {
  Eigen::MatrixXd x, pre_h, h, gate, y;
};
struct DhnCache {
  Eigen::MatrixXd x, pre1, h1, d, pre2, h2, y;
  Eigen::VectorXd g1, g2;
};
struct GruCache {
  int steps = 0, batch = 0;
  Eigen::MatrixXd a;              // k x TB, the input
  Eigen::MatrixXd pre_x;          // 3h x TB, w_x a + b
  Eigen::MatrixXd z, r, c, q, h;  // h x TB each; q = r . h_{t-1}; h = the states
  Eigen::MatrixXd zr;             // 2h x B scratch
};
struct GruDhnCache {
  GruCache gru1, gru2;
  Eigen::MatrixXd d, y;  // n x TB, m x TB
  Eigen::VectorXd g1, g2;
};

// x: m x B.
void HighwayForward(const HighwayParams& p, const Eigen::MatrixXd& x, HighwayCache* cache);
void HighwayBackward(const HighwayParams& p,
                     const HighwayCache& cache,
                     const Eigen::MatrixXd& dy,
                     HighwayParams* grad,
                     Eigen::MatrixXd* dx);

// x: m x B.
void DhnForward(const DhnParams& p, const Eigen::MatrixXd& x, DhnCache* cache);
void DhnBackward(const DhnParams& p,
                 const DhnCache& cache,
                 const Eigen::MatrixXd& dy,
                 DhnParams* grad,
                 Eigen::MatrixXd* dx);

// a: k x (steps * batch), time-major. cache->h holds the states.
void GruForward(const GruParams& p, const Eigen::MatrixXd& a, int steps, GruCache* cache);
// dh: the gradient on every state h_t (h x TB).
void GruBackward(const GruParams& p,
                 const GruCache& cache,
                 const Eigen::MatrixXd& dh,
                 GruParams* grad,
                 Eigen::MatrixXd* da);

// x: m x (steps * batch), time-major; cache->y the same shape.
void GruDhnForward(const GruDhnParams& p, const Eigen::MatrixXd& x, int steps, GruDhnCache* cache);
void GruDhnBackward(const GruDhnParams& p,
                    const GruDhnCache& cache,
                    const Eigen::MatrixXd& dy,
                    GruDhnParams* grad,
                    Eigen::MatrixXd* dx);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_BODY_BODY_LAYERS_H_
