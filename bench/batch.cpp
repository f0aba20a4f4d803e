// Batch bookkeeping at dataset scale: reading and checking a 2,000-job manifest (JSON Lines and
// CSV), and summarising 2,000 finished jobs (their records and reports) into summary.json/.csv
// and the HTML index. The jobs themselves are generate runs, measured by bench_generate.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "gg/batch/job_record.h"
#include "gg/batch/manifest.h"
#include "gg/batch/summary.h"

namespace fs = std::filesystem;

namespace {

constexpr int kJobs = 2000;

struct Fixture {
  fs::path dir;
  std::string jsonl, csv;
  gg::GenerateSchema schema;
  Fixture() {
    dir = fs::temp_directory_path() / ("gg_bench_batch_" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "photo.png") << "x";
    schema.options = {{"iterations", gg::OptionKind::kValue}, {"texture-size", gg::OptionKind::kValue},
                      {"weight", gg::OptionKind::kList},      {"sketch", gg::OptionKind::kFlag},
                      {"prompt", gg::OptionKind::kValue}};
    csv = "image,template,out,options\n";
    for (int i = 0; i < kJobs; ++i) {
      jsonl += "{\"image\": \"photo.png\", \"template\": \"tshirt\", \"out\": \"o/" + std::to_string(i) +
               "\", \"options\": {\"iterations\": 600, \"weight\": {\"sil\": 2, \"lap\": 5}, \"sketch\": false}}\n";
      csv += "photo.png,tshirt,o/" + std::to_string(i) + ",\"{\"\"iterations\"\": 600}\"\n";
    }
  }
  ~Fixture() { fs::remove_all(dir); }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ReadManifestJsonl(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    const gg::Manifest m =
        gg::parse_manifest(f.jsonl, gg::ManifestFormat::kJsonLines, f.dir / "jobs.jsonl", f.dir / "out", f.schema);
    benchmark::DoNotOptimize(m.jobs.data());
  }
  state.SetItemsProcessed(state.iterations() * kJobs);
}
BENCHMARK(BM_ReadManifestJsonl)->Unit(benchmark::kMillisecond);

void BM_ReadManifestCsv(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    const gg::Manifest m =
        gg::parse_manifest(f.csv, gg::ManifestFormat::kCsv, f.dir / "jobs.csv", f.dir / "out", f.schema);
    benchmark::DoNotOptimize(m.jobs.data());
  }
  state.SetItemsProcessed(state.iterations() * kJobs);
}
BENCHMARK(BM_ReadManifestCsv)->Unit(benchmark::kMillisecond);

// Every job done: a record and a small report each; thumbnails are not part of this (no renders).
void BM_WriteSummary(benchmark::State& state) {
  Fixture& f = fixture();
  const gg::Manifest m =
      gg::parse_manifest(f.jsonl, gg::ManifestFormat::kJsonLines, f.dir / "jobs.jsonl", f.dir / "out", f.schema);
  for (const gg::BatchJob& j : m.jobs) {
    fs::create_directories(j.out);
    nlohmann::json r;
    r["fit"] = {{"silhouette_iou", 0.9}};
    r["output"] = {{"angle_p01_deg", 30.0}};
    std::ofstream(j.out / "report.json") << r.dump();
    std::ofstream(j.out / "garment.glb") << "g";
    std::ofstream(j.out / "report.html") << "h";
    gg::JobRecord rec;
    rec.id = j.id;
    rec.status = gg::JobStatus::kDone;
    gg::write_job_record(f.dir / "out", rec);
  }
  for (auto _ : state) {
    gg::BatchSummary s;
    s.manifest = m.path;
    s.out_root = f.dir / "out";
    for (const gg::BatchJob& j : m.jobs) s.jobs.push_back(gg::summarize_job(j, s.out_root));
    gg::write_batch_summary(s);
  }
  state.SetItemsProcessed(state.iterations() * kJobs);
}
BENCHMARK(BM_WriteSummary)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
