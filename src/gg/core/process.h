// Running a user-supplied external program (an image-to-3D tool, a diffusion painter) safely: the
// command template is split into an argv vector (quotes group words; no shell, no expansions),
// placeholders such as {image} are substituted per argument, and the program runs with a time-out
// and its stderr captured.
#pragma once

#include <map>
#include <string>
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

}  // namespace gg
