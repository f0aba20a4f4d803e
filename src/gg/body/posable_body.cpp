#include "gg/body/posable_body.h"

#include <algorithm>

#include <fmt/core.h>

#include "gg/body/body_shape.h"
#include "gg/body/lbs.h"
#include "gg/body/parametric_body.h"
#include "gg/body/smpl_model.h"
#include "gg/core/errors.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/units.h"
#include "gg/mesh/weld.h"

namespace gg::body {
namespace {

class ParametricPosable : public PosableBody {
 public:
  explicit ParametricPosable(ParametricBody b) : b_(std::move(b)) {
    // Height duplicates the fit's global scale; it stays fixed and the scale absorbs it.
    for (size_t i = 0; i < shape_parameters().size(); ++i) {
      if (shape_parameters()[i].name != "height") free_.push_back(static_cast<int>(i));
    }
  }
  std::string kind() const override { return "parametric"; }
  const MatX3i& faces() const override { return b_.mesh.F; }
  std::vector<std::string> shape_names() const override {
    std::vector<std::string> n;
    for (int i : free_) n.push_back(shape_parameters()[static_cast<size_t>(i)].name);
    return n;
  }
  Eigen::VectorXd shape_start() const override {
    const auto x = shape_to_vector(b_.shape);
    Eigen::VectorXd v(static_cast<Eigen::Index>(free_.size()));
    for (size_t k = 0; k < free_.size(); ++k) v[static_cast<Eigen::Index>(k)] = x[static_cast<size_t>(free_[k])];
    return v;
  }
  Eigen::VectorXd shape_scale() const override {
    Eigen::VectorXd v(static_cast<Eigen::Index>(free_.size()));
    for (size_t k = 0; k < free_.size(); ++k) {
      const auto& p = shape_parameters()[static_cast<size_t>(free_[k])];
      v[static_cast<Eigen::Index>(k)] = 0.25 * (p.max - p.min);
    }
    return v;
  }
  Eigen::VectorXd shape_min() const override { return bound(true); }
  Eigen::VectorXd shape_max() const override { return bound(false); }
  const Skeleton& skeleton() const override { return b_.skeleton; }
  std::vector<int> fit_joints() const override {
    std::vector<int> j;
    for (const char* n : {"spine", "chest", "neck", "left_clavicle", "left_shoulder", "left_elbow",
                          "right_clavicle", "right_shoulder", "right_elbow", "left_hip", "left_knee",
                          "right_hip", "right_knee"}) {
      j.push_back(b_.skeleton.find(n));
    }
    return j;
  }
  MatX3d vertices(const Eigen::VectorXd& shape, const std::vector<Eigen::Vector3d>& pose) const override {
    auto x = shape_to_vector(b_.shape);
    for (size_t k = 0; k < free_.size(); ++k) x[static_cast<size_t>(free_[k])] = shape[static_cast<Eigen::Index>(k)];
    MatX3d V, J;
    reshape(b_, shape_from_vector(x), V, J);
    return pose_vertices(V, J, b_.skeleton.parents, b_.W, pose);
  }
  MatX3d joints(const Eigen::VectorXd& shape, const std::vector<Eigen::Vector3d>& pose) const override {
    auto x = shape_to_vector(b_.shape);
    for (size_t k = 0; k < free_.size(); ++k) x[static_cast<size_t>(free_[k])] = shape[static_cast<Eigen::Index>(k)];
    // The joints depend on the shape's skeleton only (no surface is placed).
    const BodyImplicit target(shape_from_vector(x), b_.calibration);
    std::vector<Eigen::Matrix3d> R;
    R.reserve(pose.size());
    for (const auto& r : pose) R.push_back(rodrigues(r));
    return posed_joints(forward_kinematics(target.skeleton().J, b_.skeleton.parents, R));
  }
  const ParametricBody& body() const { return b_; }

 private:
  Eigen::VectorXd bound(bool lo) const {
    Eigen::VectorXd v(static_cast<Eigen::Index>(free_.size()));
    for (size_t k = 0; k < free_.size(); ++k) {
      const auto& p = shape_parameters()[static_cast<size_t>(free_[k])];
      v[static_cast<Eigen::Index>(k)] = lo ? p.min : p.max;
    }
    return v;
  }
  ParametricBody b_;
  std::vector<int> free_;
};

class SmplPosable : public PosableBody {
 public:
  explicit SmplPosable(SmplModel m) : m_(std::move(m)) {
    nb_ = std::min(10, m_.num_betas());
    sk_ = smpl_skeleton(m_, Eigen::VectorXd::Zero(nb_));
  }
  std::string kind() const override { return "smpl"; }
  const MatX3i& faces() const override { return m_.F; }
  std::vector<std::string> shape_names() const override {
    std::vector<std::string> n;
    for (int i = 0; i < nb_; ++i) n.push_back(fmt::format("beta{}", i));
    return n;
  }
  Eigen::VectorXd shape_start() const override { return Eigen::VectorXd::Zero(nb_); }
  Eigen::VectorXd shape_scale() const override { return Eigen::VectorXd::Constant(nb_, 1.0); }
  Eigen::VectorXd shape_min() const override { return Eigen::VectorXd::Constant(nb_, -3.0); }
  Eigen::VectorXd shape_max() const override { return Eigen::VectorXd::Constant(nb_, 3.0); }
  const Skeleton& skeleton() const override { return sk_; }
  std::vector<int> fit_joints() const override {
    std::vector<int> j;
    if (m_.num_joints() >= 22) {
      // SMPL order: spine1-3, neck, collars, shoulders, elbows, hips, knees.
      for (int k : {3, 6, 9, 12, 13, 14, 16, 17, 18, 19, 1, 2, 4, 5}) j.push_back(k);
    } else {
      for (int k = 1; k < m_.num_joints(); ++k) j.push_back(k);
    }
    return j;
  }
  MatX3d vertices(const Eigen::VectorXd& shape, const std::vector<Eigen::Vector3d>& pose) const override {
    return smpl_forward(m_, shape, pose).V;
  }
  MatX3d joints(const Eigen::VectorXd& shape, const std::vector<Eigen::Vector3d>& pose) const override {
    return smpl_forward(m_, shape, pose).J;
  }

 private:
  SmplModel m_;
  int nb_ = 0;
  Skeleton sk_;
};

class MeshPosable : public PosableBody {
 public:
  explicit MeshPosable(MatX3d V, MatX3i F) : V_(std::move(V)), F_(std::move(F)) {}
  std::string kind() const override { return "mesh"; }
  const MatX3i& faces() const override { return F_; }
  std::vector<std::string> shape_names() const override { return {}; }
  Eigen::VectorXd shape_start() const override { return {}; }
  Eigen::VectorXd shape_scale() const override { return {}; }
  Eigen::VectorXd shape_min() const override { return {}; }
  Eigen::VectorXd shape_max() const override { return {}; }
  const Skeleton& skeleton() const override { return sk_; }
  std::vector<int> fit_joints() const override { return {}; }
  MatX3d vertices(const Eigen::VectorXd&, const std::vector<Eigen::Vector3d>&) const override { return V_; }
  MatX3d joints(const Eigen::VectorXd&, const std::vector<Eigen::Vector3d>&) const override { return MatX3d(0, 3); }

 private:
  MatX3d V_;
  MatX3i F_;
  Skeleton sk_;
};

bool ends_with(std::string s, const std::string& suffix) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::unique_ptr<PosableBody> load_body(const std::string& spec, const std::string& units) {
  if (spec == "default") return std::make_unique<ParametricPosable>(make_parametric_body(BodyShape{}));
  if (ends_with(spec, ".npz")) return std::make_unique<SmplPosable>(load_smpl_npz(spec));
  TriMesh m = read_mesh(spec);
  // Plain meshes arrive split at UV seams and in any unit: weld, then metres.
  const WeldResult w = weld_positions(m.V, m.F);
  MatX3d V = w.V;
  const Eigen::Vector3d ext = V.colwise().maxCoeff() - V.colwise().minCoeff();
  V *= metres_per_unit(choose_unit(units, ext.maxCoeff(), "--body-units").unit);
  return std::make_unique<MeshPosable>(std::move(V), w.F);
}

}  // namespace gg::body
