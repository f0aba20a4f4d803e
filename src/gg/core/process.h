// Running a user-supplied external program (an image-to-3D tool, a diffusion painter) safely: the
// command template is split into an argv vector (quotes group words; no shell, no expansions),
// placeholders such as {image} are substituted per argument, and the program runs with a time-out
// and its stderr captured.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gg {

// Splits a command line into words: whitespace separates, '...' and "..." group (quotes removed),
// a backslash escapes the next character. Throws InvalidInputError on an unterminated quote or an
// empty command.
std::vector<std::string> split_command(const std::string& command);

// Replaces every "{key}" in every word by its value. A "{name}" (lower-case letters and '_')
// that is not a key throws InvalidInputError naming the known placeholders.
std::vector<std::string> substitute_placeholders(std::vector<std::string> argv,
                                                 const std::map<std::string, std::string>& values);

struct ProcessResult {
  int exit_code = -1;      // exit status, or -1 when killed by a signal / the time-out
  int signal = 0;          // the signal that ended the program (not the time-out's SIGKILL), else 0
  bool timed_out = false;
  std::string stderr_text;  // the last 64 KiB the program wrote to stderr
};

// Runs argv[0] (looked up on PATH) with the arguments, stdin from /dev/null, stdout discarded,
// stderr captured, in a process group of its own. The whole group is killed (SIGKILL) after
// timeout_s seconds, as soon as the program itself exits (descendants it left behind, even ones
// still holding its stderr, do not outlive it and do not make it "time out"), and when SIGINT,
// SIGTERM or SIGHUP ends garmentgen (gg/core/signal_cleanup.h). Throws InvalidInputError for a
// time-out that is not a positive finite number, IoError when the program cannot be started.
ProcessResult run_process(const std::vector<std::string>& argv, double timeout_s);

// "SIGSEGV" for 11 (the name, not strsignal's description).
std::string signal_name(int sig);

// Runs the program and throws InvalidInputError "<what>: '<prog>' failed (exit N): <last stderr
// line>", "... timed out after T s" or "... was killed by SIGSEGV" unless it exits with 0.
void run_process_checked(const std::vector<std::string>& argv, double timeout_s,
                         const std::string& what);

// A child program running alongside the caller (the batch runner keeps several at once). It gets
// its own process group, so signals meant for the caller's terminal do not reach it and the whole
// group can be ended at once; with end_with_parent it also receives SIGTERM when the caller dies,
// even by SIGKILL (Linux PR_SET_PDEATHSIG), so no child outlives a killed caller.
struct SpawnOptions {
  std::filesystem::path cwd;          // working directory; empty: the caller's
  std::filesystem::path stdout_path;  // truncated and written; empty: /dev/null
  std::filesystem::path stderr_path;  // truncated and written; empty: /dev/null
  std::vector<std::pair<std::string, std::string>> env;  // set (or overridden) in the child
  bool end_with_parent = true;
};

struct ExitStatus {
  int exit_code = -1;  // 0..255 when the program exited, -1 when a signal ended it
  int signal = 0;      // the signal that ended it, 0 when it exited
  bool ok() const { return exit_code == 0; }
};

// "exit 3" or "killed by SIGKILL".
std::string describe(const ExitStatus& s);

class ChildProcess {
 public:
  // Starts argv[0] (looked up on PATH). Throws IoError when it cannot be started (the program
  // does not exist, is not executable, or cwd/output files cannot be opened).
  static ChildProcess start(const std::vector<std::string>& argv, const SpawnOptions& options = {});

  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  // A child still running is killed (its whole group, SIGKILL) and reaped.
  ~ChildProcess();

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0 && !status_; }
  // Non-blocking: the exit status once the child has ended (reaped on the first such call).
  std::optional<ExitStatus> poll();
  // Blocks until the child ends.
  ExitStatus wait();
  // Sends sig to the child's process group (the child and what it started); nothing once the
  // child has been reaped.
  void signal_group(int sig);
  // SIGTERM to the group, then SIGKILL if it has not ended after grace_s seconds; waits.
  ExitStatus terminate(double grace_s);

 private:
  ChildProcess() = default;
  pid_t pid_ = -1;
  std::optional<ExitStatus> status_;
};

}  // namespace gg
