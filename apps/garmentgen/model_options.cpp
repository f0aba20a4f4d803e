#include "model_options.h"

#include <fmt/core.h>

#include "gg/core/errors.h"

#if GG_HAVE_TORCH
#include <memory>

#include "gg/models/embedding_term.h"
#include "gg/models/image_encoder.h"
#include "gg/models/image_pair_metric.h"
#include "gg/models/load_model_plugin.h"
#include "gg/models/model_metrics.h"
#endif

namespace gg::cli {

#if GG_HAVE_TORCH

namespace {
// A plug-in that cannot be loaded is the option's problem: "--embed-model: LibTorch plug-in ...".
template <class F>
auto for_option(const char* option, F&& load) {
  try {
    return load();
  } catch (const ModelPluginError& e) {
    throw ModelPluginError(std::string(option) + ": " + e.what());
  }
}
}  // namespace

bool have_models() { return true; }

// Loads the plug-in (--version is the one command without a model that does): what it runs with.
std::string models_description() {
  try {
    const std::string d = load_model_plugin().description();
    return fmt::format("{}, plug-in {}", d, loaded_model_plugin_file().string());
  } catch (const ModelPluginError& e) {
    std::string why = e.what();
    if (why.rfind("LibTorch plug-in ", 0) == 0) why.erase(0, 17);  // said once is enough
    return "LibTorch plug-in unavailable: " + why;
  }
}

TermFactory load_embedding_terms(const std::string& model_file) {
  return for_option("--embed-model", [&] { return embedding_term_factory(std::make_shared<ImageEncoder>(model_file)); });
}

PictureMetrics load_picture_metrics(const std::string& clip_model, const std::string& lpips_model) {
  std::shared_ptr<ImageEncoder> clip;
  std::shared_ptr<ImagePairMetric> lpips;
  if (!clip_model.empty())
    clip = for_option("--clip-model", [&] { return std::make_shared<ImageEncoder>(clip_model); });
  if (!lpips_model.empty())
    lpips = for_option("--lpips-model", [&] { return std::make_shared<ImagePairMetric>(lpips_model); });
  return [clip, lpips](const EvaluationPictures& p) {
    nlohmann::json out{{"metrics", nlohmann::json::object()}, {"views", nlohmann::json::array()}};
    const std::size_t n = p.textured.size();
    for (std::size_t i = 0; i < n; ++i) out["views"].push_back(nlohmann::json::object());
    auto summarise = [&](const std::string& key, const std::vector<double>& v) {
      double sum = 0.0, lo = v.front(), hi = v.front();
      for (std::size_t i = 0; i < v.size(); ++i) {
        sum += v[i];
        lo = std::min(lo, v[i]);
        hi = std::max(hi, v[i]);
        out["views"][i][key] = v[i];
      }
      out["metrics"][key + "_mean"] = sum / double(v.size());
      out["metrics"][key + "_min"] = lo;
      out["metrics"][key + "_max"] = hi;
    };
    if (clip) {
      if (p.image.empty())
        throw InvalidInputError(fmt::format(
            "{}: --clip-model needs the input picture (--image, or input.png in the result folder)", p.name));
      summarise("clip_similarity", clip_similarities(*clip, p.image, p.textured));
    }
    if (lpips) {
      if (p.guide_gray.size() != p.result_gray.size())
        throw InvalidInputError(fmt::format(
            "{}: --lpips-model needs a guide (--guide, or guide.obj in the result folder)", p.name));
      summarise("lpips_guide", lpips_distances(*lpips, p.result_gray, p.guide_gray));
    }
    return out;
  };
}

#else

namespace {
[[noreturn]] void refuse(const std::string& option) {
  throw UsageError(option + ": this build cannot load TorchScript models (built without LibTorch)");
}
}  // namespace

bool have_models() { return false; }

std::string models_description() { return "without LibTorch"; }

TermFactory load_embedding_terms(const std::string&) { refuse("--embed-model"); }

PictureMetrics load_picture_metrics(const std::string& clip_model, const std::string&) {
  refuse(clip_model.empty() ? "--lpips-model" : "--clip-model");
}

#endif

}  // namespace gg::cli
