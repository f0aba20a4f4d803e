#include "gg/batch/batch_progress.h"

#include <unistd.h>

#include <cstdio>

#include <fmt/core.h>

namespace gg {

std::string duration_text(double s) {
  if (s < 60) return fmt::format("{:.0f}s", s);
  if (s < 3600) return fmt::format("{}m{:02}s", int(s) / 60, int(s) % 60);
  return fmt::format("{}h{:02}m", int(s) / 3600, (int(s) % 3600) / 60);
}

BatchProgress::BatchProgress(int total, bool quiet)
    : total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}

void BatchProgress::message(const std::string& line) {
  if (quiet_) return;
  clear_status();
  std::fprintf(stderr, "%s\n", line.c_str());
  draw_status();
}

void BatchProgress::finished(const JobSummary& j) {
  ++finished_;
  if (j.status == JobStatus::kFailed) ++failed_;
  if (quiet_) return;
  std::string what;
  if (j.status == JobStatus::kDone) {
    what = fmt::format("{:.1f}s", j.seconds);
    if (j.silhouette_iou) what += fmt::format("  IoU {:.3f}", *j.silhouette_iou);
    if (j.texture_mae) what += fmt::format("  texture error {:.3f}", *j.texture_mae);
  } else {
    what = fmt::format("{:.1f}s  {}", j.seconds, j.error);
  }
  message(fmt::format("[{}/{}] {:<11} {}  {}{}", finished_, total_, to_string(j.status), j.id, what,
                      tty_ ? "" : eta_suffix()));
}

void BatchProgress::tick(int running) {
  running_ = running;
  if (quiet_ || !tty_) return;
  if (drawn_ && Clock::now() - last_draw_ < std::chrono::milliseconds(500)) return;
  clear_status();
  draw_status();
}

void BatchProgress::done() { clear_status(); }

double BatchProgress::elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

std::string BatchProgress::eta_suffix() const {
  if (finished_ == 0 || finished_ >= total_) return "";
  return fmt::format("  (about {} left)", duration_text(elapsed() / finished_ * (total_ - finished_)));
}

void BatchProgress::clear_status() {
  if (tty_ && drawn_) std::fprintf(stderr, "\r\033[K");
  drawn_ = false;
}

void BatchProgress::draw_status() {
  if (quiet_ || !tty_ || finished_ >= total_) return;
  const std::string left =
      finished_ > 0 ? fmt::format(", about {} left", duration_text(elapsed() / finished_ * (total_ - finished_))) : "";
  std::fprintf(stderr, "%d/%d finished, %d failed, %d running | %s elapsed%s", finished_, total_, failed_, running_,
               duration_text(elapsed()).c_str(), left.c_str());
  std::fflush(stderr);
  drawn_ = true;
  last_draw_ = Clock::now();
}

}  // namespace gg
