// Everything that controls a deformation run, with the defaults measured in docs/DEFORM.md. A
// config can be read from and written to JSON (`--config FILE`; the report holds the full config
// that was used), and single weights can be overridden (`--weight NAME=VALUE`).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace gg {

struct DeformConfig {
  int iterations = 1000;
  double learning_rate = 5e-3;  // Adam step on the Jacobians and the translation
  int mesh_samples = 8000;      // surface samples on the deformed mesh
  int guide_samples = 8000;     // surface samples on the guide, resampled every
  int guide_resample_every = 1; // ... this many iterations (0: drawn once, one KD-tree per run;
                                // -1: 1 when the template has more vertices than guide_samples, else 0)
  int mesh_resample_every = 1;  // mesh samples (face, barycentrics) redrawn every this many iterations
  std::uint64_t seed = 1;

  // Loss weights by name: cd (mesh -> guide Chamfer), cdrev (guide -> mesh Chamfer), lap
  // (Laplacian of the displacement), triag (edge lengths + small triangles), jac (||J - I||^2),
  // open (opening shape), repel (parts apart in the template kept apart), 2d (multi-view render
  // L1), sil (image silhouette), embed (image embedding), conf (conformal distortion of the
  // per-face Jacobians, see losses/conformal_loss.h).
  std::map<std::string, double> weights = {
      {"cd", 50.0}, {"cdrev", 50.0}, {"lap", 1.0},  {"triag", 1.0}, {"jac", 0.0},
      {"open", 1.0}, {"repel", 10.0}, {"2d", 2.0},  {"sil", 0.0},  {"embed", 0.0}, {"conf", 0.0}};

  // Schedule: the Chamfer weights stay constant until `cd_decay_start`, then decay linearly to
  // `cd_decay_final` times their value at the last iteration (the paper decays w_CD after 500).
  int cd_decay_start = 500;
  double cd_decay_final = 0.25;
  // ... and over the same iterations each weight named here (any but cd and cdrev) changes
  // linearly to this many times its value: {"sil": 2} doubles the silhouette weight.
  std::map<std::string, double> final_weights;

  // The image-embedding term (`embed`, gg/models) is evaluated only at iterations that are a
  // multiple of embed_every (1 = every iteration); in between it is inactive: no value, no gradient,
  // nothing reused from its last evaluation.
  int embed_every = 1;

  // The conformal term's rest shape: 0 keeps the template's; K > 0 re-linearises it around the
  // current shape every K iterations (losses/conformal_loss.h).
  int conf_rest_every = 0;
  // Convergence stop (gg/deform/convergence.h; stop_window 0 = off, every run is `iterations`
  // long). With it on, `iterations` is an upper bound; the Chamfer decay starts at cd_decay_start
  // or as soon as the run has converged at full Chamfer weight, whichever is first, and reaches
  // cd_decay_final after cd_decay_length iterations; the run ends when it has converged again at
  // the final weight. The report's stop_reason says which test ended it.
  int stop_window = 0;
  double stop_rel_change = 0.005;  // relative decrease of the mean total loss per window
  double stop_iou_change = 0.002;  // change of the mean silhouette IoU per window
  int stop_min_iterations = 100;   // iterations of each phase before its first test
  int cd_decay_length = 150;

  // Skip guide samples whose nearest mesh point lies on a face touching an opening's rim (they
  // belong to the guide's caps over neck, sleeves and hem).
  bool protect_openings = true;

  // 2D supervision: views per iteration and their resolution.
  int views = 4;
  int view_size = 256;
  // Coarse to fine (only with the convergence stop on, stop_window > 0; 0 = off): until the run
  // first converges at full Chamfer weight, the 2D views are rendered at this size instead of
  // view_size (from a second bank of guide renders from the same cameras).
  int coarse_view_size = 128;
  // ... and with this many views per iteration (0 = views), and this many Chamfer samples on the
  // mesh and on the guide (0 = mesh_samples and guide_samples).
  int coarse_views = 0;
  int coarse_samples = 0;

  // Coarse mesh first (only with the convergence stop on, stop_window > 0): a template with more
  // than twice this many faces is first deformed as a remeshed copy of about this many faces
  // (gg/geometry/coarsen.h), the whole way with this config; the template itself then starts from
  // that shape (gg/deform/coarse_start.h) at full Chamfer weight and runs at most fine_iterations
  // (or until it converges there), its Adam step growing linearly to fine_learning_rate over the
  // first 30. 0 = off: every template runs the whole schedule itself.
  int coarse_mesh_faces = 6000;
  int fine_iterations = 100;
  double fine_learning_rate = 0.015;

  // The result: 0 = the last iterate; N > 0 = the average of the iterates of the final phase (at
  // the final Chamfer weight once the decay is over; from a coarse copy's shape, once the step has
  // grown; without the convergence stop, from cd_decay_start), their mean over the first N and
  // then an exponential moving average with a time constant of N iterations.
  int average_iterations = 0;

  // After the last iteration, vertices of triangles whose smallest angle is below this many degrees
  // take small tangential moves (boundary vertices: along their boundary) where that raises the
  // angle around them (gg/mesh/relax_slivers.h); 0 = off.
  double polish_min_angle = 30.0;
  // ... or, where it is larger, below the template's own 1st-percentile smallest angle, but at most
  // this many degrees (0 or not above polish_min_angle = polish_min_angle only): a fine, regular
  // template is kept near its own triangle shapes.
  double polish_max_angle = 0.0;

  // Robustness: on a NaN/Inf the run returns to the best iterate and multiplies the step by
  // `rollback_lr_factor`, at most `max_rollbacks` times.
  double rollback_lr_factor = 0.5;
  int max_rollbacks = 8;

  double weight(const std::string& name) const;
};

// Names accepted by --weight and the "weights" object of a config file.
const std::vector<std::string>& deform_weight_names();

// JSON <-> config. Unknown keys or weight names throw InvalidInputError naming `source`.
DeformConfig deform_config_from_json(const nlohmann::json& j, const std::string& source,
                                     DeformConfig base = {});
nlohmann::json to_json(const DeformConfig& c);
// Reads a JSON config file; keys it does not set keep their values from `base`.
DeformConfig load_deform_config(const std::filesystem::path& path, DeformConfig base = {});

// Parses "name=value" and sets the weight; throws InvalidInputError on a bad name or value.
void set_weight(DeformConfig& c, const std::string& assignment);

}  // namespace gg
