// Fitting a body to a garment, in three stages as in Garment3DGen: (1) a rigid transform and a
// uniform scale, (2) pose and shape, both by a robust Chamfer term from the garment to the body
// with a margin plus priors, (3) an interpenetration term that pushes the body out of the garment.
// The garment never moves; the body is returned in the garment's frame.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/body/posable_body.h"
#include "gg/mesh/tri_mesh.h"

namespace gg::body {

struct FitOptions {
  double margin = 0.006;        // gap (m) aimed at between the garment and the body
  double robust_scale = 0.03;   // Geman-McClure scale (m): garment parts farther off count less
  int rigid_iterations = 20;
  int pose_shape_iterations = 20;
  int penetration_iterations = 12;
  // Weight of sum |theta_j|^2 (rad^2) against the mean residual^2 (m^2), times each joint's
  // prior_weight; the rotations also stay within joint_limit(name) (gg/body/joint_limits.h).
  double pose_prior = 5e-5;
  bool joint_limits = true;  // false: no bounds, every joint's prior weight 1 (for comparison)
  double shape_prior = 1e-5;    // weight of sum ((x - x0) / scale)^2
  // Weight of log(scale)^2. A loose garment (a dress, an A-line skirt) says little about the
  // wearer's size; without a firm prior the fit shrinks the body into the garment.
  double scale_prior = 2e-3;
  // The scaled body's height (m) is kept within these bounds (plausible adults).
  double min_height = 1.50, max_height = 2.00;
  double penetration_weight = 30.0;
  // Whether the interpenetration stage may also move and turn the body (false: scale, shape and
  // pose only, so the placement found by the Chamfer stages is kept).
  bool penetration_moves_rigid = false;
  bool fit_pose = true;
  bool fit_shape = true;
  // Called once per iteration: stage name, iteration (1-based), iterations of the stage, energy.
  std::function<void(const std::string&, int, int, double)> progress;
};

// How close a garment is to a body: distances from each garment vertex to the body surface
// (point-to-plane at its nearest body vertex, positive outside), and the vertices inside.
struct FitMeasure {
  double mean_distance = 0, median_distance = 0, p90_distance = 0;  // of |signed distance|
  int penetrating = 0;            // garment vertices inside the body
  double penetrating_fraction = 0;
};

struct FitStage {
  std::string name;  // "initial", "rigid", "pose_shape", "penetration"
  FitMeasure before, after;
  double energy_before = 0, energy_after = 0;
  int iterations = 0;
  double seconds = 0;
};

struct FitResult {
  MatX3d V;                  // #V by 3 body vertices in the garment's frame (metres)
  MatX3i F;                  // #F by 3
  double scale = 1;          // body = scale * R * body(shape, pose) + t
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::VectorXd shape;                 // shape coefficients (PosableBody::shape_names order)
  std::vector<Eigen::Vector3d> pose;     // #J axis-angle rotations
  std::vector<FitStage> stages;
  // Where the garment was placed first: "shoulders" (its highest opening is much narrower than
  // the garment below it: tops, dresses), "waist" (skirts, trousers) or, for closed meshes,
  // "best of shoulders and waist".
  std::string placement;
};

// garment_V: #G by 3 garment vertices in metres (welded), garment_F its faces (its openings decide
// the initial placement; may be empty).
FitResult fit_body(const PosableBody& body, const Eigen::Ref<const MatX3d>& garment_V,
                   const Eigen::Ref<const MatX3i>& garment_F, const FitOptions& options = {});

FitMeasure measure_fit(const Eigen::Ref<const MatX3d>& body_V, const Eigen::Ref<const MatX3i>& body_F,
                       const Eigen::Ref<const MatX3d>& garment_V);

}  // namespace gg::body
