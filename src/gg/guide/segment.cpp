#include "gg/guide/segment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

constexpr double kMinMaskFraction = 0.005;

cv::Mat largest_component(const cv::Mat& mask) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  if (n <= 1) return cv::Mat::zeros(mask.size(), CV_8U);
  int best = 1;
  for (int i = 2; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  }
  cv::Mat out = (labels == best);
  return out;
}

// Pixels of `passable` (non-zero) connected to the image border through passable pixels
// (4-connectivity).
cv::Mat reached_from_border(const cv::Mat& passable) {
  cv::Mat padded;
  cv::Mat bin = (passable != 0);
  cv::copyMakeBorder(bin, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(255));
  cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(128), nullptr, cv::Scalar(0), cv::Scalar(0),
                4);
  cv::Mat inner = padded(cv::Rect(1, 1, passable.cols, passable.rows));
  cv::Mat out = (inner == 128);
  return out;
}

cv::Mat fill_holes(const cv::Mat& mask) {
  cv::Mat outside = reached_from_border(mask == 0);
  cv::Mat out = (outside == 0);
  return out;
}

cv::Mat clean_mask(const cv::Mat& mask) { return fill_holes(largest_component(mask)); }

double iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b);
  const double uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 1.0;
}

float median_of(std::vector<float> v) {
  if (v.empty()) return 0.0f;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The pixels of a ring `width` pixels wide along the image border, in row-major order.
template <typename T>
std::vector<T> border_pixels(const cv::Mat& img, int width) {
  std::vector<T> out;
  const int w = std::max(1, std::min({width, img.rows / 2, img.cols / 2}));
  for (int y = 0; y < img.rows; ++y) {
    const bool full_row = y < w || y >= img.rows - w;
    for (int x = 0; x < img.cols; ++x) {
      if (full_row || x < w || x >= img.cols - w) out.push_back(img.at<T>(y, x));
    }
  }
  return out;
}

cv::Mat downsample(const cv::Mat& img, int work_side, double* scale) {
  const int side = std::max(img.cols, img.rows);
  *scale = work_side > 0 && side > work_side ? static_cast<double>(work_side) / side : 1.0;
  if (*scale >= 1.0) return img;
  cv::Mat out;
  const cv::Size size(std::max(1, static_cast<int>(std::lround(img.cols * *scale))),
                      std::max(1, static_cast<int>(std::lround(img.rows * *scale))));
  cv::resize(img, out, size, 0, 0, cv::INTER_AREA);
  return out;
}

cv::Mat upsample_mask(const cv::Mat& small, cv::Size size) {
  if (small.size() == size) return small;
  cv::Mat up;
  cv::resize(small, up, size, 0, 0, cv::INTER_LINEAR);
  cv::Mat out = (up > 127);
  return out;
}

cv::Mat ellipse_kernel(int diameter) {
  diameter = std::max(1, diameter | 1);
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(diameter, diameter));
}

// Plain-background keying at work resolution; returns the cleaned foreground mask.
cv::Mat key_background(const cv::Mat& small_bgr, std::vector<std::string>& warnings) {
  cv::Mat blurred, f, lab;
  cv::GaussianBlur(small_bgr, blurred, cv::Size(3, 3), 0.0);
  blurred.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(f, lab, cv::COLOR_BGR2Lab);

  const int ring = std::max(2, static_cast<int>(std::lround(0.01 * std::max(lab.cols, lab.rows))));
  const std::vector<cv::Vec3f> border = border_pixels<cv::Vec3f>(lab, ring);
  std::vector<float> chan(border.size());
  cv::Vec3f med;
  for (int c = 0; c < 3; ++c) {
    for (size_t i = 0; i < border.size(); ++i) chan[i] = border[i][c];
    med[c] = median_of(chan);
  }
  std::vector<float> dist(border.size());
  for (size_t i = 0; i < border.size(); ++i) dist[i] = static_cast<float>(cv::norm(border[i] - med));
  const float med_d = median_of(dist);
  std::vector<float> dev(dist.size());
  for (size_t i = 0; i < dist.size(); ++i) dev[i] = std::abs(dist[i] - med_d);
  const float mad = median_of(dev);
  // Distance (Delta E) beyond which a pixel is not background: a floor for clean renders, wider
  // for noisy or shaded backgrounds, capped so a busy border does not swallow the garment.
  const float threshold = std::clamp(med_d + 6.0f * 1.4826f * mad, 10.0f, 30.0f);

  size_t inliers = 0;
  for (float d : dist) inliers += d <= threshold ? 1 : 0;
  const double inlier_fraction = border.empty() ? 1.0 : double(inliers) / double(border.size());
  if (inlier_fraction < 0.6) {
    warnings.push_back(fmt::format(
        "the image border is not a plain colour (only {:.0f}% of its pixels match the background); "
        "the segmentation may be wrong, consider --mask",
        100.0 * inlier_fraction));
  }

  cv::Mat bg_like(lab.size(), CV_8U);
  const float t2 = threshold * threshold;
  for (int y = 0; y < lab.rows; ++y) {
    const cv::Vec3f* row = lab.ptr<cv::Vec3f>(y);
    unsigned char* out = bg_like.ptr<unsigned char>(y);
    for (int x = 0; x < lab.cols; ++x) {
      const cv::Vec3f d = row[x] - med;
      out[x] = d.dot(d) <= t2 ? 255 : 0;
    }
  }
  cv::Mat background = reached_from_border(bg_like);
  cv::Mat fg = (background == 0);
  cv::morphologyEx(fg, fg, cv::MORPH_OPEN, ellipse_kernel(3));
  return clean_mask(fg);
}

// GrabCut initialised from `keyed`: definite foreground in the eroded core, definite background
// beyond the dilated mask, probable labels in the bands on either side of the keyed edge.
cv::Mat refine_grabcut(const cv::Mat& small_bgr, const cv::Mat& keyed) {
  const int side = std::max(keyed.cols, keyed.rows);
  const int band = std::max(2, static_cast<int>(std::lround(0.02 * side)));
  cv::Mat eroded, dilated;
  cv::erode(keyed, eroded, ellipse_kernel(2 * band + 1));
  cv::dilate(keyed, dilated, ellipse_kernel(2 * band + 1));
  cv::Mat gc(keyed.size(), CV_8U, cv::Scalar(cv::GC_BGD));
  gc.setTo(cv::GC_PR_BGD, dilated);
  gc.setTo(cv::GC_PR_FGD, keyed);
  gc.setTo(cv::GC_FGD, eroded);
  // Only the neighbourhood of the garment matters; far background adds cost, not information.
  const cv::Rect full(0, 0, keyed.cols, keyed.rows);
  cv::Rect roi = cv::boundingRect(dilated);
  roi = cv::Rect(roi.x - band, roi.y - band, roi.width + 2 * band, roi.height + 2 * band) & full;
  cv::Mat gc_roi = gc(roi);
  if (cv::countNonZero(gc_roi == cv::GC_BGD) == 0) {
    // No definite background left: let the ring along the window's edge be background.
    gc_roi.row(0).setTo(cv::GC_BGD);
    gc_roi.row(gc_roi.rows - 1).setTo(cv::GC_BGD);
    gc_roi.col(0).setTo(cv::GC_BGD);
    gc_roi.col(gc_roi.cols - 1).setTo(cv::GC_BGD);
  }
  cv::Mat roi_mask = gc_roi.clone();
  cv::Mat bgd_model, fgd_model;
  // GrabCut seeds its colour models with k-means on OpenCV's thread-local RNG: fix the seed so
  // the result does not depend on what ran before, and restore the caller's state afterwards.
  cv::RNG& rng = cv::theRNG();
  const uint64_t saved_state = rng.state;
  rng.state = 0x9e3779b97f4a7c15ULL;
  try {
    cv::grabCut(small_bgr(roi), roi_mask, cv::Rect(), bgd_model, fgd_model, 4,
                cv::GC_INIT_WITH_MASK);
  } catch (...) {
    rng.state = saved_state;
    throw;
  }
  rng.state = saved_state;
  roi_mask.copyTo(gc_roi);
  cv::Mat fg = (gc == cv::GC_FGD) | (gc == cv::GC_PR_FGD);
  return clean_mask(fg);
}

cv::Mat segment_sketch(const cv::Mat& bgr, int work_side) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<unsigned char> border = border_pixels<unsigned char>(gray, 2);
  std::vector<float> bf(border.begin(), border.end());
  const double paper = median_of(bf);
  cv::Mat tmp;
  const double otsu = cv::threshold(gray, tmp, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const double thr = std::max(1.0, std::min(otsu, paper - 25.0));
  cv::Mat strokes = (gray < thr);

  double scale = 1.0;
  cv::Mat small = downsample(strokes, work_side, &scale);
  small = (small > 0);  // a thin stroke must survive the area averaging
  const int side = std::max(small.cols, small.rows);
  const int k = std::max(3, static_cast<int>(std::lround(0.025 * side)));
  cv::Mat closed;
  cv::morphologyEx(small, closed, cv::MORPH_CLOSE, ellipse_kernel(k));
  cv::Mat outside = reached_from_border(closed == 0);
  cv::Mat garment = (outside == 0);
  garment = clean_mask(garment);
  return upsample_mask(garment, bgr.size());
}

void check_mask(const GarmentImage& image, const cv::Mat& mask, bool all_borders_fatal,
                SegmentResult& result) {
  const double total = static_cast<double>(mask.total());
  const double fraction = cv::countNonZero(mask) / total;
  if (fraction == 0.0) {
    throw InvalidInputError(fmt::format(
        "{}: no garment found (the mask is empty: nothing in the picture differs from its "
        "background); pass --mask or --sketch",
        image.path.string()));
  }
  if (fraction < kMinMaskFraction) {
    throw InvalidInputError(fmt::format(
        "{}: no garment found (the mask covers only {:.2f}% of the image, under {:.1f}%)",
        image.path.string(), 100.0 * fraction, 100.0 * kMinMaskFraction));
  }
  const int touched = count_touched_borders(mask);
  if (touched == 4 && all_borders_fatal) {
    throw InvalidInputError(fmt::format(
        "{}: the garment touches every image border; cannot tell garment from background "
        "(use a picture with background around the garment, or pass --mask)",
        image.path.string()));
  }
  if (touched > 0) {
    result.warnings.push_back(fmt::format("garment touches {} image border{}; it may be cropped",
                                          touched, touched == 1 ? "" : "s"));
  }
}

}  // namespace

int count_touched_borders(const cv::Mat& mask) {
  if (mask.empty()) return 0;
  int n = 0;
  n += cv::countNonZero(mask.row(0)) > 0 ? 1 : 0;
  n += cv::countNonZero(mask.row(mask.rows - 1)) > 0 ? 1 : 0;
  n += cv::countNonZero(mask.col(0)) > 0 ? 1 : 0;
  n += cv::countNonZero(mask.col(mask.cols - 1)) > 0 ? 1 : 0;
  return n;
}

SegmentResult segment_garment(const GarmentImage& image, const SegmentOptions& options) {
  if (image.bgr.empty() || image.bgr.type() != CV_8UC3) {
    throw InvalidInputError(
        fmt::format("{}: segmentation needs an 8-bit BGR image", image.path.string()));
  }
  SegmentResult result;
  if (!image.alpha.empty() && !options.sketch) {
    if (image.alpha.size() != image.bgr.size() || image.alpha.type() != CV_8UC1) {
      throw InvalidInputError(fmt::format("{}: alpha channel does not match the colour image",
                                          image.path.string()));
    }
    result.method = "alpha";
    result.mask = clean_mask(image.alpha > 127);
    // The alpha channel tells garment from background even when the garment is cropped.
    check_mask(image, result.mask, false, result);
    return result;
  }
  if (options.sketch) {
    result.method = "sketch";
    result.mask = segment_sketch(image.bgr, options.work_side);
    check_mask(image, result.mask, true, result);
    return result;
  }

  double scale = 1.0;
  const cv::Mat small = downsample(image.bgr, options.work_side, &scale);
  cv::Mat mask = key_background(small, result.warnings);
  result.method = "keying";
  if (options.grabcut && cv::countNonZero(mask) > 0 && cv::countNonZero(mask == 0) > 0) {
    cv::Mat refined = refine_grabcut(small, mask);
    const double agreement = iou(refined, mask);
    if (agreement >= 0.85) {
      mask = refined;
      result.method = "keying+grabcut";
    } else {
      result.warnings.push_back(fmt::format(
          "GrabCut disagreed with the keyed mask (IoU {:.2f}); kept the keyed mask", agreement));
    }
  }
  result.mask = upsample_mask(mask, image.bgr.size());
  check_mask(image, result.mask, true, result);
  return result;
}

cv::Mat read_mask(const fs::path& path, cv::Size size) {
  const GarmentImage img = load_garment_image(path);
  cv::Mat value;
  if (!img.alpha.empty()) {
    value = img.alpha;
  } else {
    cv::extractChannel(img.bgr, value, 2);  // the file's first channel (red, or the grey value)
  }
  cv::Mat mask = (value > 127);
  if (mask.size() != size) {
    const double ratio_mask = static_cast<double>(mask.cols) / mask.rows;
    const double ratio_image = static_cast<double>(size.width) / size.height;
    if (std::abs(ratio_mask / ratio_image - 1.0) > 0.01) {
      throw InvalidInputError(fmt::format(
          "{}: mask is {}x{} but the image is {}x{} (a different aspect ratio)", path.string(),
          mask.cols, mask.rows, size.width, size.height));
    }
    cv::Mat resized;
    cv::resize(mask, resized, size, 0, 0, cv::INTER_NEAREST);
    mask = resized;
  }
  return mask;
}

}  // namespace gg
