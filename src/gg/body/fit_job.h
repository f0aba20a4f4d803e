// The `fit` command's work: read a garment (any unit) and a body, fit the body in three stages,
// and write DIR/body.obj (garment's frame and units), DIR/report.json and DIR/fit.png, staged so a
// failed run leaves nothing behind.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "gg/body/fit.h"
#include "gg/mesh/tri_mesh.h"

namespace gg::body {

struct FitJobOptions {
  std::filesystem::path garment;  // garment mesh file
  std::string body = "default";   // "default", FILE.npz or a mesh file
  std::filesystem::path out;      // output directory
  std::string units;              // garment unit (m, dm, cm, mm); empty = inferred from its size
  std::string body_units;         // unit of a body mesh file; empty = inferred
  FitOptions fit;
  bool picture = true;
  int picture_size = 384;
};

// Fits in memory: the garment mesh as read, in its own units; returns the report and fills
// `body_out` with the body in the garment's frame and units.
nlohmann::json fit_garment(const TriMesh& garment, const std::string& garment_name, const FitJobOptions& options,
                           TriMesh& body_out);

// Runs the whole job and writes the outputs. Returns the report written to report.json.
nlohmann::json run_fit_job(const FitJobOptions& options);

// Writes DIR-independent pictures of the garment and the body together (four turntable views).
void write_fit_picture(const TriMesh& garment, const TriMesh& body, const std::filesystem::path& png, int size);

}  // namespace gg::body
