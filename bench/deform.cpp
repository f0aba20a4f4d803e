// Timings of the deformation stage (deform_to_guide): a procedural T-shirt template deformed toward
// a watertight lofted dress guide.
//   build/bin/bench_deform --benchmark_filter=Iteration    per-iteration cost, per phase
//   build/bin/bench_deform --benchmark_filter=Full          full runs (DESIGN budgets), slow
// Templates: 0 = T-shirt, edge 0.0182 m (5508 faces); 1 = T-shirt, edge 0.0066 m (42782 faces).
//
// Counters (wall-clock milliseconds unless named otherwise):
//   iter_ms       loop phases summed, per optimisation iteration
//   <phase>_ms    one loop phase per iteration: solve, chamfer, lap, triag, open, 2d, backward, adam
//   setup_ms      everything outside the loop phases in one run (template preparation, factoring,
//                 guide views, loss construction, the final solve)
//   factor_ms, guide_views_ms   the two largest setup phases
//   run_s         wall seconds of one deform_to_guide call
//   est1000_s     setup + 1000 * iter_ms: the extrapolated 1000-iteration run
//   peak_rss_MB   VmHWM of the process after the run (the peak is reset before each run)
//   load1         1-minute load average when the benchmark finished (the machine is shared)
// Reported CPU time is the whole process's (all threads); compare it with the real time.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "gg/core/log.h"
#include "gg/deform/deform.h"
#include "gg/deform/deform_config.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"

namespace {

const gg::TriMesh& templ(int which) {
  static std::map<int, gg::TriMesh> cache;
  auto it = cache.find(which);
  if (it == cache.end()) {
    const double edge = which == 0 ? 0.0182 : 0.0066;  // 5508 and 42782 faces
    it = cache.emplace(which, gg::make_tshirt_mesh({.edge_length = edge})).first;
  }
  return it->second;
}

const gg::TriMesh& guide() {
  static const gg::TriMesh g = gg::make_dress_guide_mesh();
  return g;
}

// Peak resident set size of this process in MB (VmHWM), or -1 when /proc is unavailable.
double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream s(line.substr(6));
      double kb = 0.0;
      s >> kb;
      return kb / 1024.0;
    }
  }
  return -1.0;
}

// Resets VmHWM to the current RSS (Linux: "5" into clear_refs); silently does nothing elsewhere.
void reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  if (out) out << "5";
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double l = -1.0;
  in >> l;
  return l;
}

const std::vector<std::string>& loop_phases() {
  static const std::vector<std::string> p = {"solve", "chamfer", "lap", "triag",    "open",
                                             "repel", "2d",      "sil", "backward", "adam"};
  return p;
}

double phase(const nlohmann::json& t, const std::string& name) {
  return t.contains(name) ? t.at(name).get<double>() : 0.0;
}

// Runs deform_to_guide once per benchmark iteration and reports per-phase, per-iteration times.
void run(benchmark::State& state, int which, const gg::DeformConfig& cfg) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh& t = templ(which);
  const gg::TriMesh& g = guide();
  std::map<std::string, double> sum;  // seconds, summed over benchmark iterations
  double iterations_run = 0.0, peak = 0.0;
  for (auto _ : state) {
    reset_peak_rss();
    gg::DeformResult r = gg::deform_to_guide(t, g, cfg);
    benchmark::DoNotOptimize(r.V.data());
    peak = std::max(peak, peak_rss_mb());
    iterations_run += r.iterations_run;
    for (const std::string& p : loop_phases()) sum[p] += phase(r.timings, p);
    for (const char* p : {"factor", "guide_views", "prepare_template", "total"})
      sum[p] += phase(r.timings, p);
  }
  const double runs = double(state.iterations());
  const double per_iter = iterations_run > 0 ? 1e3 / iterations_run : 0.0;
  double loop = 0.0;
  for (const std::string& p : loop_phases()) {
    state.counters[p + "_ms"] = sum[p] * per_iter;
    loop += sum[p];
  }
  const double iter_ms = loop * per_iter;
  const double setup_ms = (sum["total"] - loop) / runs * 1e3;
  state.counters["iter_ms"] = iter_ms;
  state.counters["setup_ms"] = setup_ms;
  state.counters["factor_ms"] = sum["factor"] / runs * 1e3;
  state.counters["guide_views_ms"] = sum["guide_views"] / runs * 1e3;
  state.counters["run_s"] = sum["total"] / runs;
  state.counters["est1000_s"] = (setup_ms + 1000.0 * iter_ms) / 1e3;
  state.counters["peak_rss_MB"] = peak;
  state.counters["load1"] = load_average();
  state.SetLabel(std::to_string(t.F.rows()) + " faces, " + std::to_string(cfg.iterations) +
                 " it" + (cfg.weight("2d") > 0.0 ? "" : ", no 2d"));
}

// Args: {template, with 2D loss}. 20 iterations per run.
void BM_DeformIteration(benchmark::State& state) {
  gg::DeformConfig cfg;
  cfg.iterations = 20;
  if (state.range(1) == 0) cfg.weights["2d"] = 0.0;
  run(state, int(state.range(0)), cfg);
}

// Args: {template, iterations}; default settings otherwise (K=4 views at 256^2).
void BM_DeformFull(benchmark::State& state) {
  gg::DeformConfig cfg;
  cfg.iterations = int(state.range(1));
  run(state, int(state.range(0)), cfg);
}

}  // namespace

BENCHMARK(BM_DeformIteration)
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DeformFull)
    ->Args({0, 1000})
    ->Args({1, 200})
    ->Args({1, 1000})
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK_MAIN();
