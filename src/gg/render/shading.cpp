#include "gg/render/shading.h"

#include <cmath>

#include <Eigen/Geometry>

namespace gg {
namespace {

struct FaceLight {
  Eigen::Vector3d e1, e2, c, n, l, m;
  double cn = 0.0, lm = 0.0;  // |c|, |eye - m| (0 for orthographic)
};

inline void face_light(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                       int f, const Camera& cam, const Eigen::Vector3d& fwd, FaceLight* fl) {
  const Eigen::Vector3d v0 = V.row(F(f, 0)), v1 = V.row(F(f, 1)), v2 = V.row(F(f, 2));
  fl->e1 = v1 - v0;
  fl->e2 = v2 - v0;
  fl->c = fl->e1.cross(fl->e2);
  fl->cn = fl->c.norm();
  fl->n = fl->cn > 0.0 ? Eigen::Vector3d(fl->c / fl->cn) : Eigen::Vector3d::Zero();
  if (cam.projection == Projection::kPerspective) {
    fl->m = (v0 + v1 + v2) / 3.0;
    const Eigen::Vector3d d = cam.eye - fl->m;
    fl->lm = d.norm();
    fl->l = fl->lm > 0.0 ? Eigen::Vector3d(d / fl->lm) : Eigen::Vector3d(-fwd);
  } else {
    fl->lm = 0.0;
    fl->l = -fwd;
  }
}

}  // namespace

Eigen::VectorXd shade_faces(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                            const Camera& camera, const ShadingOptions& o) {
  const Eigen::Vector3d fwd = camera.forward();
  Eigen::VectorXd s(F.rows());
  FaceLight fl;
  for (int f = 0; f < F.rows(); ++f) {
    face_light(V, F, f, camera, fwd, &fl);
    s[f] = o.ambient + o.diffuse * std::abs(fl.n.dot(fl.l));
  }
  return s;
}

void shade_faces(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                 const Camera& camera, const ShadingOptions& o, const std::vector<int>& faces,
                 Eigen::VectorXd* shade) {
  const Eigen::Vector3d fwd = camera.forward();
  if (shade->size() != F.rows()) shade->resize(F.rows());
  FaceLight fl;
  for (int f : faces) {
    face_light(V, F, f, camera, fwd, &fl);
    (*shade)[f] = o.ambient + o.diffuse * std::abs(fl.n.dot(fl.l));
  }
}

void shade_faces_backward(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                          const Camera& camera, const ShadingOptions& o,
                          const Eigen::Ref<const Eigen::VectorXd>& d_shade, MatX3d* d_V) {
  const Eigen::Vector3d fwd = camera.forward();
  FaceLight fl;
  for (int f = 0; f < F.rows(); ++f) {
    const double gs = d_shade[f];
    if (gs == 0.0) continue;
    face_light(V, F, f, camera, fwd, &fl);
    if (fl.cn <= 0.0) continue;
    const double nl = fl.n.dot(fl.l);
    const double sg = nl > 0.0 ? 1.0 : (nl < 0.0 ? -1.0 : 0.0);
    const double k = gs * o.diffuse * sg;
    const Eigen::Vector3d gn = k * fl.l;
    const Eigen::Vector3d gc = (gn - fl.n * fl.n.dot(gn)) / fl.cn;
    const Eigen::Vector3d ge1 = fl.e2.cross(gc), ge2 = gc.cross(fl.e1);
    d_V->row(F(f, 0)) -= (ge1 + ge2).transpose();
    d_V->row(F(f, 1)) += ge1.transpose();
    d_V->row(F(f, 2)) += ge2.transpose();
    if (fl.lm > 0.0) {
      const Eigen::Vector3d gl = k * fl.n;
      const Eigen::Vector3d gm = -(gl - fl.l * fl.l.dot(gl)) / fl.lm / 3.0;
      for (int j = 0; j < 3; ++j) d_V->row(F(f, j)) += gm.transpose();
    }
  }
}

}  // namespace gg
