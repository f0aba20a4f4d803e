#include "gg/pipeline/evaluate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <system_error>

#include <fmt/core.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/staging_dir.h"
#include "gg/eval/compare.h"
#include "gg/eval/silhouette.h"
#include "gg/geometry/align.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/weld.h"
#include "gg/render/pictures.h"
#include "gg/texture/textured_render.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

constexpr double kElevations[3] = {-30.0, 0.0, 30.0};

struct Shared {
  MatX3d V;  // welded, in the shared frame
  MatX3i F;
  MatX3d V_unwelded;  // the mesh's own vertices in the same frame (for textured renders)
};

Shared to_shared(const TriMesh& m) {
  const Similarity s = unit_box_frame(m.V);
  WeldResult w = weld_positions(m.V, m.F, 1e-7);
  return {s.to_frame(w.V), std::move(w.F), s.to_frame(m.V)};
}

// The mesh file of a result folder: garment.obj, else garment.glb, else result.obj.
std::optional<fs::path> result_mesh_in(const fs::path& dir) {
  for (const char* f : {"garment.obj", "garment.glb", "result.obj"}) {
    std::error_code ec;
    if (fs::is_regular_file(dir / f, ec)) return dir / f;
  }
  return std::nullopt;
}

EvaluationInputs load_inputs(const fs::path& result, const EvaluateOptions& o, const std::string& name) {
  EvaluationInputs in;
  in.name = name;
  fs::path mesh_file = result;
  fs::path guide = o.guide;
  std::error_code ec;
  if (fs::is_directory(result, ec)) {
    const auto m = result_mesh_in(result);
    if (!m) throw InvalidInputError(fmt::format("{}: no garment.obj, garment.glb or result.obj in this folder", result.string()));
    mesh_file = *m;
    if (guide.empty() && fs::is_regular_file(result / "guide.obj", ec)) guide = result / "guide.obj";
    if (fs::is_regular_file(result / "report.json", ec)) {
      try {
        const nlohmann::json r = nlohmann::json::parse(read_text_file(result / "report.json"));
        const auto& c = r.at("input").at("boundary_loops").at("count");
        in.expected_openings = c.get<int>();
      } catch (const std::exception&) {
        // A report without the template's openings: nothing to compare the count with.
      }
    }
  }
  if (o.picture_metrics) {
    fs::path image = o.image;
    if (image.empty() && fs::is_directory(result, ec) && fs::is_regular_file(result / "input.png", ec))
      image = result / "input.png";
    if (!image.empty()) in.image = read_image(image);
  }
  in.result = read_mesh(mesh_file);
  check_has_shape(in.result, mesh_file.string());
  if (!in.result.texture_path.empty() && in.result.has_uvs() && fs::is_regular_file(in.result.texture_path, ec)) {
    in.texture = read_image(in.result.texture_path);
  }
  if (!guide.empty()) {
    in.guide = read_mesh(guide);
    check_has_shape(*in.guide, guide.string());
  }
  if (!o.target.empty()) {
    in.target = read_mesh(o.target);
    check_has_shape(*in.target, o.target.string());
  }
  return in;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / double(v.size());
}

std::string csv_field(const nlohmann::json& v) {
  if (v.is_string()) {
    std::string s = v.get<std::string>(), q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number()) return fmt::format("{:.6g}", v.get<double>());
  return "";
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

// The metric columns in a stable order: every key any result has, in first-seen order.
std::vector<std::string> columns_of(const std::vector<nlohmann::json>& metrics) {
  std::vector<std::string> cols;
  for (const auto& m : metrics)
    for (const auto& [k, v] : m.items())
      if (std::find(cols.begin(), cols.end(), k) == cols.end()) cols.push_back(k);
  // The result's name first (the JSON objects keep their keys sorted).
  const auto it = std::find(cols.begin(), cols.end(), "result");
  if (it != cols.end()) std::rotate(cols.begin(), it, it + 1);
  return cols;
}

std::string csv_table(const std::vector<nlohmann::json>& metrics) {
  const std::vector<std::string> cols = columns_of(metrics);
  std::string out;
  for (std::size_t c = 0; c < cols.size(); ++c) out += (c ? "," : "") + cols[c];
  out += "\n";
  for (const auto& m : metrics) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      out += c ? "," : "";
      if (m.contains(cols[c])) out += csv_field(m[cols[c]]);
    }
    out += "\n";
  }
  return out;
}

nlohmann::json summary_of(const std::vector<nlohmann::json>& metrics) {
  nlohmann::json s = nlohmann::json::object();
  for (const std::string& k : columns_of(metrics)) {
    std::vector<double> x;
    for (const auto& m : metrics)
      if (m.contains(k) && m[k].is_number()) x.push_back(m[k].get<double>());
      else if (m.contains(k) && m[k].is_boolean()) x.push_back(m[k].get<bool>() ? 1.0 : 0.0);
    if (x.empty()) continue;
    const double mu = mean_of(x);
    double var = 0;
    for (double v : x) var += (v - mu) * (v - mu);
    // Sample standard deviation (n - 1); 0 for a single result.
    const double sd = x.size() > 1 ? std::sqrt(var / double(x.size() - 1)) : 0.0;
    s[k] = {{"mean", mu}, {"std", sd}, {"n", x.size()}};
  }
  return s;
}

std::string views_html(const nlohmann::json& report, const std::string& prefix) {
  std::string h;
  const bool guide = report.contains("has_guide") && report["has_guide"].get<bool>();
  const bool target = report.contains("has_target") && report["has_target"].get<bool>();
  h += "<table class=\"views\"><tr><th>view</th><th>result</th>";
  if (guide) h += "<th>guide</th>";
  if (target) h += "<th>target</th>";
  h += "<th>IoU</th></tr>\n";
  for (const auto& v : report["views"]) {
    const int i = v["index"].get<int>();
    h += fmt::format("<tr><td>az {:.0f}&deg;, el {:.0f}&deg;</td><td><img src=\"{}views/result_{:02d}.png\"></td>",
                     v["azimuth_deg"].get<double>(), v["elevation_deg"].get<double>(), prefix, i);
    if (guide) h += fmt::format("<td><img src=\"{}views/guide_{:02d}.png\"></td>", prefix, i);
    if (target) h += fmt::format("<td><img src=\"{}views/target_{:02d}.png\"></td>", prefix, i);
    std::string iou;
    if (v.contains("iou_guide")) iou += fmt::format("guide {:.3f}", v["iou_guide"].get<double>());
    if (v.contains("iou_target")) iou += fmt::format("{}target {:.3f}", iou.empty() ? "" : "<br>", v["iou_target"].get<double>());
    h += "<td>" + iou + "</td></tr>\n";
  }
  return h + "</table>\n";
}

std::string metrics_table_html(const std::vector<nlohmann::json>& metrics, const nlohmann::json* summary) {
  const std::vector<std::string> cols = columns_of(metrics);
  std::string h = "<table class=\"metrics\"><tr>";
  for (const auto& c : cols) h += "<th>" + html_escape(c) + "</th>";
  h += "</tr>\n";
  for (const auto& m : metrics) {
    h += "<tr>";
    for (const auto& c : cols) h += "<td>" + html_escape(m.contains(c) ? csv_field(m[c]) : "") + "</td>";
    h += "</tr>\n";
  }
  if (summary) {
    h += "<tr class=\"summary\">";
    for (const auto& c : cols) {
      h += "<td>";
      if (summary->contains(c))
        h += fmt::format("{:.4g} &plusmn; {:.2g}", (*summary)[c]["mean"].get<double>(), (*summary)[c]["std"].get<double>());
      else if (c == "result")
        h += "mean &plusmn; std";
      h += "</td>";
    }
    h += "</tr>\n";
  }
  return h + "</table>\n";
}

const char* kStyle =
    "<style>body{font-family:sans-serif;margin:1em}table{border-collapse:collapse}"
    "td,th{border:1px solid #ccc;padding:3px 6px;font-size:13px}img{width:160px}</style>";

}  // namespace

std::vector<EvaluationView> evaluation_views(int size) {
  std::vector<EvaluationView> v;
  for (double el : kElevations)
    for (int k = 0; k < 12; ++k) v.push_back({30.0 * k, el, orbit_camera(30.0 * k, el, 4.0, 40.0, size, size)});
  return v;
}

nlohmann::json evaluate_one(const EvaluationInputs& in, const EvaluateOptions& o, const fs::path& views_dir) {
  const Shared R = to_shared(in.result);
  std::optional<Shared> G, T;
  if (in.guide) G = to_shared(*in.guide);
  if (in.target) T = to_shared(*in.target);
  const std::vector<EvaluationView> views = evaluation_views(o.view_size);
  nlohmann::json j;
  nlohmann::json m;
  m["result"] = in.name;
  m["vertices"] = in.result.V.rows();
  m["faces"] = in.result.F.rows();
  j["has_guide"] = G.has_value();
  j["has_target"] = T.has_value();
  j["views"] = nlohmann::json::array();
  std::vector<double> iou_g, iou_t;
  PictureOptions po;
  po.normalize = false;
  TriMesh textured = in.result;
  textured.V = R.V_unwelded;
  if (!views_dir.empty()) fs::create_directories(views_dir);
  const bool pictures = o.picture_metrics != nullptr;
  std::vector<cv::Mat> textured_views, result_gray, guide_gray;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Camera& cam = views[i].camera;
    const cv::Mat rm = coverage_mask(R.V, R.F, cam);
    nlohmann::json v{{"index", i}, {"azimuth_deg", views[i].azimuth_deg}, {"elevation_deg", views[i].elevation_deg}};
    if (G) {
      iou_g.push_back(mask_iou(rm, coverage_mask(G->V, G->F, cam)));
      v["iou_guide"] = iou_g.back();
    }
    if (T) {
      iou_t.push_back(mask_iou(rm, coverage_mask(T->V, T->F, cam)));
      v["iou_target"] = iou_t.back();
    }
    j["views"].push_back(v);
    if (views_dir.empty() && !pictures) continue;
    const cv::Mat gray = render_picture(R.V, R.F, cam, po);
    const cv::Mat pic = in.texture.empty() ? gray
                                           : render_textured(textured, in.texture, cam, {255, 255, 255}, 0.3).color;
    const cv::Mat guide_pic = G ? render_picture(G->V, G->F, cam, po) : cv::Mat();
    if (pictures) {
      textured_views.push_back(pic);
      result_gray.push_back(gray);
      if (G) guide_gray.push_back(guide_pic);
    }
    if (views_dir.empty()) continue;
    write_png(pic, views_dir / fmt::format("result_{:02d}.png", i));
    if (G) write_png(guide_pic, views_dir / fmt::format("guide_{:02d}.png", i));
    if (T) write_png(render_picture(T->V, T->F, cam, po), views_dir / fmt::format("target_{:02d}.png", i));
  }
  if (pictures) {
    const nlohmann::json pm =
        o.picture_metrics(EvaluationPictures{in.name, textured_views, result_gray, guide_gray, in.image});
    if (pm.contains("metrics"))
      for (const auto& [k, val] : pm["metrics"].items()) m[k] = val;
    if (pm.contains("views") && pm["views"].size() == j["views"].size())
      for (std::size_t i = 0; i < pm["views"].size(); ++i)
        for (const auto& [k, val] : pm["views"][i].items()) j["views"][i][k] = val;
  }
  if (G) {
    m["iou_guide_mean"] = mean_of(iou_g);
    m["iou_guide_min"] = *std::min_element(iou_g.begin(), iou_g.end());
    m["chamfer_guide"] = chamfer_distance(R.V, R.F, G->V, G->F, o.samples, 7).mean;
  }
  if (T) {
    m["iou_target_mean"] = mean_of(iou_t);
    m["iou_target_min"] = *std::min_element(iou_t.begin(), iou_t.end());
    m["chamfer_target"] = chamfer_distance(R.V, R.F, T->V, T->F, o.samples, 7).mean;
  }
  const QualityReport q = analyze_quality(R.V, R.F);
  m["angle_p01_deg"] = q.min_angle.p01;
  m["min_angle_deg"] = q.min_angle.min;
  m["folded_edge_fraction"] = q.folded_edge_fraction;
  const std::vector<BoundaryLoop> loops = boundary_loops(R.V, R.F);
  m["openings"] = loops.size();
  if (T) {
    // Every opening of the real garment matched by area (compare's rule: ratio >= 0.3).
    const nlohmann::json c = compare_garments(in.result, *in.target, std::nullopt, std::nullopt,
                                              {.samples = 1000, .silhouette_size = 64, .seed = 7});
    m["openings_expected"] = c["real_openings"];
    m["min_opening_ratio"] = c["min_opening_ratio"];
    m["openings_kept"] = c["result_openings"].get<int>() == c["real_openings"].get<int>() &&
                         c["min_opening_ratio"].get<double>() >= 0.3;
  } else if (in.expected_openings >= 0) {
    m["openings_expected"] = in.expected_openings;
    m["openings_kept"] = int(loops.size()) == in.expected_openings;
  }
  j["metrics"] = m;
  return j;
}

nlohmann::json evaluate_results(const EvaluateOptions& o) {
  if (o.out.empty()) throw UsageError("--out: the output directory name is empty");
  if (o.view_size < 64 || o.view_size > 2048) throw UsageError(fmt::format("--view-size: must be 64..2048, got {}", o.view_size));
  if (o.samples < 100) throw UsageError(fmt::format("--samples: must be >= 100, got {}", o.samples));
  std::error_code ec;
  for (const fs::path& f : {o.result, o.guide, o.target, o.image})
    if (!f.empty() && !fs::exists(f, ec)) throw IoError(fmt::format("{}: no such file or folder", f.string()));
  if (o.result.empty()) throw UsageError("--result: required");
  // A folder without a result mesh of its own is a folder of results: its subfolders that have one.
  std::vector<std::pair<std::string, fs::path>> results;
  if (fs::is_directory(o.result, ec) && !result_mesh_in(o.result)) {
    for (const auto& e : fs::directory_iterator(o.result)) {
      const std::string n = e.path().filename().string();
      if (e.is_directory() && n.front() != '.' && result_mesh_in(e.path())) results.emplace_back(n, e.path());
    }
    std::sort(results.begin(), results.end());
    if (results.empty())
      throw InvalidInputError(fmt::format("{}: neither a result folder (garment.obj/.glb) nor a folder of them", o.result.string()));
  } else {
    results.emplace_back(o.result.filename().empty() ? o.result.parent_path().filename().string() : o.result.filename().string(),
                         o.result);
  }
  const bool many = results.size() > 1 || results.front().second != o.result;
  StagingDir stage(o.out);
  std::vector<nlohmann::json> metrics;
  std::vector<nlohmann::json> reports;
  stage.run([&] {
    for (std::size_t k = 0; k < results.size(); ++k) {
      const auto& [name, path] = results[k];
      info("evaluate: {} ({}/{})", name, k + 1, results.size());
      const fs::path dir = many ? stage.path() / name : stage.path();
      const EvaluationInputs in = load_inputs(path, o, name);
      nlohmann::json r = evaluate_one(in, o, dir / "views");
      r["metrics"]["result"] = name;
      metrics.push_back(r["metrics"]);
      write_text_file(dir / "metrics.json", r.dump(2) + "\n");
      write_text_file(dir / "metrics.csv", csv_table({r["metrics"]}));
      std::string h = "<!doctype html><html><head><meta charset=\"utf-8\"><title>evaluate " + html_escape(name) +
                      "</title>" + kStyle + "</head><body><h1>" + html_escape(name) + "</h1>\n";
      h += metrics_table_html({r["metrics"]}, nullptr);
      h += "<p>36 views: 12 azimuths every 30&deg; &times; elevations &minus;30&deg;, 0&deg;, +30&deg;.</p>\n";
      h += views_html(r, "");
      write_text_file(dir / "index.html", h + "</body></html>\n");
      reports.push_back(std::move(r));
    }
  });
  nlohmann::json out;
  if (many) {
    const nlohmann::json summary = summary_of(metrics);
    stage.run([&] {
      write_text_file(stage.path() / "metrics.csv", csv_table(metrics));
      out = {{"results", metrics}, {"summary", summary}};
      write_text_file(stage.path() / "summary.json", out.dump(2) + "\n");
      std::string h = std::string("<!doctype html><html><head><meta charset=\"utf-8\"><title>evaluate</title>") + kStyle +
                      "</head><body><h1>Evaluation</h1>\n" + metrics_table_html(metrics, &summary) + "<ul>";
      for (const auto& m : metrics) {
        const std::string n = html_escape(m["result"].get<std::string>());
        h += "<li><a href=\"" + n + "/index.html\">" + n + "</a></li>";
      }
      write_text_file(stage.path() / "index.html", h + "</ul></body></html>\n");
    });
  } else {
    out = {{"results", metrics}};
  }
  stage.publish();
  return out;
}

std::string format_evaluation_table(const nlohmann::json& s) {
  const std::vector<nlohmann::json> metrics = s["results"].get<std::vector<nlohmann::json>>();
  std::vector<std::string> cols;
  for (const std::string& c : columns_of(metrics))
    if (c != "vertices" && c != "faces") cols.push_back(c);
  std::string out;
  for (const auto& c : cols) out += fmt::format("{:>16} ", c.substr(0, 16));
  out += "\n";
  for (const auto& m : metrics) {
    for (const auto& c : cols) {
      std::string f = m.contains(c) ? csv_field(m[c]) : "";
      if (!f.empty() && f.front() == '"') f = f.substr(1, f.size() - 2);
      out += fmt::format("{:>16} ", f.substr(0, 16));
    }
    out += "\n";
  }
  if (s.contains("summary")) {
    for (const auto& c : cols) {
      if (s["summary"].contains(c))
        out += fmt::format("{:>16} ", fmt::format("{:.4g}±{:.2g}", s["summary"][c]["mean"].get<double>(),
                                                  s["summary"][c]["std"].get<double>()));
      else
        out += fmt::format("{:>16} ", c == "result" ? "mean ± std" : "");
    }
    out += "\n";
  }
  return out;
}

}  // namespace gg
