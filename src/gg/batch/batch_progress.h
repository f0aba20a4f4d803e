// The batch's terminal output: one line per finished job, and on a terminal a status line below
// them with the running total and the time left; nothing with --quiet.
#pragma once

#include <chrono>
#include <string>

#include "gg/batch/summary.h"

namespace gg {

// "45s", "3m05s", "2h10m".
std::string duration_text(double seconds);

class BatchProgress {
 public:
  // total: the jobs this run expects to finish.
  BatchProgress(int total, bool quiet);
  // A line of its own (the status line is redrawn below it).
  void message(const std::string& line);
  // The one line for a finished job: "[3/10] done  shirt  12.3s  IoU 0.912  texture error 0.041".
  void finished(const JobSummary& j);
  // Redraws the status line (terminal only, at most twice a second).
  void tick(int running);
  // Clears the status line.
  void done();

 private:
  using Clock = std::chrono::steady_clock;
  double elapsed() const;
  std::string eta_suffix() const;
  void clear_status();
  void draw_status();

  int total_;
  bool quiet_, tty_;
  int finished_ = 0, failed_ = 0, running_ = 0;
  bool drawn_ = false;
  Clock::time_point start_ = Clock::now(), last_draw_{};
};

}  // namespace gg
