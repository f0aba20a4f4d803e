#include "gg/eval/deform_report.h"

#include <fmt/core.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/eval/inspect.h"
#include "gg/eval/plot_svg.h"
#include "gg/io/obj.h"

namespace gg {

nlohmann::json deform_report(const TriMesh& templ, const TriMesh& result, const DeformResult& r,
                             const DeformConfig& config) {
  nlohmann::json j;
  j["input"] = inspect_mesh(templ);
  j["output"] = inspect_mesh(result);
  j["stop_reason"] = r.stop_reason;
  j["iterations_run"] = r.iterations_run;
  j["rollbacks"] = r.rollbacks;
  j["preparation"] = r.preparation;
  j["solver"] = r.solver;
  j["components"] = r.num_components;
  j["openings"] = r.num_openings;
  j["opening_ratio_relative"] = r.opening_ratio;
  if (!r.history.empty()) {
    j["final_loss"] = r.history.back().terms;
    j["final_loss"]["total"] = r.history.back().total;
  }
  j["timings_s"] = r.timings;
  j["config"] = to_json(config);
  return j;
}

void write_deform_outputs(const std::filesystem::path& dir, const TriMesh& templ,
                          const DeformResult& r, const DeformConfig& config,
                          const nlohmann::json& extra) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create directory ({})", dir.string(), ec.message()));
  TriMesh out = templ;
  out.V = r.V;
  write_obj(out, dir / "garment.obj");

  nlohmann::json report = deform_report(templ, out, r, config);
  for (const auto& [k, v] : extra.items()) report[k] = v;
  write_text_file(dir / "report.json", report.dump(2) + "\n");

  std::map<std::string, PlotSeries> series;
  for (const IterationLog& log : r.history) {
    for (const auto& [name, value] : log.terms) {
      if (name == "scale" || name == "skipped") continue;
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
  write_text_file(dir / "loss.svg", plot_series_svg(list, "deformation losses (unweighted terms)"));
}

}  // namespace gg
