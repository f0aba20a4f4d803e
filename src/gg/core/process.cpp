#include "gg/core/process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/core/signal_cleanup.h"

namespace gg {

std::vector<std::string> split_command(const std::string& command) {
  std::vector<std::string> words;
  std::string cur;
  bool in_word = false;
  char quote = 0;
  for (std::size_t i = 0; i < command.size(); ++i) {
    const char c = command[i];
    if (quote) {
      if (c == quote) quote = 0;
      else if (c == '\\' && quote == '"' && i + 1 < command.size()) cur += command[++i];
      else cur += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == '\\' && i + 1 < command.size()) {
      cur += command[++i];
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(cur), cur.clear(), in_word = false;
    } else {
      cur += c;
      in_word = true;
    }
  }
  if (quote) throw InvalidInputError(fmt::format("command '{}': unterminated quote", command));
  if (in_word) words.push_back(cur);
  if (words.empty()) throw InvalidInputError("empty command");
  return words;
}

std::vector<std::string> substitute_placeholders(std::vector<std::string> argv,
                                                 const std::map<std::string, std::string>& values) {
  // One left-to-right pass per word: inserted values are never scanned again, so a value that
  // contains braces is not mistaken for a placeholder.
  for (std::string& w : argv) {
    std::string out;
    for (std::size_t i = 0; i < w.size();) {
      const std::size_t close = w[i] == '{' ? w.find('}', i) : std::string::npos;
      if (close == std::string::npos) {
        out += w[i++];
        continue;
      }
      const std::string name = w.substr(i + 1, close - i - 1);
      const auto it = values.find(name);
      if (it != values.end()) {
        out += it->second;
      } else if (!name.empty() &&
                 name.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") == std::string::npos) {
        std::string known;
        for (const auto& [k, v] : values) known += (known.empty() ? "{" : ", {") + k + "}";
        throw InvalidInputError(
            fmt::format("command: unknown placeholder '{{{}}}' (known: {})", name, known));
      } else {
        out += w.substr(i, close - i + 1);
      }
      i = close + 1;
    }
    w = std::move(out);
  }
  return argv;
}

namespace {

// Kills the child's whole process group (the child and everything it started). Called only while
// the child is not yet reaped, so its pid (the group's id) cannot belong to anyone else.
void kill_group(pid_t pgid) { kill(-pgid, SIGKILL); }

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, double timeout_s) {
  if (argv.empty()) throw InvalidInputError("empty command");
  if (!(timeout_s > 0.0) || !std::isfinite(timeout_s)) {
    throw InvalidInputError(fmt::format("{}: the time-out must be a positive number of seconds", argv[0]));
  }
  // Everything the child needs is prepared before fork (no allocation after it).
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string exec_failed_prefix = "cannot run '" + argv[0] + "': ";
  int err_pipe[2];
  if (pipe2(err_pipe, O_CLOEXEC) != 0) throw IoError("cannot create a pipe for the child process");
  // Signals stay blocked from fork until the child's group is registered, so that a SIGINT in
  // between can neither miss the child nor run garmentgen's cleanup inside the child.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigaddset(&block, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  install_signal_cleanup();
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    close(err_pipe[0]);
    close(err_pipe[1]);
    throw IoError(fmt::format("{}: cannot start ({})", argv[0], std::strerror(e)));
  }
  if (pid == 0) {
    setpgid(0, 0);
    for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) signal(sig, SIG_DFL);
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    const int devnull = open("/dev/null", O_RDWR);
    dup2(devnull, STDIN_FILENO);
    dup2(devnull, STDOUT_FILENO);
    dup2(err_pipe[1], STDERR_FILENO);
    execvp(args[0], args.data());
    const char* why = std::strerror(errno);
    (void)!write(STDERR_FILENO, exec_failed_prefix.data(), exec_failed_prefix.size());
    (void)!write(STDERR_FILENO, why, std::strlen(why));
    (void)!write(STDERR_FILENO, "\n", 1);
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent: the group exists before anyone may signal it
  const int slot = register_child_group(pid);
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  close(err_pipe[1]);
  fcntl(err_pipe[0], F_SETFL, O_NONBLOCK);

  ProcessResult r;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[4096];
  bool eof = false, exited = false;
  int status = 0;
  auto drain = [&] {
    for (;;) {
      const ssize_t got = read(err_pipe[0], buf, sizeof buf);
      if (got > 0) {
        r.stderr_text.append(buf, std::size_t(got));
        if (r.stderr_text.size() > 65536) r.stderr_text.erase(0, r.stderr_text.size() - 65536);
        continue;
      }
      if (got == 0) eof = true;
      return;  // EOF, or nothing more right now (EAGAIN)
    }
  };
  for (;;) {
    // The child's own exit decides, not the pipe: a descendant it left behind may hold stderr.
    siginfo_t info{};
    if (waitid(P_PID, id_t(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid) {
      exited = true;
      drain();
      kill_group(pid);  // descendants never outlive the program
      waitpid(pid, &status, 0);
      break;
    }
    const double left =
        std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      r.timed_out = true;
      kill_group(pid);
      waitpid(pid, &status, 0);
      drain();
      break;
    }
    if (eof) {
      usleep(2000);
      continue;
    }
    pollfd p{err_pipe[0], POLLIN, 0};
    const int n = poll(&p, 1, int(std::min(left, 0.05) * 1000) + 1);
    if (n > 0) drain();
  }
  unregister_child_group(slot);
  close(err_pipe[0]);
  if (exited && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (exited && WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

std::string signal_name(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : fmt::format("signal {}", sig);
}

void run_process_checked(const std::vector<std::string>& argv, double timeout_s,
                         const std::string& what) {
  const ProcessResult r = run_process(argv, timeout_s);
  if (r.timed_out) {
    throw InvalidInputError(fmt::format("{}: '{}' timed out after {} s", what, argv[0], timeout_s));
  }
  if (r.signal != 0) {
    throw InvalidInputError(
        fmt::format("{}: '{}' was killed by {}", what, argv[0], signal_name(r.signal)));
  }
  if (r.exit_code != 0) {
    std::string last = r.stderr_text;
    while (!last.empty() && (last.back() == '\n' || last.back() == '\r')) last.pop_back();
    const auto nl = last.rfind('\n');
    if (nl != std::string::npos) last = last.substr(nl + 1);
    throw InvalidInputError(fmt::format("{}: '{}' failed (exit {}){}{}", what, argv[0], r.exit_code,
                                        last.empty() ? "" : ": ", last));
  }
}

std::string describe(const ExitStatus& s) {
  if (s.signal == 0) return fmt::format("exit {}", s.exit_code);
  const char* name = sigabbrev_np(s.signal);
  return name ? fmt::format("killed by SIG{}", name) : fmt::format("killed by signal {}", s.signal);
}

namespace {

ExitStatus decode_status(int status) {
  ExitStatus s;
  if (WIFEXITED(status)) s.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) s.signal = WTERMSIG(status);
  return s;
}

// Opens a file for the child's output before forking, so that failures are reported in the
// caller (an IoError naming the file) rather than lost in the child.
int open_output(const std::filesystem::path& path) {
  if (path.empty()) return open("/dev/null", O_WRONLY | O_CLOEXEC);
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(fmt::format("{}: cannot open for writing ({})", path.string(), std::strerror(errno)));
  return fd;
}

}  // namespace

ChildProcess ChildProcess::start(const std::vector<std::string>& argv, const SpawnOptions& options) {
  if (argv.empty()) throw InvalidInputError("empty command");
  const int out_fd = open_output(options.stdout_path);
  int err_fd = -1;
  try {
    err_fd = open_output(options.stderr_path);
  } catch (...) {
    close(out_fd);
    throw;
  }
  // The child reports a failed chdir/exec through this pipe (closed by a successful exec).
  int report[2];
  if (pipe2(report, O_CLOEXEC) != 0) {
    close(out_fd);
    close(err_fd);
    throw IoError("cannot create a pipe for the child process");
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    close(out_fd), close(err_fd), close(report[0]), close(report[1]);
    throw IoError(fmt::format("{}: cannot start ({})", argv[0], std::strerror(e)));
  }
  if (pid == 0) {
    setpgid(0, 0);
    if (options.end_with_parent) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    }
    // The caller may have blocked or ignored signals; the program starts with the defaults.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGCHLD}) signal(sig, SIG_DFL);
    const int in_fd = open("/dev/null", O_RDONLY);
    dup2(in_fd, STDIN_FILENO);
    dup2(out_fd, STDOUT_FILENO);
    dup2(err_fd, STDERR_FILENO);
    int step = 0;  // 0: chdir, 1: exec
    if (!options.cwd.empty() && chdir(options.cwd.c_str()) != 0) {
      const int e[2] = {step, errno};
      (void)!write(report[1], e, sizeof e);
      _exit(127);
    }
    for (const auto& [k, v] : options.env) setenv(k.c_str(), v.c_str(), 1);
    step = 1;
    execvp(args[0], args.data());
    const int e[2] = {step, errno};
    (void)!write(report[1], e, sizeof e);
    _exit(127);
  }
  close(out_fd);
  close(err_fd);
  close(report[1]);
  int e[2] = {0, 0};
  ssize_t got;
  do {
    got = read(report[0], e, sizeof e);
  } while (got < 0 && errno == EINTR);
  close(report[0]);
  ChildProcess c;
  c.pid_ = pid;
  if (got == static_cast<ssize_t>(sizeof e)) {
    c.wait();
    if (e[0] == 0) {
      throw IoError(fmt::format("{}: cannot change into the directory ({})", options.cwd.string(),
                                std::strerror(e[1])));
    }
    throw IoError(fmt::format("{}: cannot run ({})", argv[0], std::strerror(e[1])));
  }
  return c;
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)), status_(std::exchange(other.status_, std::nullopt)) {}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    if (running()) {
      signal_group(SIGKILL);
      wait();
    }
    pid_ = std::exchange(other.pid_, -1);
    status_ = std::exchange(other.status_, std::nullopt);
  }
  return *this;
}

ChildProcess::~ChildProcess() {
  if (running()) {
    signal_group(SIGKILL);
    wait();
  }
}

std::optional<ExitStatus> ChildProcess::poll() {
  if (status_ || pid_ <= 0) return status_;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) status_ = decode_status(status);
  return status_;
}

ExitStatus ChildProcess::wait() {
  if (status_) return *status_;
  int status = 0;
  pid_t r;
  do {
    r = waitpid(pid_, &status, 0);
  } while (r < 0 && errno == EINTR);
  status_ = r == pid_ ? decode_status(status) : ExitStatus{};
  return *status_;
}

void ChildProcess::signal_group(int sig) {
  // Only while the leader is unreaped: after that its pid (and so the group id) may be reused.
  if (!running()) return;
  kill(-pid_, sig);
  kill(pid_, sig);
}

ExitStatus ChildProcess::terminate(double grace_s) {
  if (!running()) return status_ ? *status_ : ExitStatus{};
  signal_group(SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (poll()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  signal_group(SIGKILL);
  return wait();
}

}  // namespace gg
