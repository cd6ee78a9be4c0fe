#include "bcm/perception/body/body_layers.h"

#include <cmath>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

double Sigmoid(double v) { return 1.0 / (1.0 + std::exp(-v)); }

// An expression, so that assigning it to a sized vector does not allocate.
auto SigmoidOf(const Eigen::MatrixXd& b) { return b.col(0).unaryExpr(&Sigmoid); }

}  // namespace

void HighwayForward(const HighwayParams& p, const Eigen::MatrixXd& x, HighwayCache* c) {
  BCM_CHECK(x.rows() == p.w_h.cols(), "highway input rows " << x.rows() << " != " << p.w_h.cols());
  c->x = x;
  c->pre_h.noalias() = p.w_h * x;
  c->pre_h.colwise() += p.b_h.col(0);
  c->h = c->pre_h.cwiseMax(0.0);
  c->gate.noalias() = p.w_t * x;
  c->gate.colwise() += p.b_t.col(0);
  c->gate = c->gate.unaryExpr(&Sigmoid);
  c->y = (c->h.array() * c->gate.array() + x.array() * (1.0 - c->gate.array())).matrix();
}

void HighwayBackward(const HighwayParams& p,
                     const HighwayCache& c,
                     const Eigen::MatrixXd& dy,
                     HighwayParams* grad,
                     Eigen::MatrixXd* dx) {
  const Eigen::MatrixXd d_pre_h =
      (dy.array() * c.gate.array() * (c.pre_h.array() > 0.0).cast<double>()).matrix();
  const Eigen::MatrixXd d_pre_t =
      (dy.array() * (c.h.array() - c.x.array()) * c.gate.array() * (1.0 - c.gate.array())).matrix();
  grad->w_h.noalias() += d_pre_h * c.x.transpose();
  grad->b_h += d_pre_h.rowwise().sum();
  grad->w_t.noalias() += d_pre_t * c.x.transpose();
  grad->b_t += d_pre_t.rowwise().sum();
  *dx = (dy.array() * (1.0 - c.gate.array())).matrix();
  dx->noalias() += p.w_h.transpose() * d_pre_h;
  dx->noalias() += p.w_t.transpose() * d_pre_t;
}

void DhnForward(const DhnParams& p, const Eigen::MatrixXd& x, DhnCache* c) {
  BCM_CHECK(x.rows() == p.w_h1.cols(), "DHN input rows " << x.rows() << " != " << p.w_h1.cols());
  c->x = x;
  c->g1 = SigmoidOf(p.b_t1);
  c->g2 = SigmoidOf(p.b_t2);
  c->pre1.noalias() = p.w_h1 * x;
  c->pre1.colwise() += p.b_h1.col(0);
  c->h1 = c->pre1.cwiseMax(0.0);
  c->d = c->g1.asDiagonal() * c->h1;
  c->pre2.noalias() = p.w_h2 * c->d;
  c->pre2.colwise() += p.b_h2.col(0);
  c->h2 = c->pre2.cwiseMax(0.0);
  c->y = c->g2.asDiagonal() * c->h2;
  c->y.noalias() += (1.0 - c->g2.array()).matrix().asDiagonal() * x;
}

void DhnBackward(const DhnParams& p,
                 const DhnCache& c,
                 const Eigen::MatrixXd& dy,
                 DhnParams* grad,
                 Eigen::MatrixXd* dx) {
  const Eigen::ArrayXd g1 = c.g1.array(), g2 = c.g2.array();
  grad->b_t2.col(0).array() +=
      (dy.array() * (c.h2.array() - c.x.array())).rowwise().sum() * g2 * (1.0 - g2);
  const Eigen::MatrixXd d_pre2 =
      (g2.matrix().asDiagonal() * dy).cwiseProduct((c.pre2.array() > 0.0).cast<double>().matrix());
  grad->w_h2.noalias() += d_pre2 * c.d.transpose();
  grad->b_h2 += d_pre2.rowwise().sum();
  const Eigen::MatrixXd dd = p.w_h2.transpose() * d_pre2;
  grad->b_t1.col(0).array() += (dd.array() * c.h1.array()).rowwise().sum() * g1 * (1.0 - g1);
  const Eigen::MatrixXd d_pre1 =
      (g1.matrix().asDiagonal() * dd).cwiseProduct((c.pre1.array() > 0.0).cast<double>().matrix());
  grad->w_h1.noalias() += d_pre1 * c.x.transpose();
  grad->b_h1 += d_pre1.rowwise().sum();
  *dx = (1.0 - g2).matrix().asDiagonal() * dy;
  dx->noalias() += p.w_h1.transpose() * d_pre1;
}

void GruForward(const GruParams& p, const Eigen::MatrixXd& a, int steps, GruCache* c) {
  const int h = p.units();
  BCM_CHECK(steps > 0 && a.cols() % steps == 0,
            "GRU input of " << a.cols() << " columns is not " << steps << " steps");
  BCM_CHECK(a.rows() == p.w_x.cols(), "GRU input rows " << a.rows() << " != " << p.w_x.cols());
  const int batch = static_cast<int>(a.cols()) / steps;
  const int n = static_cast<int>(a.cols());
  c->steps = steps;
  c->batch = batch;
  c->a = a;
  c->pre_x.resize(3 * h, n);
  c->pre_x.noalias() = p.w_x * a;
  c->pre_x.colwise() += p.b.col(0);
  c->z.resize(h, n);
  c->r.resize(h, n);
  c->c.resize(h, n);
  c->q.resize(h, n);
  c->h.resize(h, n);
  c->zr.resize(2 * h, batch);
  for (int t = 0; t < steps; ++t) {
    const int col = t * batch;
    if (t == 0) {
      c->zr = c->pre_x.block(0, col, 2 * h, batch);
    } else {
      c->zr.noalias() = p.u.topRows(2 * h) * c->h.middleCols(col - batch, batch);
      c->zr += c->pre_x.block(0, col, 2 * h, batch);
    }
    c->z.middleCols(col, batch) = c->zr.topRows(h).unaryExpr(&Sigmoid);
    c->r.middleCols(col, batch) = c->zr.bottomRows(h).unaryExpr(&Sigmoid);
    if (t == 0) {
      c->q.middleCols(col, batch).setZero();
      c->c.middleCols(col, batch) = c->pre_x.block(2 * h, col, h, batch).array().tanh().matrix();
      c->h.middleCols(col, batch) =
          (c->z.middleCols(col, batch).array() * c->c.middleCols(col, batch).array()).matrix();
    } else {
      const auto h_prev = c->h.middleCols(col - batch, batch);
      c->q.middleCols(col, batch) = (c->r.middleCols(col, batch).array() * h_prev.array()).matrix();
      c->c.middleCols(col, batch).noalias() = p.u.bottomRows(h) * c->q.middleCols(col, batch);
      c->c.middleCols(col, batch) =
          (c->c.middleCols(col, batch) + c->pre_x.block(2 * h, col, h, batch))
              .array()
              .tanh()
              .matrix();
      c->h.middleCols(col, batch) =
          ((1.0 - c->z.middleCols(col, batch).array()) * h_prev.array() +
           c->z.middleCols(col, batch).array() * c->c.middleCols(col, batch).array())
              .matrix();
    }
  }
}

void GruBackward(const GruParams& p,
                 const GruCache& c,
                 const Eigen::MatrixXd& dh_out,
                 GruParams* grad,
                 Eigen::MatrixXd* da) {
  const int h = p.units();
  const int batch = c.batch;
  Eigen::MatrixXd d_pre(3 * h, c.h.cols());
  Eigen::MatrixXd dh(h, batch), dq(h, batch), carry = Eigen::MatrixXd::Zero(h, batch);
  for (int t = c.steps - 1; t >= 0; --t) {
    const int col = t * batch;
    dh = dh_out.middleCols(col, batch) + carry;
    const auto z = c.z.middleCols(col, batch).array();
    const auto r = c.r.middleCols(col, batch).array();
    const auto cc = c.c.middleCols(col, batch).array();
    auto dz_pre = d_pre.block(0, col, h, batch);
    auto dr_pre = d_pre.block(h, col, h, batch);
    auto dc_pre = d_pre.block(2 * h, col, h, batch);
    dc_pre = (dh.array() * z * (1.0 - cc * cc)).matrix();
    if (t == 0) {
      // h_{-1} = 0: no recurrent terms.
      dz_pre = (dh.array() * cc * z * (1.0 - z)).matrix();
      dr_pre.setZero();
      break;
    }
    const auto h_prev = c.h.middleCols(col - batch, batch).array();
    dz_pre = (dh.array() * (cc - h_prev) * z * (1.0 - z)).matrix();
    dq.noalias() = p.u.bottomRows(h).transpose() * dc_pre;
    dr_pre = (dq.array() * h_prev * r * (1.0 - r)).matrix();
    carry = (dh.array() * (1.0 - z) + dq.array() * r).matrix();
    carry.noalias() += p.u.topRows(2 * h).transpose() * d_pre.block(0, col, 2 * h, batch);
    grad->u.topRows(2 * h).noalias() +=
        d_pre.block(0, col, 2 * h, batch) * c.h.middleCols(col - batch, batch).transpose();
    grad->u.bottomRows(h).noalias() += dc_pre * c.q.middleCols(col, batch).transpose();
  }
  grad->w_x.noalias() += d_pre * c.a.transpose();
  grad->b += d_pre.rowwise().sum();
  da->noalias() = p.w_x.transpose() * d_pre;
}

void GruDhnForward(const GruDhnParams& p, const Eigen::MatrixXd& x, int steps, GruDhnCache* c) {
  c->g1 = SigmoidOf(p.b_t1);
  c->g2 = SigmoidOf(p.b_t2);
  GruForward(p.gru1, x, steps, &c->gru1);
  c->d.noalias() = c->g1.asDiagonal() * c->gru1.h;
  GruForward(p.gru2, c->d, steps, &c->gru2);
  c->y.noalias() = c->g2.asDiagonal() * c->gru2.h;
  c->y.noalias() += (1.0 - c->g2.array()).matrix().asDiagonal() * x;
}

void GruDhnBackward(const GruDhnParams& p,
                    const GruDhnCache& c,
                    const Eigen::MatrixXd& dy,
                    GruDhnParams* grad,
                    Eigen::MatrixXd* dx) {
  const Eigen::ArrayXd g1 = c.g1.array(), g2 = c.g2.array();
  const Eigen::MatrixXd& x = c.gru1.a;
  grad->b_t2.col(0).array() +=
      (dy.array() * (c.gru2.h.array() - x.array())).rowwise().sum() * g2 * (1.0 - g2);
  const Eigen::MatrixXd ds2 = g2.matrix().asDiagonal() * dy;
  Eigen::MatrixXd dd;
  GruBackward(p.gru2, c.gru2, ds2, &grad->gru2, &dd);
  grad->b_t1.col(0).array() += (dd.array() * c.gru1.h.array()).rowwise().sum() * g1 * (1.0 - g1);
  const Eigen::MatrixXd ds1 = g1.matrix().asDiagonal() * dd;
  GruBackward(p.gru1, c.gru1, ds1, &grad->gru1, dx);
  dx->noalias() += (1.0 - g2).matrix().asDiagonal() * dy;
}

}  // namespace bcm::perception
