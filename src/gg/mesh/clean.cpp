#include "gg/mesh/clean.h"

#include <fmt/core.h>

#include "gg/mesh/topology.h"
#include "gg/mesh/weld.h"

namespace gg {

CleanResult clean_mesh(const TriMesh& mesh, const CleanOptions& options) {
  validate(mesh, "clean_mesh");
  const int nv = mesh.num_vertices();
  CleanResult r;
  // 1. Merge: every vertex points at its representative (the lowest vertex of its cluster).
  Eigen::VectorXi rep(nv);
  for (int v = 0; v < nv; ++v) rep(v) = v;
  MatX3i F = mesh.F;
  if (options.merge_duplicates) {
    const WeldResult w = weld_positions(mesh.V, mesh.F, options.merge_tol);
    std::vector<int> first(w.V.rows(), -1);
    for (int v = 0; v < nv; ++v) {
      int& fv = first[w.map(v)];
      if (fv < 0) fv = v;
      rep(v) = fv;
    }
    r.merged_vertices = w.num_merged;
    for (Eigen::Index i = 0; i < F.size(); ++i) F.data()[i] = rep(F.data()[i]);
  }
  // 2. Degenerate faces (a merge may create new ones).
  std::vector<char> drop(F.rows(), 0);
  if (options.remove_degenerate) {
    for (int f : degenerate_faces(mesh.V, F)) drop[f] = 1;
  }
  std::vector<int> kept;
  for (int f = 0; f < static_cast<int>(F.rows()); ++f)
    if (!drop[f]) kept.push_back(f);
  r.removed_degenerate_faces = static_cast<int>(F.rows()) - static_cast<int>(kept.size());
  // 3. Keep referenced vertices (or all representatives when unreferenced ones stay).
  std::vector<char> keep_vertex(nv, 0);
  if (options.remove_unreferenced) {
    for (int f : kept)
      for (int k = 0; k < 3; ++k) keep_vertex[F(f, k)] = 1;
  } else {
    for (int v = 0; v < nv; ++v) keep_vertex[v] = rep(v) == v;
  }
  Eigen::VectorXi new_index = Eigen::VectorXi::Constant(nv, -1);
  int count = 0;
  for (int v = 0; v < nv; ++v)
    if (keep_vertex[v]) new_index(v) = count++;
  int representatives = 0;
  for (int v = 0; v < nv; ++v) representatives += rep(v) == v;
  r.removed_unreferenced_vertices = representatives - count;

  r.vertex_map.resize(nv);
  for (int v = 0; v < nv; ++v) r.vertex_map(v) = new_index(rep(v));
  TriMesh& m = r.mesh;
  m.V.resize(count, 3);
  for (int v = 0; v < nv; ++v)
    if (new_index(v) >= 0) m.V.row(new_index(v)) = mesh.V.row(v);
  const auto nk = static_cast<Eigen::Index>(kept.size());
  m.F.resize(nk, 3);
  r.kept_faces.resize(nk);
  const bool uv = mesh.FUV.rows() == mesh.F.rows() && mesh.FUV.rows() > 0;
  const bool nrm = mesh.FN.rows() == mesh.F.rows() && mesh.FN.rows() > 0;
  if (uv) m.FUV.resize(nk, 3);
  if (nrm) m.FN.resize(nk, 3);
  if (mesh.face_group.size() > 0) m.face_group.resize(nk);
  if (mesh.face_material.size() > 0) m.face_material.resize(nk);
  for (Eigen::Index i = 0; i < nk; ++i) {
    const int f = kept[i];
    r.kept_faces(i) = f;
    for (int k = 0; k < 3; ++k) m.F(i, k) = new_index(F(f, k));
    if (uv) m.FUV.row(i) = mesh.FUV.row(f);
    if (nrm) m.FN.row(i) = mesh.FN.row(f);
    if (mesh.face_group.size() > 0) m.face_group(i) = mesh.face_group(f);
    if (mesh.face_material.size() > 0) m.face_material(i) = mesh.face_material(f);
  }
  m.UV = mesh.UV;
  m.N = mesh.N;
  m.group_names = mesh.group_names;
  m.material_names = mesh.material_names;
  m.texture_path = mesh.texture_path;

  if (r.merged_vertices > 0)
    r.actions.push_back(fmt::format("merged {} duplicate vertices", r.merged_vertices));
  if (r.removed_degenerate_faces > 0)
    r.actions.push_back(fmt::format("removed {} degenerate faces", r.removed_degenerate_faces));
  if (r.removed_unreferenced_vertices > 0)
    r.actions.push_back(
        fmt::format("removed {} unreferenced vertices", r.removed_unreferenced_vertices));
  return r;
}

}  // namespace gg
