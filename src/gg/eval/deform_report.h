// Writing the results of `garmentgen deform`: the deformed garment in the template's layout, the
// JSON report (topology and quality before and after, loss terms, timings, stop reason, config)
// and the loss curves.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "gg/deform/deform.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

// The report object written to report.json.
nlohmann::json deform_report(const TriMesh& templ, const TriMesh& result, const DeformResult& r,
                             const DeformConfig& config);

// Writes DIR/garment.obj (template's vertices, UVs and faces in its order, new positions),
// DIR/report.json, DIR/loss.svg and DIR/renders/ (turntable contact sheets of the template, the
// guide and the result, with and without a quality-coloured wireframe); creates DIR if needed.
// Each file is written atomically.
void write_deform_outputs(const std::filesystem::path& dir, const TriMesh& templ,
                          const TriMesh& guide, const DeformResult& r, const DeformConfig& config,
                          const nlohmann::json& extra = {});

// DIR/before_after.png (rows: template, guide, result; `views` turntable views each) and
// DIR/result_wireframe.png.
void write_before_after_renders(const std::filesystem::path& dir, const TriMesh& templ,
                                const TriMesh& guide, const MatX3d& result, int views = 4,
                                int size = 320);

}  // namespace gg
