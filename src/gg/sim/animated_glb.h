// An animated binary glTF of a simulation: the garment as one mesh whose morph targets are the
// recorded frames, driven by a weights animation (one target fully on per frame, blended linearly
// in between), and the static body as a second mesh. Viewers that play glTF animations (three.js,
// Blender, gltf-viewer) replay the drape.
#pragma once

#include <filesystem>
#include <vector>

#include "gg/mesh/tri_mesh.h"

namespace gg::sim {

// garment: faces, UVs (optional) and the rest positions (the base of the morph targets);
// frames: #frames matrices of garment.V's shape with the positions at each frame, played at `fps`;
// body_V/body_F: the collider (may be empty). Written atomically. Throws InvalidInputError for
// frames of the wrong shape.
void write_animated_glb(const TriMesh& garment, const std::vector<MatX3d>& frames, double fps,
                        const MatX3d& body_V, const MatX3i& body_F,
                        const std::filesystem::path& path);

}  // namespace gg::sim
