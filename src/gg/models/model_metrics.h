// The model-based metrics of `garmentgen evaluate`: CLIP similarity of the textured result
// renders to the input picture (ImageEncoder) and LPIPS between result and guide renders
// (ImagePairMetric), on 8-bit BGR pictures as the evaluation renders them.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "gg/models/image_encoder.h"
#include "gg/models/image_pair_metric.h"
#include "gg/render/mesh_renderer.h"

namespace gg {

// An 8-bit BGR (or gray) picture as the RGB image the models take (values in [0, 1]).
RenderImage to_rgb_image(const cv::Mat& bgr);

// CLIP's crop of a picture: resized (area) so that its shorter side is `size`, then the centred
// size x size square.
cv::Mat clip_crop(const cv::Mat& bgr, int size);

// Per render: the cosine similarity of enc(render) and enc(clip_crop(picture)), in [-1, 1].
// Renders are embedded in batches of `batch`.
std::vector<double> clip_similarities(ImageEncoder& encoder, const cv::Mat& picture,
                                      const std::vector<cv::Mat>& renders, int batch = 12);

// Per pair: metric(a_i, b_i); a and b of one size each. Batches of `batch` pairs.
std::vector<double> lpips_distances(ImagePairMetric& metric, const std::vector<cv::Mat>& a,
                                    const std::vector<cv::Mat>& b, int batch = 12);

}  // namespace gg
