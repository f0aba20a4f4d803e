// libFuzzer entry point for the glTF/GLB reader: any bytes must give a mesh or a gg::Error. The
// bytes are written to a private folder as in.glb (when they start with the GLB magic) or
// in.gltf and read through read_gltf, so the URI checks and the file-system sandbox are fuzzed
// too; the folder also holds a buffer file that relative URIs may name.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/gltf.h"

namespace {

std::filesystem::path g_dir;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  g_dir = std::filesystem::temp_directory_path() / ("gg_fuzz_gltf_" + std::to_string(getpid()));
  std::filesystem::create_directories(g_dir);
  std::ofstream(g_dir / "buffer.bin", std::ios::binary) << std::string(64, '\1');
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::filesystem::path file = g_dir / (glb ? "in.glb" : "in.gltf");
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    gg::read_gltf(file);
    gg::read_gltf_base_color(file);
  } catch (const gg::Error&) {
  }
  return 0;
}
