#include "gg/texture/run_program.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/core.h>

#include "gg/core/errors.h"

extern char** environ;

namespace gg {

ProgramResult run_program(const std::vector<std::string>& argv, double timeout_s) {
  if (argv.empty() || argv[0].empty()) throw InvalidInputError("run_program: empty command");
  // stderr and stdout go to a temporary file: no pipe to drain, so a chatty program cannot block.
  char log_name[] = "/tmp/gg_program_XXXXXX";
  const int log_fd = mkstemp(log_name);
  if (log_fd < 0) throw IoError(fmt::format("{}: cannot create a log file: {}", argv[0], std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, log_fd, 1);
  posix_spawn_file_actions_adddup2(&actions, log_fd, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(log_fd);
  if (rc != 0) {
    std::remove(log_name);
    throw IoError(fmt::format("{}: cannot start program: {}", argv[0], std::strerror(rc)));
  }
  ProgramResult result;
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      result.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!result.timed_out && WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  {
    std::ifstream in(log_name, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    result.stderr_text = ss.str();
    if (result.stderr_text.size() > 65536)
      result.stderr_text = result.stderr_text.substr(result.stderr_text.size() - 65536);
  }
  std::remove(log_name);
  return result;
}

std::vector<std::string> expand_command(
    const std::string& tmpl, const std::vector<std::pair<std::string, std::string>>& subs) {
  std::vector<std::string> words;
  std::string cur;
  bool in_word = false;
  char quote = 0;
  for (char ch : tmpl) {
    if (quote) {
      if (ch == quote) quote = 0;
      else cur += ch;
    } else if (ch == '\'' || ch == '"') {
      quote = ch;
      in_word = true;
    } else if (std::isspace(static_cast<unsigned char>(ch))) {
      if (in_word) words.push_back(cur);
      cur.clear();
      in_word = false;
    } else {
      cur += ch;
      in_word = true;
    }
  }
  if (quote) throw InvalidInputError(fmt::format("command '{}': unterminated quote", tmpl));
  if (in_word) words.push_back(cur);
  if (words.empty()) throw InvalidInputError("command: empty command");
  for (std::string& w : words) {
    std::string out;
    std::size_t i = 0;
    while (i < w.size()) {
      if (w[i] == '{') {
        const std::size_t j = w.find('}', i);
        if (j != std::string::npos) {
          const std::string name = w.substr(i + 1, j - i - 1);
          bool found = false;
          for (const auto& [k, v] : subs)
            if (k == name) {
              out += v;
              found = true;
              break;
            }
          if (!found)
            throw InvalidInputError(fmt::format("command '{}': unknown placeholder {{{}}}", tmpl, name));
          i = j + 1;
          continue;
        }
      }
      out += w[i++];
    }
    w = out;
  }
  return words;
}

}  // namespace gg
