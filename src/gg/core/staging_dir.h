// All-or-nothing output directories. A command that writes a directory DIR stages everything in a
// hidden folder beside DIR (never inside it), holds a lock so that two runs into the same DIR
// never mix, and publishes the staged set in one step at the end. garmentgen keeps a manifest of
// what it wrote in DIR, replaces only its own earlier outputs and never deletes or overwrites a
// file it did not write.
//
// Typical use (errors are gg::Error subclasses; see each member):
//
//   StagingDir stage(out);                       // lock, clean stale staging, check DIR
//   write_png(img, stage.path() / "texture.png");  // ... write every output under stage.path()
//   stage.publish();                             // DIR now holds exactly this run's outputs
//
// Names beside DIR (for DIR = "a/result"): "a/.result.partial-PID" (the staging folder),
// "a/.result.previous-PID" (the earlier outputs while a publish swaps them), "a/.result.lock".
// Inside DIR: ".garmentgen-manifest.json" ({"garmentgen": version, "files": [relative paths]}).
#pragma once

#include <filesystem>
#include <string>

namespace gg {

struct StagingOptions {
  // Seconds to wait for another run that holds DIR's lock; 0 refuses at once (InvalidInputError
  // "DIR: another garmentgen run (pid N) is writing this directory").
  double lock_wait_s = 0.0;
};

class StagingDir {
 public:
  // Prepares a run into `out` (a trailing '/' is ignored; "." and "/" are refused):
  //  - creates DIR's parent directory if needed;
  //  - takes the lock file beside DIR (flock: released by the kernel even on SIGKILL);
  //  - under the lock, recovers from an earlier run that was killed: a publish cut short is rolled
  //    back to the earlier result, and staging folders of runs that died are removed;
  //  - refuses (InvalidInputError) a DIR that exists but is not a directory, or that holds files
  //    and no garmentgen manifest (it is not an earlier garmentgen result);
  //  - creates the empty staging folder and registers it (and the lock file) for removal on
  //    SIGINT/SIGTERM/SIGHUP (gg/core/signal_cleanup.h).
  // Throws IoError naming DIR or its parent when a folder cannot be created ("permission denied").
  explicit StagingDir(const std::filesystem::path& out, const StagingOptions& options = {});
  // Removes the staging folder unless published, and releases the lock.
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  // Where to write the outputs (the staging folder). Subfolders may be created freely.
  const std::filesystem::path& path() const { return path_; }
  // DIR as the user named it, without a trailing slash.
  const std::filesystem::path& out() const { return out_; }

  // Publishes every regular file under path() into DIR, signals blocked meanwhile:
  //  - DIR missing: the staging folder is renamed to DIR (one rename);
  //  - DIR an earlier result: the files the earlier manifest lists are moved aside, the new files
  //    moved in, the new manifest moved in last, then the earlier files are deleted. Files in DIR
  //    that no manifest lists (the user's) are left alone; if a new output would replace one of
  //    them, nothing is changed and InvalidInputError names that file.
  // On any failure DIR is rolled back to the earlier result byte for byte and IoError is thrown.
  // A publish cut short by SIGKILL is rolled back by the next run into DIR.
  void publish();

  // `message` with the staging folder's path replaced by DIR, so that errors never name the
  // hidden folder.
  std::string user_message(const std::string& message) const;

  // Runs fn(); an exception of the gg::Error family it throws is rethrown as the same type with
  // user_message applied.
  template <class F>
  decltype(auto) run(F&& fn) const;

 private:
  [[noreturn]] void rethrow_with_user_paths() const;

  std::filesystem::path out_;      // as given, trailing slash removed
  std::filesystem::path path_;     // staging folder
  std::filesystem::path lock_path_;
  int lock_fd_ = -1;
  int stage_slot_ = -1, lock_slot_ = -1;
  bool published_ = false;
};

template <class F>
decltype(auto) StagingDir::run(F&& fn) const {
  try {
    return fn();
  } catch (...) {
    rethrow_with_user_paths();
  }
}

}  // namespace gg
