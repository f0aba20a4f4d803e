// `garmentgen generate`: the user's main job. Image -> mask -> guide mesh -> aligned template ->
// deformation (3D, 2D and silhouette losses) -> texture -> export. Each stage is a function that
// returns its value in memory; every output file is written once, at the end, from those values.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "gg/deform/deform.h"
#include "gg/deform/deform_config.h"
#include "gg/guide/load_image.h"
#include "gg/mesh/tri_mesh.h"
#include "gg/mesh/units.h"
#include "gg/pipeline/export_garment.h"
#include "gg/render/image_camera.h"
#include "gg/texture/estimate_texture.h"
#include "gg/texture/pack_uv_islands.h"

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
  // Text -> image (docs/PLUGINS.md): instead of `image`, a program writing the picture from the
  // prompt, with {prompt} {out}; `prompt` is then required.
  std::string image_cmd;
  double image_timeout_s = 600.0;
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
  // The painter's prompt: `prompt` when given, else the caption `caption_cmd` ({image} {out})
  // writes for the picture, else "a garment".
  std::string prompt;
  std::string caption_cmd;
  double caption_timeout_s = 600.0;
  // Texture enhancement: a program run on textured views ({render} {mask} {depth} {prompt} {out})
  // whose images are back-projected into the atlas (gg/texture/enhance_texture.h).
  std::string enhance_cmd;
  double enhance_timeout_s = 600.0;
  int enhance_views = 4;
  // Repack the template's UV islands to fill the atlas (gg/texture/pack_uv_islands.h) with this
  // many texels between islands; off: the template's UVs are kept as they are.
  bool repack_uvs = false;
  int repack_padding = 8;
  DeformConfig deform = default_generate_config();
  // Further deformation terms (e.g. the image-embedding loss of --embed-model), see deform_to_guide.
  TermFactory extra_terms;
  // Fit this body ("default", FILE.npz or a body mesh) to the result and drape it (empty: none).
  std::string body;
  int drape_frames = 120;  // with `body`: frames of the drape (24 per second)
  int drape_substeps = 40;  // with `body`: solver substeps per drape frame (DrapeOptions::substeps)
  // Metres (docs/GENERATE.md): the template's unit (empty = inferred from its size) sets the scale
  // unless the result's height or width is given (metres, > 0).
  std::string template_units;
  double garment_height_m = 0.0;
  double garment_width_m = 0.0;
  // Mesh files written: any of "obj", "glb", "ply", "usda" (parse_mesh_formats).
  std::vector<std::string> formats = {"obj", "glb"};
  std::filesystem::path out;
  // Called at the start of every stage and after every deformation iteration (optional).
  std::function<void(const GenerateProgress&)> on_progress;

  static DeformConfig default_generate_config();
};

// Stage 1: the garment mask (a user mask file, an external segmenter, or segmentation).
struct MaskStage {
  cv::Mat mask;        // 8-bit, 0 or 255, the image's resolution
  std::string method;  // how it was made ("mask file", "alpha", "keying+grabcut", ...)
  double confidence = 1.0;  // the segmentation's confidence (1 for a mask file)
  nlohmann::json candidates;  // the segmentation's candidates [{name, score, compactness, edge_support}]
  double key_threshold = 0.0;  // Delta E of the keying that won (0 when not keyed)
  std::vector<std::string> warnings;
};
MaskStage garment_mask(const GenerateOptions& options, const GarmentImage& image);

// Stage 2: the template (a built-in name, a mesh file, or the built-in whose front silhouette best
// matches the mask).
struct TemplateStage {
  TriMesh mesh;
  std::string name;        // the built-in name or the file as given
  // for "auto": [{template, score, parameters}] over the sewn library, best first; else null
  nlohmann::json ranking;
};
TemplateStage choose_template(const GenerateOptions& options, const cv::Mat& mask);

// Stage 3: the guide mesh and the image camera of its frame. `scratch` is a directory the stage may
// use for the files an external guide program reads and writes (removed by the caller).
struct GuideStage {
  TriMesh mesh;
  PixelFromXy pixel_from_xy = PixelFromXy::Zero();  // guide (x, y, 1) -> input image pixels
  std::string source;                               // "silhouette inflation (...)", "file X", "command P"
  std::vector<std::string> warnings;                // e.g. proportions contradicting the template
};
GuideStage make_guide(const GenerateOptions& options, const cv::Mat& mask, const TriMesh& templ,
                      const std::filesystem::path& scratch);

// Stage 4: the template deformed toward the guide, with the silhouette term in the image's camera.
// The garment keeps the template's faces, UVs and vertex order; its positions are in the guide's
// frame (so `guide.pixel_from_xy` places it on the image).
struct DeformStage {
  DeformResult result;
  TriMesh garment;
};
DeformStage deform_garment(const GenerateOptions& options, const TriMesh& templ, const cv::Mat& mask,
                           const GuideStage& guide);

// Stage 5: the texture atlas (none when texture_size is 0 or the template has no UVs). `scratch`
// holds the files an external painter reads and writes.
// With `enhance_cmd` the atlas then goes through enhance_texture (its report in *enhance_report).
std::optional<TextureResult> texture_garment(const GenerateOptions& options, const TriMesh& garment,
                                             const GarmentImage& image, const cv::Mat& mask,
                                             const PixelFromXy& pixel_from_xy,
                                             const std::filesystem::path& scratch,
                                             nlohmann::json* enhance_report = nullptr);

// Everything generate computed, in memory.
struct GenerateResult {
  std::string image_command;  // the program that made the picture (--image-cmd), else empty
  std::string prompt;         // the painter's prompt actually used
  std::string prompt_source;  // "--prompt", "--caption-cmd <prog>" or "default"
  nlohmann::json enhance;     // enhance_texture's report (null without --enhance-cmd)
  GarmentImage image;
  MaskStage mask;
  TemplateStage templ;
  GuideStage guide;
  DeformStage deformation;
  std::optional<TextureResult> texture;
  // --repack-uvs: the packing that replaced the template's UVs (deformation.garment has them).
  std::optional<PackedUvs> uv_packing;
  // Stage 6: the result in metres (gg/pipeline/export_garment.h): template unit, placement, the
  // placed garment ready for export (normals, welded index) and the image camera of that frame.
  UnitChoice template_unit;
  MetricPlacement placement;
  ExportMesh garment;
  PixelFromXy pixel_from_xy = PixelFromXy::Zero();
  nlohmann::json fit;  // silhouette_iou (placed garment through pixel_from_xy) and texture_mae
  std::vector<std::string> warnings;
  // Wall seconds per stage: segmentation (image + mask), template, guide, deformation, texture,
  // placement (metres, export mesh), fit_measures; write_generate_outputs adds export.
  std::map<std::string, double> stage_seconds;
};

// Runs stages 1-6 and measures the fit; writes nothing but scratch files under `scratch`.
GenerateResult run_generate(const GenerateOptions& options, const std::filesystem::path& scratch);

// The report.json object of a result.
nlohmann::json generate_report(const GenerateOptions& options, const GenerateResult& result);

// Writes every output of generate into `dir` (see the README), each file once; `report` gains the
// list of files written.
void write_generate_outputs(const std::filesystem::path& dir, const GenerateOptions& options,
                            const GenerateResult& result, nlohmann::json& report);

// Runs the whole pipeline and writes DIR (see the README) through gg/core/staging_dir.h: staged
// beside DIR and published at the end, so a failed or interrupted run leaves an earlier result
// intact. Option values are checked before any work (UsageError for impossible values, such as a
// time-out that is not a positive number or an unknown placeholder in a command; IoError for an
// input file that does not exist). Returns the report that was written to DIR/report.json.
nlohmann::json generate_garment(const GenerateOptions& options);

}  // namespace gg
