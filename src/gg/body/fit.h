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
  // pose only, the scale about the point the garment was placed at, so the placement found by
  // the Chamfer stages is kept).
  bool penetration_moves_rigid = false;
  // Weight (1/m^2, against the mean data residual^2) of the sleeve term: each sleeve opening's
  // centre (a lateral opening of a top or dress, see find_sleeves) and the point one opening
  // radius inside it along the opening's normal should lie on its arm's axis (shoulder, elbow,
  // wrist joints and the hand beyond), so the arms go into the sleeves along them instead of
  // leaving through the side seams or poking through a sleeve's top. Used from the `sleeves` stage (arm joints only, before
  // pose_shape) on; 0 turns it off. Needs a body with joints (not a plain mesh).
  double sleeve_weight = 1.0;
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
  std::string name;  // "initial", "rigid", "sleeves" (when the garment has sleeves), "pose_shape", "penetration"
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
  // The sleeve openings the arms were aligned with, and how far (m) each opening's centre is
  // from its arm's axis at the end.
  struct SleeveFit {
    std::string side;  // "left" (+x) or "right"
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double distance_before = 0, distance_after = 0;  // before the sleeves stage, at the end
  };
  std::vector<SleeveFit> sleeves;
};

// A sleeve opening of a garment and the arm that should go through it.
struct SleeveOpening {
  bool left = true;                                  // on the garment's +x side (the body's left)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // centroid of the opening's rim
  // Unit normal of the opening (its vector area's direction) pointing into the garment: the
  // sleeve's direction at its opening.
  Eigen::Vector3d inward = Eigen::Vector3d::UnitX();
  double radius = 0;                                 // sqrt(area / pi) of the opening (m)
  bool sleeve = true;                                // a sleeve (past the torso), not an armhole
  std::vector<int> rim;                              // its vertices
};

// The sleeve openings and armholes of a garment worn from the shoulders: boundary loops other
// than the highest (the neck) and the lowest (the hem), in the upper half of the garment, whose
// centre lies beyond the neck opening's half width and a tenth of the garment's width from its
// middle, and whose radius sqrt(area / pi) is at least min_radius (a collapsed slit takes no
// arm); at most one per side (the most lateral). Openings more than a quarter of the width out
// are sleeves, the others armholes. V: #V by 3 (m, Y up, facing +Z), F: #F by 3.
std::vector<SleeveOpening> find_sleeves(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                                        double min_radius = 0.03);

// Distance from p to a polyline through `points` (at least one point).
double distance_to_polyline(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& points,
                            Eigen::Vector3d* closest = nullptr);

// garment_V: #G by 3 garment vertices in metres (welded), garment_F its faces (its openings decide
// the initial placement; may be empty).
FitResult fit_body(const PosableBody& body, const Eigen::Ref<const MatX3d>& garment_V,
                   const Eigen::Ref<const MatX3i>& garment_F, const FitOptions& options = {});

FitMeasure measure_fit(const Eigen::Ref<const MatX3d>& body_V, const Eigen::Ref<const MatX3i>& body_F,
                       const Eigen::Ref<const MatX3d>& garment_V);

}  // namespace gg::body
