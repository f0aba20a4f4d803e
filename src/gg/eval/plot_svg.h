// Loss curves as a standalone SVG picture (log-scale y axis, one polyline per series, legend),
// readable in any browser and embeddable in the HTML report.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace gg {

struct PlotSeries {
  std::string name;
  std::vector<double> values;  // one value per iteration; non-positive values are skipped
};

// Returns the SVG document text.
std::string plot_series_svg(const std::vector<PlotSeries>& series, const std::string& title,
                            int width = 800, int height = 450);

}  // namespace gg
