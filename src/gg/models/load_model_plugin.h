// Finding and loading the LibTorch plug-in (model_plugin.h) with dlopen, once per process, the
// first time a model is loaded: commands that use no model never map LibTorch. Where it is looked
// for, and the environment variable that overrides it, are documented in docs/MODELS.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "gg/core/errors.h"
#include "gg/models/model_plugin.h"

namespace gg {

// The plug-in's file name and its entry point (model_plugin.h).
inline constexpr const char* kModelPluginFile = GG_MODEL_PLUGIN_FILE;
inline constexpr const char* kModelPluginSymbol = "garmentgen_model_plugin";
// An absolute path to the plug-in file; when set (non-empty), the only place looked at.
inline constexpr const char* kModelPluginEnv = "GARMENTGEN_TORCH_PLUGIN";

// The plug-in cannot be found or loaded, or is from another build (exit 3 in the CLI, which puts
// the option that needed it in front of the message).
class ModelPluginError : public InvalidInputError {
 public:
  using InvalidInputError::InvalidInputError;
};

// Where the plug-in is looked for, in order: $GARMENTGEN_TORCH_PLUGIN alone when it is set (it
// must be absolute: ModelPluginError otherwise); else <dir>/garmentgen-torch.so and
// <dir>/../lib/garmentgen/garmentgen-torch.so, <dir> being the directory of the running
// executable (/proc/self/exe). Never the current directory, never a path from an input file.
std::vector<std::filesystem::path> model_plugin_candidates();

// The process's plug-in: loaded (dlopen, RTLD_NOW | RTLD_LOCAL) and checked (its entry point's
// ABI version and build string must be this executable's) on the first call, then the same object
// for the life of the process. Throws ModelPluginError naming the file and the problem; a failed
// load is retried on the next call.
ModelPlugin& load_model_plugin();

// The file load_model_plugin() loaded (empty before it succeeded).
std::filesystem::path loaded_model_plugin_file();

}  // namespace gg
