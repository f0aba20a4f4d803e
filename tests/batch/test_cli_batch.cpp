// garmentgen batch as a user runs it: real generate jobs on small pictures, a failing job, resume,
// --retry-failed, and batches stopped by SIGTERM and killed by SIGKILL half-way.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli/cli_runner.h"
#include "gg/batch/job_record.h"
#include "gg/batch/run_batch.h"
#include "gg/core/atomic_file.h"
#include "gg/core/process.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path fresh(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_cli_batch_" + name);
}

const char* kFastOptions =
    R"("options": {"iterations": 30, "texture-size": 64, "config": "fast.json", "weight": {"2d": 0}})";

// Pictures drawn by garmentgen itself, a fast deformation config, and a manifest of jobs.
void make_inputs(const fs::path& d, const std::vector<std::string>& kinds) {
  std::ofstream(d / "fast.json") << R"({"mesh_samples": 800, "guide_samples": 800, "views": 1, "view_size": 64})";
  for (const std::string& k : kinds) {
    ASSERT_EQ(run_cli("example-image " + k + " --height 200 --out " + (d / (k + ".png")).string()).code, 0);
  }
}

json summary(const fs::path& root) { return json::parse(gg::read_text_file(root / "summary.json")); }

std::map<std::string, json> jobs_by_id(const json& s) {
  std::map<std::string, json> m;
  for (const json& j : s["jobs"]) m[j["id"].get<std::string>()] = j;
  return m;
}

fs::file_time_type mtime(const fs::path& p) { return fs::last_write_time(p); }

int partial_dirs(const fs::path& root) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.path().filename().string().find(".partial-") != std::string::npos) ++n;
  }
  return n;
}

std::string batch_cmd(const fs::path& d, const std::string& extra = "") {
  return "batch " + (d / "jobs.jsonl").string() + " --out-root " + (d / "out").string() + " " + extra;
}

// Waits until `n` jobs have a "done" record.
bool wait_for_done(const fs::path& root, const std::vector<std::string>& ids, int n, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    int done = 0;
    for (const std::string& id : ids) {
      const auto r = gg::read_job_record(root, id);
      if (r && r->status == gg::JobStatus::kDone) ++done;
    }
    if (done >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace

TEST(CliBatch, LocalJobsInParallelResumeAndRetryOnlyFailures) {
  const fs::path d = fresh("local");
  make_inputs(d, {"tshirt", "dress", "longsleeve"});
  std::ofstream(d / "broken.png") << "this is not a picture";
  std::ofstream(d / "jobs.jsonl")
      << "{\"image\": \"tshirt.png\", \"template\": \"tshirt\", \"out\": \"t\", " << kFastOptions << "}\n"
      << "{\"image\": \"broken.png\", \"out\": \"broken\", " << kFastOptions << "}\n"
      << "{\"image\": \"dress.png\", \"template\": \"dress\", \"out\": \"d\", " << kFastOptions << "}\n"
      << "{\"image\": \"longsleeve.png\", \"template\": \"tshirt\", \"out\": \"l\", " << kFastOptions << "}\n";
  const int workers = std::min(2, gg::available_cores());
  const std::string jobs = " --jobs " + std::to_string(workers) + " --threads-per-job 1";

  const CliResult first = run_cli(batch_cmd(d, jobs));
  EXPECT_EQ(first.code, 3) << first.out;  // one job failed
  EXPECT_NE(first.out.find(std::to_string(workers) + " at a time with 1 thread each"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("] failed      broken"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("garmentgen: error: " + (d / "jobs.jsonl").string() + ": 1 of 4 jobs not done (first: line 2, broken"),
            std::string::npos)
      << first.out;
  const fs::path root = d / "out";
  json s = summary(root);
  EXPECT_EQ(s["counts"]["done"], 3);
  EXPECT_EQ(s["counts"]["failed"], 1);
  auto by = jobs_by_id(s);
  for (const char* id : {"t", "d", "l"}) {
    EXPECT_EQ(by[id]["status"], "done") << by[id];
    EXPECT_TRUE(by[id]["ran"].get<bool>());
    EXPECT_GT(by[id]["silhouette_iou"].get<double>(), 0.5) << by[id];
    EXPECT_TRUE(by[id]["texture_mae"].is_number()) << by[id];
    EXPECT_TRUE(by[id]["min_angle_p01_deg"].is_number()) << by[id];
    EXPECT_GT(by[id]["seconds"].get<double>(), 0.0);
    EXPECT_TRUE(fs::exists(root / id / "garment.glb"));
    EXPECT_TRUE(fs::exists(root / "thumbs" / (std::string(id) + ".png")));
  }
  EXPECT_EQ(by["broken"]["status"], "failed");
  EXPECT_EQ(by["broken"]["exit_code"], 3);
  EXPECT_NE(by["broken"]["error"].get<std::string>().find("broken.png"), std::string::npos) << by["broken"];
  EXPECT_FALSE(fs::exists(root / "broken"));
  EXPECT_TRUE(fs::exists(root / "summary.csv"));
  const std::string html = gg::read_text_file(root / "index.html");
  EXPECT_NE(html.find("thumbs/t.png"), std::string::npos);
  EXPECT_NE(html.find("class=\"failed\""), std::string::npos);
  std::map<std::string, fs::file_time_type> reports;
  for (const char* id : {"t", "d", "l"}) reports[id] = mtime(root / id / "report.json");

  // Run again: nothing is redone, the failure is kept.
  const CliResult again = run_cli(batch_cmd(d, jobs));
  EXPECT_EQ(again.code, 3) << again.out;
  EXPECT_NE(again.out.find("3 done earlier, 1 failed earlier"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("0 to run"), std::string::npos) << again.out;
  for (const auto& [id, t] : reports) EXPECT_EQ(mtime(root / id / "report.json"), t) << id;
  by = jobs_by_id(summary(root));
  EXPECT_FALSE(by["t"]["ran"].get<bool>());
  EXPECT_EQ(by["broken"]["attempts"], 1);

  // Repair the input and retry: only the failed job runs.
  fs::copy_file(d / "tshirt.png", d / "broken.png", fs::copy_options::overwrite_existing);
  const CliResult retry = run_cli(batch_cmd(d, jobs + " --retry-failed"));
  EXPECT_EQ(retry.code, 0) << retry.out;
  EXPECT_NE(retry.out.find("[1/1] done        broken"), std::string::npos) << retry.out;
  for (const auto& [id, t] : reports) EXPECT_EQ(mtime(root / id / "report.json"), t) << id;
  by = jobs_by_id(summary(root));
  EXPECT_EQ(by["broken"]["status"], "done");
  EXPECT_EQ(by["broken"]["attempts"], 2);
  EXPECT_EQ(by["t"]["attempts"], 1);
  EXPECT_EQ(partial_dirs(root), 0);
  fs::remove_all(d);
}

TEST(CliBatch, StoppedAndKilledBatchesResumeWithoutRedoingFinishedJobs) {
  const fs::path d = fresh("kill");
  make_inputs(d, {"tshirt", "dress"});
  std::vector<std::string> ids;
  {
    std::ofstream m(d / "jobs.jsonl");
    for (int i = 0; i < 4; ++i) {
      const std::string id = "job" + std::to_string(i);
      ids.push_back(id);
      m << "{\"image\": \"" << (i % 2 ? "dress" : "tshirt") << ".png\", \"id\": \"" << id << "\", " << kFastOptions
        << "}\n";
    }
  }
  const fs::path root = d / "out";
  auto start_batch = [&](const std::string& log) {
    gg::SpawnOptions so;
    so.stderr_path = d / log;
    so.end_with_parent = true;
    return gg::ChildProcess::start({GG_CLI_PATH, "batch", (d / "jobs.jsonl").string(), "--out-root",
                                    root.string(), "--jobs", "1"},
                                   so);
  };
  // Every output folder is either a complete result or absent.
  auto no_half_written = [&] {
    for (const std::string& id : ids) {
      if (fs::exists(root / id)) { EXPECT_TRUE(gg::result_is_complete(root / id)) << id; }
    }
  };

  // 1. SIGTERM after the first job: the running job is ended, the summary is written, the batch
  //    ends by the signal.
  gg::ChildProcess b1 = start_batch("run1.log");
  ASSERT_TRUE(wait_for_done(root, ids, 1, 120)) << gg::read_text_file(d / "run1.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the next job is under way
  kill(b1.pid(), SIGTERM);
  const gg::ExitStatus st1 = b1.wait();
  EXPECT_EQ(st1.signal, SIGTERM) << gg::read_text_file(d / "run1.log");
  json s = summary(root);
  const int done1 = s["counts"]["done"].get<int>();
  EXPECT_GE(done1, 1);
  EXPECT_EQ(s["counts"]["interrupted"].get<int>() + s["counts"]["pending"].get<int>() + done1, 4) << s;
  EXPECT_EQ(s["counts"]["failed"], 0) << s;
  EXPECT_EQ(partial_dirs(root), 0);
  no_half_written();
  std::map<std::string, fs::file_time_type> finished;
  for (const std::string& id : ids) {
    if (gg::result_is_complete(root / id)) finished[id] = mtime(root / id / "report.json");
  }

  // 2. SIGKILL after one more job: no chance to clean up; its child ends with it.
  gg::ChildProcess b2 = start_batch("run2.log");
  ASSERT_TRUE(wait_for_done(root, ids, done1 + 1, 120)) << gg::read_text_file(d / "run2.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(b2.pid(), SIGKILL);
  EXPECT_EQ(b2.wait().signal, SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the orphaned job gets SIGTERM
  no_half_written();
  for (const auto& [id, t] : finished) EXPECT_EQ(mtime(root / id / "report.json"), t) << id;
  for (const std::string& id : ids) {
    if (gg::result_is_complete(root / id) && !finished.count(id)) finished[id] = mtime(root / id / "report.json");
  }
  EXPECT_GE(finished.size(), 2u);

  // 3. Resume: the rest runs, nothing finished runs again, no staging is left behind.
  const CliResult r3 = run_cli("batch " + (d / "jobs.jsonl").string() + " --out-root " + root.string() + " --jobs 1");
  EXPECT_EQ(r3.code, 0) << r3.out;
  EXPECT_NE(r3.out.find(std::to_string(finished.size()) + " done earlier"), std::string::npos) << r3.out;
  s = summary(root);
  EXPECT_EQ(s["counts"]["done"], 4) << s;
  for (const auto& [id, t] : finished) EXPECT_EQ(mtime(root / id / "report.json"), t) << id;
  for (const auto& j : s["jobs"]) {
    if (finished.count(j["id"].get<std::string>())) { EXPECT_FALSE(j["ran"].get<bool>()) << j; }
    else { EXPECT_TRUE(j["ran"].get<bool>()) << j; }
  }
  EXPECT_EQ(partial_dirs(root), 0);
  fs::remove_all(d);
}

TEST(CliBatch, BadManifestsAndOptionsStopBeforeAnyJob) {
  const fs::path d = fresh("bad");
  make_inputs(d, {"tshirt"});
  std::ofstream(d / "jobs.jsonl") << "{\"image\": \"tshirt.png\"}\n"
                                  << "{\"image\": \"tshirt.png\", \"out\": \"b\", \"options\": {\"iters\": 3}}\n"
                                  << "{\"image\": \"tshirt.png\", \"out\": \"c\", \"options\": {\"guide\": \"g.obj\", "
                                     "\"guide-cmd\": \"prog {out}\"}}\n"
                                  << "{\"image\": \"tshirt.png\", \"out\": \"e\", \"options\": {\"iterations\": \"x\"}}\n";
  CliResult r = run_cli(batch_cmd(d));
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("garmentgen: error: " + (d / "jobs.jsonl").string() +
                       ": line 2: unknown option 'iters' (generate has no --iters); 2 more bad lines: 3, 4"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(fs::exists(d / "out")) << "nothing ran, nothing was written";

  // The same checks hold for CSV, and generate's own parser is the judge of values.
  std::ofstream(d / "jobs.csv") << "image,out,options\ntshirt.png,a,--guide g.obj --guide-cmd prog\n";
  r = run_cli("batch " + (d / "jobs.csv").string() + " --out-root " + (d / "out").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("jobs.csv: line 2: --guide"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("excludes"), std::string::npos) << r.out;

  EXPECT_EQ(run_cli(batch_cmd(d, "--jobs 100000")).code, 2);
  EXPECT_EQ(run_cli(batch_cmd(d, "--partition x")).code, 2);
  EXPECT_EQ(run_cli(batch_cmd(d, "--slurm --collect")).code, 2);
  EXPECT_EQ(run_cli(batch_cmd(d, "--shard 2/2")).code, 2);
  EXPECT_EQ(run_cli("batch " + (d / "missing.jsonl").string()).code, 3);
  EXPECT_EQ(run_cli("--threads 0 example-image --out " + (d / "x.png").string()).code, 2);
  EXPECT_EQ(run_cli("--threads 1 example-image --height 100 --out " + (d / "x.png").string()).code, 0);
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}
