#include "tiny_models.h"

#include <cmath>

#include <torch/script.h>

namespace gg::test {
namespace {

torch::Tensor seeded(std::vector<int64_t> shape, double scale, int seed) {
  torch::manual_seed(uint64_t(seed));
  return torch::randn(shape) * scale;
}

}  // namespace

void write_tiny_encoder(const std::filesystem::path& file, int dim, int seed) {
  torch::jit::Module m("TinyEncoder");
  m.register_parameter("w1", seeded({4, 3, 8, 8}, 0.15, seed), false);
  m.register_parameter("b1", seeded({4}, 0.1, seed + 1), false);
  m.register_parameter("w2", seeded({4, 4, 7, 7}, 0.1, seed + 2), false);
  m.register_parameter("b2", seeded({4}, 0.1, seed + 3), false);
  m.register_parameter("w3", seeded({64, dim}, 0.3, seed + 4), false);
  m.register_parameter("b3", seeded({dim}, 0.1, seed + 5), false);
  m.define(R"(
def forward(self, x):
    y = torch.tanh(torch.conv2d(x, self.w1, self.b1, [8, 8]))
    y = torch.tanh(torch.conv2d(y, self.w2, self.b2, [7, 7]))
    return torch.matmul(y.flatten(1), self.w3) + self.b3
)");
  m.save(file.string());
}

void write_smooth_encoder(const std::filesystem::path& file, int dim) {
  constexpr int S = 224, M = 8;
  torch::Tensor B = torch::empty({3, S, S, M}, torch::kFloat);
  auto b = B.accessor<float, 4>();
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < S; ++y)
      for (int x = 0; x < S; ++x)
        for (int j = 0; j < M; ++j) {
          const double u = double(x) / S, v = double(y) / S;
          b[c][y][x][j] = float(std::cos(3.14159 * ((j % 3) * u + (j / 3) * v) + 0.7 * c + 0.3 * j) * 4.0 / (S * S));
        }
  torch::jit::Module m("SmoothEncoder");
  m.register_buffer("basis", B.reshape({3 * S * S, M}));
  m.register_parameter("w", seeded({M, dim}, 0.8, 3), false);
  m.register_parameter("b", seeded({dim}, 0.2, 4), false);
  m.define(R"(
def forward(self, x):
    f = torch.tanh(torch.matmul(x.flatten(1), self.basis))
    return torch.matmul(f, self.w) + self.b
)");
  m.save(file.string());
}

void write_mean_encoder(const std::filesystem::path& file) {
  torch::jit::Module m("MeanEncoder");
  m.define(R"(
def forward(self, x):
    return x.mean([2, 3])
)");
  m.save(file.string());
}

void write_wrong_shape_encoder(const std::filesystem::path& file) {
  torch::jit::Module m("WrongShape");
  m.define(R"(
def forward(self, x):
    return x.mean([2, 3]).unsqueeze(2)
)");
  m.save(file.string());
}

void write_tuple_encoder(const std::filesystem::path& file) {
  torch::jit::Module m("Tuple");
  m.define(R"(
def forward(self, x):
    return (x.mean([2, 3]), x.mean([1, 2, 3]))
)");
  m.save(file.string());
}

void write_tiny_lpips(const std::filesystem::path& file) {
  torch::jit::Module m("TinyLpips");
  m.register_parameter("w", seeded({6, 3, 5, 5}, 0.2, 11), false);
  m.define(R"(
def forward(self, x, y):
    fx = torch.tanh(torch.conv2d(x, self.w, None, [2, 2]))
    fy = torch.tanh(torch.conv2d(y, self.w, None, [2, 2]))
    return ((fx - fy) * (fx - fy)).mean([1, 2, 3])
)");
  m.save(file.string());
}

}  // namespace gg::test
