#include "gg/pipeline/report_html.h"

#include <fmt/core.h>

namespace gg {
namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) return "–";
  const auto& v = j[key];
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return fmt::format("{:.4g}", v.get<double>());
  return escape(v.dump());
}

}  // namespace

std::string report_html(const nlohmann::json& r) {
  std::string h = R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>garmentgen report</title>
<style>body{font-family:sans-serif;margin:2em;max-width:1300px}img{max-width:100%;border:1px solid #ccc}
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 10px;text-align:right}
th{background:#f4f4f4}.row{display:flex;gap:1em;flex-wrap:wrap}.row figure{margin:0;flex:1;min-width:250px}
.warn{color:#a40}</style></head><body>
<h1>garmentgen report</h1>
)";
  h += fmt::format("<p>Image <code>{}</code>, template <b>{}</b>, guide: {}, mask: {}. {}</p>\n",
                   escape(r.value("image_file", "")), escape(r.value("template", "")),
                   escape(r.value("guide", "")), escape(r.value("mask_method", "")),
                   escape(r.value("stop_reason", "")));
  if (r.contains("fit")) {
    h += fmt::format("<p>Fit to the picture: silhouette IoU of the placed result with the mask <b>{}</b>",
                     number(r["fit"], "silhouette_iou"));
    if (r["fit"].contains("texture_mae"))
      h += fmt::format(", textured render vs picture mean absolute error <b>{}</b> (RGB in [0, 1])",
                       number(r["fit"], "texture_mae"));
    h += ".</p>\n";
  }
  if (r.contains("warnings")) {
    for (const auto& w : r["warnings"]) h += "<p class=\"warn\">warning: " + escape(w.get<std::string>()) + "</p>\n";
  }
  h += R"(<div class="row"><figure><img src="input.png" alt="input image"><figcaption>input image</figcaption></figure>
<figure><img src="mask.png" alt="garment mask"><figcaption>mask</figcaption></figure></div>
<h2>Template, guide and result</h2><img src="renders/before_after.png" alt="before and after">
<h2>Result triangles (wireframe coloured by smallest angle)</h2><img src="renders/result_wireframe.png" alt="wireframe">
)";
  if (r.contains("texture")) {
    h += "<h2>Textured result</h2><img src=\"renders/textured.png\" alt=\"textured turntable\">\n"
         "<h2>Texture atlas</h2><img src=\"texture.png\" alt=\"texture\" style=\"max-width:512px\">\n";
  }
  h += "<h2>Loss curves</h2><img src=\"loss.svg\" alt=\"loss curves\">\n<h2>Mesh quality</h2>\n<table><tr><th></th>";
  const char* keys[] = {"vertices", "faces", "uvs", "components", "self_intersections", "min_angle_deg",
                        "angle_p01_deg", "edge_cv", "folded_edge_fraction", "nonmanifold_edges"};
  for (const char* k : keys) h += fmt::format("<th>{}</th>", k);
  h += "<th>openings</th></tr>\n";
  for (const char* side : {"input", "output"}) {
    if (!r.contains(side)) continue;
    const auto& m = r[side];
    h += fmt::format("<tr><th>{}</th>", side == std::string("input") ? "template" : "result");
    for (const char* k : keys) h += "<td>" + number(m, k) + "</td>";
    h += "<td>" + (m.contains("boundary_loops") ? number(m["boundary_loops"], "count") : "–") + "</td></tr>\n";
  }
  h += "</table>\n";
  if (r.contains("final_loss")) {
    h += "<h2>Final loss terms</h2><table><tr>";
    for (const auto& [k, v] : r["final_loss"].items()) h += "<th>" + escape(k) + "</th>";
    h += "</tr><tr>";
    for (const auto& [k, v] : r["final_loss"].items()) h += "<td>" + number(r["final_loss"], k.c_str()) + "</td>";
    h += "</tr></table>\n";
  }
  if (r.contains("template_ranking")) {
    h += "<h2>Template selection</h2><table><tr><th>template</th><th>front silhouette IoU</th></tr>\n";
    for (const auto& e : r["template_ranking"])
      h += fmt::format("<tr><td>{}</td><td>{:.3f}</td></tr>\n", escape(e["template"].get<std::string>()),
                       e["silhouette_iou"].get<double>());
    h += "</table>\n";
  }
  if (r.contains("body") && r["body"].contains("drape")) {
    const auto& d = r["body"]["drape"]["final"];
    h += "<h2>Draped on a body</h2><img src=\"renders/draped.png\" alt=\"draped garment on the body\">\n";
    h += fmt::format("<p>{} frames: mean edge strain {:.2f}%, max {:.1f}%, {} garment vertices inside the body. "
                     "Meshes: <a href=\"draped.obj\">draped.obj</a>, <a href=\"body.obj\">body.obj</a>.</p>\n",
                     r["body"]["drape"]["frames"].get<int>(), 100 * d["mean_strain"].get<double>(),
                     100 * d["max_strain"].get<double>(), d["penetrating"].get<int>());
  }
  h += "<p>Full details: <a href=\"report.json\">report.json</a>. Meshes: <a href=\"garment.obj\">garment.obj</a>, "
       "<a href=\"garment.glb\">garment.glb</a>, <a href=\"guide.obj\">guide.obj</a>.</p>\n</body></html>\n";
  return h;
}

}  // namespace gg
