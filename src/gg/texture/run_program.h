// Runs an external program without a shell: the argument vector goes to posix_spawnp as is, so
// user-supplied strings are never interpreted. Used by painters (and any stage that calls out).
#pragma once

#include <string>
#include <vector>

namespace gg {

struct ProgramResult {
  int exit_code = -1;      // the program's exit status; -1 when killed by a signal or timed out
  bool timed_out = false;
  std::string stderr_text;  // the program's stderr (and stdout), at most the last 64 KiB
};

// Spawns argv[0] (looked up on the PATH) with argv, waits at most timeout_s seconds (then kills
// it). Throws InvalidInputError for an empty argv and IoError when the program cannot be started.
ProgramResult run_program(const std::vector<std::string>& argv, double timeout_s);

// Splits a command template into words at whitespace; single or double quotes group words (no
// escapes, no expansion). Then every "{name}" in a word is replaced by substitutions[name].
// Throws InvalidInputError for an unterminated quote, an empty command or an unknown placeholder.
std::vector<std::string> expand_command(
    const std::string& command_template,
    const std::vector<std::pair<std::string, std::string>>& substitutions);

}  // namespace gg
