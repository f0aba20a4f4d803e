#include "gg/models/load_model_plugin.h"

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <system_error>

#include <fmt/core.h>

namespace gg {
namespace fs = std::filesystem;
namespace {

std::mutex g_mutex;
ModelPlugin* g_plugin = nullptr;  // loaded once, never unloaded: its objects live until exit
fs::path g_file;

// dlerror() names the file first ("/x/p.so: invalid ELF header"); the messages here already do.
std::string dl_problem(const fs::path& file) {
  const char* e = dlerror();
  std::string m = e ? e : "unknown dlopen error";
  const std::string prefix = file.string() + ": ";
  if (m.rfind(prefix, 0) == 0) m.erase(0, prefix.size());
  return m;
}

ModelPlugin* open_plugin(const fs::path& file) {
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle)
    throw ModelPluginError(
        fmt::format("LibTorch plug-in {}: cannot be loaded ({})", file.string(), dl_problem(file)));
  using EntryFn = const GgModelPluginEntry* (*)();
  dlerror();
  void* sym = dlsym(handle, kModelPluginSymbol);
  if (!sym) {
    dlclose(handle);
    throw ModelPluginError(
        fmt::format("LibTorch plug-in {}: not a garmentgen plug-in (no {} entry point)",
                    file.string(), kModelPluginSymbol));
  }
  const GgModelPluginEntry* entry = reinterpret_cast<EntryFn>(sym)();
  // From here on the library stays loaded even when refused: its static initialisers have run
  // (LibTorch registers operators process-wide), and unloading it again is not safe.
  if (!entry)
    throw ModelPluginError(
        fmt::format("LibTorch plug-in {}: its entry point returned nothing", file.string()));
  // The version first: in another interface version nothing past `abi` may mean the same.
  if (entry->abi != GG_MODEL_PLUGIN_ABI)
    throw ModelPluginError(
        fmt::format("LibTorch plug-in {}: interface version {}, this garmentgen needs {} (use the "
                    "plug-in built with it)",
                    file.string(), entry->abi, GG_MODEL_PLUGIN_ABI));
  if (!entry->build || std::strcmp(entry->build, GG_MODEL_PLUGIN_BUILD) != 0)
    throw ModelPluginError(
        fmt::format("LibTorch plug-in {}: built as '{}', this garmentgen is '{}' (use the "
                    "plug-in built with it)",
                    file.string(), entry->build ? entry->build : "", GG_MODEL_PLUGIN_BUILD));
  ModelPlugin* plugin = nullptr;
  try {
    if (entry->create) plugin = entry->create();
  } catch (const std::exception& e) {
    throw ModelPluginError(
        fmt::format("LibTorch plug-in {}: failed to start ({})", file.string(), e.what()));
  }
  if (!plugin)
    throw ModelPluginError(fmt::format("LibTorch plug-in {}: failed to start", file.string()));
  return plugin;
}

}  // namespace

std::vector<fs::path> model_plugin_candidates() {
  if (const char* env = std::getenv(kModelPluginEnv); env && *env) {
    const fs::path p(env);
    if (!p.is_absolute())
      throw ModelPluginError(
          fmt::format("{}={}: the plug-in path must be absolute", kModelPluginEnv, env));
    return {p};
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || !exe.is_absolute())
    throw ModelPluginError(
        fmt::format("cannot find the LibTorch plug-in: the executable's directory is "
                    "unknown (/proc/self/exe: {}); set {}",
                    ec ? ec.message() : exe.string(), kModelPluginEnv));
  const fs::path dir = exe.parent_path();
  return {dir / kModelPluginFile,
          (dir.parent_path() / "lib" / "garmentgen" / kModelPluginFile).lexically_normal()};
}

ModelPlugin& load_model_plugin() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_plugin) return *g_plugin;
  const std::vector<fs::path> candidates = model_plugin_candidates();
  for (const fs::path& file : candidates) {
    std::error_code ec;
    if (!fs::exists(file, ec)) continue;
    g_plugin = open_plugin(file);
    g_file = file;
    return *g_plugin;
  }
  if (candidates.size() == 1)  // the environment variable's file
    throw ModelPluginError(fmt::format("LibTorch plug-in {} (from {}): no such file",
                                       candidates.front().string(), kModelPluginEnv));
  throw ModelPluginError(
      fmt::format("the LibTorch plug-in is not installed: neither {} nor {} exists (or set {}; "
                  "docs/MODELS.md)",
                  candidates[0].string(), candidates[1].string(), kModelPluginEnv));
}

fs::path loaded_model_plugin_file() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_file;
}

}  // namespace gg
