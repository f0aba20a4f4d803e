#include "gg/eval/silhouette.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace gg {

SilhouetteWindow window_around(const MatX3d& A, const MatX3d& B, int size) {
  Eigen::RowVector2d lo = A.leftCols<2>().colwise().minCoeff().cwiseMin(B.leftCols<2>().colwise().minCoeff());
  Eigen::RowVector2d hi = A.leftCols<2>().colwise().maxCoeff().cwiseMax(B.leftCols<2>().colwise().maxCoeff());
  const double side = 1.05 * std::max((hi - lo).maxCoeff(), 1e-12);
  const Eigen::RowVector2d c = 0.5 * (lo + hi);
  return {c.x() - 0.5 * side, c.y() - 0.5 * side, side, size};
}

cv::Mat front_silhouette(const MatX3d& V, const MatX3i& F, const SilhouetteWindow& w) {
  cv::Mat mask = cv::Mat::zeros(w.size, w.size, CV_8U);
  constexpr int kShift = 4;  // sub-pixel precision for fillConvexPoly
  const double s = w.size / w.side * (1 << kShift);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    cv::Point pts[3];
    for (int k = 0; k < 3; ++k) {
      const auto p = V.row(F(f, k));
      // Image rows grow downward, so y is flipped.
      pts[k] = cv::Point(int(std::lround((p.x() - w.x0) * s)),
                         int(std::lround((w.y0 + w.side - p.y()) * s)));
    }
    cv::fillConvexPoly(mask, pts, 3, cv::Scalar(255), cv::LINE_8, kShift);
  }
  return mask;
}

cv::Mat silhouette_in_image(const MatX3d& V, const MatX3i& F, const Eigen::Matrix<double, 2, 3>& A,
                            int width, int height) {
  cv::Mat mask = cv::Mat::zeros(height, width, CV_8U);
  constexpr int kShift = 4;
  const double s = 1 << kShift;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    cv::Point pts[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = A * Eigen::Vector3d(V(F(f, k), 0), V(F(f, k), 1), 1.0);
      // Pixel centres are at +0.5: fillConvexPoly's integer grid is the pixel centres.
      pts[k] = cv::Point(int(std::lround((p.x() - 0.5) * s)), int(std::lround((p.y() - 0.5) * s)));
    }
    cv::fillConvexPoly(mask, pts, 3, cv::Scalar(255), cv::LINE_8, kShift);
  }
  return mask;
}

double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size());
  const int inter = cv::countNonZero(a & b);
  const int uni = cv::countNonZero(a | b);
  return uni == 0 ? 1.0 : double(inter) / uni;
}

}  // namespace gg
