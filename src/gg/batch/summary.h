// The batch's account of its jobs: one entry per manifest job (status, time, fit to the picture,
// triangle quality, why it failed), written as summary.json, summary.csv and an HTML index with a
// thumbnail per job. Shards of a Slurm array write their part as JSON; --collect merges them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gg/batch/job_record.h"
#include "gg/batch/manifest.h"

namespace gg {

struct JobSummary {
  std::string id;
  int line = 0;
  std::string image;
  std::filesystem::path out;
  JobStatus status = JobStatus::kPending;
  bool ran = false;  // run by this batch invocation (false: finished earlier, or not reached)
  int attempts = 0;
  double seconds = 0.0;
  int exit_code = -1;
  std::string signal;
  std::string error;   // why it failed, one line
  std::string host;
  // From the job's report.json (absent when it failed or the report lacks them).
  std::string template_used;
  std::optional<double> silhouette_iou;     // fit.silhouette_iou
  std::optional<double> texture_mae;        // fit.texture_mae
  std::optional<double> min_angle_p01_deg;  // output.angle_p01_deg
  std::optional<int> folded_edges;          // output.folded_edges
  std::optional<int> self_intersections;    // output.self_intersections
};

// What is known of `job` now: its outputs (complete or not), its record, its report.
JobSummary summarize_job(const BatchJob& job, const std::filesystem::path& out_root);

nlohmann::json to_json(const JobSummary& s);
// Throws InvalidInputError when a field has the wrong type.
JobSummary job_summary_from_json(const nlohmann::json& j);

struct BatchSummary {
  std::filesystem::path manifest;
  std::filesystem::path out_root;
  std::string created_utc;
  std::vector<JobSummary> jobs;  // manifest order
  nlohmann::json sharding;  // shard index and count (a shard's summary), or the merged shards and Slurm job id

  int count(JobStatus s) const;
};

nlohmann::json to_json(const BatchSummary& s);
// Reads a summary.json (or a shard's); throws IoError / InvalidInputError naming the file.
BatchSummary read_batch_summary(const std::filesystem::path& path);

// Writes out_root/summary.json, summary.csv and index.html (each atomically) and the thumbnails
// under out_root/thumbs/ that the index shows.
void write_batch_summary(const BatchSummary& s);

// The line of a job's log that says why it failed: the last "garmentgen: ..." line, else the
// last non-empty line; empty when the log is empty or missing.
std::string failure_line(const std::filesystem::path& log);

std::filesystem::path job_log_path(const std::filesystem::path& out_root, const std::string& id);

}  // namespace gg
