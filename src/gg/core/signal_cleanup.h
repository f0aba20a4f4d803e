// What garmentgen undoes when SIGINT, SIGTERM or SIGHUP ends it: staging folders and lock files are
// removed and child process groups are killed, then the signal is re-raised with its default
// action (so the exit status still says which signal ended the run).
#pragma once

#include <sys/types.h>

#include <string>

namespace gg {

// Installs the handler for SIGINT, SIGTERM and SIGHUP (idempotent; the register_* calls install it
// too). The handler only uses async-signal-safe calls: it removes the registered paths with
// openat/getdents64/unlinkat, kills the registered process groups, resets the disposition and
// re-raises.
void install_signal_cleanup();

// Registers a path (a directory tree or a file) to remove if a signal ends the process. At most 32
// paths at once; returns a slot for unregister_cleanup_path, or -1 when every slot is taken (the
// path is then simply not cleaned on a signal).
int register_cleanup_path(const std::string& path);
void unregister_cleanup_path(int slot);

// Registers a child process group (its leader's pid) to SIGKILL if a signal ends the process.
int register_child_group(pid_t pgid);
void unregister_child_group(int slot);

// Removes a directory tree or file without allocating (safe inside a signal handler; also used on
// the normal path so that both behave the same). Symbolic links are removed, never followed.
// Returns false if something could not be removed.
bool remove_tree_signal_safe(const char* path);

// Holds off SIGINT, SIGTERM and SIGHUP for the lifetime of the object, so that a short critical
// step such as publishing an output directory is never cut in half: they are blocked in the
// calling thread, and a signal that another thread receives meanwhile is noted by the handler and
// raised again when the guard ends.
class SignalBlock {
 public:
  SignalBlock();
  ~SignalBlock();
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;

 private:
  unsigned long long old_[16];  // storage for the previous sigset_t
};

}  // namespace gg
