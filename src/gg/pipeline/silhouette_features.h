// Shape features of a garment silhouette that survive framing (crop, margins, image aspect, scale)
// and how it was laid: the bounding box's aspect and row profile, proportions against the body
// (length, flare, underarm depth, torso profile), where sleeves end, leg gap and crotch notch, neck,
// top and hem widths, symmetry; computed the same way from an image mask and from a template's
// projected front silhouette (docs/PATTERNS.md, `--template auto`).
#pragma once

#include <array>

#include <opencv2/core.hpp>

namespace gg {

struct SilhouetteFeatures {
  static constexpr int kRows = 16;
  double aspect = 0;                    // log(height / width) of the bounding box
  std::array<double, kRows> width{};    // row extents at kRows heights, top to bottom, / max extent
  double leg_gap = 0;    // fraction of the height, from the bottom, where the centre column is empty between two lobes
  // Fraction of the sleeve rows: crossed three or more times with a body between the outer runs
  // that straddles the row's centre (sleeves apart from the body; a crotch slit beside a ragged
  // hem crosses a row three times too, but only with off-centre slivers between).
  double arm_gap = 0;
  double neck_dip = 0;   // depth of the top contour at the centre below its highest point / height
  double top_width = 0;  // mean extent of the top 5% of rows / max extent (waist, neck and shoulders)
  double hem_width = 0;  // mean extent of the bottom 5% of rows / max extent
  double symmetry = 0;   // IoU of the silhouette with its mirror image about its bounding box centre
  // How far down the sleeves reach: the lowest sleeve row (a sleeve apart from the body on
  // either side) / height, 0 without such rows. Long sleeves hang to the hem,
  // a T-shirt's stop in the top third, a dress's in its top fifth.
  double sleeve_reach = 0;
  // Proportions against the body rather than the bounding box, so sleeves at any angle do not
  // change them. The torso extent of a row is its whole extent, or, where the row is crossed three
  // or more times (sleeves apart from the body), the extent of its inner runs; the chest is the
  // median torso extent over the 15% of the height below the underarm.
  // Depth of the underarm (sleeveless: the armhole's bottom) below the top / height: the lowest
  // row in the top 60% whose torso extent differs by a quarter from the row 10% of the height
  // below it (sleeves wider, straps narrower), plus 5%; 0 when there is none. With a neckline
  // (neck_dip >= 0.04), an armhole curving gradually down from a wide strap (a muscle or cropped
  // tank) counts too: the lowest row there that widens by an eighth over the next 10% of the
  // height, below which the sides run straight (by 6%) for another 10%, where that lies 10% of
  // the height or more below the step (which then only marked the strap's foot).
  double armhole = 0;
  std::array<double, kRows> torso{};  // torso extent at kRows heights / chest (at most 3)
  double length_ratio = 0;            // log(height / chest): tops ~0.2-0.5, dresses ~0.6-0.9
  double flare = 0;                   // torso extent of the bottom 5% of rows / chest (A-line > 1.2)
  double shoulder_ratio = 0;          // extent of the top 5% of rows / chest (straps and waists are narrow)
  // Crotch notch: how far the bottom contour at the centre lies above the lowest point / height.
  // Trousers have it even when segmentation closes the gap between the legs (a notch remains).
  double hem_dip = 0;
  // Where the sleeves end, joined to the body or not (arms hanging down a body): the lowest row,
  // between 35% and 90% of the height, where the extent has dropped by a tenth of the largest
  // extent from the row 6% of the height above / height, or the sleeve reach when that is lower;
  // 0 without sleeves.
  double sleeve_end = 0;
};

// The mask with everything narrower than `fraction` of its bounding box width cut away by a
// horizontal morphological opening: thin straps (which product masks often lose) go, the bodice
// stays. 255 inside.
cv::Mat without_thin_straps(const cv::Mat& mask, double fraction = 0.08);

// Features of the largest connected region of `mask` (8-bit, > 127 inside). Throws
// InvalidInputError when the mask is empty.
SilhouetteFeatures silhouette_features(const cv::Mat& mask);

// The mask turned upright: the rotation within +-max_deg (1 degree steps) about the largest
// region's centre that makes it most mirror-symmetric (a garment laid slightly askew), 255 inside.
cv::Mat upright_silhouette(const cv::Mat& mask, double max_deg = 6.0);

// Weighted L1 distance between two feature sets (0: same shape). Symmetry is not compared (every
// template is symmetric); it tells how far an image's silhouette can be trusted. Not symmetric in
// its arguments: a template (`templ`) whose legs part more than the picture's (`image`) costs less
// the more of a crotch notch the picture shows, since segmentation closes gaps but never opens one.
double feature_distance(const SilhouetteFeatures& image, const SilhouetteFeatures& templ);

}  // namespace gg
