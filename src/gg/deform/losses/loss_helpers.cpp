#include "gg/deform/losses/loss_helpers.h"

#include <algorithm>
#include <utility>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg::loss_detail {

void check_faces(const Eigen::Ref<const MatX3i>& F, Eigen::Index num_vertices,
                 const std::string& who) {
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0 || F(f, k) >= num_vertices) {
        throw InvalidInputError(
            fmt::format("{}: face {} references vertex {}, but there are {} "
                        "vertices",
                        who, f, F(f, k), num_vertices));
      }
    }
  }
}

}  // namespace gg::loss_detail
