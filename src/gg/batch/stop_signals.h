// SIGINT, SIGTERM and SIGHUP turned into a flag the batch's loops look at, so that a stopped batch
// ends its children and writes its summary instead of dying mid-way.
#pragma once

#include <signal.h>

#include <array>
#include <string>

namespace gg {

// Installs the handlers for its lifetime and restores the previous ones afterwards.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  // The first stop signal received, 0 while none.
  int stopped() const;

 private:
  std::array<struct sigaction, 3> old_{};
};

}  // namespace gg
