#include "gg/batch/run_batch.h"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <list>
#include <system_error>
#include <thread>

#include <fmt/core.h>

#include "gg/batch/batch_progress.h"
#include "gg/batch/stop_signals.h"
#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/process.h"

namespace gg {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return {};
  return buf;
}

struct Running {
  std::size_t pos;  // index into the manifest's jobs
  ChildProcess child;
  Clock::time_point start;
  std::string started_utc;
  int attempts;
};

// generate's staging folder for a child that was ended before it could clean up.
void remove_staging_of(const fs::path& out, pid_t pid) {
  std::error_code ec;
  const fs::path staging = out.parent_path() / fmt::format(".{}.partial-{}", out.filename().string(), long(pid));
  if (fs::is_directory(staging, ec)) fs::remove_all(staging, ec);
}

// Staging folders generate left beside `out` when it was ended without a chance to clean up
// (SIGKILL, or SIGTERM before it handled signals): those of processes that no longer exist.
void remove_stale_staging(const fs::path& out) {
  std::error_code ec;
  const std::string prefix = fmt::format(".{}.partial-", out.filename().string());
  for (const auto& e : fs::directory_iterator(out.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::strtol(digits.c_str(), nullptr, 10);
    if (pid > 0 && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code rec;
      fs::remove_all(e.path(), rec);
    }
  }
}

}  // namespace

int available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  int n = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 0;
  if (n <= 0) n = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (std::getenv("SLURM_JOB_ID")) {
    if (const char* c = std::getenv("SLURM_CPUS_PER_TASK")) {
      const int s = std::atoi(c);
      if (s > 0) n = std::min(n, s);
    }
  }
  return n;
}

std::vector<std::size_t> shard_positions(std::size_t num_jobs, const Shard& s) {
  std::vector<std::size_t> p;
  const std::size_t b = num_jobs * s.index / s.count, e = num_jobs * (s.index + 1) / s.count;
  for (std::size_t i = b; i < e; ++i) p.push_back(i);
  return p;
}

fs::path shard_summary_path(const fs::path& out_root, const Shard& s) {
  return out_root / "shards" / fmt::format("shard-{:04}.json", s.index);
}

BatchRunResult run_batch(const Manifest& m, const BatchRunOptions& o) {
  if (o.jobs < 1) throw InvalidInputError("--jobs must be at least 1");
  const fs::path root = fs::absolute(o.out_root).lexically_normal();
  std::error_code ec;
  fs::create_directories(root / "jobs", ec);
  fs::create_directories(root / "logs", ec);
  if (ec) throw IoError(fmt::format("{}: cannot create the output folder ({})", root.string(), ec.message()));

  std::vector<std::size_t> mine;
  if (o.shard) mine = shard_positions(m.jobs.size(), *o.shard);
  else for (std::size_t i = 0; i < m.jobs.size(); ++i) mine.push_back(i);

  BatchRunResult result;
  BatchSummary& sum = result.summary;
  sum.manifest = m.path;
  sum.out_root = root;
  std::vector<JobSummary> state;
  std::deque<std::size_t> queue;  // indices into `state`
  int done_before = 0, failed_kept = 0;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    state.push_back(summarize_job(m.jobs[mine[k]], root));
    const JobStatus st = state.back().status;
    if (st == JobStatus::kDone) ++done_before;
    else if (st == JobStatus::kFailed && !o.retry_failed) ++failed_kept;
    else queue.push_back(k);
  }

  BatchProgress progress(static_cast<int>(queue.size()), o.quiet);
  {
    std::string head = fmt::format("batch: {} job{}", mine.size(), mine.size() == 1 ? "" : "s");
    if (o.shard) head += fmt::format(" (shard {} of {})", o.shard->index + 1, o.shard->count);
    if (done_before) head += fmt::format(", {} done earlier", done_before);
    if (failed_kept) head += fmt::format(", {} failed earlier (kept; --retry-failed runs them again)", failed_kept);
    head += fmt::format(", {} to run, {} at a time with {} thread{} each", queue.size(), o.jobs,
                        o.threads_per_job, o.threads_per_job == 1 ? "" : "s");
    progress.message(head);
  }

  const std::string host = host_name();
  StopSignals signals;
  std::list<Running> running;
  auto finish = [&](Running& r, const ExitStatus& st, bool timed_out, bool interrupted) {
    const BatchJob& job = m.jobs[mine[r.pos]];
    JobRecord rec;
    rec.id = job.id;
    rec.attempts = r.attempts;
    rec.seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
    rec.started_utc = r.started_utc;
    rec.finished_utc = utc_now();
    rec.host = host;
    rec.exit_code = st.exit_code;
    if (st.signal) {
      rec.signal = signal_name(st.signal);
      remove_staging_of(job.out, r.child.pid());
    }
    rec.timed_out = timed_out;
    if (st.ok() && result_is_complete(job.out)) {
      rec.status = JobStatus::kDone;
    } else if (interrupted) {
      rec.status = JobStatus::kInterrupted;
      rec.error = fmt::format("stopped by {} to the batch", signal_name(signals.stopped()));
    } else {
      rec.status = JobStatus::kFailed;
      if (timed_out) {
        rec.error = fmt::format("timed out after {} s (--job-timeout)", o.job_timeout_s);
      } else if (st.ok()) {
        rec.error = "generate exited with 0 but its outputs are incomplete";
      } else {
        const std::string line = failure_line(job_log_path(root, job.id));
        rec.error = st.signal ? fmt::format("generate {}{}{}", describe(st), line.empty() ? "" : ": ", line)
                              : (line.empty() ? fmt::format("generate failed ({})", describe(st)) : line);
      }
    }
    write_job_record(root, rec);
    state[r.pos] = summarize_job(job, root);
    state[r.pos].ran = true;
    if (!interrupted || rec.status == JobStatus::kDone) progress.finished(state[r.pos]);
  };

  while ((!queue.empty() || !running.empty()) && !signals.stopped()) {
    while (!queue.empty() && static_cast<int>(running.size()) < o.jobs && !signals.stopped()) {
      const std::size_t k = queue.front();
      queue.pop_front();
      const BatchJob& job = m.jobs[mine[k]];
      remove_stale_staging(job.out);
      std::vector<std::string> argv = {o.executable.string(), "--quiet", "--threads",
                                       std::to_string(o.threads_per_job), "generate"};
      argv.insert(argv.end(), job.args.begin(), job.args.end());
      SpawnOptions so;
      so.cwd = m.dir;
      so.stderr_path = job_log_path(root, job.id);
      const std::optional<JobRecord> prev = read_job_record(root, job.id);
      Running r{k, ChildProcess::start(argv, so), Clock::now(), utc_now(), (prev ? prev->attempts : 0) + 1};
      running.push_back(std::move(r));
    }
    for (auto it = running.begin(); it != running.end();) {
      if (const auto st = it->child.poll()) {
        finish(*it, *st, false, false);
        it = running.erase(it);
      } else if (o.job_timeout_s > 0 &&
                 std::chrono::duration<double>(Clock::now() - it->start).count() > o.job_timeout_s) {
        const ExitStatus est = it->child.terminate(5.0);
        finish(*it, est, true, false);
        it = running.erase(it);
      } else {
        ++it;
      }
    }
    progress.tick(static_cast<int>(running.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (signals.stopped()) {
    // End the running jobs; generate cleans up its staging on SIGTERM, so nothing half-written
    // stays behind, and a job that published just before the signal still counts as done.
    for (Running& r : running) r.child.signal_group(SIGTERM);
    for (Running& r : running) finish(r, r.child.terminate(10.0), false, true);
    running.clear();
    result.stopped_by_signal = signals.stopped();
  }
  progress.done();

  sum.created_utc = utc_now();
  sum.jobs = std::move(state);
  if (o.shard) {
    nlohmann::json sh;
    sh["index"] = o.shard->index;
    sh["count"] = o.shard->count;
    sh["host"] = host;
    if (const char* id = std::getenv("SLURM_ARRAY_JOB_ID")) sh["array_job_id"] = id;
    sum.sharding = sh;
    const fs::path p = shard_summary_path(root, *o.shard);
    fs::create_directories(p.parent_path(), ec);
    write_text_file(p, to_json(sum).dump(2) + "\n");
  } else {
    write_batch_summary(sum);
  }
  return result;
}

}  // namespace gg
