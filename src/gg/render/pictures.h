// Pictures for people: a mesh shaded gray from turntable views, optionally with a wireframe whose
// colour shows triangle quality (smallest angle: green good, red bad), and contact sheets that put
// several labelled pictures on one grid.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"

namespace gg {

struct PictureOptions {
  int size = 512;                // width = height in pixels
  bool wireframe = false;        // overlay the triangle edges, coloured by quality
  double wire_width_px = 0.75;   // half width of wireframe lines
  double good_angle_deg = 40.0;  // smallest angle at or above this: green
  double bad_angle_deg = 10.0;   // smallest angle at or below this: red
  double background = 1.0;       // gray level behind the mesh
  double elevation_deg = 15.0;   // turntable elevation
  bool normalize = true;         // fit the mesh into the shared frame (bbox centre 0, longest side 2)
};

// One picture (8-bit BGR) of the mesh from `camera` (its width/height are used).
cv::Mat render_picture(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                       const Camera& camera, const PictureOptions& options = {});

// `views` pictures from cameras evenly spaced in azimuth, view 0 looking at the front (+Z).
std::vector<cv::Mat> render_turntable(const Eigen::Ref<const MatX3d>& V,
                                      const Eigen::Ref<const MatX3i>& F, int views,
                                      const PictureOptions& options = {});

// Images (all of one size, 8-bit BGR) in a grid of `columns` (0: about square), each with its
// label written under it.
cv::Mat make_contact_sheet(const std::vector<cv::Mat>& images,
                           const std::vector<std::string>& labels, int columns = 0);


}  // namespace gg
