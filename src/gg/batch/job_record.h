// What the batch knows about each job between runs: a small record per job under
// OUT_ROOT/jobs/<id>.json (status, exit, error, time), written atomically when the job ends, and
// the test for a finished job, which looks at the job's own outputs, not at the record.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace gg {

enum class JobStatus {
  kPending,      // not run yet
  kDone,         // its outputs are complete
  kFailed,       // generate exited with an error (or was killed, or timed out)
  kInterrupted,  // the batch was stopped while it ran; it runs again on resume
};

const char* to_string(JobStatus s);
// Throws InvalidInputError for an unknown name.
JobStatus job_status_from_string(const std::string& s);

struct JobRecord {
  std::string id;
  JobStatus status = JobStatus::kPending;
  int exit_code = -1;       // generate's exit code; -1 when a signal ended it
  std::string signal;       // "SIGKILL" when a signal ended it
  bool timed_out = false;   // ended by --job-timeout
  std::string error;        // one line: why it failed
  double seconds = 0.0;     // wall time of the last attempt
  int attempts = 0;         // runs so far, across resumes
  std::string started_utc, finished_utc;
  std::string host;
};

std::filesystem::path job_record_path(const std::filesystem::path& out_root, const std::string& id);

// The record, or nothing when there is none or it cannot be parsed (then the job counts as not
// run: a record is only a cache of what happened, the outputs decide).
std::optional<JobRecord> read_job_record(const std::filesystem::path& out_root, const std::string& id);
void write_job_record(const std::filesystem::path& out_root, const JobRecord& record);

// A generate result is complete when its report.json parses and carries the fit section (written
// last, after every other output) and the files the report promises exist: garment.glb and
// report.html always, garment.obj and texture.png when the report has a texture section.
// generate publishes its folder in one rename, so a killed run leaves either this or nothing.
bool result_is_complete(const std::filesystem::path& out);

// "2026-12-15T01:02:03Z".
std::string utc_now();

}  // namespace gg
