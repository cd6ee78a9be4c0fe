// A progress line for long runs on a terminal: done / total, the rate, the
// real-time factor and the time left, rewritten in place ("\r") at most
// every `min_interval_s` of wall time, ended by Finish. Silent when
// disabled (not a terminal, or a machine-readable mode such as --json).
//
//   bcm::ProgressLine progress("smooth", ProgressLine::StderrIsTerminal() && !json);
//   progress.Update(log_s_done, log_s_total);  // seconds of log
//   progress.Finish();
#ifndef BCM_CORE_PROGRESS_H_
#define BCM_CORE_PROGRESS_H_

#include <chrono>
#include <string>

namespace bcm {

class ProgressLine {
 public:
  ProgressLine(std::string label, bool enabled, double min_interval_s = 0.5);
  // `done` and `total` in seconds of data (log or simulated time); the
  // line shows the percentage, the data seconds per wall second and the
  // time left. total <= 0: unknown (no percentage, no time left).
  void Update(double done_s, double total_s);
  // Ends the line (a newline) if one was printed.
  void Finish();
  static bool StderrIsTerminal();

 private:
  std::string label_;
  bool enabled_;
  double min_interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool printed_ = false;
};

}  // namespace bcm

#endif  // BCM_CORE_PROGRESS_H_
