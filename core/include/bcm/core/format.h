// Numbers as text, for error messages, reports and figures: one formatter
// for the whole library, so that a value reads the same wherever it is
// quoted.
//
//   FormatNumber(0.1)            "0.1"   (as std::ostream prints it: 6 significant digits)
//   FormatNumber(0.1, 17)        "0.10000000000000001" (17 digits: reads back exactly)
//   FormatFixed(3.14159, 2)      "3.14"  (printf's %.*f)
//   FormatPoint({1.5, -2.0})     "(1.5, -2)"
#ifndef BCM_CORE_FORMAT_H_
#define BCM_CORE_FORMAT_H_

#include <cstdio>
#include <sstream>
#include <string>

#include <Eigen/Core>

namespace bcm {

// `value` as std::ostream prints it with `significant_digits` (the stream's
// default is 6; 17 gives the shortest text that always reads back to the
// same double). Any streamable type (integers print as integers).
template <typename T>
std::string FormatNumber(const T& value, int significant_digits = 6) {
  std::ostringstream out;
  out.precision(significant_digits);
  out << value;
  return out.str();
}

// `value` with `decimals` digits after the point, as printf's "%.*f".
inline std::string FormatFixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// "(x, y)" with FormatNumber's default digits.
inline std::string FormatPoint(const Eigen::Vector2d& p) {
  return "(" + FormatNumber(p.x()) + ", " + FormatNumber(p.y()) + ")";
}

}  // namespace bcm

#endif  // BCM_CORE_FORMAT_H_
