// Tiny TorchScript models with the interfaces garmentgen loads (docs/MODELS.md), built in C++ by
// the tests and saved to disk: the only test file that includes LibTorch is tiny_models.cpp.
#pragma once

#include <filesystem>

namespace gg::test {

// N x 3 x 224 x 224 -> N x dim: strided conv + tanh, strided conv + tanh, linear (seeded weights).
void write_tiny_encoder(const std::filesystem::path& file, int dim = 8, int seed = 1);
// N x 3 x 224 x 224 -> N x dim: projections on a few smooth (low-frequency) images, tanh, linear.
// Its gradient w.r.t. the pixels is smooth, which finite differences through a rasterizer need
// (a gradient that alternates at the pixel scale makes them noise-dominated).
void write_smooth_encoder(const std::filesystem::path& file, int dim = 6);
// N x 3 x S x S -> N x 3: the per-channel mean of the (normalised) input; shows exactly what
// garmentgen feeds a model.
void write_mean_encoder(const std::filesystem::path& file);
// Valid TorchScript, wrong contract: N x 3 x 1 output; and a tuple output.
void write_wrong_shape_encoder(const std::filesystem::path& file);
void write_tuple_encoder(const std::filesystem::path& file);
// LPIPS-style: forward(x, y) -> N, the mean squared difference of conv features of x and y.
void write_tiny_lpips(const std::filesystem::path& file);

}  // namespace gg::test
