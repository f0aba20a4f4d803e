// libFuzzer entry point for the PLY reader: any bytes must give a mesh or a gg::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/ply.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    gg::read_ply_from_memory(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.ply");
  } catch (const gg::Error&) {
  }
  return 0;
}
