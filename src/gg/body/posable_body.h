// One interface for every body `fit` and `simulate` accept: garmentgen's parametric body, an
// SMPL-family model (.npz) and a plain mesh. Each maps shape coefficients and joint rotations to
// rest-frame vertices in metres; a plain mesh has neither (it is placed rigidly and scaled only).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/body/skeleton.h"
#include "gg/mesh/tri_mesh.h"

namespace gg::body {

class PosableBody {
 public:
  virtual ~PosableBody() = default;
  virtual std::string kind() const = 0;  // "parametric", "smpl", "mesh"
  virtual const MatX3i& faces() const = 0;
  // Shape coefficients: names, starting values (the prior's centre) and prior scales.
  virtual std::vector<std::string> shape_names() const = 0;
  virtual Eigen::VectorXd shape_start() const = 0;
  virtual Eigen::VectorXd shape_scale() const = 0;
  virtual Eigen::VectorXd shape_min() const = 0;
  virtual Eigen::VectorXd shape_max() const = 0;
  // Joints (rotations are axis-angle per joint, local to the parent); empty for a plain mesh.
  virtual const Skeleton& skeleton() const = 0;
  // Joints worth optimising when fitting a garment (no fingers, feet or the root).
  virtual std::vector<int> fit_joints() const = 0;
  // #V by 3 vertices in metres for a shape vector and #J rotations.
  virtual MatX3d vertices(const Eigen::VectorXd& shape, const std::vector<Eigen::Vector3d>& pose) const = 0;
  // #J by 3 posed joint positions (metres, the frame of vertices()) for the same arguments; a
  // plain mesh has none (0 by 3, also the default for bodies that do not say).
  virtual MatX3d joints(const Eigen::VectorXd& /*shape*/, const std::vector<Eigen::Vector3d>& /*pose*/) const {
    return MatX3d(0, 3);
  }
};

// "default" (garmentgen's body, A-pose), FILE.npz (SMPL-family model) or any mesh file
// (.obj/.ply/.gltf/.glb; its unit by gg/mesh/units.h's rule unless `units` is given).
// Throws InvalidInputError / IoError naming the file.
std::unique_ptr<PosableBody> load_body(const std::string& spec, const std::string& units = "");

}  // namespace gg::body
