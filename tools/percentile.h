// The nearest-rank percentile the tools report timings and errors with.
#ifndef BCM_TOOLS_PERCENTILE_H_
#define BCM_TOOLS_PERCENTILE_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace bcm::tools {

// The nearest-rank percentile q (in [0, 1]) of `v`: the smallest value with
// at least q of the values at or below it (the smallest for q 0); 0 when
// `v` is empty.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * v.size()));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

}  // namespace bcm::tools

#endif  // BCM_TOOLS_PERCENTILE_H_
