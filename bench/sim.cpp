// Cloth simulation speed: milliseconds per frame at 24 fps (default parameters: 20 substeps,
// self-collision on, body collision on) for procedural T-shirts draped on a body.
//   build/bin/bench_sim                                   all cases
//   build/bin/bench_sim --benchmark_filter=Tshirt/0       the ~3K-vertex garment
// Body: garmentgen's default parametric body (1.70 m, A-pose), or the mesh file GG_BENCH_BODY
// (unit inferred from its size). 24 frames per case. Cases: Tshirt/0 = edge 0.0176 m (~3K welded vertices), Tshirt/1 = edge
// 0.0068 m (~20K). The T-shirt is placed with its shoulders at 83% of the body's height, centred
// on the torso. Counters:
//   ms_per_frame  wall time of one 24 fps frame (the iteration)
//   vertices      welded garment vertices
//   setup_ms      solver + body distance grid construction
//   mean_strain, max_strain, inside_pct   state after the timed frames
//   load1         1-minute load average when the case finished (the machine is shared)
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "gg/body/parametric_body.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/units.h"
#include "gg/mesh/weld.h"
#include "gg/sim/cloth.h"

namespace {

double load1() {
  std::ifstream f("/proc/loadavg");
  double l = 0;
  f >> l;
  return l;
}

struct Body {
  gg::MatX3d V;
  gg::MatX3i F;
};

const Body& body() {
  static const Body b = [] {
    Body out;
    if (const char* env = std::getenv("GG_BENCH_BODY")) {
      const gg::TriMesh m = gg::read_mesh(env);
      const double longest = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).maxCoeff();
      const auto w = gg::weld_positions(m.V, m.F);
      out.V = w.V * gg::metres_per_unit(gg::infer_unit_from_extent(longest));
      out.F = w.F;
    } else {
      // garmentgen's default body (1.70 m, A-pose), as `garmentgen body make` writes it.
      const gg::body::ParametricBody pb = gg::body::make_parametric_body(gg::body::BodyShape{});
      out.V = pb.mesh.V;
      out.F = pb.mesh.F;
    }
    return out;
  }();
  return b;
}

gg::MatX3d placed(const gg::TriMesh& g, gg::MatX3i& F) {
  const auto w = gg::weld_positions(g.V, g.F);
  F = w.F;
  gg::MatX3d V = w.V;
  const Body& b = body();
  const double top = 0.83 * b.V.col(1).maxCoeff();
  // Torso centre: the body's vertices within 10 cm below the shoulder line and |x| < 0.15 m.
  Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
  int n = 0;
  for (int i = 0; i < b.V.rows(); ++i) {
    if (b.V(i, 1) < top - 0.1 && b.V(i, 1) > top - 0.3 && std::abs(b.V(i, 0)) < 0.15) {
      c += b.V.row(i);
      ++n;
    }
  }
  if (n > 0) c /= n;
  const Eigen::RowVector3d gc = 0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff());
  const Eigen::RowVector3d shift(c.x() - gc.x(), top - V.col(1).maxCoeff(), c.z() - gc.z());
  V.rowwise() += shift;
  return V;
}

void BM_Tshirt(benchmark::State& state) {
  const double edge = state.range(0) == 0 ? 0.0176 : 0.0068;
  const gg::TriMesh shirt = gg::make_tshirt_mesh({.edge_length = edge});
  gg::MatX3i F;
  const gg::MatX3d V = placed(shirt, F);
  const auto t0 = std::chrono::steady_clock::now();
  gg::sim::ClothSolver solver(V, F, gg::sim::ClothParams{});
  solver.set_body(body().V, body().F);
  const double setup =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  gg::sim::FrameStats s;
  double total_ms = 0;
  for (auto _ : state) {
    s = solver.step(1.0 / 24);
    total_ms += s.ms;
    benchmark::DoNotOptimize(solver.positions().data());
  }
  state.counters["ms_per_frame"] = total_ms / static_cast<double>(state.iterations());
  state.counters["vertices"] = solver.num_vertices();
  state.counters["setup_ms"] = setup;
  state.counters["mean_strain"] = s.mean_strain;
  state.counters["max_strain"] = s.max_strain;
  state.counters["inside_pct"] = 100.0 * s.penetrating / solver.num_vertices();
  state.counters["load1"] = load1();
}
BENCHMARK(BM_Tshirt)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(24)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
