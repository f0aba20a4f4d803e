#include "gg/texture/fabric_print.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "gg/core/errors.h"

namespace gg {

namespace {

cv::Mat ellipse(int d) {
  d = std::max(1, d | 1);
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(d, d));
}

}  // namespace

FabricPrint separate_fabric_print(const cv::Mat& image, const cv::Mat& mask_in,
                                  const FabricPrintOptions& o) {
  if (image.empty() || image.type() != CV_8UC3 || mask_in.size() != image.size() ||
      mask_in.type() != CV_8U) {
    throw InvalidInputError("fabric/print: needs an 8-bit BGR image and an 8-bit mask of its size");
  }
  FabricPrint out;
  out.print = cv::Mat::zeros(image.size(), CV_8U);
  out.fabric = image.clone();
  const double scale =
      std::min(1.0, double(o.work_side) / std::max(image.cols, image.rows));
  cv::Mat small, mask;
  cv::resize(image, small, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::resize(mask_in, mask, small.size(), 0, 0, cv::INTER_NEAREST);
  mask = mask != 0;
  // Away from the outline: anti-aliased edge pixels mix in the background.
  cv::erode(mask, mask, ellipse(3));
  const int garment = cv::countNonZero(mask);
  if (garment < 50) return out;

  cv::Mat f, lab;
  small.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(f, lab, cv::COLOR_BGR2Lab);
  std::vector<cv::Point> pts;
  cv::findNonZero(mask, pts);
  cv::Mat samples(int(pts.size()), 3, CV_32F);
  for (size_t i = 0; i < pts.size(); ++i) {
    const cv::Vec3f c = lab.at<cv::Vec3f>(pts[i]);
    for (int k = 0; k < 3; ++k) samples.at<float>(int(i), k) = c[k];
  }
  const int K = std::min<int>(o.clusters, int(pts.size()));
  cv::Mat labels, centres;
  cv::RNG& rng = cv::theRNG();
  const uint64_t saved = rng.state;
  rng.state = 0x2545F4914F6CDD1DULL;
  cv::kmeans(samples, K, labels, cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 20, 0.5),
             2, cv::KMEANS_PP_CENTERS, centres);
  rng.state = saved;

  // Spread: in how many grid cells of the garment's box a cluster has at least 3% of the pixels.
  const cv::Rect box = cv::boundingRect(mask);
  const int G = std::max(1, o.grid);
  std::vector<int> cell_total(G * G, 0);
  std::vector<std::vector<int>> cell_count(K, std::vector<int>(G * G, 0));
  std::vector<int> area(K, 0);
  for (size_t i = 0; i < pts.size(); ++i) {
    const int cx = std::min(G - 1, (pts[i].x - box.x) * G / std::max(1, box.width));
    const int cy = std::min(G - 1, (pts[i].y - box.y) * G / std::max(1, box.height));
    const int l = labels.at<int>(int(i));
    ++cell_total[cy * G + cx];
    ++cell_count[l][cy * G + cx];
    ++area[l];
  }
  int cells = 0;
  const int min_cell = std::max(1, int(0.3 * double(box.area()) / (G * G)));
  for (int c = 0; c < G * G; ++c) cells += cell_total[c] >= min_cell ? 1 : 0;
  std::vector<char> fabric(K, 0);
  for (int l = 0; l < K; ++l) {
    int present = 0;
    for (int c = 0; c < G * G; ++c) {
      if (cell_total[c] >= min_cell && cell_count[l][c] >= 0.03 * cell_total[c]) ++present;
    }
    const double spread = cells ? double(present) / cells : 0.0;
    fabric[l] = spread >= o.spread_cells || area[l] >= o.fabric_area * garment;
    out.fabric_colours += fabric[l];
  }
  if (out.fabric_colours == 0) return out;

  // Print candidates: far from every fabric colour.
  cv::Mat cand = cv::Mat::zeros(small.size(), CV_8U);
  const float t2 = float(o.print_delta_e * o.print_delta_e);
  for (const cv::Point& p : pts) {
    const cv::Vec3f c = lab.at<cv::Vec3f>(p);
    float best = 1e30f;
    for (int l = 0; l < K; ++l) {
      if (!fabric[l]) continue;
      const cv::Vec3f d = c - cv::Vec3f(centres.at<float>(l, 0), centres.at<float>(l, 1), centres.at<float>(l, 2));
      best = std::min(best, d.dot(d));
    }
    if (best > t2) cand.at<uchar>(p) = 255;
  }
  // Letters into words, words into a block; a block is print when it is localised.
  const int side = std::max(box.width, box.height);
  cv::Mat blocks;
  cv::morphologyEx(cand, blocks, cv::MORPH_CLOSE, ellipse(std::max(3, side / 25)));
  cv::Mat cl, stats, centroids;
  const int n = cv::connectedComponentsWithStats(blocks, cl, stats, centroids, 8, CV_32S);
  cv::Mat print_small = cv::Mat::zeros(small.size(), CV_8U);
  const int min_area = std::max(4, garment / 2000);
  for (int i = 1; i < n; ++i) {
    const int a = stats.at<int>(i, cv::CC_STAT_AREA);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    if (a < min_area || a > o.max_print_area * garment) continue;
    if (w > 0.9 * box.width && h > 0.9 * box.height) continue;  // all over: a pattern, not a print
    print_small.setTo(255, cl == i);
  }
  // Grow over the print's anti-aliased rim; stay inside the garment.
  cv::dilate(print_small, print_small, ellipse(5));
  cv::Mat inside;
  cv::resize(mask_in != 0, inside, small.size(), 0, 0, cv::INTER_NEAREST);
  print_small &= inside;
  out.print_fraction = double(cv::countNonZero(print_small)) / std::max(1, cv::countNonZero(inside));
  if (cv::countNonZero(print_small) == 0) return out;

  // Inpaint at the work resolution, from fabric only: the background outside the garment must not
  // bleed in, so it is inpainted too (and discarded).
  cv::Mat filled;
  cv::inpaint(small, print_small | ~inside, filled, 5.0, cv::INPAINT_TELEA);
  cv::Mat up, print_up;
  cv::resize(filled, up, image.size(), 0, 0, cv::INTER_LINEAR);
  cv::resize(print_small, print_up, image.size(), 0, 0, cv::INTER_LINEAR);
  out.print = print_up > 0;
  up.copyTo(out.fabric, out.print);
  return out;
}

}  // namespace gg
