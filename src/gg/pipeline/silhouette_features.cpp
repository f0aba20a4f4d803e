#include "gg/pipeline/silhouette_features.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"

namespace gg {
namespace {

// The largest 8-connected region, cropped to its bounding box and scaled (keeping its aspect) to
// `side` pixels along its longer side.
cv::Mat normalised_region(const cv::Mat& mask, int side) {
  cv::Mat bin = mask > 127, labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(bin, labels, stats, centroids, 8);
  int best = -1;
  for (int i = 1; i < n; ++i)
    if (best < 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  if (best < 0) throw InvalidInputError("template selection: the mask is empty");
  const cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                     stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  cv::Mat region = labels(box) == best;
  const double s = double(side) / std::max(box.width, box.height);
  cv::Mat out;
  cv::resize(region, out, cv::Size(std::max(1, int(std::lround(box.width * s))), std::max(1, int(std::lround(box.height * s)))), 0,
             0, cv::INTER_AREA);
  return out > 127;
}

// Runs of inside pixels in row y at least `min_run` long: their count and the extent they span.
struct RowRuns {
  int count = 0, lo = -1, hi = -1;
  int inner_lo = -1, inner_hi = -1;  // the second run's start and the second-last run's end
};
RowRuns row_runs(const cv::Mat& m, int y, int min_run) {
  RowRuns r;
  const uchar* p = m.ptr<uchar>(y);
  for (int x = 0; x < m.cols;) {
    if (!p[x]) {
      ++x;
      continue;
    }
    int e = x;
    while (e < m.cols && p[e]) ++e;
    if (e - x >= min_run) {
      ++r.count;
      if (r.lo < 0) r.lo = x;
      if (r.count == 2) r.inner_lo = x;
      r.inner_hi = r.hi;  // the previous run's end: the second-last once the row is done
      r.hi = e - 1;
    }
    x = e;
  }
  return r;
}

}  // namespace

SilhouetteFeatures silhouette_features(const cv::Mat& mask) {
  const cv::Mat m = normalised_region(mask, 160);
  const int H = m.rows, W = m.cols, min_run = std::max(1, W / 50);
  SilhouetteFeatures f;
  f.aspect = std::log(double(H) / W);
  std::vector<RowRuns> rows(H);
  std::vector<double> extent(H, 0);
  double max_extent = 1;
  for (int y = 0; y < H; ++y) {
    rows[y] = row_runs(m, y, min_run);
    extent[y] = rows[y].count ? rows[y].hi - rows[y].lo + 1 : 0;
    max_extent = std::max(max_extent, extent[y]);
  }
  const auto mean_extent = [&](int y0, int y1) {
    double s = 0;
    for (int y = y0; y < y1; ++y) s += extent[y];
    return s / std::max(1, y1 - y0) / max_extent;
  };
  for (int i = 0; i < SilhouetteFeatures::kRows; ++i)
    f.width[i] = mean_extent(i * H / SilhouetteFeatures::kRows, std::max(i * H / SilhouetteFeatures::kRows + 1, (i + 1) * H / SilhouetteFeatures::kRows));
  const int band = std::max(1, H / 20);
  f.top_width = mean_extent(0, band);
  f.hem_width = mean_extent(H - band, H);
  // Leg gap: the rows, from near the bottom up, whose centre (the middle of the row's extent) is
  // outside with a lobe on either side; it must start within the bottom tenth (anti-aliased or
  // ragged hem rows below it are skipped), so a neckline between two straps does not count.
  const auto parted = [&](int y) {
    const RowRuns& r = rows[y];
    return r.count >= 2 && !m.at<uchar>(y, (r.lo + r.hi) / 2);
  };
  int row = H - 1;
  while (row >= H - std::max(1, H / 10) && !parted(row)) --row;
  int gap = 0;
  for (; row >= 0 && parted(row); --row) ++gap;
  f.leg_gap = gap >= std::max(2, H / 30) ? double(gap) / H : 0.0;  // a ragged hem row or two is no gap
  // A sleeve row: crossed three or more times with a body between the outer runs that straddles
  // the row's centre (at least a tenth of its extent on either side); a crotch slit beside a
  // ragged or slanted hem also crosses a row three times, but its inner runs are off-centre
  // slivers.
  std::vector<char> sleeve_row(H, 0);
  for (int y = 0; y < H; ++y) {
    const RowRuns& r = rows[y];
    const double c = 0.5 * (r.lo + r.hi), e = extent[y];
    sleeve_row[y] = r.count >= 3 && r.inner_lo < c - 0.1 * e && r.inner_hi > c + 0.1 * e;
  }
  int three = 0;
  for (int y = 0; y < H; ++y) three += sleeve_row[y];
  f.arm_gap = double(three) / H;
  // The lowest band of such rows at least H/30 tall (a ragged or rotated hem row is no sleeve).
  for (int y = H - 1, band_rows = 0; y >= 0; --y) {
    band_rows = sleeve_row[y] ? band_rows + 1 : 0;
    if (band_rows >= std::max(3, H / 30)) {
      f.sleeve_reach = double(y + band_rows) / H;
      break;
    }
  }
  // Torso: inner runs where sleeves stand apart, the whole extent elsewhere.
  std::vector<double> torso(H, 0);
  for (int y = 0; y < H; ++y)
    torso[y] = sleeve_row[y] ? rows[y].inner_hi - rows[y].inner_lo + 1 : extent[y];
  // The underarm (or a sleeveless garment's armhole bottom): the lowest row in the top 60% whose
  // torso extent differs by a quarter from the row a tenth of the height below (sleeves wider
  // above it, straps narrower); compared over that span so a slightly askew armhole still counts.
  // 0 when there is none (skirts, trousers: they widen gently from the waist).
  const int k = std::max(2, H / 10);
  int underarm = 0;
  for (int y = 3 * H / 5; y >= 0; --y)
    if (torso[y] <= 0.8 * torso[y + k] || torso[y] >= 1.25 * torso[y + k]) {
      underarm = y + k / 2;
      break;
    }
  // Neck: the top contour (first inside row) at the centre column against its highest point.
  const int cx = W / 2;
  int top_centre = H, top = H;
  for (int x = 0; x < W; ++x) {
    int y = 0;
    while (y < H && !m.at<uchar>(y, x)) ++y;
    top = std::min(top, y);
    if (std::abs(x - cx) <= std::max(1, W / 40)) top_centre = std::min(top_centre, y);
  }
  f.neck_dip = double(std::min(top_centre, H) - top) / H;
  // A deep armhole curving gradually from the strap to the side (a muscle tank, a cropped tank)
  // widens the torso by less than a quarter over any tenth of the height: in a garment with a
  // neckline (a dip of 4% of the height or more; skirts and trousers have a flat waistband) the
  // lowest row in the top 60% that widens by an eighth over the tenth of the height below it also
  // counts, where the widening then stops (the sides run straight on for another tenth, by 6%),
  // as a top's do below its armhole and a dress's flaring skirt does not; and only a tenth of the
  // height or more below the step found above (which then was the top of the curve: a strap's
  // foot), so a bodice's shallow armhole stays where the step puts it.
  if (f.neck_dip >= 0.04)
    for (int y = 3 * H / 5; y >= 0; --y)
      if (torso[y] <= 0.88 * torso[y + k] && torso[y + 2 * k] <= 1.06 * torso[y + k]) {
        if (y + k / 2 >= underarm + k) underarm = y + k / 2;
        break;
      }
  f.armhole = double(underarm) / H;
  std::vector<double> middle(torso.begin() + underarm, torso.begin() + std::min(H, underarm + std::max(1, 15 * H / 100)));
  std::nth_element(middle.begin(), middle.begin() + middle.size() / 2, middle.end());
  const double chest = std::max(1.0, middle[middle.size() / 2]);
  const auto mean_torso = [&](int y0, int y1) {
    double s = 0;
    for (int y = y0; y < y1; ++y) s += torso[y];
    return std::min(3.0, s / std::max(1, y1 - y0) / chest);
  };
  for (int i = 0; i < SilhouetteFeatures::kRows; ++i)
    f.torso[i] = mean_torso(i * H / SilhouetteFeatures::kRows, std::max(i * H / SilhouetteFeatures::kRows + 1, (i + 1) * H / SilhouetteFeatures::kRows));
  f.length_ratio = std::log(H / chest);
  f.flare = mean_torso(H - band, H);
  f.shoulder_ratio = std::min(3.0, f.top_width * max_extent / chest);
  const int step = std::max(2, 6 * H / 100);
  for (int y = 35 * H / 100; y + step < 9 * H / 10; ++y)
    if ((extent[y] - extent[y + step]) / max_extent >= 0.1) f.sleeve_end = std::max(f.sleeve_end, double(y + step) / H);
  f.sleeve_end = std::max(f.sleeve_end, f.sleeve_reach);
  // Crotch: the bottom contour (last inside row) the same way; the highest of the centre columns,
  // so a slit a few pixels wide counts.
  int bottom_centre = H, bottom = -1;
  for (int x = 0; x < W; ++x) {
    int y = H - 1;
    while (y >= 0 && !m.at<uchar>(y, x)) --y;
    bottom = std::max(bottom, y);
    if (std::abs(x - cx) <= std::max(1, W / 40)) bottom_centre = std::min(bottom_centre, y);
  }
  f.hem_dip = std::max(0.0, double(bottom - bottom_centre) / H);
  cv::Mat mirrored;
  cv::flip(m, mirrored, 1);
  const double inter = cv::countNonZero(m & mirrored), uni = cv::countNonZero(m | mirrored);
  f.symmetry = uni > 0 ? inter / uni : 1.0;
  return f;
}

cv::Mat upright_silhouette(const cv::Mat& mask, double max_deg) {
  const cv::Mat m = normalised_region(mask, 160);
  // Padded so a rotation keeps every inside pixel.
  cv::Mat padded;
  const int pad = 20;
  cv::copyMakeBorder(m, padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  const cv::Point2f centre(0.5f * padded.cols, 0.5f * padded.rows);
  cv::Mat best = padded;
  double best_iou = -1;
  for (double deg = -max_deg; deg <= max_deg + 1e-9; deg += 1.0) {
    cv::Mat r;
    cv::warpAffine(padded, r, cv::getRotationMatrix2D(centre, deg, 1.0), padded.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                   cv::Scalar(0));
    r = r > 127;
    const cv::Rect box = cv::boundingRect(r);
    if (box.area() == 0) continue;
    cv::Mat region = r(box), mirrored;
    cv::flip(region, mirrored, 1);
    const double uni = cv::countNonZero(region | mirrored);
    const double iou = uni > 0 ? cv::countNonZero(region & mirrored) / uni : 0.0;
    if (iou > best_iou + 1e-9) best_iou = iou, best = r;
  }
  return best;
}

cv::Mat without_thin_straps(const cv::Mat& mask, double fraction) {
  const cv::Mat m = normalised_region(mask, 160);
  const int k = std::max(3, int(std::lround(fraction * m.cols)) | 1);
  cv::Mat padded, opened;
  cv::copyMakeBorder(m, padded, 0, 0, k, k, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::morphologyEx(padded, opened, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, 1)));
  if (cv::countNonZero(opened) == 0) return padded;
  return opened;
}

double feature_distance(const SilhouetteFeatures& a, const SilhouetteFeatures& b) {
  double profile = 0, torso = 0;
  for (int i = 0; i < SilhouetteFeatures::kRows; ++i) {
    profile += std::abs(a.width[i] - b.width[i]);
    torso += std::abs(a.torso[i] - b.torso[i]);
  }
  profile /= SilhouetteFeatures::kRows;
  torso /= SilhouetteFeatures::kRows;
  // A notch of 5% of the height or more is a crotch (or a front left open): present or not.
  const auto notch = [](double dip) { return std::min(1.0, dip / 0.05); };
  // Sleeves on both: how far they spread is how the garment was laid, not what it is, so the
  // bounding box and the row extents (which include the sleeves) count less than the body's.
  const double spread = a.sleeve_end > 0 && b.sleeve_end > 0 ? 0.3 : 1.0;
  // Segmentation closes gaps (GrabCut fills the slit between legs that touch) but never opens
  // one: a template parting its legs more than the picture does costs less the more of a crotch
  // notch the picture still shows.
  const double leg_gap = a.leg_gap >= b.leg_gap
                             ? a.leg_gap - b.leg_gap
                             : (b.leg_gap - a.leg_gap) * (1.0 - 0.7 * notch(a.hem_dip));
  return spread * (1.5 * std::abs(a.aspect - b.aspect) + 3.0 * profile) + 1.5 * leg_gap +
         2.0 * std::abs(a.arm_gap - b.arm_gap) + 2.0 * std::abs(a.neck_dip - b.neck_dip) +
         1.0 * std::abs(a.top_width - b.top_width) + 1.0 * std::abs(a.hem_width - b.hem_width) +
         2.5 * std::abs(a.sleeve_reach - b.sleeve_reach) + 2.0 * torso +
         1.5 * std::abs(a.length_ratio - b.length_ratio) + 1.5 * std::abs(a.flare - b.flare) +
         1.0 * std::abs(a.shoulder_ratio - b.shoulder_ratio) +
         2.0 * std::abs(notch(a.hem_dip) - notch(b.hem_dip)) +
         2.0 * std::abs(a.armhole - b.armhole) + 2.5 * std::abs(a.sleeve_end - b.sleeve_end);
}

}  // namespace gg
