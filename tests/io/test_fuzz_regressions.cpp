// Every input in fuzz/regressions/<reader>/ (inputs that once crashed or hung a reader) and in
// fuzz/corpus_seed/<reader>/ must give a mesh or a gg::Error, never a crash.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/io/gltf.h"
#include "gg/io/obj.h"
#include "gg/io/ply.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

template <typename Read>
int feed_all(const std::string& reader, Read read) {
  int n = 0;
  for (const char* root : {"fuzz/regressions", "fuzz/corpus_seed"}) {
    const fs::path dir = fs::path(GG_SOURCE_DIR) / root / reader;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (!e.is_regular_file() || e.path().filename().string().front() == '.') continue;
      const std::string bytes = gg::read_text_file(e.path());
      try {
        read(bytes, e.path().filename().string());
      } catch (const gg::Error&) {
        // a clear error is a fine outcome
      } catch (const std::exception& ex) {
        ADD_FAILURE() << e.path() << ": non-gg exception " << ex.what();
      }
      ++n;
    }
  }
  return n;
}

}  // namespace

TEST(FuzzRegressions, ObjReaderNeverCrashes) {
  const int n = feed_all("obj", [](const std::string& b, const std::string& name) {
    gg::read_obj_from_memory(b, name);
  });
  EXPECT_GT(n, 0) << "no inputs under fuzz/regressions/obj or fuzz/corpus_seed/obj";
}

TEST(FuzzRegressions, PlyReaderNeverCrashes) {
  const int n = feed_all("ply", [](const std::string& b, const std::string& name) {
    gg::read_ply_from_memory(b, name);
  });
  EXPECT_GT(n, 0) << "no inputs under fuzz/regressions/ply or fuzz/corpus_seed/ply";
}

// The glTF reader reads files (a .gltf names its buffers): each input is written to a private
// folder, as the fuzzer does.
TEST(FuzzRegressions, GltfReaderNeverCrashes) {
  const fs::path dir = gg::test::unique_temp_path("gg_fuzz_replay");
  fs::create_directories(dir);
  std::ofstream(dir / "buffer.bin", std::ios::binary) << std::string(64, '\1');
  const int n = feed_all("gltf", [&](const std::string& b, const std::string&) {
    const fs::path file = dir / (b.size() >= 4 && std::memcmp(b.data(), "glTF", 4) == 0 ? "in.glb" : "in.gltf");
    std::ofstream(file, std::ios::binary | std::ios::trunc) << b;
    gg::read_gltf(file);
    gg::read_gltf_base_color(file);
  });
  fs::remove_all(dir);
  EXPECT_GT(n, 0) << "no inputs under fuzz/regressions/gltf or fuzz/corpus_seed/gltf";
}
