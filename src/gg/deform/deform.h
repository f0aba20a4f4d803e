// The deformation stage: a template is deformed toward a coarse watertight guide by optimising one
// Jacobian per face (plus a global translation) through a Poisson solve, with Chamfer (both
// directions), multi-view render, Laplacian, triangle, Jacobian and opening losses. The template's
// vertices, UVs and faces keep their layout; only positions change.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gg/deform/deform_config.h"
#include "gg/mesh/tri_mesh.h"
#include "gg/render/image_camera.h"

#include <opencv2/core.hpp>

namespace gg {

// Loss values of one iteration: every unweighted term by name, and the weighted total.
struct IterationLog {
  int iteration = 0;
  std::map<std::string, double> terms;
  double total = 0.0;
  double learning_rate = 0.0;
};

struct DeformResult {
  // #V by 3, one row per vertex of the input template (its order), in the guide's frame and units.
  MatX3d V;
  std::vector<IterationLog> history;
  std::string stop_reason;
  int iterations_run = 0;
  int rollbacks = 0;
  // What was done to the template before factoring (welding, removed faces, ...).
  std::vector<std::string> preparation;
  std::string solver;        // factorisation used by the Poisson solve
  int num_components = 0;    // pieces of the (welded) template, one pinned vertex each
  int num_openings = 0;      // boundary loops of the welded template
  std::vector<double> opening_ratio;  // per opening, (area/perimeter^2) relative to the template
  nlohmann::json timings;    // seconds per phase and per loss term
};

// The input image for the silhouette term (`sil`): the garment mask (8-bit, > 127 inside, usually
// downscaled) and the map from the GUIDE's frame (x, y, 1) to that mask's pixels.
struct ImageFit {
  cv::Mat mask;
  PixelFromXy pixel_from_xy = PixelFromXy::Zero();
  bool empty() const { return mask.empty(); }
};

// Called after every accepted iteration with its log and the current positions of the welded working
// mesh in the shared frame (#W by 3) and its faces (#F by 3). For progress displays; it must not
// keep the references.
using IterationCallback =
    std::function<void(const IterationLog& log, const MatX3d& V, const MatX3i& F)>;

// Deforms `templ` toward `guide` (both in any frame: each is normalised to the shared frame, and
// the result is mapped back to the guide's). Shows progress unless --quiet. Throws
// InvalidInputError on unusable meshes and SolverError when the Poisson system cannot be factored.
// With a non-empty `image` and a positive `sil` weight the deformed mesh is also rendered in the
// image's orthographic camera and compared with the mask (L1 on antialiased alpha).
DeformResult deform_to_guide(const TriMesh& templ, const TriMesh& guide, const DeformConfig& config,
                             const ImageFit& image = {},
                             const IterationCallback& on_iteration = {});

// The deformation schedule's Chamfer weight multiplier at iteration i (1 until cd_decay_start,
// then linear to cd_decay_final at the last iteration).
double chamfer_schedule(const DeformConfig& config, int iteration);

}  // namespace gg
