#include "gg/guide/segment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

constexpr double kMinMaskFraction = 0.005;
// A keyed candidate smaller than this share of the picture is the remnant of a leak, not a garment.
constexpr double kViableFraction = 0.03;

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

// The background as a smooth colour field: affine in (x, y) plus a radial term r² (r from the
// image centre) per Lab channel, fitted to the border ring by least squares with outliers
// (garment pixels on the border) rejected, so a studio gradient and a lens's vignette (a backdrop
// brighter in the middle than at the corners) are background everywhere, not just at the mean
// colour. Not a general quadratic: the interior is only seen through the border, where a full
// quadratic can bulge in the middle; the radial term's one coefficient is what the border's
// corners differ from its edge midpoints, and the centre differs from those by as much.
struct BackgroundModel {
  cv::Mat lab;           // CV_32FC3, the model's colour at every pixel
  float spread = 0.0f;   // robust spread (1.4826 MAD) of the border's distances to the model
  float median = 0.0f;   // median border distance
  double inlier_fraction = 1.0;
};

BackgroundModel fit_background(const cv::Mat& lab, int ring) {
  const int w = std::max(1, std::min({ring, lab.rows / 2, lab.cols / 2}));
  std::vector<cv::Point> pts;
  for (int y = 0; y < lab.rows; ++y) {
    const bool full_row = y < w || y >= lab.rows - w;
    for (int x = 0; x < lab.cols; ++x) {
      if (full_row || x < w || x >= lab.cols - w) pts.emplace_back(x, y);
    }
  }
  constexpr int kTerms = 4;
  const double sx = 2.0 / std::max(1, lab.cols - 1), sy = 2.0 / std::max(1, lab.rows - 1);
  auto features = [&](double x, double y, double* f) {
    const double u = x * sx - 1.0, v = y * sy - 1.0;
    f[0] = 1.0; f[1] = u; f[2] = v; f[3] = u * u + v * v;
  };
  std::vector<char> use(pts.size(), 1);
  cv::Mat coef(kTerms, 3, CV_64F, cv::Scalar(0));
  std::vector<float> dist(pts.size());
  float med_d = 0.0f, mad = 0.0f;
  for (int round = 0; round < 4; ++round) {
    int n = 0;
    for (char u : use) n += u;
    if (n < 12) break;
    cv::Mat A(n, kTerms, CV_64F), B(n, 3, CV_64F);
    int row = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!use[i]) continue;
      features(pts[i].x, pts[i].y, A.ptr<double>(row));
      const cv::Vec3f c = lab.at<cv::Vec3f>(pts[i]);
      for (int k = 0; k < 3; ++k) B.at<double>(row, k) = c[k];
      ++row;
    }
    if (round == 0) {
      // Start from the median colour: a least-squares fit to every border pixel would lean toward
      // garment pixels on the border before they can be rejected.
      coef.setTo(0);
      std::vector<float> chan(static_cast<size_t>(n));
      for (int k = 0; k < 3; ++k) {
        for (int i = 0; i < n; ++i) chan[static_cast<size_t>(i)] = static_cast<float>(B.at<double>(i, k));
        coef.at<double>(0, k) = median_of(chan);
      }
    } else {
      cv::solve(A, B, coef, cv::DECOMP_SVD);
    }
    for (size_t i = 0; i < pts.size(); ++i) {
      double f[kTerms];
      features(pts[i].x, pts[i].y, f);
      const cv::Vec3f c = lab.at<cv::Vec3f>(pts[i]);
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k) {
        double m = 0.0;
        for (int j = 0; j < kTerms; ++j) m += f[j] * coef.at<double>(j, k);
        d2 += (c[k] - m) * (c[k] - m);
      }
      dist[i] = static_cast<float>(std::sqrt(d2));
    }
    med_d = median_of(dist);
    std::vector<float> dev(dist.size());
    for (size_t i = 0; i < dist.size(); ++i) dev[i] = std::abs(dist[i] - med_d);
    mad = median_of(dev);
    const float cut = std::max(med_d + 4.0f * 1.4826f * mad, 6.0f);
    for (size_t i = 0; i < pts.size(); ++i) use[i] = dist[i] <= cut ? 1 : 0;
  }
  BackgroundModel m;
  m.lab.create(lab.size(), CV_32FC3);
  for (int y = 0; y < lab.rows; ++y) {
    cv::Vec3f* row = m.lab.ptr<cv::Vec3f>(y);
    for (int x = 0; x < lab.cols; ++x) {
      double f[kTerms];
      features(x, y, f);
      for (int k = 0; k < 3; ++k) {
        double v = 0.0;
        for (int j = 0; j < kTerms; ++j) v += f[j] * coef.at<double>(j, k);
        row[x][k] = static_cast<float>(v);
      }
    }
  }
  m.median = med_d;
  m.spread = 1.4826f * mad;
  return m;
}

// What keying needs of the picture at work resolution, whatever the threshold: its colours in Lab,
// the background model and the edges, shared by every keyed candidate.
struct KeyingImage {
  cv::Mat lab;            // CV_32FC3
  BackgroundModel bg;
  int ring = 2;           // width of the border ring the model was fitted to
  cv::Mat edges;          // strong intensity/colour edges (Canny), dilated by one pixel
  cv::Mat outline_edges;  // strong or faint edges: where a candidate's outline may sit
};

KeyingImage keying_image(const cv::Mat& small_bgr) {
  KeyingImage im;
  cv::Mat blurred, f;
  cv::GaussianBlur(small_bgr, blurred, cv::Size(3, 3), 0.0);
  blurred.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(f, im.lab, cv::COLOR_BGR2Lab);
  im.ring = std::max(2, static_cast<int>(std::lround(0.01 * std::max(im.lab.cols, im.lab.rows))));
  im.bg = fit_background(im.lab, im.ring);
  // Strong edges: a garment's outline is a step, a cast shadow or a backdrop gradient a ramp.
  cv::Mat gray;
  cv::cvtColor(blurred, gray, cv::COLOR_BGR2GRAY);
  cv::Canny(gray, im.edges, 45.0, 90.0, 3, true);
  cv::dilate(im.edges, im.edges, ellipse_kernel(3));
  // Faint edges, on a smoother image: the outline of a garment a few shades off the background
  // (white on white) is a step too small for the strong edges but well above the noise.
  cv::Mat smooth, faint;
  cv::GaussianBlur(gray, smooth, cv::Size(5, 5), 0.0);
  cv::Canny(smooth, faint, 12.0, 24.0, 3, true);
  cv::dilate(faint, faint, ellipse_kernel(3));
  im.outline_edges = im.edges | faint;
  return im;
}

// The result of keying at one threshold: the background-likeness of every pixel.
struct KeyingMaps {
  cv::Mat bg_like;      // colour within the threshold of the background model
  cv::Mat shadow_like;  // darker than the model with the model's chroma (a cast shadow)
  double threshold = 0.0;
};

// `threshold_scale` < 1 keys closer to the background colour (a garment of nearly the background's
// colour), never below the border's own noise (median + 3 spreads, at least 1 Delta E).
KeyingMaps keying_maps(const KeyingImage& im, double threshold_scale, std::vector<std::string>& warnings) {
  const cv::Mat& lab = im.lab;
  const BackgroundModel& bg = im.bg;
  const int ring = im.ring;
  // Distance (Delta E) beyond which a pixel is not background: a floor a little above JPEG noise
  // (a light grey garment on white is Delta E 8-10 away), wider for noisy backgrounds, capped so
  // a busy border does not swallow the garment.
  const float noise_floor = std::max(1.0f, bg.median + 3.0f * bg.spread);
  const float threshold = std::max(noise_floor, static_cast<float>(threshold_scale) *
                                                    std::clamp(bg.median + 6.0f * bg.spread, 4.0f, 30.0f));
  const float chroma_threshold = std::max(threshold, static_cast<float>(6.0 * threshold_scale));

  KeyingMaps maps;
  maps.threshold = threshold;
  maps.bg_like.create(lab.size(), CV_8U);
  maps.shadow_like.create(lab.size(), CV_8U);
  size_t border_total = 0, border_in = 0;
  const float t2 = threshold * threshold;
  for (int y = 0; y < lab.rows; ++y) {
    const cv::Vec3f* row = lab.ptr<cv::Vec3f>(y);
    const cv::Vec3f* model = bg.lab.ptr<cv::Vec3f>(y);
    unsigned char* out = maps.bg_like.ptr<unsigned char>(y);
    unsigned char* sh = maps.shadow_like.ptr<unsigned char>(y);
    const bool border_row = y < ring || y >= lab.rows - ring;
    for (int x = 0; x < lab.cols; ++x) {
      const cv::Vec3f d = row[x] - model[x];
      out[x] = d.dot(d) <= t2 ? 255 : 0;
      const float chroma = std::sqrt(d[1] * d[1] + d[2] * d[2]);
      // A shadow darkens by up to ~45% of L* and keeps the hue.
      sh[x] = (d[0] < 0.0f && d[0] > -0.45f * model[x][0] && chroma <= chroma_threshold) ? 255 : 0;
      if (border_row || x < ring || x >= lab.cols - ring) {
        ++border_total;
        border_in += out[x] ? 1 : 0;
      }
    }
  }
  const double inlier_fraction = border_total ? double(border_in) / double(border_total) : 1.0;
  if (inlier_fraction < 0.6 && threshold_scale == 1.0) {
    warnings.push_back(fmt::format(
        "the image border is not a plain colour (only {:.0f}% of its pixels match the background); "
        "the segmentation may be wrong, consider --mask",
        100.0 * inlier_fraction));
  }
  return maps;
}

cv::Mat foreground_from_background(const cv::Mat& passable) {
  cv::Mat background = reached_from_border(passable);
  cv::Mat fg = (background == 0);
  cv::morphologyEx(fg, fg, cv::MORPH_OPEN, ellipse_kernel(3));
  return fg;
}

// The boundary pixels of `mask` (inner 1-pixel ring).
cv::Mat boundary_of(const cv::Mat& mask) {
  cv::Mat eroded;
  cv::erode(mask, eroded, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::Mat b = mask & ~eroded;
  return b;
}

double perimeter_of(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  double p = 0.0;
  for (const auto& c : contours) p += cv::arcLength(c, true);
  return p;
}

cv::Mat convex_hull_mask(const cv::Mat& mask) {
  std::vector<cv::Point> pts;
  cv::findNonZero(mask, pts);
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8U);
  if (pts.size() < 3) return out;
  std::vector<cv::Point> hull;
  cv::convexHull(pts, hull);
  cv::fillConvexPoly(out, hull, cv::Scalar(255));
  return out;
}

// Shape measurements of a candidate mask.
struct MaskShape {
  double compactness = 0.0;    // hull perimeter / perimeter, 1 for a convex shape, ~0.3 for a comb
  double edge_support = 0.0;   // fraction of boundary pixels on a strong edge
  double largest_fraction = 1.0;  // largest component's share of the foreground before cleaning
};

MaskShape measure(const cv::Mat& raw, const cv::Mat& mask, const cv::Mat& edges) {
  MaskShape s;
  const double p = perimeter_of(mask);
  s.compactness = p > 0 ? std::min(1.0, perimeter_of(convex_hull_mask(mask)) / p) : 0.0;
  const cv::Mat b = boundary_of(mask);
  const int nb = cv::countNonZero(b);
  s.edge_support = nb > 0 ? double(cv::countNonZero(b & edges)) / nb : 0.0;
  const int total = cv::countNonZero(raw);
  s.largest_fraction = total > 0 ? double(cv::countNonZero(largest_component(raw))) / total : 1.0;
  return s;
}

// The share of the largest component in the significant (>= 0.5% of the image) components of
// `raw`: 1 for one garment, lower for a garment the keying broke into pieces.
double largest_share(const cv::Mat& raw) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(raw, labels, stats, centroids, 8, CV_32S);
  const int min_area = std::max(1, static_cast<int>(0.005 * double(raw.total())));
  int largest = 0;
  long total = 0;
  for (int i = 1; i < n; ++i) {
    const int a = stats.at<int>(i, cv::CC_STAT_AREA);
    if (a < min_area) continue;
    total += a;
    largest = std::max(largest, a);
  }
  return total > 0 ? double(largest) / double(total) : 1.0;
}

// Number of separate gaps (teeth) that a closing with radius r fills into `mask`, counting gaps of
// at least 0.02% of the image.
int count_teeth(const cv::Mat& mask, int r) {
  cv::Mat closed;
  cv::morphologyEx(mask, closed, cv::MORPH_CLOSE, ellipse_kernel(2 * r + 1));
  cv::Mat gaps = fill_holes(closed) & ~mask;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(gaps, labels, stats, centroids, 8, CV_32S);
  const int min_area = std::max(4, static_cast<int>(0.0002 * double(mask.total())));
  int teeth = 0;
  for (int i = 1; i < n; ++i) teeth += stats.at<int>(i, cv::CC_STAT_AREA) >= min_area ? 1 : 0;
  return teeth;
}

struct Candidate {
  std::string name;
  cv::Mat mask;
  MaskShape shape;
  double score = 0.0;
  int closing_radius = 0;
  double fraction = 0.0;  // share of the picture the mask covers
};

// A keyed mask, checked for being comb-like (many narrow background teeth cut into it: stripes of
// the background's colour reaching the outline) or fragmented; either is repaired by the smallest
// morphological closing, from a geometric series, after which the mask is one piece and compact.
Candidate make_candidate(std::string name, const cv::Mat& raw, const cv::Mat& edges) {
  Candidate c;
  c.name = std::move(name);
  c.mask = clean_mask(raw);
  c.shape = measure(raw, c.mask, edges);
  const int side = std::max(raw.cols, raw.rows);
  const bool fragmented = largest_share(raw) < 0.9;
  const bool comb = c.shape.compactness < 0.6 || count_teeth(c.mask, std::max(2, side / 60)) >= 6;
  if (comb || fragmented) {
    for (double frac : {0.01, 0.02, 0.03, 0.045, 0.065}) {
      const int r = std::max(2, static_cast<int>(std::lround(frac * side)));
      cv::Mat closed;
      cv::morphologyEx(raw, closed, cv::MORPH_CLOSE, ellipse_kernel(2 * r + 1));
      const bool one_piece = largest_share(closed) >= 0.97;
      cv::Mat cleaned = clean_mask(closed);
      c.mask = cleaned;
      c.closing_radius = r;
      c.shape = measure(closed, cleaned, edges);
      if (one_piece && c.shape.compactness >= 0.6 && count_teeth(cleaned, std::max(2, side / 60)) < 6) break;
    }
    c.name += "+closing";
  }
  // A good mask is compact and its outline sits on the picture's edges.
  c.score = c.shape.edge_support * c.shape.compactness;
  return c;
}

// GrabCut initialised from `keyed`: definite background outside the keyed rectangle (the mask's
// bounding box grown by a band), probable background inside it, probable foreground inside the
// keyed mask's convex hull within a band of the mask, definite foreground in the eroded core.
cv::Mat refine_grabcut(const cv::Mat& small_bgr, const cv::Mat& keyed) {
  const int side = std::max(keyed.cols, keyed.rows);
  const int band = std::max(2, static_cast<int>(std::lround(0.02 * side)));
  cv::Mat eroded, dilated;
  cv::erode(keyed, eroded, ellipse_kernel(2 * band + 1));
  cv::dilate(keyed, dilated, ellipse_kernel(2 * band + 1));
  const cv::Rect full(0, 0, keyed.cols, keyed.rows);
  cv::Rect rect = cv::boundingRect(keyed);
  rect = cv::Rect(rect.x - band, rect.y - band, rect.width + 2 * band, rect.height + 2 * band) & full;
  const cv::Mat hull = convex_hull_mask(keyed);
  cv::Mat hull_band;
  cv::dilate(hull, hull_band, ellipse_kernel(2 * band + 1));
  cv::Mat in_rect = cv::Mat::zeros(keyed.size(), CV_8U);
  in_rect(rect).setTo(255);
  cv::Mat gc(keyed.size(), CV_8U, cv::Scalar(cv::GC_BGD));
  gc.setTo(cv::GC_PR_BGD, in_rect & hull_band);
  gc.setTo(cv::GC_PR_FGD, hull & dilated);
  gc.setTo(cv::GC_FGD, eroded);
  // Only the neighbourhood of the garment matters; far background adds cost, not information.
  cv::Rect roi(rect.x - band, rect.y - band, rect.width + 2 * band, rect.height + 2 * band);
  roi &= full;
  cv::Mat gc_roi = gc(roi);
  if (cv::countNonZero(gc_roi == cv::GC_BGD) == 0) {
    // No definite background left: let the keyed background along the window's edge be.
    cv::Mat ring = cv::Mat::zeros(gc_roi.size(), CV_8U);
    cv::rectangle(ring, cv::Rect(0, 0, ring.cols, ring.rows), cv::Scalar(255), 1);
    gc_roi.setTo(cv::GC_BGD, ring & (keyed(roi) == 0));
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

cv::Mat clean_garment_mask(const cv::Mat& mask) { return clean_mask(mask > 0); }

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
  // Two keyed candidates: the plain flood over background-coloured pixels, and the edge-aware
  // one that also passes cast shadows but never crosses a strong edge (so a leak into a stripe of
  // the background's colour stops where the stripe meets a dark one). A candidate is viable when it
  // covers at least kViableFraction of the picture: a leak that swallowed the garment leaves a
  // small crisp piece (a print, a logo) whose outline and compactness score well but which is not
  // the garment. The garment may be nearly the background's colour (white on white), so the keying
  // is repeated closer to the background colour; the viable candidate with the best score over
  // all thresholds wins (at a threshold below the garment's contrast the flood stays out of it and
  // the outline sits on the picture's faint edges; above it the flood leaks and leaves a comb).
  const KeyingImage keyed_image = keying_image(small);
  std::vector<Candidate> candidates;
  std::vector<double> thresholds;  // the keying threshold each candidate came from
  size_t best = 0;
  // The three thresholds are independent: keyed in parallel, gathered in threshold order (the
  // same candidates, names and warnings for any thread count).
  constexpr double kThresholdScales[] = {1.0, 0.7, 0.5};
  constexpr std::size_t kLevels = std::size(kThresholdScales);
  std::vector<Candidate> level_candidates[kLevels];
  std::vector<std::string> level_warnings[kLevels];
  double level_threshold[kLevels] = {};
  parallel_for(kLevels, [&](std::size_t l0, std::size_t l1) {
    for (std::size_t l = l0; l < l1; ++l) {
      const double threshold_scale = kThresholdScales[l];
      const KeyingMaps level = keying_maps(keyed_image, threshold_scale, level_warnings[l]);
      std::vector<Candidate>& keyed = level_candidates[l];
      keyed.push_back(make_candidate("keying", foreground_from_background(level.bg_like), keyed_image.outline_edges));
      keyed.push_back(make_candidate(
          "edge-aware keying",
          foreground_from_background((level.bg_like | level.shadow_like) & ~keyed_image.edges),
          keyed_image.outline_edges));
      if (threshold_scale < 1.0) {
        for (auto& c : keyed) c.name += fmt::format(" (at {:.1f} Delta E)", level.threshold);
      }
      for (auto& c : keyed) c.fraction = cv::countNonZero(c.mask) / static_cast<double>(c.mask.total());
      level_threshold[l] = level.threshold;
    }
  }, 1);
  for (std::size_t l = 0; l < kLevels; ++l) {
    result.warnings.insert(result.warnings.end(), level_warnings[l].begin(), level_warnings[l].end());
    for (auto& c : level_candidates[l]) {
      candidates.push_back(std::move(c));
      thresholds.push_back(level_threshold[l]);
    }
  }
  // A leak only ever removes garment: among viable candidates (not a remnant, not the picture's
  // background keyed as garment), one much smaller than the largest unrepaired one is discounted
  // by the square root of its share of it.
  auto is_viable = [](const Candidate& c) {
    return c.fraction >= kViableFraction && c.fraction <= 0.9 && count_touched_borders(c.mask) < 3;
  };
  // A mask repaired by a closing is not evidence of the garment's extent (the closing adds area).
  double largest = 0.0, largest_closed = 0.0;
  for (const auto& c : candidates) {
    if (!is_viable(c)) continue;
    (c.closing_radius == 0 ? largest : largest_closed) = std::max(c.closing_radius == 0 ? largest : largest_closed, c.fraction);
  }
  if (largest == 0.0) largest = largest_closed;
  bool have_viable = false;
  for (size_t i = 0; i < candidates.size(); ++i) {
    Candidate& c = candidates[i];
    const bool viable = is_viable(c);
    if (viable) c.score *= std::sqrt(std::min(1.0, c.fraction / largest));
    if (i == 0 || (viable && !have_viable) || (viable == have_viable && c.score > candidates[best].score)) {
      best = i;
      have_viable = viable;
    }
  }
  result.key_threshold = thresholds[best];
  for (const auto& c : candidates) {
    result.candidates.push_back({c.name, c.score, c.shape.compactness, c.shape.edge_support});
  }
  cv::Mat mask = candidates[best].mask;
  result.method = candidates[best].name;
  double agreement = 1.0;
  if (options.grabcut && cv::countNonZero(mask) > 0 && cv::countNonZero(mask == 0) > 0) {
    cv::Mat refined = refine_grabcut(small, mask);
    agreement = iou(refined, mask);
    if (agreement >= 0.85) {
      mask = refined;
      result.method += "+grabcut";
    } else {
      result.warnings.push_back(fmt::format(
          "GrabCut disagreed with the keyed mask (IoU {:.2f}); kept the keyed mask", agreement));
    }
  }
  // Confidence: the colour-model refinement agrees with the keyed shape, and the outline lies on
  // edges of the picture (an outline guessed across a background-coloured stretch has none).
  const MaskShape final_shape = measure(mask, mask, keyed_image.edges);
  result.confidence = std::clamp(0.5 * agreement + 0.5 * final_shape.edge_support, 0.0, 1.0);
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
