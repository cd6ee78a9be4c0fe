#include "bcm/core/progress.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <utility>

namespace bcm {

ProgressLine::ProgressLine(std::string label, bool enabled, double min_interval_s)
    : label_(std::move(label)),
      enabled_(enabled),
      min_interval_s_(min_interval_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

bool ProgressLine::StderrIsTerminal() { return isatty(2) != 0; }

void ProgressLine::Update(double done_s, double total_s) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (printed_ && std::chrono::duration<double>(now - last_).count() < min_interval_s_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done_s / elapsed : 0.0;
  char line[200];
  if (total_s > 0) {
    const double left = rate > 0 ? (total_s - done_s) / rate : 0.0;
    std::snprintf(line,
                  sizeof(line),
                  "%s: %.0f / %.0f s (%.0f%%), %.1fx real time, %.0f s left   ",
                  label_.c_str(),
                  done_s,
                  total_s,
                  100.0 * done_s / total_s,
                  rate,
                  left);
  } else {
    std::snprintf(
        line, sizeof(line), "%s: %.0f s, %.1fx real time   ", label_.c_str(), done_s, rate);
  }
  std::cerr << "\r" << line << std::flush;
  printed_ = true;
}

void ProgressLine::Finish() {
  if (enabled_ && printed_) std::cerr << "\n" << std::flush;
  printed_ = false;
}

}  // namespace bcm
