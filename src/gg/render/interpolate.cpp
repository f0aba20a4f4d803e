#include "gg/render/interpolate.h"

#include "gg/core/errors.h"
#include "gg/core/parallel.h"

namespace gg {

std::vector<double> interpolate(const Eigen::Ref<const MatXd>& attr,
                                const Eigen::Ref<const MatX3i>& attr_F, const RasterOutput& rast) {
  const int C = static_cast<int>(attr.cols());
  const std::size_t np = rast.num_pixels();
  std::vector<double> out(np * C, 0.0);
  parallel_for(np, [&](std::size_t b, std::size_t e) {
    for (std::size_t p = b; p < e; ++p) {
      const int f = rast.tri[p];
      if (f < 0) continue;
      const double u = rast.bary[2 * p], v = rast.bary[2 * p + 1], w = 1.0 - u - v;
      const int i0 = attr_F(f, 0), i1 = attr_F(f, 1), i2 = attr_F(f, 2);
      for (int c = 0; c < C; ++c)
        out[p * C + c] = u * attr(i0, c) + v * attr(i1, c) + w * attr(i2, c);
    }
  }, 4096);
  return out;
}

void interpolate_backward(const Eigen::Ref<const MatXd>& attr,
                          const Eigen::Ref<const MatX3i>& attr_F, const RasterOutput& rast,
                          const std::vector<double>& d_out, MatXd* d_attr,
                          std::vector<double>* d_bary) {
  const int C = static_cast<int>(attr.cols());
  const std::size_t np = rast.num_pixels();
  if (d_out.size() != np * C)
    throw InvalidInputError("interpolate_backward: gradient size does not match the image");
  if (d_bary) {
    d_bary->assign(2 * np, 0.0);
    parallel_for(np, [&](std::size_t b, std::size_t e) {
      for (std::size_t p = b; p < e; ++p) {
        const int f = rast.tri[p];
        if (f < 0) continue;
        const int i0 = attr_F(f, 0), i1 = attr_F(f, 1), i2 = attr_F(f, 2);
        double gu = 0, gv = 0;
        for (int c = 0; c < C; ++c) {
          const double g = d_out[p * C + c];
          gu += g * (attr(i0, c) - attr(i2, c));
          gv += g * (attr(i1, c) - attr(i2, c));
        }
        (*d_bary)[2 * p] = gu;
        (*d_bary)[2 * p + 1] = gv;
      }
    }, 4096);
  }
  if (d_attr) {
    // Serial scatter in pixel order: deterministic, and cheap next to the other passes.
    for (std::size_t p = 0; p < np; ++p) {
      const int f = rast.tri[p];
      if (f < 0) continue;
      const double u = rast.bary[2 * p], v = rast.bary[2 * p + 1], w = 1.0 - u - v;
      const int i0 = attr_F(f, 0), i1 = attr_F(f, 1), i2 = attr_F(f, 2);
      for (int c = 0; c < C; ++c) {
        const double g = d_out[p * C + c];
        (*d_attr)(i0, c) += u * g;
        (*d_attr)(i1, c) += v * g;
        (*d_attr)(i2, c) += w * g;
      }
    }
  }
}

}  // namespace gg
