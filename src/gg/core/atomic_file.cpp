#include "gg/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>

#include <fstream>
#include <sstream>
#include <system_error>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg {

void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& write) {
  std::filesystem::path tmp = path;
  tmp += fmt::format(".tmp{}", static_cast<long>(getpid()));
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError(fmt::format("{}: cannot write file ({})", path.string(), ec.message()));
  }
}

std::string errno_text(int e) {
  std::string m = std::strerror(e);
  if (!m.empty()) m[0] = char(std::tolower(static_cast<unsigned char>(m[0])));
  return m;
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw IoError(fmt::format("{}: cannot open for writing ({})", path.string(), errno_text(errno)));
    out << text;
    out.close();
    if (!out) throw IoError(fmt::format("{}: write failed", path.string()));
  });
}

namespace {

// Opens `path` for reading without blocking (a FIFO would block in open), and checks that it is a
// regular file. Returns the descriptor.
int open_regular(const std::filesystem::path& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int e = errno;
    const char* why = e == ENOENT ? "no such file" : e == EACCES ? "permission denied" : nullptr;
    throw IoError(fmt::format("{}: cannot open file ({})", path.string(), why ? why : std::strerror(e)));
  }
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool dir = S_ISDIR(st.st_mode);
    close(fd);
    throw IoError(fmt::format("{}: {}", path.string(), dir ? "is a directory" : "not a regular file"));
  }
  return fd;
}

}  // namespace

void check_regular_file(const std::filesystem::path& path) { close(open_regular(path)); }

std::vector<unsigned char> read_binary_file(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  return std::vector<unsigned char>(text.begin(), text.end());
}

std::string read_text_file(const std::filesystem::path& path) {
  const int fd = open_regular(path);
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n > 0) {
      text.append(buf, std::size_t(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    const int e = errno;
    close(fd);
    if (n < 0) throw IoError(fmt::format("{}: cannot read file ({})", path.string(), std::strerror(e)));
    return text;
  }
}

}  // namespace gg
