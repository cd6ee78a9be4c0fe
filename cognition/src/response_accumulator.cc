#include "bcm/cognition/response_accumulator.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::cognition {

bool ResponseAccumulators::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"ResponseAccumulators::Options::", " = ", ": "});
  check.Rule(half_life_s > 0, "half_life_s", half_life_s, "must be > 0");
  check.Positive("threshold", threshold);
  check.InRightOpenRange("release_fraction", release_fraction, 0.0, 1.0, "[0, 1)");
  return check.ok();
}

ResponseAccumulators::ResponseAccumulators(int cells_x, int cells_y)
    : ResponseAccumulators(cells_x, cells_y, Options()) {}

ResponseAccumulators::ResponseAccumulators(int cells_x, int cells_y, const Options& options)
    : options_(options), cells_x_(cells_x), cells_y_(cells_y) {
  ThrowIfInvalid<std::invalid_argument>(options_, "");
  if (cells_x < 1 || cells_y < 1) {
    throw std::invalid_argument("ResponseAccumulators: grid " + std::to_string(cells_x) + " x " +
                                std::to_string(cells_y) + " must have at least one cell");
  }
  slots_.assign(static_cast<std::size_t>(cells_x) * cells_y, Slot{});
}

void ResponseAccumulators::Check(const CellIndex& cell, double t_s, const char* where) const {
  if (cell.ix < 0 || cell.iy < 0 || cell.ix >= cells_x_ || cell.iy >= cells_y_) {
    throw InputError(std::string(where) + ": cell (" + std::to_string(cell.ix) + ", " +
                     std::to_string(cell.iy) + ") is outside the " + std::to_string(cells_x_) +
                     " x " + std::to_string(cells_y_) + " grid");
  }
  if (!std::isfinite(t_s) || t_s < t_now_s_) {
    std::ostringstream os;
    os.precision(17);
    os << where << ": t_s = " << t_s << " must be finite and not before the newest time "
       << t_now_s_ << " (time going backwards)";
    throw InputError(os.str());
  }
}

double ResponseAccumulators::Decayed(const Slot& slot, double t_s) const {
  if (slot.value == 0.0) return 0.0;
  return slot.value * std::exp2(-(t_s - slot.t_s) / options_.half_life_s);
}

std::optional<ResponseEvent> ResponseAccumulators::Add(const CellIndex& cell,
                                                       double t_s,
                                                       double amount) {
  Check(cell, t_s, "ResponseAccumulators::Add");
  if (!(std::isfinite(amount) && amount >= 0)) {
    std::ostringstream os;
    os << "ResponseAccumulators::Add: amount = " << amount << " must be finite and >= 0";
    throw InputError(os.str());
  }
  t_now_s_ = t_s;
  Slot& slot = slots_[static_cast<std::size_t>(cell.iy) * cells_x_ + cell.ix];
  const double before = Decayed(slot, t_s);
  if (!slot.armed && before < options_.release_fraction * options_.threshold) slot.armed = true;
  slot.value = before + amount;
  slot.t_s = t_s;
  if (slot.armed && slot.value >= options_.threshold) {
    slot.armed = false;
    ++events_;
    return ResponseEvent{cell, t_s, slot.value};
  }
  return std::nullopt;
}

double ResponseAccumulators::Value(const CellIndex& cell, double t_s) const {
  Check(cell, t_s, "ResponseAccumulators::Value");
  return Decayed(slots_[static_cast<std::size_t>(cell.iy) * cells_x_ + cell.ix], t_s);
}

bool ResponseAccumulators::Armed(const CellIndex& cell, double t_s) const {
  Check(cell, t_s, "ResponseAccumulators::Armed");
  const Slot& slot = slots_[static_cast<std::size_t>(cell.iy) * cells_x_ + cell.ix];
  return slot.armed || Decayed(slot, t_s) < options_.release_fraction * options_.threshold;
}

}  // namespace bcm::cognition
