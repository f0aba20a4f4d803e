#include "gg/core/log.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

namespace gg {
namespace {
std::atomic<Verbosity> g_verbosity{Verbosity::kNormal};

std::mutex g_held_mutex;
bool g_holding = false;
std::vector<std::string> g_held;

void print_warning(std::string_view msg) {
  std::fprintf(stderr, "warning: %.*s\n", static_cast<int>(msg.size()), msg.data());
}
}  // namespace

void set_verbosity(Verbosity v) { g_verbosity = v; }
Verbosity verbosity() { return g_verbosity; }

void log_info(std::string_view msg) {
  if (g_verbosity == Verbosity::kQuiet) return;
  std::fprintf(stderr, "%.*s\n", static_cast<int>(msg.size()), msg.data());
}

void log_warn(std::string_view msg) {
  if (g_verbosity == Verbosity::kQuiet) return;
  {
    const std::lock_guard<std::mutex> lock(g_held_mutex);
    if (g_holding) {
      g_held.emplace_back(msg);
      return;
    }
  }
  print_warning(msg);
}

void hold_warnings() {
  const std::lock_guard<std::mutex> lock(g_held_mutex);
  g_holding = true;
}

void release_warnings() {
  std::vector<std::string> held;
  {
    const std::lock_guard<std::mutex> lock(g_held_mutex);
    held.swap(g_held);
    g_holding = false;
  }
  // A warning raised by several stages (the same file read twice) is printed once.
  std::vector<std::string> printed;
  for (const std::string& m : held) {
    if (std::find(printed.begin(), printed.end(), m) != printed.end()) continue;
    printed.push_back(m);
    if (g_verbosity != Verbosity::kQuiet) print_warning(m);
  }
  std::fflush(stderr);
}

void discard_warnings() {
  const std::lock_guard<std::mutex> lock(g_held_mutex);
  g_held.clear();
  g_holding = false;
}

Progress::Progress(std::string label, int total)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void Progress::update(int done, std::string_view status) {
  if (g_verbosity == Verbosity::kQuiet) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_print_).count();
  // On a terminal redraw at ~10 Hz; in a log file print a line every ~2 s.
  const double interval = tty_ ? 0.1 : 2.0;
  if (printed_ && since_last < interval && done < total_) return;
  last_print_ = now;
  printed_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double left = done > 0 ? elapsed / done * (total_ - done) : 0.0;
  const std::string line = fmt::format("{} {:>5}/{} | {} | {:.1f}s elapsed, {:.1f}s left", label_,
                                       done, total_, status, elapsed, left);
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish(std::string_view status) {
  if (g_verbosity == Verbosity::kQuiet) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (tty_ && printed_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s done in %.1fs | %.*s\n", label_.c_str(), elapsed,
               static_cast<int>(status.size()), status.data());
}

}  // namespace gg
