// Terminal output: one verbosity switch for the whole program, messages on stderr, and a progress
// line that rewrites itself on a terminal and prints sparse plain lines otherwise.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

#include <fmt/core.h>

namespace gg {

enum class Verbosity { kQuiet, kNormal, kVerbose };

void set_verbosity(Verbosity v);
Verbosity verbosity();

// Informational message (suppressed by --quiet).
void log_info(std::string_view msg);
// Warning (suppressed by --quiet; warnings that matter also go into reports).
void log_warn(std::string_view msg);

// Holding warnings back: a command that fails must print exactly one line (its error), so the CLI
// holds every warning while a command runs and prints them when it succeeds. While held,
// log_warn only records the message (thread-safe); release_warnings() prints what was held, in
// order and once each, and stops holding (later warnings print at once: a server calls it when it
// starts listening); discard_warnings() forgets what was held and stops holding.
void hold_warnings();
void release_warnings();
void discard_warnings();

template <typename... Args>
void info(fmt::format_string<Args...> f, Args&&... args) {
  log_info(fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void warn(fmt::format_string<Args...> f, Args&&... args) {
  log_warn(fmt::format(f, std::forward<Args>(args)...));
}

// Progress of an iterative job: iteration count, a free-form status (the loss terms) and the time
// left, estimated from the mean time per step so far.
class Progress {
 public:
  Progress(std::string label, int total);
  // Reports step `done` (1-based) of `total` with a status text; rate-limited to ~10 Hz.
  void update(int done, std::string_view status);
  // Ends the line (on a terminal) and prints the total elapsed time.
  void finish(std::string_view status);

 private:
  std::string label_;
  int total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  bool printed_ = false;
};

}  // namespace gg
