// The deformation stage: a template is deformed toward a coarse watertight guide by optimising one
// Jacobian per face (plus a global translation) through a Poisson solve, with Chamfer (both
// directions), multi-view render, Laplacian, triangle, Jacobian and opening losses. The template's
// vertices, UVs and faces keep their layout; only positions change.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gg/deform/deform_config.h"
#include "gg/mesh/tri_mesh.h"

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

// Deforms `templ` toward `guide` (both in any frame: each is normalised to the shared frame, and
// the result is mapped back to the guide's). Shows progress unless --quiet. Throws
// InvalidInputError on unusable meshes and SolverError when the Poisson system cannot be factored.
DeformResult deform_to_guide(const TriMesh& templ, const TriMesh& guide, const DeformConfig& config);

// The deformation schedule's Chamfer weight multiplier at iteration i (1 until cd_decay_start,
// then linear to cd_decay_final at the last iteration).
double chamfer_schedule(const DeformConfig& config, int iteration);

}  // namespace gg
