#include "bcm/perception/hand/fuzzy_measure.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

constexpr double kSumOneTolerance = 1e-12;

void ValidateDensities(const std::vector<double>& g, const char* where) {
  if (g.empty()) throw InputError(std::string(where) + ": no densities");
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!std::isfinite(g[i]) || g[i] < 0.0 || g[i] > 1.0) {
      std::ostringstream out;
      out << where << ": density " << i << " = " << g[i] << " must be finite and in [0, 1]";
      throw InputError(out.str());
    }
  }
}

// Safeguarded Newton on [lo, hi] (same sign, F(lo) and F(hi) of opposite
// signs); falls back to bisection in |x| on a log scale when a Newton step
// leaves the bracket or does not shrink it enough.
template <typename Fn>
double SolveBracketed(Fn fn, double lo, double hi) {
  double f_lo = fn(lo).first;
  BCM_CHECK((f_lo > 0.0) != (fn(hi).first > 0.0), "lambda bracket [" << lo << ", " << hi << "]");
  double x = 0.5 * (lo + hi);
  for (int iter = 0; iter < 400; ++iter) {
    const auto [f, df] = fn(x);
    if (f == 0.0) return x;
    if ((f > 0.0) == (f_lo > 0.0)) {
      lo = x;
      f_lo = f;
    } else {
      hi = x;
    }
    if (std::abs(hi - lo) <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(x)) break;
    double next = (df != 0.0 && std::isfinite(df)) ? x - f / df : lo;
    const double a = std::min(lo, hi), b = std::max(lo, hi);
    if (!(next > a && next < b)) {
      // Geometric midpoint: the bracket may span many orders of magnitude.
      next = std::copysign(std::sqrt(std::abs(a) * std::abs(b)), a);
      if (!(next > a && next < b)) next = 0.5 * (a + b);
    }
    x = next;
  }
  return x;
}

}  // namespace

std::string_view ToString(FuzzyIntegral k) {
  switch (k) {
    case FuzzyIntegral::kSugeno:
      return "sugeno";
    case FuzzyIntegral::kChoquet:
      return "choquet";
  }
  BCM_CHECK(false, "FuzzyIntegral value " << static_cast<int>(k));
}

FuzzyIntegral FuzzyIntegralFromString(std::string_view name) {
  if (name == "sugeno") return FuzzyIntegral::kSugeno;
  if (name == "choquet") return FuzzyIntegral::kChoquet;
  throw InputError("unknown fuzzy integral '" + std::string(name) + "' (known: sugeno, choquet)");
}

bool HasLambdaMeasure(const std::vector<double>& densities) {
  double sum = 0.0;
  int nonzero = 0;
  for (double g : densities) {
    sum += g;
    nonzero += g > 0.0 ? 1 : 0;
  }
  if (nonzero == 0) return false;
  if (sum >= 1.0 - kSumOneTolerance) return true;
  return nonzero >= 2;
}

double SolveLambda(const std::vector<double>& densities) {
  ValidateDensities(densities, "SolveLambda");
  std::vector<double> g;
  for (double d : densities) {
    if (d > 0.0) g.push_back(d);
  }
  const double sum = std::accumulate(g.begin(), g.end(), 0.0);
  if (g.empty()) {
    throw InputError("SolveLambda: all " + std::to_string(densities.size()) +
                     " densities are 0: no normalised measure exists");
  }
  if (std::abs(sum - 1.0) <= kSumOneTolerance) return 0.0;
  if (sum > 1.0) {
    if (std::find(g.begin(), g.end(), 1.0) != g.end()) return -1.0;
    // Root in s = log(1 + lambda) in (-inf, 0): F(s) = sum log(1 + (e^s - 1) g) - s.
    auto fn = [&g](double s) {
      const double em1 = std::expm1(s);
      const double es = em1 + 1.0;
      double f = -s, df = -1.0;
      for (double gi : g) {
        f += std::log1p(em1 * gi);
        df += gi * es / (1.0 + em1 * gi);
      }
      return std::make_pair(f, df);
    };
    double s_lo = -1.0;
    for (double gi : g) s_lo += std::log1p(-gi);  // F(s_lo) > 0
    const double s_hi = -1e-200;                  // F(s_hi) ~ s_hi (sum g - 1) < 0
    return std::expm1(SolveBracketed(fn, s_lo, s_hi));
  }
  if (g.size() < 2) {
    std::ostringstream out;
    out << "SolveLambda: a single nonzero density " << g[0]
        << " below 1 admits no normalised measure (need sum >= 1 or two nonzero densities)";
    throw InputError(out.str());
  }
  // lambda > 0: F(l) = sum log(1 + l g) - log(1 + l).
  auto fn = [&g](double l) {
    double f = -std::log1p(l), df = -1.0 / (1.0 + l);
    for (double gi : g) {
      f += std::log1p(l * gi);
      df += gi / (1.0 + l * gi);
    }
    return std::make_pair(f, df);
  };
  const double lo = 1e-200;
  double hi = 1.0;
  while (fn(hi).first <= 0.0) {
    hi *= 4.0;
    BCM_CHECK(std::isfinite(hi), "no upper bracket for lambda");
  }
  return SolveBracketed(fn, lo, hi);
}

LambdaFuzzyMeasure::LambdaFuzzyMeasure(std::vector<double> densities)
    : densities_(std::move(densities)), lambda_(SolveLambda(densities_)) {}

double LambdaFuzzyMeasure::Measure(const std::vector<int>& subset) const {
  std::vector<bool> seen(densities_.size(), false);
  for (int i : subset) {
    if (i < 0 || i >= static_cast<int>(densities_.size()) || seen[i]) {
      std::ostringstream out;
      out << "LambdaFuzzyMeasure::Measure: element " << i
          << (i >= 0 && i < static_cast<int>(densities_.size()) ? " repeated" : " out of range")
          << " (elements 0.." << densities_.size() - 1 << ", each once)";
      throw InputError(out.str());
    }
    seen[i] = true;
  }
  double m = 0.0;
  for (int i : subset) m = m + densities_[i] + lambda_ * m * densities_[i];
  return m;
}

double LambdaFuzzyMeasure::Integrate(const std::vector<double>& h, FuzzyIntegral kind) const {
  if (h.size() != densities_.size()) {
    throw InputError("LambdaFuzzyMeasure::Integrate: " + std::to_string(h.size()) + " values for " +
                     std::to_string(densities_.size()) + " densities");
  }
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!std::isfinite(h[i]) || h[i] < 0.0 || h[i] > 1.0) {
      std::ostringstream out;
      out << "LambdaFuzzyMeasure::Integrate: value " << i << " = " << h[i]
          << " must be finite and in [0, 1]";
      throw InputError(out.str());
    }
  }
  // Descending order of h, stable. Up to 32 elements (the 22 LMA features,
  // once per library recording) by an insertion sort on the stack: no
  // allocation on the identification's hot path.
  constexpr std::size_t kSmall = 32;
  std::array<int, kSmall> small{};
  std::vector<int> large;
  int* order = small.data();
  if (h.size() > kSmall) {
    large.resize(h.size());
    order = large.data();
  }
  const std::size_t n = h.size();
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t j = k;
    while (j > 0 && h[order[j - 1]] < h[k]) {
      order[j] = order[j - 1];
      --j;
    }
    order[j] = static_cast<int>(k);
  }
  double g_a = 0.0;
  double result = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double gi = densities_[order[k]];
    g_a = g_a + gi + lambda_ * g_a * gi;
    const double hk = h[order[k]];
    if (kind == FuzzyIntegral::kSugeno) {
      result = std::max(result, std::min(hk, g_a));
    } else {
      const double next = k + 1 < n ? h[order[k + 1]] : 0.0;
      result += (hk - next) * g_a;
    }
  }
  return result;
}

std::optional<double> FuseWithMissing(const std::vector<std::optional<double>>& h,
                                      const std::vector<double>& densities,
                                      FuzzyIntegral kind) {
  if (h.size() != densities.size()) {
    throw InputError("FuseWithMissing: " + std::to_string(h.size()) + " values for " +
                     std::to_string(densities.size()) + " densities");
  }
  ValidateDensities(densities, "FuseWithMissing");
  std::vector<double> g, v;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!h[i]) continue;
    if (!std::isfinite(*h[i]) || *h[i] < 0.0 || *h[i] > 1.0) {
      std::ostringstream out;
      out << "FuseWithMissing: value " << i << " = " << *h[i] << " must be finite and in [0, 1]";
      throw InputError(out.str());
    }
    g.push_back(densities[i]);
    v.push_back(*h[i]);
  }
  if (g.empty() || !HasLambdaMeasure(g)) return std::nullopt;
  return LambdaFuzzyMeasure(std::move(g)).Integrate(v, kind);
}

}  // namespace bcm::perception
