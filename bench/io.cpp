// Mesh I/O throughput: reading and writing a 40K-face OBJ (also PLY and GLB for comparison).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "gg/core/log.h"
#include "gg/io/gltf.h"
#include "gg/io/obj.h"
#include "gg/io/ply.h"
#include "gg/mesh/primitives.h"

namespace fs = std::filesystem;

namespace {

// A 40,000-face grid (100 x 200 quads) with UVs and per-vertex normals, written once.
struct Fixture {
  gg::TriMesh mesh;
  fs::path dir;
  Fixture() {
    mesh = gg::make_grid(1.0, 2.0, 100, 200);
    mesh.N = Eigen::RowVector3d(0, 0, 1).replicate(mesh.V.rows(), 1);
    mesh.FN = mesh.F;
    dir = fs::temp_directory_path() / ("gg_bench_io_" + std::to_string(getpid()));
    fs::create_directories(dir);
    gg::write_obj(mesh, dir / "mesh.obj");
    gg::write_ply(mesh, dir / "mesh.ply");
    gg::write_glb(mesh, dir / "mesh.glb");
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ReadObj40k(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(gg::read_obj(f.dir / "mesh.obj"));
  state.counters["faces"] = static_cast<double>(f.mesh.num_faces());
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(fs::file_size(f.dir / "mesh.obj")));
}
BENCHMARK(BM_ReadObj40k)->Unit(benchmark::kMillisecond);

void BM_WriteObj40k(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) gg::write_obj(f.mesh, f.dir / "out.obj");
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(fs::file_size(f.dir / "out.obj")));
}
BENCHMARK(BM_WriteObj40k)->Unit(benchmark::kMillisecond);

void BM_ReadPly40k(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(gg::read_ply(f.dir / "mesh.ply"));
}
BENCHMARK(BM_ReadPly40k)->Unit(benchmark::kMillisecond);

void BM_WriteGlb40k(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) gg::write_glb(f.mesh, f.dir / "out.glb");
}
BENCHMARK(BM_WriteGlb40k)->Unit(benchmark::kMillisecond);

void BM_ReadGlb40k(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(gg::read_gltf(f.dir / "mesh.glb"));
}
BENCHMARK(BM_ReadGlb40k)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
