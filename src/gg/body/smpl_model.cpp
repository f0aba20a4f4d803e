#include "gg/body/smpl_model.h"

#include <fmt/core.h>

#include "gg/body/lbs.h"
#include "gg/body/npz.h"
#include "gg/core/errors.h"

namespace gg::body {
namespace {

void expect_shape(const NpyArray& a, const std::vector<size_t>& shape, const std::string& src,
                  const char* name, const char* what) {
  if (a.shape != shape) {
    std::string got, want;
    for (size_t d : a.shape) got += (got.empty() ? "" : ", ") + std::to_string(d);
    for (size_t d : shape) want += (want.empty() ? "" : ", ") + std::to_string(d);
    throw InvalidInputError(fmt::format("{}: {} has shape ({}), expected ({}) ({})", src, name, got, want, what));
  }
}

}  // namespace

SmplModel load_smpl_npz(const std::filesystem::path& path) {
  const NpzFile npz(path);
  const std::string src = path.string();
  SmplModel m;
  const NpyArray vt = npz.read("v_template");
  if (vt.shape.size() != 2 || vt.shape[1] != 3 || vt.shape[0] == 0) {
    throw InvalidInputError(fmt::format("{}: v_template must be #V by 3", src));
  }
  const size_t nv = vt.shape[0];
  m.v_template.resize(static_cast<Eigen::Index>(nv), 3);
  for (size_t i = 0; i < nv; ++i)
    for (size_t k = 0; k < 3; ++k) m.v_template(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = vt.at(i, k);

  const NpyArray kt = npz.read("kintree_table");
  if (kt.shape.size() != 2 || kt.shape[0] != 2 || kt.shape[1] == 0) {
    throw InvalidInputError(fmt::format("{}: kintree_table must be 2 by #J", src));
  }
  const size_t nj = kt.shape[1];
  m.parents.assign(nj, -1);
  for (size_t j = 1; j < nj; ++j) {
    const double p = kt.at(0, j);
    if (!(p >= 0 && p < static_cast<double>(j))) {
      throw InvalidInputError(fmt::format("{}: kintree_table: joint {} has parent {} (parents must come first)", src, j, p));
    }
    m.parents[j] = static_cast<int>(p);
  }

  const NpyArray sd = npz.read("shapedirs");
  if (sd.shape.size() != 3 || sd.shape[0] != nv || sd.shape[1] != 3) {
    throw InvalidInputError(fmt::format("{}: shapedirs must be #V by 3 by #betas ({} by 3 by B)", src, nv));
  }
  const size_t nb = sd.shape[2];
  m.shapedirs.resize(static_cast<Eigen::Index>(3 * nv), static_cast<Eigen::Index>(nb));
  for (size_t r = 0; r < 3 * nv; ++r)
    for (size_t b = 0; b < nb; ++b) m.shapedirs(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(b)) = sd.data[r * nb + b];

  if (npz.contains("posedirs")) {
    const NpyArray pd = npz.read("posedirs");
    expect_shape(pd, {nv, 3, 9 * (nj - 1)}, src, "posedirs", "#V by 3 by 9(#J-1)");
    const size_t np = 9 * (nj - 1);
    m.posedirs.resize(static_cast<Eigen::Index>(3 * nv), static_cast<Eigen::Index>(np));
    for (size_t r = 0; r < 3 * nv; ++r)
      for (size_t c = 0; c < np; ++c) m.posedirs(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = pd.data[r * np + c];
  } else {
    m.posedirs.resize(static_cast<Eigen::Index>(3 * nv), 0);
  }

  const NpyArray jr = npz.read("J_regressor");
  expect_shape(jr, {nj, nv}, src, "J_regressor", "#J by #V");
  std::vector<Eigen::Triplet<double>> trip;
  for (size_t j = 0; j < nj; ++j)
    for (size_t i = 0; i < nv; ++i) {
      const double w = jr.at(j, i);
      if (w != 0.0) trip.emplace_back(static_cast<int>(j), static_cast<int>(i), w);
    }
  m.J_regressor.resize(static_cast<Eigen::Index>(nj), static_cast<Eigen::Index>(nv));
  m.J_regressor.setFromTriplets(trip.begin(), trip.end());

  const NpyArray w = npz.read("weights");
  expect_shape(w, {nv, nj}, src, "weights", "#V by #J");
  m.weights.resize(static_cast<Eigen::Index>(nv), static_cast<Eigen::Index>(nj));
  for (size_t i = 0; i < nv; ++i)
    for (size_t j = 0; j < nj; ++j) m.weights(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = w.at(i, j);

  const NpyArray f = npz.read("f");
  if (f.shape.size() != 2 || f.shape[1] != 3 || f.shape[0] == 0) {
    throw InvalidInputError(fmt::format("{}: f must be #F by 3", src));
  }
  m.F.resize(static_cast<Eigen::Index>(f.shape[0]), 3);
  for (size_t i = 0; i < f.shape[0]; ++i)
    for (size_t k = 0; k < 3; ++k) {
      const double v = f.at(i, k);
      if (!(v >= 0 && v < static_cast<double>(nv)) || v != static_cast<double>(static_cast<long long>(v))) {
        throw InvalidInputError(fmt::format("{}: f: face {} references vertex {}, but the model has {} vertices", src, i, v, nv));
      }
      m.F(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = static_cast<int>(v);
    }
  if (!m.v_template.allFinite() || !m.shapedirs.allFinite() || !m.posedirs.allFinite() || !m.weights.allFinite()) {
    throw InvalidInputError(fmt::format("{}: the model contains NaN or infinite values", src));
  }
  return m;
}

namespace {

MatX3d shaped_vertices(const SmplModel& m, const Eigen::Ref<const Eigen::VectorXd>& betas) {
  if (betas.size() > m.num_betas()) {
    throw InvalidInputError(fmt::format("{} shape coefficients given, the model has {}", betas.size(), m.num_betas()));
  }
  MatX3d V = m.v_template;
  if (betas.size() > 0) {
    const Eigen::VectorXd d = m.shapedirs.leftCols(betas.size()) * betas;
    for (Eigen::Index i = 0; i < V.rows(); ++i) V.row(i) += d.segment<3>(3 * i).transpose();
  }
  return V;
}

}  // namespace

SmplOutput smpl_forward(const SmplModel& m, const Eigen::Ref<const Eigen::VectorXd>& betas,
                        const std::vector<Eigen::Vector3d>& pose, const Eigen::Vector3d& translation) {
  if (static_cast<int>(pose.size()) != m.num_joints()) {
    throw InvalidInputError(fmt::format("pose has {} joints, the model has {}", pose.size(), m.num_joints()));
  }
  SmplOutput out;
  MatX3d V = shaped_vertices(m, betas);
  out.J_rest = m.J_regressor * V;
  std::vector<Eigen::Matrix3d> R(pose.size());
  for (size_t j = 0; j < pose.size(); ++j) R[j] = rodrigues(pose[j]);
  if (m.posedirs.cols() > 0) {
    // Pose feature: (R_j - I) flattened row-major for every joint but the root.
    Eigen::VectorXd feat(m.posedirs.cols());
    for (int j = 1; j < m.num_joints(); ++j) {
      const Eigen::Matrix3d D = R[static_cast<size_t>(j)] - Eigen::Matrix3d::Identity();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) feat[9 * (j - 1) + 3 * r + c] = D(r, c);
    }
    const Eigen::VectorXd d = m.posedirs * feat;
    for (Eigen::Index i = 0; i < V.rows(); ++i) V.row(i) += d.segment<3>(3 * i).transpose();
  }
  const auto G = forward_kinematics(out.J_rest, m.parents, R);
  out.V = linear_blend_skinning(V, m.weights, skinning_transforms(out.J_rest, G));
  out.V.rowwise() += translation.transpose();
  out.J = posed_joints(G);
  out.J.rowwise() += translation.transpose();
  return out;
}

Skeleton smpl_skeleton(const SmplModel& m, const Eigen::Ref<const Eigen::VectorXd>& betas) {
  static const char* kSmpl[24] = {"pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee",
                                  "spine2", "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot",
                                  "neck", "left_collar", "right_collar", "head", "left_shoulder",
                                  "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist",
                                  "left_hand", "right_hand"};
  Skeleton s;
  s.parents = m.parents;
  for (int j = 0; j < m.num_joints(); ++j) {
    if (m.num_joints() == 24) {
      s.names.emplace_back(kSmpl[j]);
    } else {
      s.names.push_back(fmt::format("j{}", j));
    }
  }
  s.J = m.J_regressor * shaped_vertices(m, betas);
  return s;
}

}  // namespace gg::body
