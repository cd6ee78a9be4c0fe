// The Beta distribution's CDF (the regularized incomplete beta function) and
// its quantile, for the credible intervals of the cognitive map: the marginal
// of a Dirichlet(alpha_1..alpha_K) posterior on component b is
// Beta(alpha_b, alpha_0 - alpha_b), alpha_0 = sum alpha. Eigen has no
// incomplete beta, so it is written here.
//
// Pipeline: CognitiveMap queries (credible intervals, P(ratio >= threshold)).
//
//   double p = bcm::cognition::RegularizedIncompleteBeta(2.0, 3.0, 0.4);  // 0.5248
//   double q = bcm::cognition::BetaQuantile(2.0, 3.0, 0.5248);           // 0.4
//
// Method: I_x(a, b) by the continued fraction of Numerical Recipes (6.4),
// evaluated with the modified Lentz algorithm, on the side x < (a + 1) /
// (a + b + 2) where it converges fast, else through I_x(a, b) = 1 -
// I_{1-x}(b, a); the prefactor x^a (1-x)^b / (a B(a, b)) in logs, written
// around the mean with Stirling corrections so that shapes of 1e5 and more
// keep their precision (plain lgamma differences lose ~1e-10 there).
// The quantile solves I_x(a, b) = p from the first guess of Numerical
// Recipes (6.4: Abramowitz-Stegun 26.5.22 for a, b >= 1, the tails' power
// laws otherwise) by Newton steps with Halley's correction, safeguarded by a
// bisection bracket (every step that leaves the bracket is replaced by a
// bisection, geometric while the bracket spans orders of magnitude, so that
// tiny shapes reach quantiles far below 1e-15), to a relative 1e-15.
#ifndef BCM_COGNITION_BETA_DISTRIBUTION_H_
#define BCM_COGNITION_BETA_DISTRIBUTION_H_

namespace bcm::cognition {

// I_x(a, b) = P(X <= x), X ~ Beta(a, b). Throws InputError unless a, b are
// finite and > 0 and x is in [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x);

// The x in [0, 1] with I_x(a, b) = p. Throws InputError unless a, b are
// finite and > 0 and p is in [0, 1]. p = 0 gives 0, p = 1 gives 1.
double BetaQuantile(double a, double b, double p);

// The central credible interval of Beta(a, b) at `level`: the quantiles
// (1 - level) / 2 and (1 + level) / 2, sharing the work that depends on the
// shapes only (equal to two BetaQuantile calls). Throws InputError unless a,
// b are finite and > 0 and level is in (0, 1).
struct BetaInterval {
  double lower = 0.0;
  double upper = 1.0;
};
BetaInterval BetaCentralInterval(double a, double b, double level);

}  // namespace bcm::cognition

#endif  // BCM_COGNITION_BETA_DISTRIBUTION_H_
