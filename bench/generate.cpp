// `generate` end to end (image -> mask -> template -> guide -> deformation -> texture -> export) on
// the built-in example picture, with generate's default settings (convergence stop on, at most
// 1000 iterations):
//   build/bin/bench_generate                                 both templates
//   build/bin/bench_generate --benchmark_filter='/0'         built-in T-shirt template (5.2K faces)
// Templates: 0 = the built-in "tshirt" (edge 0.0188 m); 1 = the same T-shirt at edge 0.0066 m
// (about 43K faces), given as an OBJ file.
//
// Counters: <stage>_s wall seconds of each stage of report.json's stage_timings_s (segmentation,
// template, guide, deformation, texture, placement, fit_measures, export); iterations (run);
// converged (1 when the convergence test ended the run); faces; silhouette_iou (report fit);
// cpu_user_s and cpu_sys_s of the process during the run (getrusage); load1 (the 1-minute load
// average when the benchmark finished: the machine is shared).
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gg/core/log.h"
#include "gg/io/image_io.h"
#include "gg/io/obj.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/pipeline/example_image.h"
#include "gg/pipeline/generate.h"
#include "gg/pipeline/template_library.h"

namespace {
namespace fs = std::filesystem;

double load_average() {
  std::ifstream in("/proc/loadavg");
  double l = -1.0;
  in >> l;
  return l;
}

void cpu_seconds(double* user, double* sys) {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  *user = double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec);
  *sys = double(u.ru_stime.tv_sec) + 1e-6 * double(u.ru_stime.tv_usec);
}

void BM_Generate(benchmark::State& state) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const fs::path dir = fs::temp_directory_path() / ("gg_bench_generate_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  gg::write_png(gg::make_example_photo("tshirt"), dir / "photo.png");
  gg::GenerateOptions o;
  o.image = dir / "photo.png";
  gg::TriMesh templ;
  if (state.range(0) == 0) {
    o.template_spec = "tshirt";
    templ = gg::builtin_template("tshirt");
  } else {
    templ = gg::make_tshirt_mesh({.edge_length = 0.0066});
    gg::write_obj(templ, dir / "tshirt_43k.obj");
    o.template_spec = (dir / "tshirt_43k.obj").string();
  }
  nlohmann::json report;
  double u0 = 0, s0 = 0, u1 = 0, s1 = 0;
  for (auto _ : state) {
    o.out = dir / "out";
    fs::remove_all(o.out);
    cpu_seconds(&u0, &s0);
    report = gg::generate_garment(o);
    cpu_seconds(&u1, &s1);
  }
  for (const auto& [stage, s] : report["stage_timings_s"].items()) state.counters[stage + "_s"] = s.get<double>();
  state.counters["iterations"] = report["iterations_run"].get<double>();
  state.counters["converged"] = report.value("converged", false) ? 1.0 : 0.0;
  state.counters["faces"] = double(templ.F.rows());
  state.counters["silhouette_iou"] = report["fit"]["silhouette_iou"].get<double>();
  state.counters["cpu_user_s"] = u1 - u0;
  state.counters["cpu_sys_s"] = s1 - s0;
  state.counters["load1"] = load_average();
  state.SetLabel(std::to_string(templ.F.rows()) + " faces, " + report["stop_reason"].get<std::string>());
  fs::remove_all(dir);
}

}  // namespace

BENCHMARK(BM_Generate)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK_MAIN();
