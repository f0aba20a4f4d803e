// The cloth simulator: XPBD (extended position-based dynamics) with many small substeps, one
// constraint pass per substep. Stretch per edge with a hard strain limit, dihedral bending whose rest
// angles are measured on the input (or flat), gravity, air damping, a static body collider (signed
// distance grid, continuous along each substep's motion, thickness and friction), self-collision
// through a spatial hash, pins and an interactive grab. All quantities in SI units (m, kg, s).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"
#include "gg/sim/body_sdf.h"

namespace gg::sim {

struct ClothParams {
  double density = 0.15;  // kg/m^2, areal density (lumped onto the vertices by area)
  // XPBD compliance of the membrane, m/N: the inverse of the stretch stiffness k (N/m) in the
  // energy 1/2 k A_e ((l - l0) / l0)^2 per edge (A_e: a third of the areas of its faces).
  double stretch_compliance = 1e-4;
  // XPBD compliance of bending, 1/(N m): the inverse of the bending stiffness k_b (J) in the
  // discrete-shell energy 1/2 k_b 3 |e|^2 / (A_1 + A_2) (theta - theta0)^2 per interior edge.
  double bend_compliance = 2e5;
  double stretch_limit = 0.10;  // max relative edge strain enforced (hard constraint; < 0: none)
  bool flat_rest = false;       // bending rest angles flat instead of measured on the input
  double air_damping = 1.0;     // 1/s: velocities decay as exp(-air_damping t)
  Eigen::Vector3d gravity{0, -9.81, 0};  // m/s^2
  double thickness = 0.004;  // m, collision distance to the body
  double friction = 0.3;     // Coulomb coefficient against the body
  bool self_collision = true;
  // m, distance self-collision keeps between cloth vertices that are not neighbours in the rest
  // shape; <= 0: half the median rest edge length.
  double self_thickness = 0;
  int substeps = 20;  // per frame
  // XPBD stretch passes per substep (multipliers accumulated over the passes). One pass leaves a
  // hanging garment visibly stretched where it hangs from (error ~ chain length * g dt^2).
  int stretch_iterations = 8;
  // Rounds of (strain limit, body projection) after the collision pass of each substep, so the
  // limit also holds where the body pushes the cloth (a garment hanging on the shoulders).
  int limit_iterations = 5;
  // m, cell size of the body's signed-distance grid (trilinear; parts thinner than about a cell
  // are blurred).
  double sdf_cell = 0.008;
};

struct FrameStats {
  double mean_strain = 0, max_strain = 0;  // |l - l0| / l0 over the edges, at the frame's end
  int penetrating = 0;                     // vertices inside the body (signed distance < 0)
  double kinetic_energy = 0;               // J
  double ms = 0;                           // wall time of the frame
  int moving_vertices = 0;                 // moved > 0.3 mm this frame
};

class ClothSolver {
 public:
  // Garment in metres, welded (one vertex per position; UV seams must not split it).
  // V: #V by 3 positions (also the rest shape), F: #F by 3 triangles. Throws InvalidInputError
  // for empty or invalid meshes and impossible parameters.
  ClothSolver(const MatX3d& V, const MatX3i& F, const ClothParams& params);
  ~ClothSolver();
  ClothSolver(ClothSolver&&) noexcept;
  ClothSolver& operator=(ClothSolver&&) noexcept;

  void set_body(const MatX3d& V, const MatX3i& F);  // static collider, metres
  // A static collider given by its sampled signed distance (e.g. BodySdf::from_field of an
  // implicit body-sized proxy) instead of a mesh.
  void set_body_sdf(BodySdf sdf);
  // Collisions use the body eroded by `inset` metres (its signed distance plus inset: the surface
  // moved inward along the distance gradient, thin parts such as arms shrinking toward their
  // axes); 0 is the body itself. Statistics (measure, body_distance) still use the true body.
  void set_body_inset(double inset);
  // The inset moves linearly from its current value to `inset` over the substeps of the next
  // step(), so a shrinking inset grows the body smoothly under the cloth (the drape driver's
  // dressing phase).
  void set_body_inset_target(double inset);
  double body_inset() const;  // the current inset
  // Gravity from now on (m/s^2; the constructor takes params.gravity).
  void set_gravity(const Eigen::Vector3d& gravity);
  void set_pinned(const std::vector<int>& vertices);
  // Replaces the stretch rest lengths (m), one per edge of edges(), e.g. with a sewing pattern's
  // 2D edge lengths so that the cloth relaxes towards the pattern instead of its input shape
  // (bending rest angles, masses and self-collision distances stay those of the input). Throws
  // InvalidInputError for a wrong count or lengths that are not positive and finite.
  void set_rest_lengths(const Eigen::VectorXd& rest_length);
  const Eigen::MatrixX2i& edges() const;  // #E by 2 unique edges (vertex indices)
  void grab(int vertex, const Eigen::Vector3d& target);  // interactive drag: vertex follows target
  void release();
  FrameStats step(double frame_dt);  // one frame = params.substeps substeps
  const MatX3d& positions() const;
  int num_vertices() const;

  // Further access for drivers and tests.
  const MatX3d& velocities() const;
  const ClothParams& params() const;
  // Signed distance to the body (m; negative inside) at p; +infinity when no body is set.
  double body_distance(const Eigen::Vector3d& p) const;
  // Statistics of the current state (ms = 0, moving_vertices = 0).
  FrameStats measure() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gg::sim
