// The drape driver: runs a ClothSolver frame by frame on a garment around a body, records frames
// for the animation, stops early once the cloth is static (if asked), and names the vertex groups
// that can be pinned.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "gg/mesh/tri_mesh.h"
#include "gg/sim/cloth.h"

namespace gg::sim {

// The dressing phase: a garment that a fitted body still crosses (a flat garment on a rounder
// body) would be pushed out of it toward the nearest surface, which sends vertices of the front
// and back through the wrong side of the body. Instead the body starts eroded (its signed
// distance offset inward, so the torso thins toward the spine and the limbs toward their axes)
// just enough that the garment is outside it, and grows back to full size over the first frames
// with gravity off: every vertex it reaches is pushed outward, consistently.
struct DressingOptions {
  bool enabled = true;
  int frames = 24;  // frames over which the body grows back (part of DrapeOptions::frames)
  // The starting inset is the deepest garment vertex's depth inside the body plus the collision
  // thickness, at most this (m); vertices deeper still are pushed out as any penetration is.
  double max_inset = 0.10;
  bool gravity_off = true;  // no gravity while the body grows
};

struct DrapeOptions {
  ClothParams cloth;
  DressingOptions dressing;
  int frames = 120;   // frames to run (the maximum with until_static)
  double fps = 24;    // frames per second
  bool until_static = false;
  // Static: fewer than this fraction of the vertices moved more than 0.3 mm in a frame.
  double static_fraction = 0.015;
  // At most this many frames are kept for the animation (evenly spaced, the last one always).
  int max_recorded_frames = 240;
};

struct DrapeResult {
  std::vector<FrameStats> stats;    // one per frame run
  std::vector<MatX3d> recorded;     // positions (m) of the recorded frames
  std::vector<int> recorded_frame;  // their frame numbers (1-based)
  MatX3d positions;                 // final positions (m)
  bool reached_static = false;
  int static_frame = 0;             // the frame at which it was static (0: never)
  double setup_ms = 0;              // solver and body distance grid set-up
  // The dressing phase: the starting inset (m; 0 when the garment was outside the body or
  // dressing was off), its frames, and the garment vertices inside the body at the start.
  double dressing_inset = 0;
  int dressing_frames = 0;
  int initially_inside = 0;
};

// The starting inset of the dressing phase for garment positions X (m) around a solver's body:
// the deepest vertex's depth inside the body plus the collision thickness, capped at max_inset;
// 0 when no vertex is closer to the body than the thickness.
double dressing_inset(const ClothSolver& solver, const MatX3d& X, double max_inset);

// V, F: welded garment (m); body_V, body_F: the collider (m; may be empty); pinned: vertex
// indices into V. on_frame(frame, stats) is called after each frame (1-based). Throws SolverError
// when positions stop being finite.
DrapeResult drape(const MatX3d& V, const MatX3i& F, const MatX3d& body_V, const MatX3i& body_F,
                  const std::vector<int>& pinned, const DrapeOptions& options,
                  const std::function<void(int, const FrameStats&)>& on_frame = {});

// Names accepted by pin_group, with what each selects.
std::vector<std::pair<std::string, std::string>> pin_group_names();

// Vertices of a named group of a welded garment (V: #V by 3, any unit, Y up):
//   "waistband" / "top-rim": the rim of the top opening (the boundary loop whose centroid is
//                            highest: the waist of trousers and skirts, the neck of tops);
//   "top-edge":  every vertex within 1.5% of the garment's height of its highest point;
//   "none":      no vertex.
// Throws InvalidInputError for unknown names (listing the known ones) and for groups that are
// empty on this garment (e.g. a garment without openings).
std::vector<int> pin_group(const MatX3d& V, const MatX3i& F, const std::string& name);

// Reads 0-based vertex indices (whitespace or comma separated, '#' starts a comment) and checks
// them against num_vertices; InvalidInputError names the file and the offending entry.
std::vector<int> read_pin_file(const std::filesystem::path& path, int num_vertices);

}  // namespace gg::sim
