// One checker for every Options::IsValid of the library: each call checks
// one field against one rule, and the first field that breaks its rule
// gives the message "<field> <value> <rule>" (as Ceres' solver.cc option
// checks do with their OPTION_GT / OPTION_LE macros). Later calls do
// nothing once a rule failed, so the checks read as the list of rules.
//
//   bool ScanMatcher::Options::IsValid(std::string* why) const {
//     OptionCheck check(why);
//     check.Positive("resolution_m", resolution_m);          // finite and > 0
//     check.AtLeast("coarse_factor", coarse_factor, 1);       // >= 1
//     check.InRange("search_window_rad", search_window_rad, 0.0, M_PI, "[0, pi]");
//     check.Rule(a <= b, "b_m", b, "must be >= a_m");        // any other rule
//     return check.ok();
//   }
//   ScanMatcher::ScanMatcher(Options options) : options_(std::move(options)) {
//     ThrowIfInvalid<std::invalid_argument>(options_, "ScanMatcher::Options: ");
//   }
//
// Values print as std::ostream prints them (6 significant digits for a
// double), so a message shows the value the caller set. A Style puts a
// prefix before every message and other separators around the value, for
// the messages that read "Class::Options: <field> = <value>: <rule>", and
// may print doubles with more digits:
//
//   OptionCheck check(why, {"CarmenReader::Options: ", " = ", ": "});
//   check.Nested(filter, "filter.");   // "filter." + filter's own message
//   check.Require(!empty, "warn_text must not be empty");  // no value to show
#ifndef BCM_CORE_OPTION_CHECK_H_
#define BCM_CORE_OPTION_CHECK_H_

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "bcm/core/error.h"
#include "bcm/core/format.h"

namespace bcm {

// How a message is written: prefix + field + after_field + value +
// after_value + rule. The views must outlive the check (string literals).
struct OptionStyle {
  std::string_view prefix = "";
  std::string_view after_field = " ";
  std::string_view after_value = " ";
  int precision = 6;  // significant digits of a floating-point value
};

class OptionCheck {
 public:
  using Style = OptionStyle;

  // `why` receives the first failure's message (may be null).
  explicit OptionCheck(std::string* why, Style style = {}) : why_(why), style_(style) {}

  // Whether every rule so far held.
  bool ok() const { return ok_; }

  // The generic rule: fails with "<field> <value> <rule>" unless `holds`.
  template <typename T>
  OptionCheck& Rule(bool holds, std::string_view field, const T& value, std::string_view rule) {
    if (ok_ && !holds) Fail(field, value, rule);
    return *this;
  }

  // "must be finite and > 0"
  OptionCheck& Positive(std::string_view field, double value) {
    return Rule(value > 0.0 && std::isfinite(value), field, value, "must be finite and > 0");
  }
  // "must be finite and >= 0"
  OptionCheck& NonNegative(std::string_view field, double value) {
    return Rule(value >= 0.0 && std::isfinite(value), field, value, "must be finite and >= 0");
  }
  // "must be finite"
  OptionCheck& Finite(std::string_view field, double value) {
    return Rule(std::isfinite(value), field, value, "must be finite");
  }
  // Fails with prefix + `message` unless `holds`: a rule over several
  // fields, or one whose message shows no single value.
  OptionCheck& Require(bool holds, std::string_view message) {
    if (ok_ && !holds) Fail(message);
    return *this;
  }
  // Fails with prefix + `label` + the nested options' own message when
  // `options.IsValid` rejects them (label "tracking." or "camera: ").
  template <typename NestedOptions>
  OptionCheck& Nested(const NestedOptions& options, std::string_view label) {
    if (!ok_) return *this;
    std::string inner;
    if (!options.IsValid(&inner)) Fail(std::string(label) + inner);
    return *this;
  }

  // "must be >= <min>" (integers and other exactly comparable values).
  template <typename T>
  OptionCheck& AtLeast(std::string_view field, const T& value, const T& min) {
    if (ok_ && !(value >= min)) {
      std::ostringstream rule;
      rule << "must be >= " << min;
      Fail(field, value, rule.str());
    }
    return *this;
  }
  // "must be in <interval>" for lo <= value <= hi; `interval` is how the
  // message writes it ("[0, 1]", "[0, pi]"). NaN fails.
  OptionCheck& InRange(
      std::string_view field, double value, double lo, double hi, std::string_view interval) {
    return InInterval(field, value, value >= lo && value <= hi, interval);
  }
  // lo <= value <= hi for integers, which print as integers.
  OptionCheck& InRange(
      std::string_view field, int value, int lo, int hi, std::string_view interval) {
    return InInterval(field, value, value >= lo && value <= hi, interval);
  }
  // lo < value <= hi, written "(lo, hi]".
  OptionCheck& InLeftOpenRange(
      std::string_view field, double value, double lo, double hi, std::string_view interval) {
    return InInterval(field, value, value > lo && value <= hi, interval);
  }
  // lo <= value < hi, written "[lo, hi)".
  OptionCheck& InRightOpenRange(
      std::string_view field, double value, double lo, double hi, std::string_view interval) {
    return InInterval(field, value, value >= lo && value < hi, interval);
  }
  // lo < value < hi, written "(lo, hi)".
  OptionCheck& InOpenRange(
      std::string_view field, double value, double lo, double hi, std::string_view interval) {
    return InInterval(field, value, value > lo && value < hi, interval);
  }

 private:
  template <typename T>
  OptionCheck& InInterval(std::string_view field,
                          const T& value,
                          bool holds,
                          std::string_view interval) {
    if (ok_ && !holds) Fail(field, value, "must be in " + std::string(interval));
    return *this;
  }
  template <typename T>
  void Fail(std::string_view field, const T& value, std::string_view rule) {
    ok_ = false;
    if (why_ == nullptr) return;
    std::ostringstream out;
    out.precision(style_.precision);
    out << style_.prefix << field << style_.after_field << value << style_.after_value << rule;
    *why_ = out.str();
  }
  void Fail(std::string_view message) {
    ok_ = false;
    if (why_ != nullptr) *why_ = std::string(style_.prefix) + std::string(message);
  }

  std::string* why_;
  Style style_;
  bool ok_ = true;
};

// Throws InputError (a std::invalid_argument) with `prefix` + the reason
// when options.IsValid rejects them; the constructors' one check. Where
// invalid options are the caller's programming error rather than bad
// input, `Error` names the plain std::invalid_argument (the tools then
// exit 1, not 2):
//
//   ThrowIfInvalid<std::invalid_argument>(options_, "ScanMatcher::Options: ");
template <typename Error = InputError, typename Options>
void ThrowIfInvalid(const Options& options, std::string_view prefix) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(std::string(prefix) + why);
}

}  // namespace bcm

#endif  // BCM_CORE_OPTION_CHECK_H_
