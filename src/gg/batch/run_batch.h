// Running a manifest's jobs on this machine: up to N `garmentgen generate` child processes at a
// time, each limited to a share of the cores; finished jobs (complete outputs) are skipped, so a
// killed batch resumes where it stopped; a summary is written at the end (or a shard's part of it
// when this is one task of a Slurm array).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>

#include "gg/batch/manifest.h"
#include "gg/batch/summary.h"

namespace gg {

struct Shard {
  std::size_t index = 0;  // 0-based
  std::size_t count = 1;
};

struct BatchRunOptions {
  std::filesystem::path executable;  // the garmentgen binary the jobs run
  std::filesystem::path out_root;
  int jobs = 1;              // child processes at a time
  int threads_per_job = 1;   // passed to each child as --threads
  bool retry_failed = false; // run again the jobs whose last run failed (else they are kept as failed)
  double job_timeout_s = 0;  // a job running longer is ended and failed; 0: no limit
  std::optional<Shard> shard;  // run only this part of the manifest and write a shard summary
  bool quiet = false;
};

struct BatchRunResult {
  BatchSummary summary;  // the jobs this run was responsible for
  int stopped_by_signal = 0;  // SIGINT/SIGTERM/SIGHUP that stopped the batch, 0 when it ran through
};

// Cores this process may use: its CPU affinity, capped by SLURM_CPUS_PER_TASK inside a Slurm job.
int available_cores();

// The manifest positions of shard `s`: contiguous blocks, sizes differing by at most one.
std::vector<std::size_t> shard_positions(std::size_t num_jobs, const Shard& s);

// Where a shard writes its part of the summary.
std::filesystem::path shard_summary_path(const std::filesystem::path& out_root, const Shard& s);

// Runs the jobs. On SIGINT, SIGTERM or SIGHUP the running jobs are ended (SIGTERM to their process
// groups, SIGKILL after a grace period), left as "interrupted", the summary is written and the
// function returns with stopped_by_signal set; the caller re-raises it. Jobs finished before the
// stop are kept and skipped by the next run.
BatchRunResult run_batch(const Manifest& manifest, const BatchRunOptions& options);

}  // namespace gg
