#include "bcm/perception/body/body_gru_dhn_inference.h"

#include <cmath>
#include <sstream>
#include <string>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

Eigen::VectorXf SigmoidOfBias(const Eigen::MatrixXd& b) {
  return (1.0 / (1.0 + (-b.col(0).array()).exp())).cast<float>().matrix();
}

}  // namespace

BodyGruDhnInference::BodyGruDhnInference(const BodyNetwork& network) {
  const BodyNetworkConfig& c = network.config();
  if (c.kind != BodyNetworkKind::kGruDhn) {
    throw InputError("BodyGruDhnInference: the network is of kind '" +
                     std::string(ToString(c.kind)) + "', not gru_dhn");
  }
  const BodyNetworkParams& p = network.params();
  frame_features_ = c.frame_features;
  window_frames_ = c.window_frames;
  width_ = c.width;
  const int T = window_frames_;
  w_in_ = p.w_in.cast<float>();
  b_in_ = p.b_in.col(0).cast<float>();
  w_out_ = p.w_out.cast<float>();
  b_out_ = p.b_out.col(0).cast<float>();
  auto make_gru = [T](const GruParams& src, const Eigen::VectorXf* input_scale) {
    Gru g;
    const int h = src.units();
    g.w_x = src.w_x.cast<float>();
    if (input_scale != nullptr) g.w_x = g.w_x * input_scale->asDiagonal();
    g.b = src.b.col(0).cast<float>();
    g.u_zr = src.u.topRows(2 * h).cast<float>();
    g.u_c = src.u.bottomRows(h).cast<float>();
    g.pre.resize(3 * h, T);
    g.h.resize(h, T);
    g.zr.resize(2 * h);
    g.c.resize(h);
    g.q.resize(h);
    g.state = Eigen::VectorXf::Zero(h);
    return g;
  };
  for (const GruDhnParams& l : p.gru_dhn) {
    Layer layer;
    const Eigen::VectorXf g1 = SigmoidOfBias(l.b_t1);
    layer.gru1 = make_gru(l.gru1, nullptr);
    layer.gru2 = make_gru(l.gru2, &g1);
    layer.g2 = SigmoidOfBias(l.b_t2);
    layer.one_minus_g2 = (1.0f - layer.g2.array()).matrix();
    layers_.push_back(std::move(layer));
  }
  input_.resize(frame_features_, T);
  x_.resize(width_, T);
  y_.resize(width_, T);
  xs_.resize(width_);
  ys_.resize(width_);
  probabilities_.resize(b_out_.size());
}

void BodyGruDhnInference::CheckInput(const double* x,
                                     Eigen::Index rows,
                                     Eigen::Index cols,
                                     const char* what,
                                     int expected_cols) const {
  if (rows != frame_features_ || cols != expected_cols) {
    std::ostringstream m;
    m << "BodyGruDhnInference::" << what << ": input is " << rows << " x " << cols
      << ", the network takes " << frame_features_ << " x " << expected_cols;
    throw InputError(m.str());
  }
  for (Eigen::Index k = 0; k < rows * cols; ++k) {
    if (!std::isfinite(x[k])) {
      std::ostringstream m;
      m << "BodyGruDhnInference::" << what << ": value (" << k % rows << ", " << k / rows << ") is "
        << x[k] << ", must be finite";
      throw InputError(m.str());
    }
  }
}

void BodyGruDhnInference::GruStep(Gru* g,
                                  const Eigen::Ref<const Eigen::VectorXf>& pre,
                                  const float* h_prev,
                                  Eigen::Ref<Eigen::VectorXf> h_out) {
  const Eigen::Index h = g->u_c.rows();
  if (h_prev == nullptr) {
    // Zero state: no recurrent products, h = z . c.
    h_out = ((1.0f + (-pre.head(h).array()).exp()).inverse() * pre.tail(h).array().tanh()).matrix();
    return;
  }
  const Eigen::Map<const Eigen::VectorXf> hp(h_prev, h);
  g->zr.noalias() = g->u_zr * hp;
  g->zr.array() = (1.0f + (-(g->zr.array() + pre.head(2 * h).array())).exp()).inverse();
  g->q = g->zr.tail(h).cwiseProduct(hp);
  g->c.noalias() = g->u_c * g->q;
  g->c.array() = (g->c.array() + pre.tail(h).array()).tanh();
  h_out = (hp.array() + g->zr.head(h).array() * (g->c.array() - hp.array())).matrix();
}

void BodyGruDhnInference::Softmax() {
  const float top = probabilities_.maxCoeff();
  probabilities_.array() = (probabilities_.array() - top).exp();
  probabilities_ /= probabilities_.sum();
}

const Eigen::VectorXf& BodyGruDhnInference::ClassifyWindow(const Eigen::MatrixXd& window) {
  CheckInput(window.data(), window.rows(), window.cols(), "ClassifyWindow", window_frames_);
  const int T = window_frames_;
  input_ = window.cast<float>();
  x_.noalias() = w_in_ * input_;
  x_.colwise() += b_in_;
  for (Layer& l : layers_) {
    for (Gru* g : {&l.gru1, &l.gru2}) {
      const Eigen::MatrixXf& in = g == &l.gru1 ? x_ : l.gru1.h;
      g->pre.noalias() = g->w_x * in;
      g->pre.colwise() += g->b;
      for (int t = 0; t < T; ++t) {
        GruStep(g, g->pre.col(t), t == 0 ? nullptr : g->h.col(t - 1).data(), g->h.col(t));
      }
    }
    y_.array() =
        l.gru2.h.array().colwise() * l.g2.array() + x_.array().colwise() * l.one_minus_g2.array();
    x_.swap(y_);
  }
  probabilities_.noalias() = w_out_ * x_.col(T - 1);
  probabilities_ += b_out_;
  Softmax();
  return probabilities_;
}

const Eigen::VectorXf& BodyGruDhnInference::Step(const Eigen::VectorXd& frame) {
  CheckInput(frame.data(), frame.rows(), frame.cols(), "Step", 1);
  input_.col(0) = frame.cast<float>();
  xs_.noalias() = w_in_ * input_.col(0);
  xs_ += b_in_;
  for (Layer& l : layers_) {
    for (Gru* g : {&l.gru1, &l.gru2}) {
      const Eigen::VectorXf& in = g == &l.gru1 ? xs_ : l.gru1.state;
      g->pre.col(0).noalias() = g->w_x * in;
      g->pre.col(0) += g->b;
      GruStep(g, g->pre.col(0), steps_ == 0 ? nullptr : g->state.data(), g->h.col(0));
      g->state = g->h.col(0);
    }
    ys_.array() = l.gru2.state.array() * l.g2.array() + xs_.array() * l.one_minus_g2.array();
    xs_.swap(ys_);
  }
  probabilities_.noalias() = w_out_ * xs_;
  probabilities_ += b_out_;
  Softmax();
  ++steps_;
  return probabilities_;
}

void BodyGruDhnInference::ResetState() {
  steps_ = 0;
  for (Layer& l : layers_) {
    l.gru1.state.setZero();
    l.gru2.state.setZero();
  }
}

double BodyGruDhnInference::FlopsPerWindow() const {
  const double T = window_frames_, m = width_, D = frame_features_;
  double flop = 2.0 * m * D * T + 2.0 * num_classes() * m;
  for (const Layer& l : layers_) {
    const double n = static_cast<double>(l.gru1.u_c.rows());
    flop += 2.0 * T * (3 * n * m + 3 * m * n) + 2.0 * (T - 1) * (3 * n * n + 3 * m * m);
  }
  return flop;
}

double BodyGruDhnInference::FlopsPerStep() const {
  const double m = width_, D = frame_features_;
  double flop = 2.0 * m * D + 2.0 * num_classes() * m;
  for (const Layer& l : layers_) {
    const double n = static_cast<double>(l.gru1.u_c.rows());
    flop += 2.0 * (3 * n * m + 3 * m * n + 3 * n * n + 3 * m * m);
  }
  return flop;
}

}  // namespace bcm::perception
