#include "gg/mesh/split_edges.h"

#include <array>

#include "gg/core/errors.h"

namespace gg {

EdgeSplit split_edges(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                      const Connectivity& c, const std::vector<bool>& split) {
  if (static_cast<int>(split.size()) != c.num_edges() || c.num_faces() != F.rows()) {
    throw InvalidInputError("split_edges: the split flags or faces do not match the connectivity");
  }
  EdgeSplit r;
  r.midpoint.assign(split.size(), -1);
  std::vector<Eigen::RowVector3d> mids;
  for (int e = 0; e < c.num_edges(); ++e) {
    if (!split[static_cast<std::size_t>(e)]) continue;
    r.midpoint[static_cast<std::size_t>(e)] = static_cast<int>(V.rows() + Eigen::Index(mids.size()));
    mids.push_back(0.5 * (V.row(c.E(e, 0)) + V.row(c.E(e, 1))));
  }
  r.V.resize(V.rows() + Eigen::Index(mids.size()), 3);
  r.V.topRows(V.rows()) = V;
  for (std::size_t k = 0; k < mids.size(); ++k) r.V.row(V.rows() + Eigen::Index(k)) = mids[k];

  auto mid = [&](Eigen::Index f, int k) { return c.FE(f, k) < 0 ? -1 : r.midpoint[c.FE(f, k)]; };
  std::vector<std::array<int, 3>> out;
  out.reserve(static_cast<std::size_t>(F.rows()) + 2 * mids.size());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const std::array<int, 3> v{F(f, 0), F(f, 1), F(f, 2)};
    const std::array<int, 3> m{mid(f, 0), mid(f, 1), mid(f, 2)};
    const int n_split = (m[0] >= 0) + (m[1] >= 0) + (m[2] >= 0);
    if (n_split == 0) {
      out.push_back(v);
    } else if (n_split == 3) {
      out.push_back({v[0], m[0], m[2]});
      out.push_back({m[0], v[1], m[1]});
      out.push_back({m[2], m[1], v[2]});
      out.push_back({m[0], m[1], m[2]});
    } else if (n_split == 1) {
      const int k = m[0] >= 0 ? 0 : (m[1] >= 0 ? 1 : 2);
      const int a = v[k], b = v[(k + 1) % 3], cc = v[(k + 2) % 3], mk = m[k];
      out.push_back({a, mk, cc});
      out.push_back({mk, b, cc});
    } else {
      // Edges k and k+1 split, edge k+2 kept.
      const int k = m[0] < 0 ? 1 : (m[1] < 0 ? 2 : 0);
      const int a = v[k], b = v[(k + 1) % 3], cc = v[(k + 2) % 3];
      const int mk = m[k], mk1 = m[(k + 1) % 3];
      out.push_back({mk, b, mk1});
      out.push_back({a, mk, mk1});
      out.push_back({a, mk1, cc});
    }
  }
  r.F.resize(static_cast<Eigen::Index>(out.size()), 3);
  for (std::size_t f = 0; f < out.size(); ++f)
    for (int k = 0; k < 3; ++k) r.F(static_cast<Eigen::Index>(f), k) = out[f][k];
  return r;
}

}  // namespace gg
