// Textured pictures: rasterise a mesh in a camera, interpolate its UVs and sample an atlas
// (bilinear, unlit albedo). Also returns what the texture stage needs per view: the mesh mask,
// the per-pixel UVs and the depth along the view axis.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"

namespace gg {

struct TexturedRender {
  cv::Mat color;  // CV_8UC3 BGR; background pixels get the background colour
  cv::Mat mask;   // CV_8U, 255 where a triangle covers the pixel centre
  cv::Mat uv;     // CV_32FC2 interpolated (u, v) per pixel (0 on background)
  cv::Mat depth;  // CV_32F distance along the view axis from the eye (0 on background)
};

// texture: 8-bit BGR atlas in the OBJ convention (v = 0 at the bottom row). A mesh without UVs or
// an empty texture renders in uniform gray. `shade` multiplies the albedo by a soft headlight
// term (for pictures people look at); 0 gives the plain albedo.
TexturedRender render_textured(const TriMesh& mesh, const cv::Mat& texture, const Camera& camera,
                               const cv::Vec3b& background = {255, 255, 255}, double shade = 0.0);

// Bilinear sample of an 8-bit BGR image at continuous pixel coordinates (pixel centres at +0.5),
// clamped to the border.
cv::Vec3d sample_bilinear(const cv::Mat& image, double px, double py);

// `views` textured pictures of the mesh (normalised to the shared frame) from turntable cameras
// starting at the front, `size` pixels square, lightly shaded.
std::vector<cv::Mat> render_textured_turntable(const TriMesh& mesh, const cv::Mat& texture,
                                               int views, int size = 512,
                                               double elevation_deg = 15.0);

}  // namespace gg
