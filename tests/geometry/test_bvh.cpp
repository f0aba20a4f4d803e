#include <gtest/gtest.h>

#include <algorithm>

#include "gg/core/rng.h"
#include "gg/geometry/bvh.h"
#include "gg/mesh/primitives.h"

namespace gg {
namespace {

TEST(Bvh, BoxQueryMatchesBruteForce) {
  const TriMesh m = make_icosphere(1.0, 3);
  const TriangleBvh bvh(m.V, m.F);
  ASSERT_FALSE(bvh.empty());
  EXPECT_TRUE(bvh.nodes()[0].box.contains(Eigen::Vector3d(0.99, 0, 0)));
  std::vector<int> order = bvh.face_order();
  std::sort(order.begin(), order.end());
  for (int f = 0; f < m.num_faces(); ++f) ASSERT_EQ(order[f], f);
  for (int t = 0; t < 20; ++t) {
    const Eigen::Vector3d c(0.1 * t - 1.0, 0.5 * std::sin(t), 0.3 * std::cos(t));
    const Eigen::AlignedBox3d q(c - Eigen::Vector3d::Constant(0.2), c + Eigen::Vector3d::Constant(0.2));
    std::vector<int> brute;
    for (int f = 0; f < m.num_faces(); ++f)
      if (bvh.face_box(f).intersects(q)) brute.push_back(f);
    EXPECT_EQ(bvh.query_box(q), brute);
  }
}

TEST(Bvh, LeavesRespectLeafSize) {
  const TriMesh m = make_grid(1.0, 1.0, 10, 10);
  const TriangleBvh bvh(m.V, m.F, 3);
  int leaf_faces = 0;
  for (const BvhNode& n : bvh.nodes()) {
    if (!n.is_leaf()) {
      EXPECT_TRUE(n.box.contains(bvh.nodes()[n.left].box));
      EXPECT_TRUE(n.box.contains(bvh.nodes()[n.right].box));
      continue;
    }
    EXPECT_LE(n.end - n.begin, 3);
    leaf_faces += n.end - n.begin;
  }
  EXPECT_EQ(leaf_faces, m.num_faces());
}

TEST(Bvh, EmptyMesh) {
  const TriangleBvh bvh(MatX3d(0, 3), MatX3i(0, 3));
  EXPECT_TRUE(bvh.empty());
  EXPECT_TRUE(bvh.query_box(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones())).empty());
}

}  // namespace
}  // namespace gg
