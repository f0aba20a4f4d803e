// Fabric and print in the front picture: the garment's repeating or plain colours (fabric) versus
// localised graphics and lettering (print), so that the unseen back continues the fabric and never
// shows a mirrored copy of a chest print.
#pragma once

#include <opencv2/core.hpp>

namespace gg {

struct FabricPrintOptions {
  int clusters = 5;            // colour clusters (k-means in Lab) of the garment's pixels
  int grid = 6;                // the garment's bounding box is cut into grid x grid cells
  double spread_cells = 0.5;   // a colour present in this share of the cells is fabric
  double fabric_area = 0.3;    // ... and so is a colour covering this share of the garment
  double print_delta_e = 12.0;  // print pixels are at least this far from every fabric colour
  double max_print_area = 0.3;  // a print component is localised: under this share of the garment
  int work_side = 384;         // longest side the analysis runs at
};

struct FabricPrint {
  cv::Mat print;    // CV_8U of the image's size, 255 on print pixels (dilated a little)
  cv::Mat fabric;   // CV_8UC3, the image with the print replaced by the surrounding fabric
  int fabric_colours = 0;    // clusters judged fabric
  double print_fraction = 0.0;  // print pixels / garment pixels
};

// image_bgr: 8-bit BGR; mask: CV_8U of its size, nonzero on the garment (not empty). Colours are
// clustered; a cluster spread over most of the garment, or covering much of it, is fabric; pixels
// far from every fabric colour form print candidates, closed into blocks (letters into words) and
// kept where a block is localised; the print is then inpainted (OpenCV Telea) from the fabric
// around it. Deterministic (k-means seeded with a fixed state).
FabricPrint separate_fabric_print(const cv::Mat& image_bgr, const cv::Mat& mask,
                                  const FabricPrintOptions& options = {});

}  // namespace gg
