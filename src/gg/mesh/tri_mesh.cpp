#include "gg/mesh/tri_mesh.h"

#include <Eigen/Geometry>
#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg {
namespace {

void check_indices(const MatX3i& idx, Eigen::Index count, const std::string& source,
                   const char* what, const char* target) {
  int bad = 0;
  int example = 0;
  for (Eigen::Index f = 0; f < idx.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = idx(f, k);
      if (i < 0 || i >= count) {
        if (bad == 0) example = i;
        ++bad;
        break;
      }
    }
  }
  if (bad > 0) {
    throw InvalidInputError(fmt::format("{}: {} faces reference {} {}, but the file has {} {}",
                                        source, bad, what, example, count, target));
  }
}

}  // namespace

void validate(const TriMesh& m, const std::string& source) {
  if (m.V.rows() == 0) throw InvalidInputError(fmt::format("{}: the mesh has no vertices", source));
  if (m.F.rows() == 0) throw InvalidInputError(fmt::format("{}: the mesh has no faces", source));
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    if (!m.V.row(i).allFinite()) {
      throw InvalidInputError(
          fmt::format("{}: vertex {} has a NaN or infinite coordinate", source, i + 1));
    }
  }
  check_indices(m.F, m.V.rows(), source, "vertex", "vertices");
  if (m.UV.rows() > 0 || m.FUV.rows() > 0) {
    if (m.FUV.rows() != m.F.rows()) {
      throw InvalidInputError(fmt::format("{}: {} faces but {} UV faces", source, m.F.rows(),
                                          m.FUV.rows()));
    }
    check_indices(m.FUV, m.UV.rows(), source, "texture coordinate", "texture coordinates");
    if (!m.UV.allFinite()) {
      throw InvalidInputError(fmt::format("{}: a texture coordinate is NaN or infinite", source));
    }
  }
  if (m.N.rows() > 0 || m.FN.rows() > 0) {
    if (m.FN.rows() != m.F.rows()) {
      throw InvalidInputError(
          fmt::format("{}: {} faces but {} normal faces", source, m.F.rows(), m.FN.rows()));
    }
    check_indices(m.FN, m.N.rows(), source, "normal", "normals");
  }
  if (m.face_group.size() != 0 && m.face_group.size() != m.F.rows()) {
    throw InvalidInputError(fmt::format("{}: face group count does not match faces", source));
  }
  if (m.face_material.size() != 0 && m.face_material.size() != m.F.rows()) {
    throw InvalidInputError(fmt::format("{}: face material count does not match faces", source));
  }
}

void check_has_shape(const TriMesh& m, const std::string& source) {
  validate(m, source);
  const Eigen::RowVector3d ext = m.V.colwise().maxCoeff() - m.V.colwise().minCoeff();
  const double longest = ext.maxCoeff();
  if (!(longest > 0.0)) throw InvalidInputError(fmt::format("{}: the mesh has zero extent", source));
  // Relative to the mesh's size: faces thinner than rounding are degenerate too.
  const double eps = 1e-24 * longest * longest;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::RowVector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    if ((b - a).cross(c - a).norm() > eps) return;
  }
  throw InvalidInputError(fmt::format("{}: every face has zero area (the mesh is degenerate)", source));
}

}  // namespace gg
