// The image-embedding loss on the embeddings themselves: mean cosine distance between rows, value
// and gradient side by side (the gradient w.r.t. the pixels then comes from ImageEncoder::backward).
#pragma once

#include <Eigen/Core>

namespace gg {

// E, T: N by D (rows are embeddings; T is a constant target). Returns
//   L = (1/N) sum_i (1 - <E_i, T_i> / (max(|E_i|, eps) max(|T_i|, eps))),  eps = 1e-8,
// and, when dL_dE is not null, dL/dE (N by D). L is in [0, 2]; 0 when every E_i points like T_i.
double cosine_distance_loss(const Eigen::Ref<const Eigen::MatrixXd>& E,
                            const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::MatrixXd* dL_dE);

}  // namespace gg
