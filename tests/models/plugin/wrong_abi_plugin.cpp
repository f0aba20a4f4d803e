// A library with the plug-in's entry point (src/gg/models/model_plugin.h) from another build:
// another interface version (GG_TEST_PLUGIN_ABI 9999), or the right one (1) with another build
// string. The loader must refuse both before calling anything in it
// (tests/models/test_plugin_cli.cpp).
#include <cstdint>

extern "C" {
struct GgModelPluginEntry {
  std::uint32_t abi;
  const char* build;
  void* (*create)();
};

__attribute__((visibility("default"))) const GgModelPluginEntry* garmentgen_model_plugin() {
  static const GgModelPluginEntry entry{GG_TEST_PLUGIN_ABI, "garmentgen 0.0.0 (another build)",
                                        nullptr};
  return &entry;
}
}
