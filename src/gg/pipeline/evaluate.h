// `garmentgen evaluate`: the method's evaluation protocol on any result. The result is rendered
// from 36 views (12 azimuths every 30 deg x elevations -30, 0, +30 deg) and compared with the guide
// and/or the real target: per-view silhouette IoU, two-sided Chamfer, mesh quality and openings
// kept. Writes metrics.json, metrics.csv and index.html (the 36 views side by side); over a folder
// of results, one table with mean +- std per metric.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"

namespace gg {

// The 36 evaluation cameras in the shared frame (bounding-box centre at 0, longest side 2):
// azimuth 30 k deg (k = 0..11, 0 = front), elevation e in {-30, 0, 30} deg, distance 4, vertical
// field of view 40 deg, size x size pixels. Order: elevation-major.
struct EvaluationView {
  double azimuth_deg = 0, elevation_deg = 0;
  Camera camera;
};
std::vector<EvaluationView> evaluation_views(int size);

// The pictures of one result that model-based metrics see (evaluate --clip-model/--lpips-model,
// gg/models through the CLI), one per evaluation view: the result textured (shaded gray without a
// texture), the result and the guide both shaded gray (guide_gray empty without a guide), and the
// input picture (empty when there is none). The references live during the call only.
struct EvaluationPictures {
  const std::string& name;
  const std::vector<cv::Mat>& textured;
  const std::vector<cv::Mat>& result_gray;
  const std::vector<cv::Mat>& guide_gray;
  const cv::Mat& image;
};
// Returns {"metrics": {name: number}, "views": [one object per view, or empty]}, merged into the
// result's metrics and per-view records. Throws InvalidInputError when a picture it needs is missing.
using PictureMetrics = std::function<nlohmann::json(const EvaluationPictures&)>;

struct EvaluateOptions {
  std::filesystem::path result;  // a generate/deform output folder, a folder of them, or a mesh
  std::filesystem::path guide;   // optional; default for a result folder: its guide.obj
  std::filesystem::path target;  // optional real garment
  std::filesystem::path out;
  int view_size = 256;   // 64..2048
  int samples = 20000;   // Chamfer surface samples per mesh
  // Optional model metrics; `image` is the input picture they compare with (default for a result
  // folder: its input.png). Without picture_metrics no picture is read.
  PictureMetrics picture_metrics;
  std::filesystem::path image;
};

// One result, loaded: the mesh, its texture (empty when none) and the references.
struct EvaluationInputs {
  std::string name;
  TriMesh result;
  cv::Mat texture;
  std::optional<TriMesh> guide, target;
  int expected_openings = -1;  // the template's boundary-loop count from the result's report, else -1
  cv::Mat image;               // the input picture (only read for picture_metrics), else empty
};

// The metrics of one result (flat numbers for the CSV under "metrics", per-view IoUs under
// "views"), and the pictures of the 36 views (result, and the guide/target when given) into
// `views_dir` as result_NN.png / guide_NN.png / target_NN.png (empty path: none written).
nlohmann::json evaluate_one(const EvaluationInputs& in, const EvaluateOptions& options,
                            const std::filesystem::path& views_dir);

// Runs `garmentgen evaluate` into options.out (staged, published at the end); returns the summary
// (one result: its metrics; a folder: {results: [...], summary: {metric: {mean, std, n}}}).
// Throws UsageError for impossible options, IoError/InvalidInputError for unreadable inputs.
nlohmann::json evaluate_results(const EvaluateOptions& options);

// The text table printed by the command (one row per result, mean +- std last).
std::string format_evaluation_table(const nlohmann::json& summary);

}  // namespace gg
