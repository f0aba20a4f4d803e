#include "gg/deform/deform.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/parallel.h"
#include "gg/core/rng.h"
#include "gg/deform/adam.h"
#include "gg/deform/coarse_start.h"
#include "gg/deform/convergence.h"
#include "gg/geometry/align.h"
#include "gg/geometry/coarsen.h"
#include "gg/deform/jacobian_deformer.h"
#include "gg/deform/losses/chamfer_loss.h"
#include "gg/deform/losses/chamfer_term.h"
#include "gg/deform/losses/conformal_loss.h"
#include "gg/deform/losses/jacobian_identity_loss.h"
#include "gg/deform/losses/laplacian_loss.h"
#include "gg/deform/losses/opening_loss.h"
#include "gg/deform/losses/render_terms.h"
#include "gg/deform/losses/repulsion_loss.h"
#include "gg/deform/losses/triangle_loss.h"
#include "gg/geometry/sample_surface.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"
#include "gg/mesh/clean.h"
#include "gg/render/image_camera.h"
#include "gg/render/render_loss_2d.h"

namespace gg {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kDivergedCoordinate = 1e6;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Accumulates wall time per named phase.
struct Timer {
  std::map<std::string, double> seconds;
  template <typename Fn>
  auto time(const std::string& name, Fn&& fn) {
    const auto t0 = Clock::now();
    if constexpr (std::is_void_v<decltype(fn())>) {
      fn();
      seconds[name] += seconds_since(t0);
    } else {
      auto r = fn();
      seconds[name] += seconds_since(t0);
      return r;
    }
  }
};

// The template as the solver sees it: positions welded (exports split vertices at UV seams, which
// would tear the garment apart), degenerate faces removed.
struct WorkingMesh {
  MatX3d V;
  MatX3i F;
  Eigen::VectorXi map;  // input vertex -> working vertex
  std::vector<std::string> actions;
};

WorkingMesh prepare_template(const TriMesh& templ) {
  CleanOptions options;
  options.merge_tol = 1e-7;             // of the bounding-box diagonal: seams split by exporters
  options.remove_unreferenced = false;  // stray vertices stay; the solver pins them at V0 + t
  CleanResult clean = clean_mesh(templ, options);
  WorkingMesh w;
  w.V = std::move(clean.mesh.V);
  w.F = std::move(clean.mesh.F);
  w.map = std::move(clean.vertex_map);
  if (clean.merged_vertices > 0) {
    w.actions.push_back(
        fmt::format("welded {} vertices split at seams or duplicated", clean.merged_vertices));
  }
  if (clean.removed_degenerate_faces > 0) {
    w.actions.push_back(fmt::format("ignored {} degenerate faces in the solve (they stay in the output)",
                                    clean.removed_degenerate_faces));
  }
  if (w.F.rows() == 0) throw InvalidInputError("template: every face is degenerate");
  return w;
}

std::string format_status(const IterationLog& log) {
  std::string s = fmt::format("loss {:.4g}", log.total);
  for (const auto& [name, value] : log.terms) {
    if (name == "scale" || name == "skipped") continue;
    s += fmt::format(" {} {:.3g}", name, value);
  }
  return s;
}

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

// The polish relaxes triangles below polish_min_angle, or below the template's own 1st-percentile
// smallest angle where that is larger, up to polish_max_angle.
double polish_threshold(const DeformConfig& cfg, const MatX3d& V0, const MatX3i& F) {
  if (!(cfg.polish_max_angle > cfg.polish_min_angle) || F.rows() == 0) return cfg.polish_min_angle;
  return std::clamp(summarize(triangle_min_angles(V0, F)).p01, cfg.polish_min_angle,
                    cfg.polish_max_angle);
}

// How far iteration i is through the fixed-length run's weight change: 0 until cd_decay_start,
// then linear to 1 at the last iteration.
double schedule_progress(const DeformConfig& c, int i) {
  if (i < c.cd_decay_start || c.iterations <= c.cd_decay_start + 1) return 0.0;
  return std::clamp(double(i - c.cd_decay_start) / double(c.iterations - 1 - c.cd_decay_start), 0.0,
                    1.0);
}
}  // namespace

double chamfer_schedule(const DeformConfig& c, int i) {
  return 1.0 + (c.cd_decay_final - 1.0) * schedule_progress(c, i);
}

double final_weight_schedule(const DeformConfig& c, const std::string& name, int i) {
  const auto f = c.final_weights.find(name);
  return f == c.final_weights.end() ? 1.0 : 1.0 + (f->second - 1.0) * schedule_progress(c, i);
}

DeformObjective make_deform_objective(const JacobianDeformer& deformer,
                                      const Eigen::Ref<const MatX3d>& G,
                                      const Eigen::Ref<const MatX3i>& GF, const DeformConfig& cfg,
                                      const std::vector<std::vector<int>>& loops,
                                      const SilhouetteTarget* silhouette) {
  LossWeights weights(cfg.weights);
  for (const char* name : {"cd", "cdrev"}) {
    weights.set_schedule(name, [cfg](int it) { return chamfer_schedule(cfg, it); });
  }
  for (const auto& [name, factor] : cfg.final_weights)
    weights.set_schedule(name,
                         [cfg, name](int it) { return final_weight_schedule(cfg, name, it); });
  if (cfg.embed_every > 1) {
    const int every = cfg.embed_every;
    weights.set_schedule("embed", [every](int it) { return it % every == 0 ? 1.0 : 0.0; });
  }
  DeformObjective objective(deformer, std::move(weights));
  const MatX3d& V0 = deformer.template_vertices();
  const MatX3i& F = deformer.faces();

  std::vector<bool> protected_faces;
  if (cfg.protect_openings && !loops.empty()) {
    protected_faces = rim_faces(int(V0.rows()), F, loops, 2);
  }
  // -1: a fixed set of guide samples holds a template with more vertices than samples to a worse
  // fit (43K-face T-shirt IoU 0.957 against 0.971 with fresh ones, docs/PERFORMANCE.md).
  const int guide_resample_every =
      cfg.guide_resample_every >= 0 ? cfg.guide_resample_every : (V0.rows() > cfg.guide_samples ? 1 : 0);
  // Coarse sample counts only where there is a coarse phase (the convergence stop ends it).
  const int coarse_samples = cfg.stop_window > 0 ? cfg.coarse_samples : 0;
  objective.add(std::make_unique<ChamferTerm>(
      G, GF, F,
      ChamferTermOptions{cfg.mesh_samples, cfg.guide_samples, guide_resample_every, cfg.mesh_resample_every,
                         std::min(coarse_samples, cfg.mesh_samples), std::min(coarse_samples, cfg.guide_samples)},
      std::move(protected_faces)));
  objective.add(std::make_unique<LaplacianLoss>(V0, F));
  objective.add(std::make_unique<TriangleLoss>(V0, F));
  if (!loops.empty()) objective.add(std::make_unique<OpeningLoss>(V0, loops));
  objective.add(std::make_unique<RepulsionLoss>(V0, F));

  RenderLossOptions ropts;
  ropts.views = cfg.views;
  ropts.size = cfg.view_size;
  if (cfg.weight("2d") > 0.0) {
    // 2D supervision: a bank of guide renders from random cameras, K of them drawn per iteration.
    const auto t0 = Clock::now();
    std::vector<TargetView> bank;
    Rng cam_rng(cfg.seed ^ 0x9e3779b97f4a7c15ull);
    RenderLossOptions bank_opts = ropts;
    bank_opts.views = std::max(48, cfg.views);
    const std::vector<Camera> cams = RenderLoss2D(GF, bank_opts).sample_views(cam_rng);
    std::vector<TargetView> coarse_bank;
    const bool coarse = cfg.coarse_view_size > 0 && cfg.stop_window > 0;
    bank.resize(cams.size());
    if (coarse) coarse_bank.resize(cams.size());
    // One edge topology of the guide for every view; the views are independent, so groups of
    // them render in parallel, each group with its own renderer (copies share the topology).
    const MeshRenderer guide_renderer(GF);
    const std::size_t groups = std::min<std::size_t>(cams.size(), std::size_t(std::max(1, num_threads())));
    parallel_for(groups, [&](std::size_t gb, std::size_t ge) {
      for (std::size_t g = gb; g < ge; ++g) {
        MeshRenderer r = guide_renderer;
        for (std::size_t i = g; i < cams.size(); i += groups) {
          bank[i] = r.render(G, cams[i], ropts.render);
          if (!coarse) continue;
          Camera small = cams[i];
          small.width = small.height = cfg.coarse_view_size;
          coarse_bank[i] = r.render(G, small, ropts.render);
        }
      }
    }, 1);
    auto term = std::make_unique<MultiViewRenderTerm>(F, ropts, std::move(bank), std::move(coarse_bank));
    if (coarse) term->set_coarse_views(cfg.coarse_views);
    objective.add(std::move(term));
    objective.add_seconds("guide_views", seconds_since(t0));
  }
  if (silhouette) {
    objective.add(std::make_unique<SilhouetteTerm>(F, ropts, silhouette->camera, silhouette->mask));
  }
  objective.add(std::make_unique<JacobianIdentityLoss>(deformer.areas()));
  objective.add(std::make_unique<ConformalLoss>(V0, F, deformer.areas(), cfg.conf_rest_every));
  return objective;
}

namespace {

DeformResult run_deformation(const TriMesh& templ, const TriMesh& guide, const DeformConfig& cfg,
                             const ImageFit& image, const IterationCallback& on_iteration,
                             const TermFactory& extra_terms, const char* label) {
  validate(templ, "template");
  validate(guide, "guide");
  Timer timer;
  const auto t_start = Clock::now();
  DeformResult result;

  // --- preparation -------------------------------------------------------------------------
  WorkingMesh work = timer.time("prepare_template", [&] { return prepare_template(templ); });
  result.preparation = work.actions;
  // Frames from referenced vertices only, so stray unreferenced points do not move the box.
  auto referenced_box = [](const MatX3d& V, const MatX3i& F) {
    std::vector<bool> used(V.rows(), false);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) used[F(f, k)] = true;
    MatX3d U(std::count(used.begin(), used.end(), true), 3);
    Eigen::Index n = 0;
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      if (used[v]) U.row(n++) = V.row(v);
    return unit_box_frame(U);
  };
  const Similarity tframe = referenced_box(work.V, work.F);
  const Similarity gframe = referenced_box(guide.V, guide.F);
  const MatX3d V0 = tframe.to_frame(work.V);
  const MatX3d G = gframe.to_frame(guide.V);
  const MatX3i& F = work.F;

  const JacobianDeformer deformer =
      timer.time("factor", [&] { return JacobianDeformer(V0, F); });
  result.solver = deformer.solver_name();
  result.num_components = deformer.num_components();
  if (result.num_components > 1) {
    result.preparation.push_back(fmt::format(
        "template has {} pieces; one vertex pinned per piece", result.num_components));
  }

  std::vector<std::vector<int>> loops;
  for (const BoundaryLoop& loop : boundary_loops(V0, F)) {
    if (loop.closed && loop.vertices.size() >= 3 && loop.area > 0.0) loops.push_back(loop.vertices);
  }
  result.num_openings = int(loops.size());

  const OpeningLoss opening(V0, loops);  // for the report's opening ratios

  // Silhouette against the input mask, in the image's camera expressed in the normalised frame:
  // x_guide = x_frame / scale + centre, so pixel = A (x_guide, y_guide, 1) = A' (x_frame, y_frame, 1).
  const bool use_sil = cfg.weight("sil") > 0.0 && !image.empty();
  SilhouetteTarget sil;
  if (use_sil) {
    Eigen::Matrix3d to_guide = Eigen::Matrix3d::Identity();
    to_guide(0, 0) = to_guide(1, 1) = 1.0 / gframe.scale;
    to_guide(0, 2) = gframe.centre.x();
    to_guide(1, 2) = gframe.centre.y();
    const PixelFromXy A = image.pixel_from_xy * to_guide;
    sil.camera = image_camera(A, image.mask.cols, image.mask.rows);
    sil.mask.width = image.mask.cols;
    sil.mask.height = image.mask.rows;
    sil.mask.channels = 1;
    sil.mask.data.resize(std::size_t(image.mask.total()));
    for (int y = 0; y < image.mask.rows; ++y)
      for (int x = 0; x < image.mask.cols; ++x)
        sil.mask.data[std::size_t(y) * image.mask.cols + x] = image.mask.at<unsigned char>(y, x) > 127 ? 1.0 : 0.0;
  }
  // Coarse mesh first: a coarser copy of the template is deformed the whole way; this run starts
  // from its shape (coarse_start.h) at full Chamfer weight and full-size views and samples, with a
  // step growing to fine_learning_rate, and ends when it converges there or after fine_iterations.
  const bool stop_on_convergence = cfg.stop_window > 0;
  const Eigen::Index nF = deformer.num_faces();
  Eigen::MatrixXd P(3 * nF + 1, 3);  // stacked Jacobians and the translation row
  P.topRows(3 * nF) = deformer.identity_jacobians();
  P.row(3 * nF).setZero();
  bool from_coarse = false;
  if (cfg.coarse_mesh_faces > 0 && stop_on_convergence && nF > 2 * Eigen::Index(cfg.coarse_mesh_faces)) {
    const auto t0 = Clock::now();
    const std::optional<TriMesh> coarse = coarsen(V0, F, cfg.coarse_mesh_faces);
    timer.seconds["coarsen"] = seconds_since(t0);
    if (!coarse) {
      result.coarse_mesh.skipped = "the template is not a manifold surface that can be remeshed";
    } else {
      TriMesh coarse_templ;
      coarse_templ.V = tframe.from_frame(coarse->V);
      coarse_templ.F = coarse->F;
      DeformConfig coarse_cfg = cfg;
      coarse_cfg.coarse_mesh_faces = 0;
      coarse_cfg.polish_min_angle = 0.0;
      // Progress callers see the copy's iterations (with its own mesh), then the template's
      // numbered on after them.
      const DeformResult cr =
          run_deformation(coarse_templ, guide, coarse_cfg, image, on_iteration, extra_terms, "deform (coarse)");
      result.coarse_mesh.faces = int(coarse->F.rows());
      result.coarse_mesh.iterations_run = cr.iterations_run;
      result.coarse_mesh.stop_reason = cr.stop_reason;
      if (!cr.history.empty()) result.coarse_mesh.final_terms = cr.history.back().terms;
      if (cr.failed_numerically) {
        result.coarse_mesh.skipped = "its deformation failed numerically (" + cr.stop_reason + ")";
      } else {
        const MatX3d X = carry_through_coarse(V0, F, coarse->V, coarse->F, gframe.to_frame(cr.V));
        P.topRows(3 * nF) = face_jacobians(V0, X, F);
        // The translation that puts the solved shape, on average, where the coarse mesh carried
        // the template's vertices.
        P.row(3 * nF) = (X - deformer.solve(P.topRows(3 * nF), Eigen::RowVector3d::Zero())).colwise().mean();
        from_coarse = true;
        result.convergence.push_back({0, fmt::format("started from the shape of a {}-face copy after its {} iterations",
                                                     result.coarse_mesh.faces, cr.iterations_run)});
      }
    }
    result.coarse_mesh.seconds = seconds_since(t0);
    if (!result.coarse_mesh.skipped.empty()) warn("deform: no coarse mesh first: {}", result.coarse_mesh.skipped);
  }
  // From a coarse shape there is no coarse phase: full-size views and samples from the start.
  DeformConfig objective_cfg = cfg;
  if (from_coarse) objective_cfg.coarse_view_size = objective_cfg.coarse_samples = objective_cfg.coarse_views = 0;
  DeformObjective objective =
      make_deform_objective(deformer, G, guide.F, objective_cfg, loops, use_sil ? &sil : nullptr);
  if (extra_terms) {
    const auto t0 = Clock::now();
    for (auto& term : extra_terms(TermContext{V0, F, G, guide.F, cfg})) objective.add(std::move(term));
    objective.add_seconds("extra_terms_setup", seconds_since(t0));
  }
  if (cfg.weight("embed") > 0.0) {
    bool read = false;
    for (const auto& term : objective.terms())
      for (const std::string& w : term->weight_names()) read = read || w == "embed";
    if (!read)
      throw InvalidInputError(fmt::format(
          "weight 'embed' is {} but no image-encoder model was given (--embed-model FILE.pt); leave it at 0",
          cfg.weight("embed")));
  }
  Rng rng(cfg.seed);

  // Convergence stop: phase 0 at full Chamfer weight, phase 1 the decay, phase 2 at the final
  // weight. The decay starts at cd_decay_start or when phase 0 converges, whichever is first.
  // From a coarse shape the run ends where phase 0 would.
  ConvergenceMonitor monitor({.window = cfg.stop_window,
                              .rel_change = cfg.stop_rel_change,
                              .iou_change = cfg.stop_iou_change,
                              .min_iterations = cfg.stop_min_iterations});
  auto decay_start = std::make_shared<int>(-1);
  MultiViewRenderTerm* render_term = nullptr;  // coarse views and samples until phase 0 ends
  ChamferTerm* chamfer_term = nullptr;
  for (const auto& term : objective.terms()) {
    if (auto* r = dynamic_cast<MultiViewRenderTerm*>(term.get())) render_term = r;
    if (auto* c = dynamic_cast<ChamferTerm*>(term.get())) chamfer_term = c;
  }
  if (stop_on_convergence) {
    // How far the run is through the weight change that starts with phase 1 (0 before, 1 after).
    const int length = cfg.cd_decay_length;
    auto progress = [decay_start, length](int it) {
      if (*decay_start < 0 || it < *decay_start) return 0.0;
      if (length <= 0) return 1.0;
      return std::clamp(double(it - *decay_start) / double(length), 0.0, 1.0);
    };
    std::map<std::string, double> finals = cfg.final_weights;
    if (from_coarse) {
      // From a coarse shape the weights are constant: full Chamfer weight (starting at
      // cd_decay_final drifted from the guide) and the copy's final factors for the others, so the
      // template keeps the copy's fit to the mask; the Laplacian weight is also scaled by the ratio
      // of face counts (about the squared ratio of mean edge lengths), so a smooth displacement
      // costs what it cost on the copy: at the copy's weight the term pulled at the kinks the carry
      // leaves along the copy's edges, against the fit.
      finals["cd"] = finals["cdrev"] = 1.0;
      finals.try_emplace("lap", 1.0).first->second *= double(result.coarse_mesh.faces) / double(nF);
      for (const auto& [name, f] : finals) {
        const double factor = f;
        objective.weights().set_schedule(name, [factor](int) { return factor; });
      }
    } else {
      finals["cd"] = finals["cdrev"] = cfg.cd_decay_final;
      for (const auto& [name, f] : finals) {
        const double factor = f;
        objective.weights().set_schedule(
            name, [progress, factor](int it) { return 1.0 + (factor - 1.0) * progress(it); });
      }
    }
  }

  // --- optimisation ------------------------------------------------------------------------
  const int iteration_bound = from_coarse ? std::min(cfg.iterations, cfg.fine_iterations) : cfg.iterations;
  Eigen::MatrixXd best_P = P;
  double best_total = std::numeric_limits<double>::infinity();
  double base_lr = from_coarse ? cfg.fine_learning_rate : cfg.learning_rate;
  Adam adam(P.rows(), P.cols(), {.lr = base_lr});
  // Adam's first steps have about the full step size in every coordinate: from a coarse shape
  // that would undo much of the fit, so the step grows linearly over this many iterations.
  constexpr int kWarmupFromCoarse = 30;
  const int warmup = from_coarse ? kWarmupFromCoarse : 0;

  // The result is the running average of the iterates over the final phase (average_iterations):
  // their mean while fewer than that many, then an exponential moving average with that time
  // constant. It smooths out the step-to-step noise of the randomly drawn views and samples.
  Eigen::MatrixXd mean_P;
  int averaged = 0;
  auto in_final_phase = [&](int it) {
    if (from_coarse) return it >= warmup;
    if (!stop_on_convergence) return it >= cfg.cd_decay_start;
    return *decay_start >= 0 && it >= *decay_start + cfg.cd_decay_length;
  };

  Progress progress(label, iteration_bound);
  MatX3d V = V0;
  result.stop_reason = fmt::format("completed {} iterations", iteration_bound);
  // On non-finite positions, losses or gradients: back to the best iterate with a smaller step.
  // Returns false when the rollbacks are used up (the run stops).
  auto roll_back = [&](int it) {
    if (result.rollbacks >= cfg.max_rollbacks) {
      result.stop_reason = fmt::format("stopped at iteration {}: non-finite values after {} rollbacks",
                                       it, result.rollbacks);
      result.failed_numerically = true;
      P = best_P;
      return false;
    }
    ++result.rollbacks;
    P = best_P;
    averaged = 0;
    adam.reset();
    base_lr *= cfg.rollback_lr_factor;
    adam.set_lr(base_lr);
    warn("deform: non-finite values at iteration {}; back to the best iterate, step {:.3g}", it,
         base_lr);
    return true;
  };
  for (int it = 0; it < iteration_bound; ++it) {
    IterationLog log;
    log.iteration = it;
    if (warmup > 0) adam.set_lr(base_lr * std::min(1.0, double(it + 1) / double(warmup)));
    log.learning_rate = adam.lr();
    V = timer.time("solve", [&] { return deformer.solve(P.topRows(3 * nF), P.row(3 * nF)); });
    // In the shared frame the garment spans about 2 units; far beyond that the run has diverged
    // even while the numbers are still finite (areas and squared distances would overflow).
    if (!V.allFinite() || V.cwiseAbs().maxCoeff() > kDivergedCoordinate) {
      if (!roll_back(it)) break;
      continue;
    }
    Eigen::MatrixXd grad_P;
    LossLog terms;
    const double total = objective.value_and_gradient(P, V, it, rng, &grad_P, terms);
    log.terms = std::move(terms);
    log.total = total;

    if (!std::isfinite(total) || !finite(grad_P)) {
      if (!roll_back(it)) break;
      continue;
    }
    if (total < best_total) {
      best_total = total;
      best_P = P;
    }
    result.history.push_back(log);
    result.iterations_run = it + 1;
    if (cfg.average_iterations > 0 && in_final_phase(it)) {
      if (averaged++ == 0)
        mean_P = P;
      else
        mean_P += (P - mean_P) / double(std::min(averaged, cfg.average_iterations));
    }
    timer.time("adam", [&] { adam.step(P, grad_P); });
    progress.update(it + 1, format_status(log));
    if (on_iteration && from_coarse) {
      IterationLog numbered = log;
      numbered.iteration += result.coarse_mesh.iterations_run;
      on_iteration(numbered, V, F);
    } else if (on_iteration) {
      on_iteration(log, V, F);
    }

    if (stop_on_convergence) {
      const auto iou_it = log.terms.find("sil_iou");
      const double iou = iou_it == log.terms.end() ? std::numeric_limits<double>::quiet_NaN() : iou_it->second;
      const bool decaying = *decay_start >= 0;
      const bool decayed = decaying && it + 1 >= *decay_start + cfg.cd_decay_length;
      if (!decaying) {
        if (from_coarse && monitor.add(total, iou)) {
          result.convergence.push_back({it + 1, "converged at full Chamfer weight: " + monitor.describe()});
          result.converged = true;
          result.stop_reason = fmt::format("converged at iteration {} of at most {} ({})", it + 1,
                                           iteration_bound, monitor.describe());
          break;
        }
        if (!from_coarse && (monitor.add(total, iou) || it + 1 >= cfg.cd_decay_start)) {
          result.convergence.push_back(
              {it + 1, monitor.converged() ? "converged at full Chamfer weight: " + monitor.describe()
                                           : "reached cd_decay_start"});
          *decay_start = it + 1;
          monitor.restart();
          if (render_term) render_term->use_coarse(false);
          if (chamfer_term) chamfer_term->use_coarse(false);
        }
      } else if (decayed) {
        if (monitor.add(total, iou)) {
          result.convergence.push_back({it + 1, "converged at the final Chamfer weight: " + monitor.describe()});
          result.converged = true;
          result.stop_reason = fmt::format("converged at iteration {} of at most {} ({})", it + 1,
                                           iteration_bound, monitor.describe());
          break;
        }
      }
    }
  }
  if (from_coarse && !result.converged && !result.failed_numerically && result.iterations_run == iteration_bound) {
    result.stop_reason = fmt::format("completed {} iterations from the {}-face copy's shape (fine_iterations)",
                                     iteration_bound, result.coarse_mesh.faces);
  } else if (stop_on_convergence && !result.converged && !result.failed_numerically &&
      result.iterations_run == iteration_bound) {
    result.stop_reason = fmt::format("completed {} iterations (the upper bound) before converging", iteration_bound);
  }
  if (averaged > 0) {
    P = mean_P;
    result.averaged_iterations = averaged;
  }
  V = deformer.solve(P.topRows(3 * nF), P.row(3 * nF));
  if (!V.allFinite() || V.cwiseAbs().maxCoeff() > kDivergedCoordinate) {
    V = deformer.solve(best_P.topRows(3 * nF), best_P.row(3 * nF));
    result.stop_reason += "; final iterate was not finite, best iterate returned";
    result.failed_numerically = true;
  }
  progress.finish(result.history.empty() ? result.stop_reason : format_status(result.history.back()));
  if (cfg.polish_min_angle > 0.0 && !result.failed_numerically) {
    const double threshold = polish_threshold(cfg, V0, F);
    result.polish = timer.time("polish", [&] {
      return relax_slivers(
          V, F, {.min_angle_deg = threshold, .keep_above_deg = std::max(40.0, threshold)});
    });
  } else {
    result.polish.min_angle_before = result.polish.min_angle_after = triangle_min_angles(V, F).minCoeff();
  }

  // --- back to the template's layout and the guide's frame ---------------------------------
  const Eigen::VectorXd ratios = opening.relative_ratios(V);
  result.opening_ratio.assign(ratios.data(), ratios.data() + ratios.size());
  const MatX3d Vg = gframe.from_frame(V);
  result.V.resize(templ.V.rows(), 3);
  for (Eigen::Index v = 0; v < templ.V.rows(); ++v) result.V.row(v) = Vg.row(work.map(v));

  nlohmann::json t;
  for (const auto& [name, s] : timer.seconds) t[name] = s;
  for (const auto& [name, s] : objective.seconds()) t[name] = s;
  t["total"] = seconds_since(t_start);
  result.timings = t;
  return result;
}

}  // namespace

DeformResult deform_to_guide(const TriMesh& templ, const TriMesh& guide, const DeformConfig& cfg,
                             const ImageFit& image, const IterationCallback& on_iteration,
                             const TermFactory& extra_terms) {
  return run_deformation(templ, guide, cfg, image, on_iteration, extra_terms, "deform");
}

void require_numerical_success(const DeformResult& r) {
  if (r.failed_numerically) throw SolverError(fmt::format("the deformation failed numerically ({})", r.stop_reason));
}

}  // namespace gg
