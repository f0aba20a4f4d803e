// A child program the server starts and may stop: argv without a shell, in its own process group
// (so stopping it also stops whatever it started), stdout/stderr to files, polled without blocking.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gg::serve {

class ChildProcess {
 public:
  // Starts argv[0] (an absolute path or looked up on PATH) with stdin from /dev/null and stdout
  // and stderr appended to `log_file`. Throws IoError when it cannot be started.
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log_file);
  // Stops the process group (if still running) and reaps the child.
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // The exit code once the child has ended (128 + signal when killed), nothing while it runs.
  std::optional<int> poll();
  // SIGTERM to the whole process group, SIGKILL after `grace_s`, then reaps. Returns the status.
  int stop(double grace_s = 2.0);
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

}  // namespace gg::serve
