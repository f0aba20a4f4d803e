#include "gg/batch/slurm.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <system_error>
#include <thread>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "gg/batch/batch_progress.h"
#include "gg/batch/run_batch.h"
#include "gg/batch/stop_signals.h"
#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/process.h"

namespace gg {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path slurm_dir(const fs::path& root) { return root / "slurm"; }

// Single-quoted for the shell.
std::string sh_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

void check_sbatch_path(const fs::path& p, const char* what) {
  const std::string s = p.string();
  if (s.find_first_of(" \t\n\"'%\\") != std::string::npos) {
    throw InvalidInputError(fmt::format("{}: the {} path holds whitespace, a quote, '\\' or '%', which an #SBATCH "
                                        "line cannot carry; use another folder for --slurm",
                                        s, what));
  }
}

std::size_t task_count(const Manifest& m, const SlurmOptions& o) {
  const std::size_t n = m.jobs.size();
  std::size_t k = o.array_size > 0 ? o.array_size : std::min<std::size_t>(n, 1000);
  return std::max<std::size_t>(1, std::min(k, n));
}

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string l;
  std::getline(in, l);
  while (!l.empty() && (l.back() == '\r' || l.back() == ' ')) l.pop_back();
  return l;
}

}  // namespace

fs::path write_slurm_script(const Manifest& m, const SlurmOptions& o, std::size_t tasks) {
  const fs::path root = fs::absolute(o.out_root).lexically_normal();
  check_sbatch_path(root, "output root");
  check_sbatch_path(m.dir, "manifest folder");
  if (!o.partition.empty() && o.partition.find_first_of(" \t\n\"'%\\") != std::string::npos) {
    throw InvalidInputError(fmt::format("--partition '{}': not a partition name", o.partition));
  }
  std::error_code ec;
  fs::create_directories(slurm_dir(root) / "logs", ec);
  if (ec) throw IoError(fmt::format("{}: cannot create ({})", (slurm_dir(root) / "logs").string(), ec.message()));
  std::string s = "#!/bin/sh\n";
  s += "# garmentgen batch as a Slurm job array: task I runs shard I of the manifest.\n";
  s += "#SBATCH --job-name=garmentgen-batch\n";
  s += fmt::format("#SBATCH --array=0-{}\n", tasks - 1);
  s += "#SBATCH --ntasks=1\n";
  s += fmt::format("#SBATCH --cpus-per-task={}\n", o.jobs_per_task * o.threads_per_job);
  s += fmt::format("#SBATCH --output={}/shard-%a.out\n", (slurm_dir(root) / "logs").string());
  s += fmt::format("#SBATCH --chdir={}\n", m.dir.string());
  if (!o.partition.empty()) s += fmt::format("#SBATCH --partition={}\n", o.partition);
  s += fmt::format("exec {} --quiet batch {} --out-root {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{}\" --jobs {} "
                   "--threads-per-job {}",
                   sh_quote(o.executable.string()), sh_quote(m.path.string()), sh_quote(root.string()), tasks,
                   o.jobs_per_task, o.threads_per_job);
  if (o.retry_failed) s += " --retry-failed";
  if (o.job_timeout_s > 0) s += fmt::format(" --job-timeout {}", o.job_timeout_s);
  s += "\n";
  const fs::path script = slurm_dir(root) / "batch.sbatch";
  write_text_file(script, s);
  fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
  return script;
}

SlurmSubmission submit_slurm_batch(const Manifest& m, const SlurmOptions& o) {
  const fs::path root = fs::absolute(o.out_root).lexically_normal();
  SlurmSubmission sub;
  sub.tasks = task_count(m, o);
  sub.script = write_slurm_script(m, o, sub.tasks);
  const fs::path out_file = slurm_dir(root) / "sbatch.out", err_file = slurm_dir(root) / "sbatch.err";
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  if (o.wait) argv.push_back("--wait");
  argv.push_back(sub.script.string());
  // Earlier shard summaries would be mistaken for this submission's.
  std::error_code ec;
  fs::remove_all(root / "shards", ec);
  const auto submitted = fs::file_time_type::clock::now();
  const std::string submitted_utc = utc_now();

  StopSignals signals;
  ChildProcess sbatch = [&] {
    SpawnOptions so;
    so.stdout_path = out_file;
    so.stderr_path = err_file;
    so.end_with_parent = false;  // a stopped wait leaves the array (and its submission) alone
    try {
      return ChildProcess::start(argv, so);
    } catch (const IoError& e) {
      throw InvalidInputError(fmt::format("sbatch: cannot run it; is Slurm installed? ({})", e.what()));
    }
  }();
  auto record = [&] {
    json j;
    j["job_id"] = sub.job_id;
    j["tasks"] = sub.tasks;
    j["manifest"] = m.path.string();
    j["jobs"] = m.jobs.size();
    j["script"] = sub.script.string();
    j["submitted_utc"] = submitted_utc;
    j["partition"] = o.partition;
    write_text_file(slurm_dir(root) / "submission.json", j.dump(2) + "\n");
  };

  // With --wait, sbatch prints the id at submission and exits when the array ends; meanwhile the
  // jobs' records appear one by one on the shared file system.
  std::set<std::string> seen;
  std::map<std::string, const BatchJob*> by_id;
  for (const BatchJob& j : m.jobs) by_id[j.id] = &j;
  // The tasks will run the jobs that are neither done nor (without --retry-failed) failed before.
  int to_run = 0;
  for (const BatchJob& j : m.jobs) {
    const JobStatus st = summarize_job(j, root).status;
    if (st != JobStatus::kDone && (o.retry_failed || st != JobStatus::kFailed)) ++to_run;
  }
  BatchProgress lines(to_run, o.quiet);
  bool announced = false;
  std::optional<ExitStatus> st;
  while (!(st = sbatch.poll())) {
    if (signals.stopped()) {
      sbatch.terminate(2.0);
      if (sub.job_id.empty()) sub.job_id = first_line(out_file);
      if (!sub.job_id.empty()) record();
      lines.done();
      throw InvalidInputError(fmt::format(
          "{}: stopped waiting for Slurm array {}; it keeps running; collect its results later with "
          "--collect",
          m.path.string(), sub.job_id.empty() ? "(not submitted)" : sub.job_id));
    }
    if (sub.job_id.empty()) {
      const std::string id = first_line(out_file);
      if (!id.empty()) {
        sub.job_id = id.substr(0, id.find(';'));
        record();
      }
    }
    if (!sub.job_id.empty() && !announced) {
      lines.message(fmt::format("batch: {} jobs submitted to Slurm as array job {} ({} tasks)", m.jobs.size(),
                                sub.job_id, sub.tasks));
      announced = true;
    }
    for (const auto& e : fs::directory_iterator(root / "jobs", ec)) {
      const std::string id = e.path().stem().string();
      if (seen.count(id) || !by_id.count(id)) continue;
      std::error_code tec;
      if (fs::last_write_time(e.path(), tec) < submitted || tec) continue;
      const std::optional<JobRecord> rec = read_job_record(root, id);
      if (!rec || rec->status == JobStatus::kInterrupted) continue;
      seen.insert(id);
      JobSummary js = summarize_job(*by_id[id], root);
      lines.finished(js);
    }
    lines.tick(0);
    std::this_thread::sleep_for(std::chrono::milliseconds(o.wait ? 500 : 50));
  }
  lines.done();
  if (sub.job_id.empty()) {
    const std::string id = first_line(out_file);
    sub.job_id = id.substr(0, id.find(';'));
  }
  if (sub.job_id.empty()) {
    std::string why;
    {
      std::ifstream in(err_file);
      std::string l;
      while (std::getline(in, l)) if (!l.empty()) why = l;
    }
    throw InvalidInputError(fmt::format("sbatch: submission failed ({}){}{}", describe(*st), why.empty() ? "" : ": ", why));
  }
  record();
  if (o.wait) {
    collect_shards(m, root);
  } else {
    lines.message(fmt::format("batch: {} jobs submitted to Slurm as array job {} ({} tasks); collect with "
                                 "`garmentgen batch {} --out-root {} --collect`",
                                 m.jobs.size(), sub.job_id, sub.tasks, m.path.string(), root.string()));
  }
  return sub;
}

BatchSummary collect_shards(const Manifest& m, const fs::path& out_root) {
  const fs::path root = fs::absolute(out_root).lexically_normal();
  const fs::path sub_path = slurm_dir(root) / "submission.json";
  std::error_code ec;
  json sub = json::object();
  std::size_t tasks = 0;
  if (fs::is_regular_file(sub_path, ec)) {
    try {
      sub = json::parse(read_text_file(sub_path));
    } catch (const json::parse_error& e) {
      throw InvalidInputError(fmt::format("{}: not valid JSON ({})", sub_path.string(), e.what()));
    }
    if (sub.value("manifest", "") != m.path.string()) {
      throw InvalidInputError(fmt::format("{}: the submission there is of another manifest ({})", root.string(),
                                          sub.value("manifest", "?")));
    }
    tasks = sub.value("tasks", std::size_t(0));
  } else {
    // Shards run by another engine (a Kubernetes Indexed Job): the count is in their summaries.
    for (const auto& e : fs::directory_iterator(root / "shards", ec)) {
      if (e.path().extension() != ".json") continue;
      const BatchSummary sh = read_batch_summary(e.path());
      if (sh.manifest != m.path) {
        throw InvalidInputError(fmt::format("{}: a shard of another manifest ({})", e.path().string(), sh.manifest.string()));
      }
      const std::size_t k = sh.sharding.value("count", std::size_t(0));
      if (tasks != 0 && k != tasks) {
        throw InvalidInputError(fmt::format("{}: shards of {} and {} parts mixed", (root / "shards").string(), tasks, k));
      }
      tasks = k;
    }
  }
  if (tasks == 0) {
    throw InvalidInputError(fmt::format("{}: no shard summaries and no Slurm submission here", root.string()));
  }

  std::map<std::string, JobSummary> from_shards;
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < tasks; ++i) {
    const fs::path p = shard_summary_path(root, Shard{i, tasks});
    if (!fs::is_regular_file(p, ec)) {
      missing.push_back(i);
      continue;
    }
    for (JobSummary& j : read_batch_summary(p).jobs) from_shards[j.id] = std::move(j);
  }
  BatchSummary s;
  s.manifest = m.path;
  s.out_root = root;
  s.created_utc = utc_now();
  for (std::size_t i = 0; i < tasks; ++i) {
    const bool shard_missing = std::find(missing.begin(), missing.end(), i) != missing.end();
    for (std::size_t pos : shard_positions(m.jobs.size(), Shard{i, tasks})) {
      const BatchJob& job = m.jobs[pos];
      const auto it = from_shards.find(job.id);
      JobSummary j = it != from_shards.end() ? it->second : summarize_job(job, root);
      if (shard_missing && j.status != JobStatus::kDone && j.error.empty()) {
        const fs::path log = slurm_dir(root) / "logs" / fmt::format("shard-{}.out", i);
        const std::string last = fs::exists(log, ec) ? failure_line(log) : "";
        j.error = fmt::format("shard {} wrote no summary{}{}", i,
                              fs::exists(log, ec) ? fmt::format(" (see slurm/logs/shard-{}.out)", i) : "",
                              last.empty() ? "" : ": " + last);
      }
      s.jobs.push_back(std::move(j));
    }
  }
  s.sharding = {{"slurm_job_id", sub.value("job_id", "")}, {"tasks", tasks}, {"missing_shards", missing}};
  write_batch_summary(s);
  return s;
}

}  // namespace gg
