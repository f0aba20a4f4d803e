// Past one machine with an existing engine: a manifest becomes a Slurm job array (one task per
// shard, each task running `garmentgen batch --shard I/K` on the shared file system), submitted
// with sbatch; --collect merges the shards' summaries into the batch's summary.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "gg/batch/manifest.h"
#include "gg/batch/summary.h"

namespace gg {

struct SlurmOptions {
  std::filesystem::path executable;  // garmentgen, on a path every node sees
  std::filesystem::path out_root;    // on the shared file system
  std::string partition;             // empty: the cluster's default
  std::size_t array_size = 0;        // tasks (shards); 0: one per job, at most 1000
  int jobs_per_task = 1;             // each task's --jobs
  int threads_per_job = 1;           // each job's --threads; a task asks for jobs × threads CPUs
  bool retry_failed = false;
  double job_timeout_s = 0;
  bool wait = true;  // wait for the array (with progress) and collect; false: return after submitting
  bool quiet = false;
};

struct SlurmSubmission {
  std::string job_id;
  std::size_t tasks = 0;
  std::filesystem::path script;
};

// Writes OUT_ROOT/slurm/batch.sbatch (an ordinary sbatch script that can also be submitted by
// hand) and returns its path. Throws InvalidInputError when a path cannot be written into an
// #SBATCH line (whitespace, quotes or '%').
std::filesystem::path write_slurm_script(const Manifest& m, const SlurmOptions& o, std::size_t tasks);

// Writes the script, submits it with `sbatch --parsable` (found on PATH; SLURM_CONF and the rest
// of the environment pass through) and records OUT_ROOT/slurm/submission.json. With o.wait it
// waits for the array to end, printing one line per finished job, then collects. Throws
// InvalidInputError with sbatch's own message when submission fails.
SlurmSubmission submit_slurm_batch(const Manifest& m, const SlurmOptions& o);

// Merges the shard summaries (OUT_ROOT/shards/) into OUT_ROOT/summary.json, summary.csv and
// index.html. The shard count comes from the last Slurm submission of this manifest, or, without
// one (shards run by another engine, e.g. a Kubernetes Indexed Job), from the shard summaries.
// Jobs of a shard that wrote no summary (its task failed to start, was cancelled or is still
// running) are reported from their own records and outputs, with the shard's Slurm log named.
// Throws InvalidInputError when there is nothing to collect or it belongs to another manifest.
BatchSummary collect_shards(const Manifest& m, const std::filesystem::path& out_root);

}  // namespace gg
