#include "bcm/cognition/beta_distribution.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "bcm/core/error.h"

namespace bcm::cognition {
namespace {

void CheckShape(const char* where, double a, double b) {
  if (!(std::isfinite(a) && a > 0.0) || !(std::isfinite(b) && b > 0.0)) {
    std::ostringstream os;
    os << where << ": shape parameters a = " << a << ", b = " << b
       << " must both be finite and > 0";
    throw InputError(os.str());
  }
}

// Continued fraction for I_x(a, b) (modified Lentz), valid and fast for
// x < (a + 1) / (a + b + 2).
// The continued fraction of I_x(a, b) (Numerical Recipes 6.4, eq. 6.4.5):
// 1 / (1 + d1 / (1 + d2 / (1 + ...))), d_n = p_n / q_n. Evaluated by the
// forward recurrence of the convergents A_n / B_n after the equivalence
// transformation by q_n (A_n = q_n A_(n-1) + q_(n-1) p_n A_(n-2), the same
// for B), so a term needs no division; the convergents are rescaled before
// they overflow and compared once per pair of terms (one division instead
// of Lentz's six). Checked against closed forms and binomial sums to 1e-13
// (beta_distribution_test).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr double kEps = 1e-16;
  constexpr double kBig = 1e150, kSmall = 1e-150;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  // Convergents of K = 1 + d1 / (1 + d2 / ...): A_(-1) = 1, B_(-1) = 0,
  // A_0 = B_0 = 1; term 1 (d1 = -qab x / qap) has a' = p_1, b' = q_1.
  double p = -qab * x, q = qap;
  double a_prev = 1.0, b_prev = 1.0;  // A_0, B_0
  double a_cur = q + p, b_cur = q;    // A_1, B_1
  double q_prev = q;
  double h_old = b_cur / a_cur;
  auto step = [&](double p_n, double q_n) {  // a' = q_(n-1) p_n, b' = q_n
    const double f = q_prev * p_n;
    const double a_next = q_n * a_cur + f * a_prev;
    const double b_next = q_n * b_cur + f * b_prev;
    a_prev = a_cur, b_prev = b_cur;
    a_cur = a_next, b_cur = b_next;
    q_prev = q_n;
  };
  for (int m = 1; m <= 10000; ++m) {
    const double m2 = 2.0 * m;
    step(m * (b - m) * x, (qam + m2) * (a + m2));           // d_2m
    step(-(a + m) * (qab + m) * x, (a + m2) * (qap + m2));  // d_(2m+1)
    const double magnitude = std::max(std::fabs(a_cur), std::fabs(b_cur));
    if (magnitude > kBig) {
      a_cur *= kSmall, b_cur *= kSmall, a_prev *= kSmall, b_prev *= kSmall;
    } else if (magnitude < kSmall) {
      a_cur *= kBig, b_cur *= kBig, a_prev *= kBig, b_prev *= kBig;
    }
    const double h = b_cur / a_cur;
    if (std::fabs(h - h_old) <= kEps * std::fabs(h)) return h;
    h_old = h;
  }
  BCM_CHECK(false,
            "incomplete beta continued fraction did not converge for a = " << a << ", b = " << b
                                                                           << ", x = " << x);
}

double StirlingCorrection(double x) {
  if (x >= 30.0) {
    const double x2 = x * x;
    return (1.0 / 12.0 - (1.0 / 360.0 - (1.0 / 1260.0 - 1.0 / (1680.0 * x2)) / x2) / x2) / x;
  }
  return std::lgamma(x) - ((x - 0.5) * std::log(x) - x + 0.5 * std::log(2.0 * M_PI));
}

// a log(u / u0) = a log1p((u - u0) / u0): small and exact near the mode.
// Far from u0 (where the relative difference itself rounds) by plain logs.
double LogRatioTimes(double a, double u, double u0) {
  const double r = (u - u0) / u0;
  if (std::fabs(r) < 0.5) return a * std::log1p(r);
  return a * (std::log(u) - std::log(u0));
}

// The parts of log( x^a (1 - x)^b / B(a, b) ) that depend on a and b only
// (so that a quantile search computes them once, not per CDF evaluation).
double LogPrefactorConstant(double a, double b) {
  const double s = a + b;
  return 0.5 * (std::log(a) + std::log(b) - std::log(s) - std::log(2.0 * M_PI)) -
         StirlingCorrection(a) - StirlingCorrection(b) + StirlingCorrection(s);
}

// log( x^a (1 - x)^b / B(a, b) ), written around the mean a / (a + b) so
// that it keeps its precision for shapes of 1e5 and more; `constant` is
// LogPrefactorConstant(a, b).
double LogPrefactor(double a, double b, double x, double constant) {
  const double s = a + b;
  return LogRatioTimes(a, x, a / s) + LogRatioTimes(b, 1.0 - x, b / s) + constant;
}

// I_x(a, b) for x in (0, 1), with the shape constant precomputed; *front_out
// (if given) receives x^a (1 - x)^b / B(a, b) = x (1 - x) pdf(x).
double IncompleteBetaInterior(
    double a, double b, double x, double constant, double* front_out = nullptr) {
  const double front = std::exp(LogPrefactor(a, b, x, constant));
  if (front_out) *front_out = front;
  if (x < (a + 1.0) / (a + b + 2.0)) {
    return std::clamp(front * BetaContinuedFraction(a, b, x) / a, 0.0, 1.0);
  }
  return std::clamp(1.0 - front * BetaContinuedFraction(b, a, 1.0 - x) / b, 0.0, 1.0);
}

// A first guess of the quantile (Numerical Recipes 3rd ed., 6.4, after
// Abramowitz and Stegun 26.5.22 for a, b >= 1; the tails' power laws
// otherwise), close enough for a few Newton-Halley steps.
double QuantileGuess(double a, double b, double p) {
  double x;
  if (a >= 1.0 && b >= 1.0) {
    const double pp = p < 0.5 ? p : 1.0 - p;
    const double t = std::sqrt(-2.0 * std::log(pp));
    double z = (2.30753 + t * 0.27061) / (1.0 + t * (0.99229 + t * 0.04481)) - t;
    if (p < 0.5) z = -z;
    const double al = (z * z - 3.0) / 6.0;
    const double h = 2.0 / (1.0 / (2.0 * a - 1.0) + 1.0 / (2.0 * b - 1.0));
    const double w = z * std::sqrt(al + h) / h - (1.0 / (2.0 * b - 1.0) - 1.0 / (2.0 * a - 1.0)) *
                                                     (al + 5.0 / 6.0 - 2.0 / (3.0 * h));
    x = a / (a + b * std::exp(2.0 * w));
  } else {
    const double lna = std::log(a / (a + b)), lnb = std::log(b / (a + b));
    const double t = std::exp(a * lna) / a, u = std::exp(b * lnb) / b, w = t + u;
    if (p < t / w) {
      x = std::pow(a * w * p, 1.0 / a);
    } else {
      x = 1.0 - std::pow(b * w * (1.0 - p), 1.0 / b);
    }
  }
  return x;
}

}  // namespace

double RegularizedIncompleteBeta(double a, double b, double x) {
  CheckShape("RegularizedIncompleteBeta", a, b);
  if (!(x >= 0.0 && x <= 1.0)) {
    std::ostringstream os;
    os << "RegularizedIncompleteBeta: x = " << x << " must be in [0, 1]";
    throw InputError(os.str());
  }
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  return IncompleteBetaInterior(a, b, x, LogPrefactorConstant(a, b));
}

namespace {

void CheckProbability(const char* where, double p) {
  if (!(p >= 0.0 && p <= 1.0)) {
    std::ostringstream os;
    os << where << ": probability p = " << p << " must be in [0, 1]";
    throw InputError(os.str());
  }
}

// The quantile with valid arguments and LogPrefactorConstant(a, b) given.
double QuantileWithConstant(double a, double b, double p, double constant) {
  if (p == 0.0) return 0.0;
  if (p == 1.0) return 1.0;
  double lo = 0.0, hi = 1.0;
  // Start at the approximation when it is inside (0, 1), else at the mean.
  double x = QuantileGuess(a, b, p);
  if (!(x > 0.0 && x < 1.0)) x = a / (a + b);
  for (int iteration = 0; iteration < 200; ++iteration) {
    double front = 0.0;
    const double f = IncompleteBetaInterior(a, b, x, constant, &front) - p;
    if (f == 0.0) return x;
    if (f < 0.0) {
      lo = x;
    } else {
      hi = x;
    }
    // Density at x, from the CDF's prefactor (no further logarithms).
    const double pdf = front / (x * (1.0 - x));
    // Newton with Halley's correction (the density's log-derivative is
    // (a - 1) / x - (b - 1) / (1 - x)): cubic convergence near the root.
    double next = lo - 1.0;
    bool halley = false;
    if (pdf > 0.0 && std::isfinite(pdf)) {
      halley = true;
      const double u = f / pdf;
      const double curvature = u * ((a - 1.0) / x - (b - 1.0) / (1.0 - x));
      next = x - u / (1.0 - 0.5 * std::min(1.0, curvature));
    }
    if (!(next > lo && next < hi)) {
      halley = false;
      // Bisection; geometric in x (lower tail) or in 1 - x (upper tail)
      // while the bracket spans orders of magnitude, so that the extreme
      // quantiles of tiny shapes are reached.
      auto geometric = [](double u, double v) {
        return std::exp(0.5 * (std::log(std::max(u, 1e-300)) + std::log(v)));
      };
      if (hi <= 0.5 && !(lo > 0.0 && hi < 4.0 * lo)) {
        next = geometric(lo, hi);
      } else if (lo >= 0.5 && !(1.0 - lo < 4.0 * (1.0 - hi))) {
        next = 1.0 - geometric(1.0 - hi, 1.0 - lo);
      } else {
        next = 0.5 * (lo + hi);
      }
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) return x;  // resolved to one representable step
    }
    const double scale = std::min(next, 1.0 - next);
    // A Halley step of relative size e leaves an error of order e^3: below
    // 1e-8 the step lands within rounding, one CDF evaluation is saved.
    const double tolerance = halley ? 1e-8 : 1e-15;
    if (std::fabs(next - x) <= tolerance * scale || hi - lo <= 1e-15 * std::min(hi, 1.0 - lo)) {
      return next;
    }
    x = next;
  }
  return x;
}

}  // namespace

double BetaQuantile(double a, double b, double p) {
  CheckShape("BetaQuantile", a, b);
  CheckProbability("BetaQuantile", p);
  return QuantileWithConstant(a, b, p, LogPrefactorConstant(a, b));
}

BetaInterval BetaCentralInterval(double a, double b, double level) {
  CheckShape("BetaCentralInterval", a, b);
  if (!(level > 0.0 && level < 1.0)) {
    std::ostringstream os;
    os << "BetaCentralInterval: level = " << level << " must be in (0, 1)";
    throw InputError(os.str());
  }
  const double constant = LogPrefactorConstant(a, b);
  const double tail = 0.5 * (1.0 - level);
  return {QuantileWithConstant(a, b, tail, constant),
          QuantileWithConstant(a, b, 1.0 - tail, constant)};
}

}  // namespace bcm::cognition
