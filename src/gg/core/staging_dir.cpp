#include "gg/core/staging_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "gg/core/errors.h"
#include "gg/core/signal_cleanup.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = ".garmentgen-manifest.json";

// "Permission denied" -> "permission denied": the message follows "<file>: ".
std::string describe(const std::error_code& ec) {
  std::string m = ec.message();
  if (!m.empty()) m[0] = char(std::tolower(static_cast<unsigned char>(m[0])));
  return m;
}
std::string describe_errno(int e) { return describe(std::error_code(e, std::generic_category())); }

// A failed step of a publish, carrying the path and the reason.
struct StepError {
  fs::path path;
  std::string reason;
};

void move_file(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) throw StepError{to, describe(ec)};
}

// Regular files (and symbolic links) under `root`, as sorted relative generic paths.
std::vector<std::string> list_files(const fs::path& root) {
  std::vector<std::string> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::file_status st = it->symlink_status(ec);
    if (ec) break;
    if (fs::is_directory(st)) continue;
    files.push_back(fs::relative(it->path(), root).generic_string());
  }
  if (ec) throw IoError(fmt::format("{}: cannot list ({})", root.string(), describe(ec)));
  std::sort(files.begin(), files.end());
  return files;
}

// The file list of a manifest; throws InvalidInputError naming `shown` when it is not one.
std::vector<std::string> read_manifest(const fs::path& file, const fs::path& shown) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot read the garmentgen manifest", shown.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  std::vector<std::string> files;
  try {
    const nlohmann::json j = nlohmann::json::parse(ss.str());
    for (const auto& f : j.at("files")) {
      const std::string s = f.get<std::string>();
      const fs::path p(s);
      // Only plain relative paths that stay inside DIR.
      if (s.empty() || p.is_absolute() ||
          std::any_of(p.begin(), p.end(), [](const fs::path& c) { return c == ".." || c == "."; })) {
        throw std::runtime_error("bad path");
      }
      files.push_back(s);
    }
  } catch (const std::exception&) {
    throw InvalidInputError(fmt::format("{}: not a valid garmentgen manifest", shown.string()));
  }
  return files;
}

bool lexists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

void make_parents(const fs::path& root, const std::string& rel, std::vector<fs::path>* created) {
  fs::path dir = root;
  const fs::path parent = fs::path(rel).parent_path();
  for (const fs::path& c : parent) {
    dir /= c;
    std::error_code ec;
    if (fs::is_directory(dir, ec)) continue;
    if (!fs::create_directory(dir, ec) || ec) throw StepError{dir, ec ? describe(ec) : "cannot create"};
    if (created) created->push_back(dir);
  }
}

// Moves every file of `files` found under `from` to the same place under `to`.
void move_back(const fs::path& from, const fs::path& to, const std::vector<std::string>& files) {
  for (const std::string& f : files) {
    if (!lexists(from / f)) continue;
    std::error_code ec;
    fs::create_directories((to / f).parent_path(), ec);
    fs::rename(from / f, to / f, ec);
  }
}

pid_t pid_suffix(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0) return 0;
  const std::string digits = name.substr(prefix.size());
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return 0;
  return pid_t(std::stol(digits));
}

}  // namespace

StagingDir::StagingDir(const fs::path& out, const StagingOptions& options) {
  std::string s = out.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  if (s.empty()) throw InvalidInputError("--out: the output directory name is empty");
  out_ = s;
  const std::string name = out_.filename().string();
  if (name.empty() || name == "." || name == ".." || s == "/") {
    throw InvalidInputError(fmt::format("{}: cannot be an output directory; name a new folder", s));
  }
  const fs::path parent = out_.has_parent_path() ? out_.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    fs::create_directories(parent, ec);
    if (ec) throw IoError(fmt::format("{}: cannot create directory: {}", parent.string(), describe(ec)));
  }

  // 1. The lock, beside DIR. flock is released by the kernel when the process dies, however it
  // dies; the inode check catches a lock file that the previous holder unlinked meanwhile.
  lock_path_ = parent / ("." + name + ".lock");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.lock_wait_s);
  for (;;) {
    const int fd = open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) {
      throw IoError(fmt::format("{}: cannot create a lock file here: {}", parent.string(), describe_errno(errno)));
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {};
      (void)!pread(fd, buf, sizeof buf - 1, 0);
      close(fd);
      if (std::chrono::steady_clock::now() >= deadline) {
        const long pid = std::strtol(buf, nullptr, 10);
        throw InvalidInputError(fmt::format(
            "{}: another garmentgen run{} is writing this directory; wait for it to finish or choose "
            "another --out",
            s, pid > 0 ? fmt::format(" (pid {})", pid) : std::string()));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    struct stat a {}, b {};
    if (fstat(fd, &a) != 0 || stat(lock_path_.c_str(), &b) != 0 || a.st_ino != b.st_ino || a.st_dev != b.st_dev) {
      close(fd);  // the holder before us removed it: lock the new one
      continue;
    }
    const std::string pid = std::to_string(long(getpid())) + "\n";
    (void)!ftruncate(fd, 0);
    (void)!pwrite(fd, pid.data(), pid.size(), 0);
    lock_fd_ = fd;
    break;
  }
  lock_slot_ = register_cleanup_path(lock_path_.string());

  try {
    // 2. Under the lock no other run is alive for DIR: whatever staging is left is stale. A
    // publish that was cut short (its backup is still there) is rolled back first.
    const std::string partial = "." + name + ".partial-", previous = "." + name + ".previous-";
    std::vector<fs::path> stale;
    for (auto it = fs::directory_iterator(parent, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
      const std::string n = it->path().filename().string();
      if (pid_suffix(n, partial) || pid_suffix(n, previous)) stale.push_back(it->path());
    }
    std::sort(stale.begin(), stale.end());
    for (const fs::path& p : stale) {
      const pid_t pid = pid_suffix(p.filename().string(), previous);
      if (!pid) continue;
      const fs::path staged = parent / (partial + std::to_string(pid));
      if (lexists(staged / kManifest)) {
        // The new manifest never reached DIR: take the new files out again, put the old back.
        const std::vector<std::string> new_files = read_manifest(staged / kManifest, out_ / kManifest);
        for (const std::string& f : new_files) {
          if (!lexists(staged / f) && lexists(out_ / f)) fs::remove(out_ / f, ec);
        }
        move_back(p, out_, list_files(p));
      }
    }
    for (const fs::path& p : stale) remove_tree_signal_safe(p.c_str());

    // 3. DIR itself.
    const fs::file_status st = fs::status(out_, ec);
    if (fs::exists(st)) {
      if (!fs::is_directory(st)) throw InvalidInputError(fmt::format("{}: exists and is not a directory", s));
      if (lexists(out_ / kManifest)) {
        read_manifest(out_ / kManifest, out_ / kManifest);
      } else {
        const bool empty = fs::is_empty(out_, ec);
        if (ec) throw IoError(fmt::format("{}: cannot read directory: {}", s, describe(ec)));
        if (!empty) {
          throw InvalidInputError(fmt::format(
              "{}: holds files that garmentgen did not write (no {}); choose a new or empty --out "
              "directory",
              s, kManifest));
        }
      }
    }

    // 4. The staging folder.
    path_ = parent / (partial + std::to_string(long(getpid())));
    if (!fs::create_directory(path_, ec) || ec) {
      throw IoError(fmt::format("{}: cannot create the output directory here: {}", parent.string(),
                                ec ? describe(ec) : "it exists"));
    }
    stage_slot_ = register_cleanup_path(path_.string());
  } catch (...) {
    unregister_cleanup_path(lock_slot_);
    unlink(lock_path_.c_str());
    close(lock_fd_);
    throw;
  }
}

StagingDir::~StagingDir() {
  if (!published_ && !path_.empty()) remove_tree_signal_safe(path_.c_str());
  unregister_cleanup_path(stage_slot_);
  // Unlink while still holding the lock: a run that opened the old file notices (inode check).
  unlink(lock_path_.c_str());
  close(lock_fd_);
  unregister_cleanup_path(lock_slot_);
}

void StagingDir::publish() {
  if (published_) throw Error("StagingDir::publish called twice");
  SignalBlock block;
  const std::vector<std::string> files = list_files(path_);
  for (const std::string& f : files) {
    if (f == kManifest) throw Error(fmt::format("{}: reserved output name", f));
  }
  {
    nlohmann::json j;
    j["garmentgen"] = GG_VERSION;
    j["files"] = files;
    std::ofstream o(path_ / kManifest, std::ios::binary);
    o << j.dump(1) << "\n";
    o.close();
    if (!o) throw IoError(fmt::format("{}: cannot write the manifest", (out_ / kManifest).string()));
  }

  std::error_code ec;
  if (!fs::exists(fs::symlink_status(out_, ec))) {
    fs::rename(path_, out_, ec);
    if (ec) throw IoError(fmt::format("{}: cannot publish the results: {}", out_.string(), describe(ec)));
    published_ = true;
    unregister_cleanup_path(stage_slot_);
    return;
  }

  const std::vector<std::string> old_files =
      lexists(out_ / kManifest) ? read_manifest(out_ / kManifest, out_ / kManifest) : std::vector<std::string>{};
  const std::set<std::string> old_set(old_files.begin(), old_files.end());
  // Nothing of the user's is replaced: every new path, and every folder on the way, is either
  // absent, an earlier output, or (for folders) a directory.
  for (const std::string& f : files) {
    fs::path p = out_;
    std::string rel;
    for (const fs::path& c : fs::path(f)) {
      p /= c;
      rel = rel.empty() ? c.string() : rel + "/" + c.string();
      if (!lexists(p)) break;
      const bool last = rel == f;
      const bool ours = old_set.count(rel) && !fs::is_directory(fs::symlink_status(p, ec));
      if (ours) break;
      if (last || !fs::is_directory(fs::symlink_status(p, ec))) {
        throw InvalidInputError(fmt::format(
            "{}: exists and was not written by garmentgen; not replaced (nothing was changed)", p.string()));
      }
    }
  }

  const fs::path parent = path_.parent_path();
  const fs::path backup =
      parent / ("." + out_.filename().string() + ".previous-" + std::to_string(long(getpid())));
  remove_tree_signal_safe(backup.c_str());
  if (!fs::create_directory(backup, ec) || ec) {
    throw IoError(fmt::format("{}: cannot publish the results: {}", out_.string(),
                              ec ? describe(ec) : "cannot create a folder beside it"));
  }

  std::vector<std::string> moved_old, moved_new;
  std::vector<fs::path> created;
  try {
    // The old manifest leaves first and the new one arrives last: a run killed in between is
    // recognised (and rolled back) by the next one.
    if (lexists(out_ / kManifest)) {
      move_file(out_ / kManifest, backup / kManifest);
      moved_old.push_back(kManifest);
    }
    for (const std::string& f : old_files) {
      const fs::path p = out_ / f;
      if (!lexists(p) || fs::is_directory(fs::symlink_status(p, ec))) continue;  // gone, or now the user's
      make_parents(backup, f, nullptr);
      move_file(p, backup / f);
      moved_old.push_back(f);
    }
    for (const std::string& f : files) {
      make_parents(out_, f, &created);
      move_file(path_ / f, out_ / f);
      moved_new.push_back(f);
    }
    move_file(path_ / kManifest, out_ / kManifest);
  } catch (const StepError& e) {
    for (auto it = moved_new.rbegin(); it != moved_new.rend(); ++it) fs::rename(out_ / *it, path_ / *it, ec);
    for (auto it = created.rbegin(); it != created.rend(); ++it) fs::remove(*it, ec);
    move_back(backup, out_, moved_old);
    remove_tree_signal_safe(backup.c_str());
    std::string shown = e.path.string();
    if (shown.rfind(path_.string(), 0) == 0 || shown.rfind(backup.string(), 0) == 0) shown = out_.string();
    throw IoError(fmt::format("{}: cannot publish the results ({}); the earlier result is unchanged", shown,
                              e.reason));
  }
  published_ = true;
  remove_tree_signal_safe(backup.c_str());
  remove_tree_signal_safe(path_.c_str());
  unregister_cleanup_path(stage_slot_);
  // Folders that only held earlier outputs and are empty now go too; the user's stay.
  std::set<fs::path, std::greater<>> dirs;
  for (const std::string& f : old_files) {
    for (fs::path d = fs::path(f).parent_path(); !d.empty(); d = d.parent_path()) dirs.insert(d);
  }
  for (const fs::path& d : dirs) {
    if (fs::is_directory(out_ / d, ec) && fs::is_empty(out_ / d, ec)) fs::remove(out_ / d, ec);
  }
}

std::string StagingDir::user_message(const std::string& message) const {
  std::string m = message;
  const std::string from = path_.string(), to = out_.string();
  if (from.empty()) return m;
  for (std::size_t at = m.find(from); at != std::string::npos; at = m.find(from, at + to.size())) {
    m.replace(at, from.size(), to);
  }
  return m;
}

void StagingDir::rethrow_with_user_paths() const {
  try {
    throw;
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(user_message(e.what()));
  } catch (const IoError& e) {
    throw IoError(user_message(e.what()));
  } catch (const TopologyError& e) {
    throw TopologyError(user_message(e.what()));
  } catch (const SolverError& e) {
    throw SolverError(user_message(e.what()));
  } catch (const Error& e) {
    throw Error(user_message(e.what()));
  }
}

}  // namespace gg
