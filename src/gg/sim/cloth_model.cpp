#include <Eigen/Geometry>

#include "gg/sim/cloth_model.h"

#include <algorithm>

#include "gg/mesh/edges.h"
#include "gg/sim/cloth_energy.h"

namespace gg::sim {

ClothModel build_cloth_model(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                             double density, bool flat_rest) {
  ClothModel m;
  const EdgeTopology topo = build_edge_topology(F);
  const int ne = topo.num_edges();
  const int nv = static_cast<int>(V.rows());
  Eigen::VectorXd face_area(F.rows());
  for (int f = 0; f < F.rows(); ++f) {
    face_area(f) =
        0.5 * (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0))).norm();
  }
  m.E = topo.E;
  m.rest_length.resize(ne);
  m.edge_area.setZero(ne);
  std::vector<Eigen::Vector4i> hinges;
  for (int e = 0; e < ne; ++e) {
    m.rest_length(e) = (V.row(topo.E(e, 0)) - V.row(topo.E(e, 1))).norm();
    for (int i = topo.edge_face_start[e]; i < topo.edge_face_start[e + 1]; ++i) {
      m.edge_area(e) += face_area(topo.edge_faces[i]) / 3.0;
    }
    if (topo.num_edge_faces(e) != 2) continue;
    const int i0 = topo.edge_face_start[e];
    const int f1 = topo.edge_faces[i0], k1 = topo.edge_corners[i0];
    const int f2 = topo.edge_faces[i0 + 1], k2 = topo.edge_corners[i0 + 1];
    if (face_area(f1) <= 0 || face_area(f2) <= 0) continue;
    const int a = F(f1, k1), b = F(f1, (k1 + 1) % 3), c = F(f1, (k1 + 2) % 3);
    const int d = F(f2, (k2 + 2) % 3);
    if (d == a || d == b || d == c) continue;
    hinges.emplace_back(a, b, c, d);
  }
  const int nh = static_cast<int>(hinges.size());
  m.H.resize(nh, 4);
  m.rest_angle.setZero(nh);
  m.hinge_weight.resize(nh);
  for (int h = 0; h < nh; ++h) {
    m.H.row(h) = hinges[h].transpose();
    const Eigen::Vector3d a = V.row(hinges[h](0)), b = V.row(hinges[h](1));
    const Eigen::Vector3d c = V.row(hinges[h](2)), d = V.row(hinges[h](3));
    const double a1 = 0.5 * (b - a).cross(c - a).norm(), a2 = 0.5 * (a - b).cross(d - b).norm();
    m.hinge_weight(h) = 3.0 * (b - a).squaredNorm() / (a1 + a2);
    if (!flat_rest) m.rest_angle(h) = dihedral_angle(a, b, c, d);
  }
  m.mass.setZero(nv);
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) m.mass(F(f, k)) += density * face_area(f) / 3.0;
  }
  double mean_mass = 0;
  int used = 0;
  for (int i = 0; i < nv; ++i) {
    if (m.mass(i) > 0) mean_mass += m.mass(i), ++used;
  }
  mean_mass = used > 0 ? mean_mass / used : 1e-4;
  for (int i = 0; i < nv; ++i) {
    if (!(m.mass(i) > 0)) m.mass(i) = mean_mass;
  }
  if (ne > 0) {
    std::vector<double> l(m.rest_length.data(), m.rest_length.data() + ne);
    std::nth_element(l.begin(), l.begin() + ne / 2, l.end());
    m.median_edge_length = l[ne / 2];
  }
  return m;
}

}  // namespace gg::sim
