// Garment segmentation for the generate stage: a binary mask of the garment in the input picture,
// from its alpha channel, a user mask file, plain-background keying refined with GrabCut, or, for
// line drawings, closed strokes filled from outside.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gg/guide/load_image.h"

namespace gg {

struct SegmentOptions {
  bool sketch = false;   // line drawing: close strokes, fill from outside
  int work_side = 512;   // longest side used for keying/GrabCut; the mask is upsampled back
  bool grabcut = true;   // refine the keyed mask with cv::grabCut
};

struct SegmentResult {
  cv::Mat mask;                       // 8-bit, 0 or 255, original resolution
  std::string method;                 // "alpha", "mask file", "keying", "keying+grabcut", "sketch"
  std::vector<std::string> warnings;  // e.g. "garment touches 3 image borders"
  double confidence = 1.0;            // 0..1, see segment_garment
  struct Candidate {
    std::string name;     // "keying", "edge-aware keying", with "+closing" when repaired
    double score = 0.0;   // edge_support * compactness; the highest wins
    double compactness = 0.0;   // convex hull perimeter / perimeter
    double edge_support = 0.0;  // fraction of the outline on strong picture edges
  };
  std::vector<Candidate> candidates;  // the keyed candidates that were compared
  double key_threshold = 0.0;         // Delta E from the background model under which a pixel keyed as background
};

// Alpha channel when present (alpha > 127, largest component, holes filled); else plain-background
// keying: the background colour is the median of the border pixels in Lab, its spread their median
// absolute deviation; pixels far from it are foreground; a flood fill from the border over
// background-like pixels decides what is background, so background-coloured regions enclosed by
// the garment (a white logo on a dark shirt) stay inside; largest component, holes filled; then
// GrabCut initialised from that mask (definite core, probable bands either side of the edge).
// Sketch mode: strokes are dark pixels, closed morphologically, filled from the border; whatever
// the fill does not reach is the garment.
// Throws InvalidInputError "<path>: no garment found (...)" when the mask is empty or under 0.5% of
// the image, and "<path>: the garment touches every image border; ..." when it touches all four.
SegmentResult segment_garment(const GarmentImage& image, const SegmentOptions& options = {});

// A user mask (--mask FILE): any image; > 127 in its first channel (red for colour files, the grey
// value for grey ones), or in its alpha channel when it has a non-opaque one, is inside. Resized
// (nearest) to `size` when it differs but has the same aspect ratio (within 1%); otherwise
// InvalidInputError naming the file. Read errors as load_garment_image.
cv::Mat read_mask(const std::filesystem::path& path, cv::Size size);

// The largest 8-connected component of a binary mask with its holes filled (0/255).
cv::Mat clean_garment_mask(const cv::Mat& mask);

// Which image borders (top, bottom, left, right) a binary mask touches, as a count 0..4.
int count_touched_borders(const cv::Mat& mask);

}  // namespace gg
