// The studio's jobs: each is a `generate` run in a child process with its own folder under
// WORKSPACE/jobs/<id>/ (inputs, progress, log, outputs, job.json), queued and run one at a time by a
// worker thread, persisted so that a restarted server shows finished jobs and resumes unfinished
// ones.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "gg/core/errors.h"

namespace gg::serve {

// The queue holds as many waiting jobs as it may.
class QueueFullError : public Error {
 public:
  using Error::Error;
};

struct JobStoreOptions {
  std::filesystem::path workspace;   // jobs live in workspace/jobs/<id>/
  std::filesystem::path garmentgen;  // the CLI executable that runs `generate`
  std::size_t max_queued = 8;        // waiting jobs (the running one not counted)
};

// What a new job runs on. The image bytes were type-checked by the caller (`image_type` png|jpeg);
// the template is a name (built-in or "auto") or the bytes of a mesh file of `template_type`.
struct JobInput {
  std::string image;
  std::string image_type;
  std::string template_name = "auto";
  std::string template_file;
  std::string template_type;  // obj|ply|glb when template_file is set
  nlohmann::json options = nlohmann::json::object();
};

// Frames (24 per second) of the drape on the built-in body a studio job runs.
inline constexpr int kStudioDrapeFrames = 12;

// `generate` arguments for the studio's options JSON (iterations, seed, texture_size, weights,
// sketch, guide_thickness, prompt, body: "default" (also when absent) = generate --body default
// --drape-frames kStudioDrapeFrames, "none" = no body). Throws InvalidInputError naming the first
// bad key or value.
std::vector<std::string> generate_arguments(const nlohmann::json& options);

class JobStore {
 public:
  // Loads WORKSPACE/jobs/*/job.json (queued and interrupted running jobs are queued again) and
  // starts the worker.
  explicit JobStore(JobStoreOptions options);
  // Stops the worker; a running job is stopped and left queued for the next start.
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  // Stores the inputs and queues the job; returns its id. Throws QueueFullError when max_queued
  // jobs are waiting, InvalidInputError for bad options.
  std::string submit(const JobInput& input);

  // The job as the API shows it (id, status, stage, progress, error, ...), or nothing.
  std::optional<nlohmann::json> get(const std::string& id) const;
  // All jobs, newest first.
  nlohmann::json list() const;
  // Stops the job if it runs and deletes its folder. False when there is no such job.
  bool remove(const std::string& id);

  // Waits until the job changed after `version` (or `timeout`), then returns its state and the new
  // version; nothing once the job is gone.
  std::optional<std::pair<nlohmann::json, std::uint64_t>> wait_change(const std::string& id,
                                                                      std::uint64_t version,
                                                                      std::chrono::milliseconds timeout) const;

  // The folder generate writes to (files served from it), and the folder with live files
  // (preview.png).
  std::filesystem::path output_dir(const std::string& id) const;
  std::filesystem::path live_dir(const std::string& id) const;

 private:
  struct Job {
    std::string id;
    std::string status = "queued";  // queued|running|done|failed
    std::string stage;
    double progress = 0.0;
    std::string error;
    int iteration = -1, iterations = 0;
    nlohmann::json terms;
    int previews = 0;
    double created = 0.0;
    double started = 0.0, finished = 0.0;
    std::string template_spec;  // a name, or "upload" for a file
    std::string image_file;     // relative to the job folder
    std::string template_file;  // relative to the job folder, empty for names
    nlohmann::json options;
    std::uint64_t version = 1;
    bool cancelled = false;
    // While running: the child's pid (= its process group), persisted so that a server started
    // after a crash (kill -9) stops a generate the old one left running in the job's folder.
    long long pid = 0;
  };

  nlohmann::json to_json(const Job& j) const;
  void persist(const Job& j) const;
  void load_existing();
  void worker();
  void run(const std::string& id);
  std::filesystem::path job_dir(const std::string& id) const;

  JobStoreOptions options_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<std::string, Job> jobs_;
  std::deque<std::string> queue_;
  bool stopping_ = false;
  std::thread worker_;
};

}  // namespace gg::serve
