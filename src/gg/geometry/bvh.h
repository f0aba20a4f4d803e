// Axis-aligned bounding-box tree over the triangles of a mesh, for overlap queries (self-
// intersection tests, broad phases of collision and closest-point searches). Built by median
// splits along the longest axis of the centroids' box, O(F log F).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct BvhNode {
  Eigen::AlignedBox3d box;
  int left = -1, right = -1;  // child nodes; -1 for a leaf
  int begin = 0, end = 0;     // leaf: faces face_order[begin .. end)
  bool is_leaf() const { return left < 0; }
};

class TriangleBvh {
 public:
  TriangleBvh() = default;
  // V: #V by 3 positions, F: #F by 3 triangles (valid indices). Leaves hold <= leaf_size faces.
  TriangleBvh(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
              int leaf_size = 4);

  const std::vector<BvhNode>& nodes() const { return nodes_; }  // nodes_[0] is the root
  const std::vector<int>& face_order() const { return order_; }
  const Eigen::AlignedBox3d& face_box(int f) const { return face_boxes_[f]; }
  bool empty() const { return nodes_.empty(); }

  // Calls visit(f) for every face whose box overlaps `box` (closed boxes; touching counts).
  template <class Visit>
  void for_each_overlap(const Eigen::AlignedBox3d& box, Visit&& visit) const {
    if (nodes_.empty()) return;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const BvhNode& n = nodes_[stack[--top]];
      if (!n.box.intersects(box)) continue;
      if (n.is_leaf()) {
        for (int i = n.begin; i < n.end; ++i) {
          if (face_boxes_[order_[i]].intersects(box)) visit(order_[i]);
        }
      } else {
        stack[top++] = n.left;
        stack[top++] = n.right;
      }
    }
  }

  // Faces whose boxes overlap `box`, in increasing order.
  std::vector<int> query_box(const Eigen::AlignedBox3d& box) const;

 private:
  int build(int begin, int end, int leaf_size, const std::vector<Eigen::Vector3d>& centroids);

  std::vector<BvhNode> nodes_;
  std::vector<int> order_;
  std::vector<Eigen::AlignedBox3d> face_boxes_;
};

}  // namespace gg
