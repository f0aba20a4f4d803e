#include <gtest/gtest.h>

#include <csv.h>

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gg/batch/job_record.h"
#include "gg/batch/run_batch.h"
#include "gg/batch/summary.h"
#include "gg/core/atomic_file.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;
using namespace gg;

namespace {

fs::path fresh(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_batch_state_" + name);
}

// The files of a finished generate result, with a report carrying the given fit section.
void fake_result(const fs::path& out, bool textured) {
  fs::create_directories(out / "renders");
  nlohmann::json r;
  r["template"] = "tshirt";
  r["output"] = {{"angle_p01_deg", 31.5}, {"folded_edges", 2}, {"self_intersections", 0}};
  r["fit"] = {{"silhouette_iou", 0.91}};
  if (textured) {
    r["texture"] = {{"size", 64}};
    r["fit"]["texture_mae"] = 0.04;
    std::ofstream(out / "garment.obj") << "v 0 0 0\n";
    cv::imwrite((out / "texture.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  }
  std::ofstream(out / "garment.glb") << "glTF";
  std::ofstream(out / "report.html") << "<html>";
  cv::imwrite((out / "renders" / "textured.png").string(), cv::Mat(200, 400, CV_8UC3, cv::Scalar(0, 128, 255)));
  std::ofstream(out / "report.json") << r.dump();
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  struct S {
    std::vector<std::string> row;
    std::vector<std::vector<std::string>> rows;
  } s;
  const std::string text = read_text_file(p);
  csv_parser parser;
  csv_init(&parser, CSV_STRICT);
  auto field = [](void* f, std::size_t n, void* d) { static_cast<S*>(d)->row.emplace_back(static_cast<char*>(f), n); };
  auto row = [](int, void* d) {
    auto* st = static_cast<S*>(d);
    st->rows.push_back(std::move(st->row));
    st->row.clear();
  };
  EXPECT_EQ(csv_parse(&parser, text.data(), text.size(), field, row, &s), text.size());
  csv_fini(&parser, field, row, &s);
  csv_free(&parser);
  return s.rows;
}

}  // namespace

TEST(BatchState, CompleteResultsAreRecognisedByTheirReport) {
  const fs::path d = fresh("complete");
  fake_result(d / "plain", false);
  fake_result(d / "tex", true);
  EXPECT_TRUE(result_is_complete(d / "plain"));
  EXPECT_TRUE(result_is_complete(d / "tex"));
  EXPECT_FALSE(result_is_complete(d / "nothing"));
  // A textured report without its texture, a report without the fit section, a torn report.
  fs::remove(d / "tex" / "texture.png");
  EXPECT_FALSE(result_is_complete(d / "tex"));
  fake_result(d / "nofit", false);
  std::ofstream(d / "nofit" / "report.json") << R"({"template": "tshirt"})";
  EXPECT_FALSE(result_is_complete(d / "nofit"));
  fake_result(d / "torn", false);
  std::ofstream(d / "torn" / "report.json") << R"({"fit": {"silhouette_iou": 0.)";
  EXPECT_FALSE(result_is_complete(d / "torn"));
  fake_result(d / "nohtml", false);
  fs::remove(d / "nohtml" / "report.html");
  EXPECT_FALSE(result_is_complete(d / "nohtml"));
  fs::remove_all(d);
}

TEST(BatchState, RecordsRoundTripAndCorruptOnesCountAsNone) {
  const fs::path d = fresh("records");
  JobRecord r;
  r.id = "shirt_01";
  r.status = JobStatus::kFailed;
  r.exit_code = 3;
  r.error = "garmentgen: error: a.png: no garment found";
  r.seconds = 2.5;
  r.attempts = 2;
  write_job_record(d, r);
  const auto back = read_job_record(d, "shirt_01");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->status, JobStatus::kFailed);
  EXPECT_EQ(back->exit_code, 3);
  EXPECT_EQ(back->error, r.error);
  EXPECT_EQ(back->attempts, 2);
  EXPECT_FALSE(read_job_record(d, "other"));
  std::ofstream(job_record_path(d, "shirt_01")) << "{\"id\": \"shirt_01\", \"status\": \"weird\"}";
  EXPECT_FALSE(read_job_record(d, "shirt_01"));
  fs::remove_all(d);
}

TEST(BatchState, ShardsCoverEveryJobOnce) {
  for (std::size_t n : {1u, 5u, 17u}) {
    for (std::size_t k : {1u, 2u, 3u, 5u}) {
      if (k > n) continue;
      std::vector<int> seen(n, 0);
      std::size_t prev_end = 0;
      for (std::size_t i = 0; i < k; ++i) {
        const auto p = shard_positions(n, Shard{i, k});
        EXPECT_GE(p.size(), n / k);
        EXPECT_LE(p.size(), n / k + 1);
        if (!p.empty()) { EXPECT_EQ(p.front(), prev_end); }
        for (std::size_t x : p) ++seen[x];
        if (!p.empty()) prev_end = p.back() + 1;
      }
      for (int s : seen) EXPECT_EQ(s, 1) << n << " jobs, " << k << " shards";
    }
  }
}

TEST(BatchState, SummaryTellsWhichJobsFailedAndWhy) {
  const fs::path d = fresh("summary");
  cv::imwrite((d / "in.png").string(), cv::Mat(300, 200, CV_8UC3, cv::Scalar(200, 200, 200)));
  BatchJob ok{1, "ok", "in.png", "tshirt", "", d / "ok", {}};
  BatchJob bad{2, "bad", "in.png", "", "", d / "bad", {}};
  BatchJob later{3, "later", "in.png", "", "", d / "later", {}};
  fake_result(ok.out, true);
  JobRecord r;
  r.id = "ok";
  r.status = JobStatus::kDone;
  r.seconds = 4.25;
  r.attempts = 1;
  write_job_record(d, r);
  r.id = "bad";
  r.status = JobStatus::kFailed;
  r.exit_code = 3;
  r.error = "garmentgen: error: in.png: no garment, \"plain\" background";
  write_job_record(d, r);

  BatchSummary s;
  s.manifest = d / "jobs.jsonl";
  s.out_root = d;
  s.created_utc = utc_now();
  for (const BatchJob* j : {&ok, &bad, &later}) s.jobs.push_back(summarize_job(*j, d));
  EXPECT_EQ(s.jobs[0].status, JobStatus::kDone);
  EXPECT_DOUBLE_EQ(*s.jobs[0].silhouette_iou, 0.91);
  EXPECT_DOUBLE_EQ(*s.jobs[0].texture_mae, 0.04);
  EXPECT_DOUBLE_EQ(*s.jobs[0].min_angle_p01_deg, 31.5);
  EXPECT_EQ(s.jobs[1].status, JobStatus::kFailed);
  EXPECT_FALSE(s.jobs[1].silhouette_iou);
  EXPECT_EQ(s.jobs[2].status, JobStatus::kPending);
  write_batch_summary(s);

  const BatchSummary back = read_batch_summary(d / "summary.json");
  ASSERT_EQ(back.jobs.size(), 3u);
  EXPECT_EQ(back.jobs[1].error, r.error);
  EXPECT_EQ(back.count(JobStatus::kDone), 1);
  const auto j = nlohmann::json::parse(read_text_file(d / "summary.json"));
  EXPECT_EQ(j["counts"]["failed"], 1);
  EXPECT_EQ(j["counts"]["pending"], 1);

  const auto rows = read_csv(d / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  const auto& h = rows[0];
  const auto col = [&](const std::string& name) { return std::find(h.begin(), h.end(), name) - h.begin(); };
  EXPECT_EQ(rows[1][col("status")], "done");
  EXPECT_EQ(rows[1][col("silhouette_iou")], "0.9100");
  EXPECT_EQ(rows[2][col("status")], "failed");
  EXPECT_EQ(rows[2][col("error")], r.error);  // quotes and commas survive
  EXPECT_EQ(rows[2][col("exit_code")], "3");

  const std::string html = read_text_file(d / "index.html");
  EXPECT_NE(html.find("src=\"thumbs/ok.png\""), std::string::npos);
  EXPECT_NE(html.find("src=\"thumbs/bad.png\""), std::string::npos);  // the input picture
  EXPECT_NE(html.find("href=\"ok/report.html\""), std::string::npos);
  EXPECT_NE(html.find("no garment, &quot;plain&quot; background"), std::string::npos);
  const cv::Mat thumb = cv::imread((d / "thumbs" / "ok.png").string());
  ASSERT_FALSE(thumb.empty());
  EXPECT_EQ(thumb.rows, 96);
  EXPECT_EQ(thumb.cols, 192);
  fs::remove_all(d);
}

TEST(BatchState, FailureLineIsTheLastErrorLine) {
  const fs::path d = fresh("log");
  std::ofstream(d / "a.log") << "warning: something\ngarmentgen: error: x.png: bad\nafter\n\n";
  EXPECT_EQ(failure_line(d / "a.log"), "garmentgen: error: x.png: bad");
  std::ofstream(d / "b.log") << "Segmentation fault\n";
  EXPECT_EQ(failure_line(d / "b.log"), "Segmentation fault");
  EXPECT_EQ(failure_line(d / "none.log"), "");
  fs::remove_all(d);
}
