// The outputs of a deformation, shared by `deform` and `generate`: the report object (topology and
// quality before and after, loss terms, timings, stop reason, config), the loss curves and the
// before/after renders; `write_deform_outputs` writes the whole set for `garmentgen deform`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gg/deform/deform.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

// The report object of a deformation (written to report.json by deform, a part of generate's).
nlohmann::json deform_report(const TriMesh& templ, const TriMesh& result, const DeformResult& r,
                             const DeformConfig& config);

// The loss curves of `history` as an SVG plot: every unweighted term and the weighted total.
std::string loss_plot_svg(const std::vector<IterationLog>& history);

// Writes DIR/garment.<format> for each of `formats` (obj, glb, ply, usda: the template's vertices,
// UVs and faces in its order, new positions in the guide's frame and units, smooth normals),
// DIR/report.json, DIR/loss.svg and DIR/renders/ (turntable contact sheets of the template, the
// guide and the result, with and without a quality-coloured wireframe); creates DIR if needed.
// Each file is written atomically.
void write_deform_outputs(const std::filesystem::path& dir, const TriMesh& templ,
                          const TriMesh& guide, const DeformResult& r, const DeformConfig& config,
                          const nlohmann::json& extra = {},
                          const std::vector<std::string>& formats = {"obj"});

// DIR/before_after.png (rows: template, guide, result; `views` turntable views each) and
// DIR/result_wireframe.png.
void write_before_after_renders(const std::filesystem::path& dir, const TriMesh& templ,
                                const TriMesh& guide, const MatX3d& result, int views = 4,
                                int size = 320);

}  // namespace gg
