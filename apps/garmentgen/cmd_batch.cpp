#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "gg/batch/manifest.h"
#include "gg/batch/run_batch.h"
#include "gg/batch/slurm.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"

namespace gg::cli {
namespace fs = std::filesystem;

namespace {

// generate's options, read off generate's own parser, and a check that runs that parser (without
// its callback) on a job's arguments: a manifest is held to exactly what generate accepts.
GenerateSchema generate_schema() {
  GenerateSchema s;
  CLI::App probe;
  register_generate(probe);
  const CLI::App* gen = probe.get_subcommand("generate");
  for (const CLI::Option* opt : gen->get_options()) {
    if (opt->get_lnames().empty() || opt->get_lnames()[0] == "help") continue;
    const std::string name = opt->get_lnames()[0];
    const OptionKind kind = opt->get_type_size_max() == 0      ? OptionKind::kFlag
                            : opt->get_items_expected_max() > 1 ? OptionKind::kList
                                                                : OptionKind::kValue;
    s.options[name] = kind;
    if (name == "image") s.image_required = opt->get_required();
  }
  s.check = [](const std::vector<std::string>& args) {
    CLI::App p;
    register_generate(p);
    CLI::App* g = p.get_subcommand("generate");
    g->final_callback(nullptr);
    g->parse_complete_callback(nullptr);
    std::vector<std::string> argv(args.rbegin(), args.rend());
    argv.push_back("generate");
    try {
      p.parse(argv);
    } catch (const CLI::ParseError& e) {
      throw std::runtime_error(e.what());
    }
  };
  return s;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  try {
    if (slash != std::string::npos) {
      std::size_t used_i = 0, used_k = 0;
      const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
      const unsigned long i = std::stoul(a, &used_i), k = std::stoul(b, &used_k);
      if (used_i == a.size() && used_k == b.size() && k >= 1 && i < k) return Shard{i, k};
    }
  } catch (const std::exception&) {
  }
  throw CLI::ValidationError("--shard", "'" + text + "' is not I/K with 0 <= I < K");
}

// Exit status 3 with one line when jobs failed; the summary says which and why.
void report_outcome(const BatchSummary& s, const fs::path& manifest, const fs::path& summary) {
  const int failed = s.count(JobStatus::kFailed);
  const int not_done = static_cast<int>(s.jobs.size()) - s.count(JobStatus::kDone);
  info("batch: {} of {} jobs done, {} failed; summary in {}", s.count(JobStatus::kDone), s.jobs.size(), failed,
       summary.string());
  if (not_done == 0) return;
  const JobSummary* first = nullptr;
  for (const JobSummary& j : s.jobs) {
    if (j.status != JobStatus::kDone) {
      first = &j;
      break;
    }
  }
  throw InvalidInputError(fmt::format("{}: {} of {} jobs not done (first: line {}, {}: {}); see {}", manifest.string(),
                                      not_done, s.jobs.size(), first->line, first->id,
                                      first->error.empty() ? to_string(first->status) : first->error,
                                      summary.string()));
}

}  // namespace

void register_batch(CLI::App& app) {
  struct Args {
    std::string manifest, out_root, partition, shard;
    int jobs = 1, threads_per_job = 0;
    bool retry_failed = false, slurm = false, no_wait = false, collect = false;
    double job_timeout = 0;
    std::size_t array_size = 0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "batch", "Run a manifest of generate jobs (JSON Lines or CSV) locally or as a Slurm job array; resumable");
  cmd->add_option("manifest", a->manifest, "Jobs, one per line: image, template, options, out (docs/BATCH.md)")
      ->required();
  cmd->add_option("--out-root", a->out_root, "Folder for the jobs' outputs and the summary (default: the manifest's)");
  cmd->add_option("--jobs", a->jobs, "Jobs at a time (locally: jobs x threads <= cores; on Slurm: per task)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--threads-per-job", a->threads_per_job, "Threads of each job (default: cores / jobs)")
      ->check(CLI::Range(1, 4096));
  cmd->add_flag("--retry-failed", a->retry_failed, "Run again the jobs whose last run failed");
  cmd->add_option("--job-timeout", a->job_timeout, "Seconds after which a job is ended and counted failed (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  auto* slurm = cmd->add_flag("--slurm", a->slurm, "Submit as a Slurm job array with sbatch, wait, and collect");
  cmd->add_option("--partition", a->partition, "Slurm partition")->needs(slurm);
  cmd->add_option("--array-size", a->array_size, "Slurm array tasks (manifest shards; default: one per job, <= 1000)")
      ->check(CLI::Range(std::size_t(1), std::size_t(1000000)))
      ->needs(slurm);
  cmd->add_flag("--no-wait", a->no_wait, "Return after submitting (then --collect)")->needs(slurm);
  cmd->add_flag("--collect", a->collect, "Merge the shard summaries (of --slurm, or of shards run elsewhere)")->excludes(slurm);
  auto* shard = cmd->add_option("--shard", a->shard, "Run only shard I of K (what each Slurm array task runs)")
                    ->excludes(slurm);
  shard->excludes("--collect");

  cmd->callback([a] {
    const fs::path manifest = a->manifest;
    const fs::path out_root = a->out_root.empty() ? fs::absolute(manifest).parent_path() : fs::absolute(a->out_root);
    const bool quiet = verbosity() == Verbosity::kQuiet;
    std::optional<Shard> shard_sel;
    if (!a->shard.empty()) shard_sel = parse_shard(a->shard);
    const Manifest m = read_manifest(manifest, out_root, generate_schema());
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw IoError("/proc/self/exe: cannot find the garmentgen binary");

    if (a->collect) {
      report_outcome(collect_shards(m, out_root), manifest, out_root / "summary.json");
      return;
    }
    if (a->slurm) {
      SlurmOptions so;
      so.executable = exe;
      so.out_root = out_root;
      so.partition = a->partition;
      so.array_size = a->array_size;
      so.jobs_per_task = a->jobs;
      so.threads_per_job = a->threads_per_job > 0 ? a->threads_per_job : 1;
      so.retry_failed = a->retry_failed;
      so.job_timeout_s = a->job_timeout;
      so.wait = !a->no_wait;
      so.quiet = quiet;
      submit_slurm_batch(m, so);
      if (so.wait) report_outcome(read_batch_summary(out_root / "summary.json"), manifest, out_root / "summary.json");
      return;
    }
    const int cores = available_cores();
    if (a->jobs > cores) {
      throw CLI::ValidationError("--jobs", fmt::format("{} jobs at a time, but only {} cores", a->jobs, cores));
    }
    BatchRunOptions o;
    o.executable = exe;
    o.out_root = out_root;
    o.jobs = a->jobs;
    o.threads_per_job = a->threads_per_job > 0 ? a->threads_per_job : std::max(1, cores / a->jobs);
    if (o.jobs * o.threads_per_job > cores) {
      throw CLI::ValidationError("--threads-per-job", fmt::format("{} jobs x {} threads exceed the {} cores", o.jobs,
                                                                  o.threads_per_job, cores));
    }
    o.retry_failed = a->retry_failed;
    o.job_timeout_s = a->job_timeout;
    o.shard = shard_sel;
    o.quiet = quiet;
    const BatchRunResult r = run_batch(m, o);
    if (r.stopped_by_signal) {
      // The summary is written; end the way the signal would have ended us.
      std::signal(r.stopped_by_signal, SIG_DFL);
      std::raise(r.stopped_by_signal);
    }
    report_outcome(r.summary, manifest,
                   shard_sel ? shard_summary_path(out_root, *shard_sel) : out_root / "summary.json");
  });
}

}  // namespace gg::cli
