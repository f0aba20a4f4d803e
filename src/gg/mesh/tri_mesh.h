// TriMesh: the triangle mesh every stage works on. Positions and triangles, plus optional UVs and
// normals with their own index buffers (so UV seams never split the position topology), and
// optional per-face groups / materials. Element order is part of the contract: readers keep the
// file's order and writers write it back unchanged.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace gg {

using MatX3d = Eigen::Matrix<double, Eigen::Dynamic, 3>;
using MatX3i = Eigen::Matrix<int, Eigen::Dynamic, 3>;
using MatX2d = Eigen::Matrix<double, Eigen::Dynamic, 2>;

struct TriMesh {
  MatX3d V;    // #V by 3 positions
  MatX3i F;    // #F by 3 triangles, indices into V, counter-clockwise seen from the front
  MatX2d UV;   // #UV by 2 texture coordinates (may be empty)
  MatX3i FUV;  // #F by 3 indices into UV (empty iff UV is empty)
  MatX3d N;    // #N by 3 normals (may be empty)
  MatX3i FN;   // #F by 3 indices into N (empty iff N is empty)

  // Optional face groups: face_group(f) indexes group_names; empty when the file had none.
  Eigen::VectorXi face_group;
  std::vector<std::string> group_names;
  // Optional per-face material: face_material(f) indexes material_names (-1 = none).
  Eigen::VectorXi face_material;
  std::vector<std::string> material_names;

  // Texture image the mesh refers to (OBJ map_Kd, glTF baseColorTexture); empty if none.
  std::filesystem::path texture_path;

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
  bool has_uvs() const { return UV.rows() > 0 && FUV.rows() == F.rows(); }
  bool has_normals() const { return N.rows() > 0 && FN.rows() == F.rows(); }
};

// Checks the invariants above (indices in range, finite coordinates, matching buffer sizes, at
// least one face). Throws InvalidInputError whose message starts with `source` (usually the file
// name), e.g. "shirt.obj: 12 faces reference vertex 4031, but the file has 4000 vertices".
void validate(const TriMesh& mesh, const std::string& source);

// What deforming, aligning or texturing a mesh needs beyond validate(): a bounding box that is
// not flat in every direction and at least one face of non-zero area. Throws InvalidInputError
// "<source>: the mesh has zero extent" / "<source>: every face has zero area".
void check_has_shape(const TriMesh& mesh, const std::string& source);

}  // namespace gg
