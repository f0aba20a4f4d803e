// The deformation stage: a template is deformed toward a coarse watertight guide by optimising one
// Jacobian per face (plus a global translation) through a Poisson solve, with Chamfer (both
// directions), multi-view render, Laplacian, triangle, Jacobian and opening losses. The template's
// vertices, UVs and faces keep their layout; only positions change.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gg/deform/deform_config.h"
#include "gg/deform/jacobian_deformer.h"
#include "gg/deform/objective.h"
#include "gg/mesh/relax_slivers.h"
#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"
#include "gg/render/image_camera.h"
#include "gg/render/mesh_renderer.h"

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
  // With the convergence stop on (DeformConfig::stop_window > 0): true when the run ended on its
  // test rather than at the upper bound, and the phase changes with the iteration they happened
  // after and why.
  bool converged = false;
  struct PhaseChange {
    int iteration = 0;
    std::string reason;
  };
  std::vector<PhaseChange> convergence;
  int rollbacks = 0;
  // Iterates averaged into the result (DeformConfig::average_iterations; 0: V is the last iterate).
  int averaged_iterations = 0;
  // True when the run stopped because non-finite values came back after every rollback: V is
  // then the best iterate, not a converged result, and commands refuse to publish it (exit 3).
  bool failed_numerically = false;
  // What was done to the template before factoring (welding, removed faces, ...).
  std::vector<std::string> preparation;
  std::string solver;        // factorisation used by the Poisson solve
  int num_components = 0;    // pieces of the (welded) template, one pinned vertex each
  int num_openings = 0;      // boundary loops of the welded template
  std::vector<double> opening_ratio;  // per opening, (area/perimeter^2) relative to the template
  // The clean-up of badly shaped triangles after the last iteration (DeformConfig::polish_min_angle;
  // moved_vertices 0 and both angles equal when it is off or found nothing to do).
  SliverRelaxResult polish;
  // The coarse first stage (DeformConfig::coarse_mesh_faces): faces of the remeshed copy (0 when
  // there was none), its iterations, stop reason and last iteration's terms, its seconds (remeshing
  // included), and why it was not used when it was due ("" otherwise). iterations_run, history and
  // stop_reason above are the template's own run.
  struct CoarseStage {
    int faces = 0;
    int iterations_run = 0;
    std::string stop_reason;
    double seconds = 0.0;
    std::map<std::string, double> final_terms;  // its last iteration's unweighted terms
    std::string skipped;
  };
  CoarseStage coarse_mesh;
  nlohmann::json timings;    // seconds per phase and per loss term
};

// Throws SolverError "the deformation failed numerically (<stop reason>)" when
// r.failed_numerically: what the commands do instead of writing a result that did not converge.
void require_numerical_success(const DeformResult& r);

// The input image for the silhouette term (`sil`): the garment mask (8-bit, > 127 inside, usually
// downscaled) and the map from the GUIDE's frame (x, y, 1) to that mask's pixels.
struct ImageFit {
  cv::Mat mask;
  PixelFromXy pixel_from_xy = PixelFromXy::Zero();
  bool empty() const { return mask.empty(); }
};

// Called after every accepted iteration with its log and the current positions of the welded working
// mesh in the shared frame (#W by 3) and its faces (#F by 3). For progress displays; it must not
// keep the references. With a coarse copy first (DeformConfig::coarse_mesh_faces) it sees the
// copy's iterations with the copy's mesh, then the template's, numbered on after the copy's.
using IterationCallback =
    std::function<void(const IterationLog& log, const MatX3d& V, const MatX3i& F)>;

// What caller-supplied terms are built from: the working template (welded, in the shared frame:
// V0 #V by 3, F #F by 3), the guide in the same frame (G, GF) and the run's config. The references
// are valid only during the call.
struct TermContext {
  const MatX3d& V0;
  const MatX3i& F;
  const MatX3d& G;
  const MatX3i& GF;
  const DeformConfig& config;
};
// Builds further LossTerms for one run (e.g. the image-embedding loss of gg/models, built on a
// model the deform module does not know).
using TermFactory = std::function<std::vector<std::unique_ptr<LossTerm>>(const TermContext&)>;

// Deforms `templ` toward `guide` (both in any frame: each is normalised to the shared frame, and
// the result is mapped back to the guide's). Shows progress unless --quiet. Throws
// InvalidInputError on unusable meshes and SolverError when the Poisson system cannot be factored.
// With a non-empty `image` and a positive `sil` weight the deformed mesh is also rendered in the
// image's orthographic camera and compared with the mask (L1 on antialiased alpha).
// extra_terms: called once after the built-in terms are made; its terms are added to the
// objective after them, their weights looked up by name in config.weights (a name without a
// weight there is inactive). A positive `embed` weight with no term reading it is refused
// (InvalidInputError): it needs an image-encoder model.
DeformResult deform_to_guide(const TriMesh& templ, const TriMesh& guide, const DeformConfig& config,
                             const ImageFit& image = {},
                             const IterationCallback& on_iteration = {},
                             const TermFactory& extra_terms = {});

// The silhouette target of the `sil` term in the shared frame: the image's camera and its mask
// (1 channel, values 0 or 1).
struct SilhouetteTarget {
  Camera camera;
  RenderImage mask;
};

// The objective deform_to_guide optimises, over the deformer's template (already prepared and in
// the shared frame) toward the guide G, GF (same frame). Terms, in evaluation order: chamfer
// (cd, cdrev), lap, triag, open (only with openings), repel, 2d (only with a positive weight; its
// bank of max(48, views) guide renders is drawn here from a stream seeded by config.seed), sil
// (only with a target), jac. Weights from config.weights, cd and cdrev scaled by
// chamfer_schedule, those in config.final_weights by final_weight_schedule, embed (a term the
// caller adds) active only every config.embed_every iterations. loops: the template's openings
// (closed boundary loops, ordered vertices).
DeformObjective make_deform_objective(const JacobianDeformer& deformer,
                                      const Eigen::Ref<const MatX3d>& G,
                                      const Eigen::Ref<const MatX3i>& GF, const DeformConfig& config,
                                      const std::vector<std::vector<int>>& loops,
                                      const SilhouetteTarget* silhouette = nullptr);

// The deformation schedule's Chamfer weight multiplier at iteration i (1 until cd_decay_start,
// then linear to cd_decay_final at the last iteration).
double chamfer_schedule(const DeformConfig& config, int iteration);
// The multiplier of weight `name` at iteration i: 1 until cd_decay_start, then linear to its
// factor in config.final_weights (1 when it has none) at the last iteration.
double final_weight_schedule(const DeformConfig& config, const std::string& name, int iteration);

}  // namespace gg
