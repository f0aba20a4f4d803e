// The CLI's access to the optional TorchScript models (gg/models, built with LibTorch): loading
// happens here, before any work, so a bad model file or a missing LibTorch plug-in fails with one
// line and no output. Without LibTorch every function refuses with a UsageError naming the option.
#pragma once

#include <string>

#include "gg/deform/deform.h"
#include "gg/pipeline/evaluate.h"

namespace gg::cli {

// True when this build can load TorchScript models.
bool have_models();
// "LibTorch 1.13.0 (CPU), plug-in /x/garmentgen-torch.so" (the plug-in is loaded to say so),
// "LibTorch plug-in unavailable: <why>" or "without LibTorch": for --version.
std::string models_description();
// The "embed" term of `--embed-model FILE`.
TermFactory load_embedding_terms(const std::string& model_file);
// evaluate's --clip-model / --lpips-model (either may be empty; not both).
PictureMetrics load_picture_metrics(const std::string& clip_model, const std::string& lpips_model);

}  // namespace gg::cli
