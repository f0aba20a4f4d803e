// The texture stage: a texture for a deformed garment (which keeps its template's UV atlas) from
// the input image. Front view = the image in its own camera (inside the garment mask); back = a
// user photo or, by default, the mirrored front; then automatic view selection with a painter;
// then a harmonic fill of what no view reaches and gutter padding.
#pragma once

#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"
#include "gg/render/image_camera.h"
#include "gg/texture/painter.h"

namespace gg {

// The atlas sizes every command accepts (generate's --texture-size 0 means "no texture").
inline constexpr int kMinTextureSize = 16;
inline constexpr int kMaxTextureSize = 8192;

struct TextureOptions {
  int size = 1024;            // atlas width = height, kMinTextureSize..kMaxTextureSize
  int padding = 16;           // gutter texels padded around every chart
  bool view_selection = true;  // paint further views chosen automatically
  int max_views = 6;          // at most this many painted views
  bool mirrored_back = true;  // without a back image: the mirrored front seen from -Z
  // The mirrored back shows the front's fabric only: localised prints (logos, lettering) are
  // found and inpainted from the fabric around them first (see fabric_print.h).
  bool back_without_print = true;
  double grazing_cos = 0.15;  // |n . v| below this: a view does not see the texel
  // The input pictures (front, back) near the outline: their mask is eroded by this share of the
  // garment's longest side (at least one pixel) so outline colour (background, shadow) is never
  // sampled; they see a texel only above input_grazing_cos and blend with weight cos^cosine_power,
  // so a side texel takes the view that faces it.
  double edge_erosion = 0.02;
  double input_grazing_cos = 0.3;
  double cosine_power = 2.0;
  int view_size = 512;        // candidate views are view_size x view_size
  // Stop view selection when the best candidate sees fewer new texels than this fraction of the
  // covered texels.
  double min_new_fraction = 0.002;
  cv::Vec3b gutter_color{0, 0, 0};  // atlas texels beyond the padding
};

struct TextureInputs {
  // Photo of the back, framed like the front (same size; the garment's silhouette is the mirrored
  // front mask). Empty: the mirrored-front heuristic (when enabled).
  cv::Mat back_image;
  Painter* painter = nullptr;  // null: the classical painter
  std::string prompt = "a garment";
};

struct TextureResult {
  cv::Mat texture;   // CV_8UC3 BGR atlas, OBJ convention (v = 0 at the bottom row)
  // CV_8U per texel: 0 gutter beyond the padding, 1 padding, 2 harmonic fill, 3 front/back
  // images, 4 painted views.
  cv::Mat source;
  nlohmann::json report;  // per view coverage, fractions by source, timings
};

enum TexelSource : unsigned char {
  kTexelGutter = 0,
  kTexelPadding = 1,
  kTexelHarmonic = 2,
  kTexelImage = 3,
  kTexelPaintedView = 4
};

// mesh: the garment in the image's frame (pixel = A (x, y, 1)) with UVs; image_bgr: 8-bit BGR;
// mask: CV_8U of the image's size, nonzero on the garment (empty: every pixel). Throws
// InvalidInputError for a mesh without UVs, size mismatches or a bad A.
TextureResult estimate_texture(const TriMesh& mesh, const cv::Mat& image_bgr, const cv::Mat& mask,
                               const PixelFromXy& A, const TextureInputs& extra = {},
                               const TextureOptions& options = {});

// The back camera of the mirrored-front heuristic: the image camera turned around the vertical
// axis (eye on -Z looking toward +Z, same framing), so that the front image flipped horizontally
// is what it sees: a point (x, y, z) lands at pixel (W - px, py) where the front has (px, py).
Camera mirrored_back_camera(const Camera& front);

}  // namespace gg
