#include "gg/core/signal_cleanup.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>

namespace gg {
namespace {

constexpr int kSlots = 32;
constexpr int kPathMax = 4096;

struct PathSlot {
  std::atomic<int> used{0};
  char path[kPathMax];
};
PathSlot g_paths[kSlots];
std::atomic<pid_t> g_groups[kSlots];
std::mutex g_mutex;  // serialises registration (never taken in the handler)
std::atomic<bool> g_installed{false};
// While a SignalBlock is alive anywhere, a signal delivered to another thread (TBB's workers do
// not block it) is only noted here and re-raised when the block ends.
std::atomic<int> g_block_depth{0};
std::atomic<int> g_pending{0};

const int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

// struct linux_dirent64: u64 d_ino, s64 d_off, u16 d_reclen, u8 d_type, char d_name[].
constexpr int kRecLenAt = 16, kNameAt = 19;

// Removes `name` inside the directory `parent_fd`; depth-first, no allocation.
bool remove_at(int parent_fd, const char* name, int depth) {
  if (unlinkat(parent_fd, name, 0) == 0) return true;
  if (errno == ENOENT) return true;
  if (errno != EISDIR && errno != EPERM) return false;
  if (depth > 64) return false;
  const int fd = openat(parent_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return false;
  bool ok = true;
  alignas(8) char buf[4096];
  for (;;) {
    const long n = syscall(SYS_getdents64, fd, buf, sizeof buf);
    if (n <= 0) {
      if (n < 0) ok = false;
      break;
    }
    bool removed_any = false;
    for (long off = 0; off < n;) {
      unsigned short reclen = 0;
      std::memcpy(&reclen, buf + off + kRecLenAt, sizeof reclen);
      const char* entry = buf + off + kNameAt;
      off += reclen;
      if (std::strcmp(entry, ".") == 0 || std::strcmp(entry, "..") == 0) continue;
      if (remove_at(fd, entry, depth + 1)) removed_any = true;
      else ok = false;
    }
    if (removed_any) lseek(fd, 0, SEEK_SET);  // entries moved: read the directory again
    else if (!ok) break;
  }
  close(fd);
  return unlinkat(parent_fd, name, AT_REMOVEDIR) == 0 && ok;
}

void handler(int sig) {
  if (g_block_depth.load() > 0) {
    g_pending.store(sig);
    return;
  }
  const int saved = errno;
  for (auto& g : g_groups) {
    const pid_t p = g.load();
    if (p > 0) kill(-p, SIGKILL);
  }
  for (auto& s : g_paths) {
    if (s.used.load(std::memory_order_acquire)) remove_tree_signal_safe(s.path);
  }
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  sigaction(sig, &sa, nullptr);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  errno = saved;
  raise(sig);
}

}  // namespace

bool remove_tree_signal_safe(const char* path) { return remove_at(AT_FDCWD, path, 0); }

void install_signal_cleanup() {
  if (g_installed.exchange(true)) return;
  for (const int sig : kSignals) {
    struct sigaction old;
    sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // e.g. run under nohup: keep ignoring
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    for (const int s : kSignals) sigaddset(&sa.sa_mask, s);
    sigaction(sig, &sa, nullptr);
  }
}

int register_cleanup_path(const std::string& path) {
  install_signal_cleanup();
  if (path.size() + 1 > std::size_t(kPathMax)) return -1;
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kSlots; ++i) {
    if (g_paths[i].used.load()) continue;
    std::memcpy(g_paths[i].path, path.c_str(), path.size() + 1);
    g_paths[i].used.store(1, std::memory_order_release);
    return i;
  }
  return -1;
}

void unregister_cleanup_path(int slot) {
  if (slot < 0 || slot >= kSlots) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_paths[slot].used.store(0, std::memory_order_release);
}

int register_child_group(pid_t pgid) {
  install_signal_cleanup();
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kSlots; ++i) {
    if (g_groups[i].load() != 0) continue;
    g_groups[i].store(pgid);
    return i;
  }
  return -1;
}

void unregister_child_group(int slot) {
  if (slot < 0 || slot >= kSlots) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_groups[slot].store(0);
}

SignalBlock::SignalBlock() {
  static_assert(sizeof(old_) >= sizeof(sigset_t));
  sigset_t set;
  sigemptyset(&set);
  for (const int s : kSignals) sigaddset(&set, s);
  pthread_sigmask(SIG_BLOCK, &set, reinterpret_cast<sigset_t*>(old_));
  g_block_depth.fetch_add(1);
}

SignalBlock::~SignalBlock() {
  const int depth = g_block_depth.fetch_sub(1) - 1;
  pthread_sigmask(SIG_SETMASK, reinterpret_cast<sigset_t*>(old_), nullptr);
  if (depth == 0) {
    const int sig = g_pending.exchange(0);
    if (sig != 0) raise(sig);
  }
}

}  // namespace gg
