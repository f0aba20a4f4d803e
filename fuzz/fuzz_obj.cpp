// libFuzzer entry point for the OBJ reader: any bytes must give a mesh or a gg::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/obj.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    // No material folder: the fuzzer exercises the parser, not the file system.
    gg::read_obj_from_memory(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.obj");
  } catch (const gg::Error&) {
  }
  return 0;
}
