#include "gg/pipeline/report_html.h"

#include <fmt/core.h>

#include "gg/pipeline/web_viewer.h"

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
  if (!j.is_object() || !j.contains(key)) return "–";
  const auto& v = j[key];
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return fmt::format("{:.4g}", v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  return escape(v.dump());
}

std::string text(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) return "";
  return j[key].is_string() ? j[key].get<std::string>() : j[key].dump();
}

// Script text inlined in a page must not close its <script> element early.
std::string script_safe(std::string_view js) {
  std::string out;
  out.reserve(js.size() + 64);
  for (std::size_t i = 0; i < js.size(); ++i) {
    out.push_back(js[i]);
    if (js[i] == '<' && i + 1 < js.size() && js[i + 1] == '/') out.push_back('\\');  // "<\/": same text in JS
  }
  return out;
}

// RGB of the wireframe colour at t in [0, 1] (0: smallest angle <= bad, 1: >= good), as drawn by
// gg/render/pictures.cpp.
std::string wire_rgb(double t) {
  return fmt::format("rgb({},{},{})", int((0.85 * (1 - t) + 0.1) * 255 + 0.5), int((0.75 * t + 0.1) * 255 + 0.5),
                     int(0.1 * 255 + 0.5));
}

}  // namespace

std::string base64_encode(std::string_view in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned(static_cast<unsigned char>(in[i])) << 16) |
                       (unsigned(static_cast<unsigned char>(in[i + 1])) << 8) | static_cast<unsigned char>(in[i + 2]);
    for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
  }
  if (i < in.size()) {
    unsigned v = unsigned(static_cast<unsigned char>(in[i])) << 16;
    if (i + 1 < in.size()) v |= unsigned(static_cast<unsigned char>(in[i + 1])) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string report_html(const nlohmann::json& r, const ReportAssets& a) {
  std::string h = R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>garmentgen report</title>
<style>body{font-family:sans-serif;margin:2em auto;max-width:1200px;padding:0 1em;line-height:1.4}
img{max-width:100%;border:1px solid #ccc}h2{margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 10px;text-align:right}
th{background:#f4f4f4;text-align:left;font-weight:600}.row{display:flex;gap:1.5em;flex-wrap:wrap;align-items:flex-start}
.row figure{margin:0;flex:1;min-width:260px}.warn{color:#a40}.wrap{overflow-x:auto}
#viewer3d{width:100%;height:520px;border:1px solid #ccc;background:#f4f4f4}
.legend{display:inline-block;width:260px;height:14px;vertical-align:middle;border:1px solid #999}
.overlay{position:relative;display:inline-block;max-width:100%}.overlay img{display:block;border:none}
.overlay .layer{position:absolute;left:0;top:0;width:100%;height:100%}
button{margin-right:.4em}</style></head><body>
<h1>garmentgen report</h1>
)";
  const std::string source = r.contains("template_file") ? text(r, "template_file") : text(r, "template");
  h += fmt::format("<p>Image <code>{}</code>, template <b>{}</b>, guide: {}, mask: {}. {}</p>\n",
                   escape(text(r, "image_file")), escape(source), escape(text(r, "guide")),
                   escape(text(r, "mask_method")), escape(text(r, "stop_reason")));
  if (r.contains("garment")) {
    const auto& g = r["garment"];
    h += fmt::format("<p>Result in metres: <b>{} m</b> tall, {} m wide, {} m deep ({}). {}</p>\n",
                     number(g, "height_m"), number(g, "width_m"), number(g, "depth_m"),
                     escape(text(g, "scale_rule")), escape(text(g, "placement")));
  }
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

  // The result over the input image.
  h += "<h2>Result over the input image</h2>\n<div class=\"row\"><figure>";
  if (a.input_width > 0) {
    h += fmt::format("<div class=\"overlay\"><img src=\"input.png\" width=\"{0}\" height=\"{1}\" alt=\"input image\">",
                     a.input_width, a.input_height);
    if (a.overlay)
      h += "<img class=\"layer\" id=\"textured-overlay\" src=\"renders/overlay.png\" alt=\"textured result\" style=\"opacity:0.6\">";
    h += fmt::format("<svg class=\"layer\" viewBox=\"0 0 {} {}\" preserveAspectRatio=\"none\">", a.input_width,
                     a.input_height);
    for (const auto& poly : a.outlines)
      h += "<polygon points=\"" + poly + "\" fill=\"none\" stroke=\"#e6007e\" stroke-width=\"2\" vector-effect=\"non-scaling-stroke\"/>";
    h += "</svg></div>\n";
    h += fmt::format(
        "<figcaption>Magenta: outline of the result placed with <code>image_camera.pixel_from_xy</code>{}. "
        "<code>input.png</code> is {} × {} px, {}.</figcaption>",
        a.overlay ? "; under it the textured result rendered in the image's camera (opacity: "
                    "<input type=\"range\" min=\"0\" max=\"100\" value=\"60\" oninput=\"document."
                    "getElementById('textured-overlay').style.opacity=this.value/100\">)"
                  : "",
        a.input_width, a.input_height,
        a.input_scale == 1.0 ? std::string("the original resolution")
                             : fmt::format("the original scaled by {:.4g}", a.input_scale));
  } else {
    h += "<img src=\"input.png\" alt=\"input image\"><figcaption>input image</figcaption>";
  }
  h += "</figure>\n<figure><img src=\"mask.png\" alt=\"garment mask\"><figcaption>garment mask</figcaption></figure></div>\n";

  // Interactive 3D view: the viewer bundle and the GLB inline, so it works from file://.
  const std::string_view bundle = web_viewer_bundle();
  h += "<h2>3D view</h2>\n";
  if (!bundle.empty() && !a.glb.empty()) {
    h += R"(<div id="viewer3d"></div>
<p><button type="button" data-mode="textured">textured</button><button type="button" data-mode="wireframe">wireframe</button>
<span id="viewer-status" data-state="loading">loading garment.glb…</span> Drag to orbit, scroll to zoom; the grid is the floor (10 cm cells).</p>
<script>)";
    h += script_safe(bundle);
    h += "</script>\n<script id=\"garment-glb\" type=\"application/octet-stream\">";
    h += base64_encode(a.glb);
    h += R"(</script>
<script>
(function () {
  var status = document.getElementById('viewer-status');
  function fail(e) { status.textContent = '3D view unavailable: ' + (e && e.message ? e.message : e); status.dataset.state = 'error'; }
  try {
    var viewer = GarmentViewer.createViewer(document.getElementById('viewer3d'));
    var glb = GarmentViewer.base64ToArrayBuffer(document.getElementById('garment-glb').textContent.trim());
    viewer.load(glb).then(function (info) {
      status.textContent = 'garment.glb: ' + info.vertices + ' vertices, ' + info.triangles + ' triangles, ' +
        info.size[1].toFixed(3) + ' m tall';
      status.dataset.state = 'loaded';
    }, fail);
    document.querySelectorAll('button[data-mode]').forEach(function (b) {
      b.addEventListener('click', function () { viewer.setMode(b.dataset.mode); });
    });
  } catch (e) { fail(e); }
})();
</script>
)";
  } else {
    h += "<p>Not available: this build of garmentgen has no web viewer (run <code>make deps</code> and rebuild).</p>\n";
  }

  h += R"(<h2>Template, guide and result</h2><img src="renders/before_after.png" alt="before and after">
<h2>Result triangles</h2><img src="renders/result_wireframe.png" alt="wireframe">
)";
  h += fmt::format(
      "<p>Wireframe colour: each triangle's smallest angle, <span class=\"legend\" style=\"background:linear-gradient("
      "to right,{},{},{})\"></span> from red (10° or less) to green (40° or more).</p>\n",
      wire_rgb(0.0), wire_rgb(0.5), wire_rgb(1.0));
  if (r.contains("texture")) {
    h += "<h2>Textured result</h2><img src=\"renders/textured.png\" alt=\"textured turntable\">\n"
         "<h2>Texture atlas</h2><img src=\"texture.png\" alt=\"texture\" style=\"max-width:512px\">\n";
    const auto& t = r["texture"];
    if (t.contains("texel_density_px_per_m")) {
      h += fmt::format("<p>Texel density {} texels per metre; UV islands cover {}% of the atlas",
                       number(t, "texel_density_px_per_m"),
                       fmt::format("{:.1f}", 100.0 * t.value("uv_coverage", 0.0)));
      if (t.contains("texel_density_range_px_per_m") && t["texel_density_range_px_per_m"].size() == 2)
        h += fmt::format(" ({} islands, {:.0f} to {:.0f} texels per metre)", t.value("uv_islands", 0),
                         t["texel_density_range_px_per_m"][0].get<double>(),
                         t["texel_density_range_px_per_m"][1].get<double>());
      h += ".";
      if (r.contains("uv_layout") && r["uv_layout"].value("source", "") == "repacked")
        h += fmt::format(" The template's UV islands were repacked (<code>--repack-uvs</code>, {} texels apart); "
                         "its own layout covered {:.1f}%.",
                         r["uv_layout"].value("padding_texels", 0),
                         100.0 * r["uv_layout"].value("template_uv_coverage", 0.0));
      else
        h += " The UVs are the template's own (<code>--repack-uvs</code> repacks them to fill the atlas).";
      h += "</p>\n";
    }
  }
  h += "<h2>Loss curves</h2><img src=\"loss.svg\" alt=\"loss curves\">\n";
  if (r.contains("loss_terms")) {
    h += "<h2>Final loss terms</h2><p>Unweighted value and weight of each term, and the weighted total.</p>"
         "<div class=\"wrap\"><table><tr><th>term</th><th>value</th><th>weight</th></tr>\n";
    const nlohmann::json weights = r.contains("config") ? r["config"].value("weights", nlohmann::json::object())
                                                        : nlohmann::json::object();
    for (const auto& [k, v] : r["loss_terms"].items()) {
      if (k == "total") continue;
      h += fmt::format("<tr><th>{}</th><td>{}</td><td>{}</td></tr>\n", escape(k), number(r["loss_terms"], k.c_str()),
                       number(weights, k.c_str()));
    }
    h += fmt::format("<tr><th>total (weighted)</th><td>{}</td><td></td></tr></table></div>\n",
                     number(r["loss_terms"], "total"));
  }
  h += "<h2>Mesh quality</h2>\n<div class=\"wrap\"><table><tr><th></th><th>template</th><th>result</th></tr>\n";
  const std::pair<const char*, const char*> rows[] = {
      {"vertices", "vertices"},
      {"faces", "faces"},
      {"uvs", "UV coordinates"},
      {"components", "connected components"},
      {"self_intersections", "self-intersecting face pairs"},
      {"min_angle_deg", "smallest angle (°)"},
      {"angle_p01_deg", "smallest angle, 1st percentile (°)"},
      {"edge_cv", "edge length variation (CV)"},
      {"folded_edge_fraction", "folded edges (fraction)"},
      {"nonmanifold_edges", "non-manifold edges"}};
  const nlohmann::json in = r.value("input", nlohmann::json::object()), out = r.value("output", nlohmann::json::object());
  for (const auto& [key, label] : rows)
    h += fmt::format("<tr><th>{}</th><td>{}</td><td>{}</td></tr>\n", label, number(in, key), number(out, key));
  auto loops = [](const nlohmann::json& m) {
    return m.contains("boundary_loops") ? number(m["boundary_loops"], "count") : std::string("–");
  };
  h += fmt::format("<tr><th>openings</th><td>{}</td><td>{}</td></tr></table></div>\n", loops(in), loops(out));
  if (r.contains("template_ranking")) {
    h += "<h2>Template selection</h2><table><tr><th>template</th><th>shape score</th></tr>\n";
    for (const auto& e : r["template_ranking"])
      h += fmt::format("<tr><td>{}</td><td>{:.3f}</td></tr>\n", escape(e["template"].get<std::string>()),
                       e["score"].get<double>());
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
  h += "<p>Full details: <a href=\"report.json\">report.json</a>. Files:";
  if (r.contains("files")) {
    for (const auto& f : r["files"]) {
      const std::string name = f.get<std::string>();
      h += fmt::format(" <a href=\"{0}\">{0}</a>", escape(name));
    }
  }
  h += ".</p>\n</body></html>\n";
  return h;
}

}  // namespace gg
