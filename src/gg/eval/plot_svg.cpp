#include "gg/eval/plot_svg.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

namespace gg {
namespace {

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                          "#8c564b", "#e377c2", "#7f7f7f", "#17becf", "#bcbd22"};

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

}  // namespace

std::string plot_series_svg(const std::vector<PlotSeries>& series, const std::string& title,
                            int width, int height) {
  const double left = 70, right = 160, top = 40, bottom = 45;
  const double pw = width - left - right, ph = height - top - bottom;
  // Values below 1e-12 of the largest (a term that reached zero, round-off) are left out, so the
  // log axis does not stretch over many empty decades.
  double hi = -std::numeric_limits<double>::infinity();
  std::size_t n = 1;
  for (const auto& s : series) {
    n = std::max(n, s.values.size());
    for (double v : s.values)
      if (v > 0 && std::isfinite(v)) hi = std::max(hi, std::log10(v));
  }
  const double cutoff = hi - 12.0;
  double lo = std::numeric_limits<double>::infinity();
  for (const auto& s : series)
    for (double v : s.values)
      if (v > 0 && std::isfinite(v) && std::log10(v) >= cutoff) lo = std::min(lo, std::log10(v));
  if (!std::isfinite(lo)) lo = -1, hi = 0;
  lo = std::floor(lo);
  hi = std::max(std::ceil(hi), lo + 1);
  auto X = [&](double i) { return left + pw * i / std::max<double>(1.0, double(n - 1)); };
  auto Y = [&](double lv) { return top + ph * (hi - lv) / (hi - lo); };

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n<text x=\"{}\" y=\"22\" font-size=\"15\">{}</text>\n",
      width, height, left, escape(title));
  for (int d = int(lo); d <= int(hi); ++d) {
    svg += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#ddd\"/>"
        "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">1e{}</text>\n",
        left, Y(d), left + pw, Y(d), left - 6, Y(d) + 4, d);
  }
  // Iteration ticks at whole numbers: a 1-2-5 step giving at most 6 intervals.
  {
    const double span = std::max<double>(1.0, double(n - 1));
    double step = 1.0;
    for (double base = 1.0;; base *= 10.0) {
      if (span / base <= 6.0) { step = base; break; }
      if (span / (2.0 * base) <= 6.0) { step = 2.0 * base; break; }
      if (span / (5.0 * base) <= 6.0) { step = 5.0 * base; break; }
    }
    for (double i = 0.0; i <= span + 1e-9; i += step) {
      svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", X(i),
                         top + ph + 18, static_cast<long long>(i));
    }
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">iteration</text>\n",
                     left + pw / 2, height - 8);
  svg += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333\"/>\n", left,
      top, pw, ph);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const char* colour = kColours[s % std::size(kColours)];
    std::string pts;
    for (std::size_t i = 0; i < series[s].values.size(); ++i) {
      const double v = series[s].values[i];
      if (!(v > 0) || !std::isfinite(v) || std::log10(v) < cutoff) continue;
      pts += fmt::format("{:.1f},{:.1f} ", X(double(i)), Y(std::log10(v)));
    }
    svg += fmt::format(
        "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" points=\"{}\"/>\n", colour, pts);
    const double ly = top + 14 + 18 * double(s);
    svg += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
        "stroke-width=\"3\"/><text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n",
        left + pw + 12, ly, left + pw + 32, ly, colour, left + pw + 38, ly + 4,
        escape(series[s].name));
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace gg
