#include "gg/pipeline/deform_outputs.h"

#include <fmt/core.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/eval/inspect.h"
#include "gg/eval/plot_svg.h"
#include "gg/io/image_io.h"
#include "gg/io/obj.h"
#include "gg/pipeline/export_garment.h"
#include "gg/pipeline/garment_files.h"
#include "gg/render/pictures.h"

namespace gg {

nlohmann::json deform_report(const TriMesh& templ, const TriMesh& result, const DeformResult& r,
                             const DeformConfig& config) {
  nlohmann::json j;
  j["input"] = inspect_mesh(templ);
  j["output"] = inspect_mesh(result);
  j["stop_reason"] = r.stop_reason;
  j["iterations_run"] = r.iterations_run;
  if (r.coarse_mesh.faces > 0 || !r.coarse_mesh.skipped.empty()) {
    j["coarse_mesh"] = {{"faces", r.coarse_mesh.faces},
                        {"iterations_run", r.coarse_mesh.iterations_run},
                        {"stop_reason", r.coarse_mesh.stop_reason},
                        {"seconds", r.coarse_mesh.seconds},
                        {"final_terms", r.coarse_mesh.final_terms},
                        {"skipped", r.coarse_mesh.skipped}};
  }
  if (config.stop_window > 0) {
    j["converged"] = r.converged;
    j["convergence_phases"] = nlohmann::json::array();
    for (const auto& c : r.convergence)
      j["convergence_phases"].push_back({{"after_iteration", c.iteration}, {"reason", c.reason}});
  }
  // What the convergence stop looks at, every 10th iteration and the last: the weighted total
  // and the silhouette IoU of the silhouette term (when there is one).
  nlohmann::json trace = nlohmann::json::array();
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    if (i % 10 != 9 && i + 1 != r.history.size()) continue;
    const IterationLog& log = r.history[i];
    nlohmann::json e = {{"iteration", log.iteration + 1}, {"total", log.total}};
    if (const auto it = log.terms.find("sil_iou"); it != log.terms.end()) e["sil_iou"] = it->second;
    trace.push_back(e);
  }
  j["convergence_trace"] = trace;
  j["rollbacks"] = r.rollbacks;
  j["averaged_iterations"] = r.averaged_iterations;
  j["polish"] = {{"threshold_deg", r.polish.threshold_deg},
                 {"moved_vertices", r.polish.moved_vertices},
                 {"faces_below_before", r.polish.faces_below_before},
                 {"faces_below_after", r.polish.faces_below_after},
                 {"min_angle_before_deg", r.polish.min_angle_before},
                 {"min_angle_after_deg", r.polish.min_angle_after}};
  j["preparation"] = r.preparation;
  j["solver"] = r.solver;
  j["components"] = r.num_components;
  j["openings"] = r.num_openings;
  j["opening_ratio_relative"] = r.opening_ratio;
  if (!r.history.empty()) {
    // Only the loss terms (the log also records diagnostics such as the Chamfer "scale" and the
    // "skipped" guide-sample fraction, which are not losses).
    j["loss_terms"] = nlohmann::json::object();
    for (const auto& [name, value] : r.history.back().terms)
      if (config.weights.count(name)) j["loss_terms"][name] = value;
    j["loss_terms"]["total"] = r.history.back().total;
  }
  // The image-embedding loss (mean cosine distance of the K views' embeddings) at every iteration
  // it was evaluated (every embed_every-th).
  nlohmann::json embed = nlohmann::json::array();
  for (const IterationLog& log : r.history) {
    const auto it = log.terms.find("embed");
    if (it != log.terms.end()) embed.push_back({{"iteration", log.iteration}, {"distance", it->second}});
  }
  if (!embed.empty()) j["embedding_distance"] = embed;
  j["timings_s"] = r.timings;
  j["config"] = to_json(config);
  return j;
}

std::string loss_plot_svg(const std::vector<IterationLog>& history) {
  std::map<std::string, PlotSeries> series;
  for (const IterationLog& log : history) {
    for (const auto& [name, value] : log.terms) {
      if (name == "scale" || name == "skipped" || name == "sil_iou") continue;
      auto& s = series[name];
      s.name = name;
      s.values.resize(std::size_t(log.iteration), 0.0);
      s.values.push_back(value);
    }
    auto& total = series["total (weighted)"];
    total.name = "total (weighted)";
    total.values.push_back(log.total);
  }
  std::vector<PlotSeries> list;
  for (auto& [name, s] : series) list.push_back(std::move(s));
  return plot_series_svg(list, "deformation losses (unweighted terms)");
}

namespace {

void make_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create directory ({})", dir.string(), ec.message()));
}

}  // namespace

void write_before_after_renders(const std::filesystem::path& dir, const TriMesh& templ,
                                const TriMesh& guide, const MatX3d& result, int views, int size) {
  make_directory(dir);
  PictureOptions o;
  o.size = size;
  std::vector<cv::Mat> images;
  std::vector<std::string> labels;
  const std::pair<const char*, std::pair<const MatX3d*, const MatX3i*>> rows[] = {
      {"template", {&templ.V, &templ.F}}, {"guide", {&guide.V, &guide.F}}, {"result", {&result, &templ.F}}};
  for (const auto& [name, mesh] : rows) {
    const std::vector<cv::Mat> turn = render_turntable(*mesh.first, *mesh.second, views, o);
    for (int k = 0; k < views; ++k) {
      images.push_back(turn[std::size_t(k)]);
      labels.push_back(fmt::format("{} {} deg", name, 360 * k / views));
    }
  }
  write_png(make_contact_sheet(images, labels, views), dir / "before_after.png");
  o.wireframe = true;
  o.size = 2 * size;
  const std::vector<cv::Mat> wire = render_turntable(result, templ.F, 2, o);
  write_png(make_contact_sheet(wire, {"result front (wireframe: min angle)", "result back"}, 2),
            dir / "result_wireframe.png");
}

void write_deform_outputs(const std::filesystem::path& dir, const TriMesh& templ,
                          const TriMesh& guide, const DeformResult& r, const DeformConfig& config,
                          const nlohmann::json& extra, const std::vector<std::string>& formats) {
  make_directory(dir);
  TriMesh out = templ;
  out.V = r.V;
  const ExportMesh mesh = prepare_export_mesh(out);
  GarmentFiles files;
  files.formats = formats;
  files.meters_per_unit = 1.0;  // unknown: the guide's units; USD readers assume metres
  files.mesh_extras = {{"garmentgen", {{"version", GG_VERSION}, {"units", "the guide's"},
                                       {"welded_vertices", mesh.welded_vertices},
                                       {"openings", named_openings(mesh)}}}};
  const std::vector<std::string> written = write_garment_files(dir, "garment", mesh, files);

  nlohmann::json report = deform_report(templ, out, r, config);
  for (const auto& [k, v] : extra.items()) report[k] = v;
  report["files"] = written;
  write_text_file(dir / "report.json", report.dump(2) + "\n");

  write_text_file(dir / "loss.svg", loss_plot_svg(r.history));
  write_before_after_renders(dir / "renders", templ, guide, r.V);
}

}  // namespace gg
