// Topology, quality and self-intersection analysis on ~40K-face meshes (icosphere level 6 is
// 81920 faces, level 5 20480; the fine T-shirt template is 42782 faces).
#include <benchmark/benchmark.h>

#include "gg/eval/inspect.h"
#include "gg/geometry/self_intersections.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"
#include "gg/mesh/weld.h"

namespace {

const gg::TriMesh& tshirt_43k() {
  static const gg::TriMesh m = [] {
    gg::GarmentShapeOptions o;
    o.edge_length = 0.0066;
    return gg::make_tshirt_mesh(o);
  }();
  return m;
}

const gg::TriMesh& icosphere_l6() {
  static const gg::TriMesh m = gg::make_icosphere(1.0, 6);
  return m;
}

void BM_Topology_Tshirt43K(benchmark::State& state) {
  const gg::TriMesh& m = tshirt_43k();
  for (auto _ : state) benchmark::DoNotOptimize(gg::analyze_topology(m.V, m.F));
  state.counters["faces"] = m.num_faces();
}
BENCHMARK(BM_Topology_Tshirt43K)->Unit(benchmark::kMillisecond);

void BM_Weld_Tshirt43K(benchmark::State& state) {
  const gg::TriMesh& m = tshirt_43k();
  for (auto _ : state) benchmark::DoNotOptimize(gg::weld_positions(m.V, m.F, 1e-7));
}
BENCHMARK(BM_Weld_Tshirt43K)->Unit(benchmark::kMillisecond);

void BM_Quality_Tshirt43K(benchmark::State& state) {
  const gg::TriMesh& m = tshirt_43k();
  for (auto _ : state) benchmark::DoNotOptimize(gg::analyze_quality(m.V, m.F));
}
BENCHMARK(BM_Quality_Tshirt43K)->Unit(benchmark::kMillisecond);

void BM_SelfIntersections_Tshirt43K(benchmark::State& state) {
  const gg::TriMesh& m = tshirt_43k();
  int n = 0;
  for (auto _ : state) benchmark::DoNotOptimize(n = gg::count_self_intersections(m.V, m.F));
  state.counters["pairs"] = n;
}
BENCHMARK(BM_SelfIntersections_Tshirt43K)->Unit(benchmark::kMillisecond);

void BM_SelfIntersections_Icosphere82K(benchmark::State& state) {
  const gg::TriMesh& m = icosphere_l6();
  for (auto _ : state) benchmark::DoNotOptimize(gg::count_self_intersections(m.V, m.F));
  state.counters["faces"] = m.num_faces();
}
BENCHMARK(BM_SelfIntersections_Icosphere82K)->Unit(benchmark::kMillisecond);

void BM_Inspect_Tshirt43K(benchmark::State& state) {
  const gg::TriMesh& m = tshirt_43k();
  for (auto _ : state) benchmark::DoNotOptimize(gg::inspect_mesh(m));
}
BENCHMARK(BM_Inspect_Tshirt43K)->Unit(benchmark::kMillisecond);

void BM_MakeTshirt(benchmark::State& state) {
  gg::GarmentShapeOptions o;
  o.edge_length = state.range(0) / 10000.0;
  int faces = 0;
  for (auto _ : state) faces = gg::make_tshirt_mesh(o).num_faces();
  state.counters["faces"] = faces;
}
BENCHMARK(BM_MakeTshirt)->Arg(182)->Arg(66)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
