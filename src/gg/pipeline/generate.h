// `garmentgen generate`: the user's main job. Image -> mask -> guide mesh -> aligned template ->
// deformation (3D, 2D and silhouette losses) -> export, with every result in the image's frame.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "gg/deform/deform.h"
#include "gg/deform/deform_config.h"

namespace gg {

// One progress report of generate, for machine-readable progress (the studio's job runner): the
// stage that starts or runs, the fraction of the whole run done (0..1), and during the deformation
// the iteration, its loss terms and the working mesh (shared frame, see IterationCallback).
struct GenerateProgress {
  std::string stage;  // mask, template, guide, deform, texture, export, done
  double fraction = 0.0;
  int iteration = -1;  // 1-based during "deform", -1 otherwise
  int iterations = 0;
  const IterationLog* log = nullptr;  // during "deform"
  const MatX3d* V = nullptr;          // during "deform"
  const MatX3i* F = nullptr;          // during "deform"
};

struct GenerateOptions {
  std::filesystem::path image;
  std::filesystem::path mask;   // optional user mask
  std::string mask_cmd;         // optional external segmenter, with {image} {out}
  double mask_timeout_s = 600.0;
  bool sketch = false;          // the image is a line drawing
  std::string template_spec = "auto";  // a built-in name, a mesh file, or "auto"
  std::filesystem::path guide;  // optional user guide mesh
  std::string guide_cmd;        // optional external guide program, with {image} {mask} {out}
  double guide_timeout_s = 600.0;
  double guide_thickness = 0.0;  // guide depth / width; 0 = the template's ratio
  int silhouette_side = 256;     // longest side of the mask used by the silhouette loss
  // Texture: atlas size (0 = no texture; -1 = 1024 when the template has UVs, else none, with a
  // warning; a size > 0 with a template without UVs is refused), optional back photo and external
  // painter program ({render} {mask} {depth} {out} {prompt}) with its time-out.
  int texture_size = -1;
  std::filesystem::path back_image;
  std::string painter_cmd;
  double painter_timeout_s = 600.0;
  std::string prompt = "a garment";
  DeformConfig deform = default_generate_config();
  std::filesystem::path out;
  // Called at the start of every stage and after every deformation iteration (optional).
  std::function<void(const GenerateProgress&)> on_progress;

  static DeformConfig default_generate_config();
};

// Runs the whole pipeline and writes DIR (see the README) through gg/core/staging_dir.h: staged
// beside DIR and published at the end, so a failed or interrupted run leaves an earlier result
// intact. Option values are checked before any work (UsageError for impossible values, such as a
// time-out that is not a positive number or an unknown placeholder in a command; IoError for an
// input file that does not exist). Returns the report that was written to DIR/report.json.
nlohmann::json generate_garment(const GenerateOptions& options);

}  // namespace gg
