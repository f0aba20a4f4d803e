#include "gg/geometry/bvh.h"

#include <algorithm>
#include <numeric>

namespace gg {

TriangleBvh::TriangleBvh(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                         int leaf_size) {
  const int nf = static_cast<int>(F.rows());
  if (nf == 0) return;
  face_boxes_.resize(nf);
  std::vector<Eigen::Vector3d> centroids(nf);
  for (int f = 0; f < nf; ++f) {
    Eigen::AlignedBox3d b;
    for (int k = 0; k < 3; ++k) b.extend(V.row(F(f, k)).transpose());
    face_boxes_[f] = b;
    centroids[f] = b.center();
  }
  order_.resize(nf);
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(2 * static_cast<std::size_t>(nf / std::max(1, leaf_size)) + 2);
  build(0, nf, std::max(1, leaf_size), centroids);
}

int TriangleBvh::build(int begin, int end, int leaf_size,
                       const std::vector<Eigen::Vector3d>& centroids) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, cbox;
  for (int i = begin; i < end; ++i) {
    box.extend(face_boxes_[order_[i]]);
    cbox.extend(centroids[order_[i]]);
  }
  nodes_[id].box = box;
  if (end - begin <= leaf_size) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  cbox.sizes().maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  // Ties broken by face index so the tree does not depend on the sort implementation.
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) {
                     const double ca = centroids[a][axis], cb = centroids[b][axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  const int left = build(begin, mid, leaf_size, centroids);
  const int right = build(mid, end, leaf_size, centroids);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

std::vector<int> TriangleBvh::query_box(const Eigen::AlignedBox3d& box) const {
  std::vector<int> out;
  for_each_overlap(box, [&](int f) { out.push_back(f); });
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace gg
