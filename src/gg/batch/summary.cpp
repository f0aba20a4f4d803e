#include "gg/batch/summary.h"

#include <csv.h>

#include <algorithm>
#include <fstream>
#include <system_error>

#include <fmt/core.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/io/image_io.h"

namespace gg {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

template <typename T>
std::optional<T> number_at(const json& j, const char* section, const char* key) {
  if (!j.contains(section) || !j[section].is_object()) return std::nullopt;
  const json& s = j[section];
  if (!s.contains(key) || !s[key].is_number()) return std::nullopt;
  return s[key].get<T>();
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

// A path relative to out_root for links, with each component percent-encoded where needed.
std::string href(const fs::path& p, const fs::path& out_root) {
  const fs::path rel = p.lexically_relative(out_root);
  const fs::path use = rel.empty() ? p : rel;
  std::string o;
  for (unsigned char c : use.generic_string()) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_') o += static_cast<char>(c);
    else o += fmt::format("%{:02X}", c);
  }
  return o;
}

std::string csv_cell(const std::string& s) {
  std::string buf(2 * s.size() + 3, '\0');
  const std::size_t n = csv_write(buf.data(), buf.size(), s.data(), s.size());
  buf.resize(n);
  return buf;
}

template <typename T>
std::string opt_text(const std::optional<T>& v, const char* fmtstr) {
  return v ? fmt::format(fmt::runtime(fmtstr), *v) : std::string();
}

fs::path thumbnail_path(const fs::path& out_root, const std::string& id) {
  return out_root / "thumbs" / (id + ".png");
}

// The picture a job's row shows: the textured result (or the shaded turntable) when it is done,
// the input picture otherwise.
fs::path thumbnail_source(const JobSummary& j, const fs::path& manifest_dir) {
  std::error_code ec;
  if (j.status == JobStatus::kDone) {
    for (const char* f : {"renders/textured.png", "renders/before_after.png", "input.png"}) {
      if (fs::is_regular_file(j.out / f, ec)) return j.out / f;
    }
  }
  const fs::path img = fs::path(j.image).is_absolute() ? fs::path(j.image) : manifest_dir / j.image;
  return fs::is_regular_file(img, ec) ? img : fs::path();
}

// Makes (or refreshes) the thumbnail; returns false when there is nothing to show.
bool make_thumbnail(const JobSummary& j, const fs::path& out_root, const fs::path& manifest_dir) {
  const fs::path src = thumbnail_source(j, manifest_dir);
  if (src.empty()) return false;
  const fs::path dst = thumbnail_path(out_root, j.id);
  std::error_code ec;
  if (fs::exists(dst, ec) && fs::last_write_time(dst, ec) >= fs::last_write_time(src, ec)) return true;
  const cv::Mat img = cv::imread(src.string(), cv::IMREAD_COLOR);
  if (img.empty()) return false;
  const double f = std::min(1.0, 96.0 / img.rows);
  cv::Mat small;
  cv::resize(img, small, cv::Size(), f, f, cv::INTER_AREA);
  fs::create_directories(dst.parent_path(), ec);
  write_png(small, dst);
  return true;
}

}  // namespace

fs::path job_log_path(const fs::path& out_root, const std::string& id) {
  return out_root / "logs" / (id + ".log");
}

std::string failure_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last, last_gg;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    // A progress line redrawn with \r keeps only its last state.
    if (const auto cr = line.rfind('\r'); cr != std::string::npos) line = line.substr(cr + 1);
    if (line.empty()) continue;
    last = line;
    if (line.rfind("garmentgen: ", 0) == 0) last_gg = line;
  }
  std::string r = last_gg.empty() ? last : last_gg;
  if (r.size() > 400) r = r.substr(0, 397) + "...";
  return r;
}

JobSummary summarize_job(const BatchJob& job, const fs::path& out_root) {
  JobSummary s;
  s.id = job.id;
  s.line = job.line;
  s.image = job.image;
  s.out = job.out;
  const std::optional<JobRecord> rec = read_job_record(out_root, job.id);
  if (rec) {
    s.status = rec->status;
    s.attempts = rec->attempts;
    s.seconds = rec->seconds;
    s.exit_code = rec->exit_code;
    s.signal = rec->signal;
    s.error = rec->error;
    s.host = rec->host;
  }
  // The outputs decide: a complete result is done whatever the record says (a record may be
  // missing when the batch was killed just after the job published its folder).
  if (result_is_complete(job.out)) {
    s.status = JobStatus::kDone;
    s.error.clear();
    s.exit_code = 0;
    s.signal.clear();
    try {
      const json r = json::parse(read_text_file(job.out / "report.json"));
      if (r.contains("template") && r["template"].is_string()) s.template_used = r["template"].get<std::string>();
      s.silhouette_iou = number_at<double>(r, "fit", "silhouette_iou");
      s.texture_mae = number_at<double>(r, "fit", "texture_mae");
      s.min_angle_p01_deg = number_at<double>(r, "output", "angle_p01_deg");
      s.folded_edges = number_at<int>(r, "output", "folded_edges");
      s.self_intersections = number_at<int>(r, "output", "self_intersections");
    } catch (const std::exception&) {
      // result_is_complete parsed it a moment ago; a concurrent replacement leaves the numbers out.
    }
  } else if (s.status == JobStatus::kDone) {
    s.status = JobStatus::kPending;  // the record claims done but the outputs are gone
  }
  return s;
}

json to_json(const JobSummary& s) {
  json j;
  j["id"] = s.id;
  j["line"] = s.line;
  j["image"] = s.image;
  j["out"] = s.out.string();
  j["status"] = to_string(s.status);
  j["ran"] = s.ran;
  j["attempts"] = s.attempts;
  j["seconds"] = s.seconds;
  j["exit_code"] = s.exit_code;
  j["signal"] = s.signal;
  j["error"] = s.error;
  j["host"] = s.host;
  j["template"] = s.template_used;
  auto opt = [&](const char* k, const auto& v) {
    if (v) j[k] = *v;
    else j[k] = nullptr;
  };
  opt("silhouette_iou", s.silhouette_iou);
  opt("texture_mae", s.texture_mae);
  opt("min_angle_p01_deg", s.min_angle_p01_deg);
  opt("folded_edges", s.folded_edges);
  opt("self_intersections", s.self_intersections);
  return j;
}

JobSummary job_summary_from_json(const json& j) {
  try {
    JobSummary s;
    s.id = j.at("id").get<std::string>();
    s.line = j.at("line").get<int>();
    s.image = j.at("image").get<std::string>();
    s.out = j.at("out").get<std::string>();
    s.status = job_status_from_string(j.at("status").get<std::string>());
    s.ran = j.value("ran", false);
    s.attempts = j.value("attempts", 0);
    s.seconds = j.value("seconds", 0.0);
    s.exit_code = j.value("exit_code", -1);
    s.signal = j.value("signal", "");
    s.error = j.value("error", "");
    s.host = j.value("host", "");
    s.template_used = j.value("template", "");
    auto opt_d = [&](const char* k, std::optional<double>& v) {
      if (j.contains(k) && j[k].is_number()) v = j[k].get<double>();
    };
    auto opt_i = [&](const char* k, std::optional<int>& v) {
      if (j.contains(k) && j[k].is_number()) v = j[k].get<int>();
    };
    opt_d("silhouette_iou", s.silhouette_iou);
    opt_d("texture_mae", s.texture_mae);
    opt_d("min_angle_p01_deg", s.min_angle_p01_deg);
    opt_i("folded_edges", s.folded_edges);
    opt_i("self_intersections", s.self_intersections);
    return s;
  } catch (const json::exception& e) {
    throw InvalidInputError(fmt::format("job entry: {}", e.what()));
  }
}

int BatchSummary::count(JobStatus st) const {
  return static_cast<int>(std::count_if(jobs.begin(), jobs.end(), [&](const JobSummary& j) { return j.status == st; }));
}

json to_json(const BatchSummary& s) {
  json j;
  j["manifest"] = s.manifest.string();
  j["out_root"] = s.out_root.string();
  j["created_utc"] = s.created_utc;
  j["counts"] = {{"total", s.jobs.size()},
                 {"done", s.count(JobStatus::kDone)},
                 {"failed", s.count(JobStatus::kFailed)},
                 {"interrupted", s.count(JobStatus::kInterrupted)},
                 {"pending", s.count(JobStatus::kPending)}};
  j["jobs"] = json::array();
  for (const JobSummary& js : s.jobs) j["jobs"].push_back(to_json(js));
  if (!s.sharding.is_null()) j["sharding"] = s.sharding;
  return j;
}

BatchSummary read_batch_summary(const fs::path& path) {
  json j;
  try {
    j = json::parse(read_text_file(path));
  } catch (const json::parse_error& e) {
    throw InvalidInputError(fmt::format("{}: not valid JSON ({})", path.string(), e.what()));
  }
  try {
    BatchSummary s;
    s.manifest = j.at("manifest").get<std::string>();
    s.out_root = j.at("out_root").get<std::string>();
    s.created_utc = j.value("created_utc", "");
    for (const json& e : j.at("jobs")) s.jobs.push_back(job_summary_from_json(e));
    if (j.contains("sharding")) s.sharding = j["sharding"];
    return s;
  } catch (const std::exception& e) {
    throw InvalidInputError(fmt::format("{}: not a batch summary ({})", path.string(), e.what()));
  }
}

void write_batch_summary(const BatchSummary& s) {
  std::error_code ec;
  fs::create_directories(s.out_root, ec);
  write_text_file(s.out_root / "summary.json", to_json(s).dump(2) + "\n");

  std::string csv =
      "id,line,image,out,status,seconds,attempts,silhouette_iou,texture_mae,min_angle_p01_deg,"
      "folded_edges,self_intersections,template,exit_code,signal,error\n";
  for (const JobSummary& j : s.jobs) {
    const std::vector<std::string> cells = {
        j.id, std::to_string(j.line), j.image, j.out.string(), to_string(j.status),
        j.attempts > 0 ? fmt::format("{:.2f}", j.seconds) : "", std::to_string(j.attempts),
        opt_text(j.silhouette_iou, "{:.4f}"), opt_text(j.texture_mae, "{:.4f}"),
        opt_text(j.min_angle_p01_deg, "{:.2f}"), opt_text(j.folded_edges, "{}"),
        opt_text(j.self_intersections, "{}"), j.template_used,
        j.status == JobStatus::kFailed && j.signal.empty() ? std::to_string(j.exit_code) : "", j.signal, j.error};
    std::string row;
    for (const std::string& c : cells) {
      if (!row.empty()) row += ',';
      row += csv_cell(c);
    }
    csv += row + "\n";
  }
  write_text_file(s.out_root / "summary.csv", csv);

  const fs::path manifest_dir = s.manifest.parent_path();
  std::string rows;
  for (const JobSummary& j : s.jobs) {
    const bool thumb = make_thumbnail(j, s.out_root, manifest_dir);
    const std::string img =
        thumb ? fmt::format("<img src=\"{}\" alt=\"\">", href(thumbnail_path(s.out_root, j.id), s.out_root)) : "";
    const std::string name =
        j.status == JobStatus::kDone
            ? fmt::format("<a href=\"{}\">{}</a>", href(j.out / "report.html", s.out_root), html_escape(j.id))
            : html_escape(j.id);
    std::error_code lec;
    const fs::path log = job_log_path(s.out_root, j.id);
    const std::string log_link =
        fs::exists(log, lec) ? fmt::format(" <a href=\"{}\">log</a>", href(log, s.out_root)) : "";
    rows += fmt::format(
        "<tr class=\"{}\"><td>{}</td><td>{}<br><small>line {}</small></td><td>{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}{}</td></tr>\n",
        to_string(j.status), img, name, j.line, to_string(j.status),
        j.attempts > 0 ? fmt::format("{:.1f} s", j.seconds) : "", opt_text(j.silhouette_iou, "{:.3f}"),
        opt_text(j.texture_mae, "{:.3f}"), opt_text(j.min_angle_p01_deg, "{:.1f}&deg;"),
        opt_text(j.folded_edges, "{}"), html_escape(j.template_used), html_escape(j.error), log_link);
  }
  const std::string html = fmt::format(
      R"(<!doctype html>
<html><head><meta charset="utf-8"><title>garmentgen batch: {title}</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; }}
table {{ border-collapse: collapse; }}
td, th {{ border-bottom: 1px solid #ddd; padding: 4px 8px; text-align: left; vertical-align: middle; }}
img {{ height: 96px; }}
tr.failed td:nth-child(4) {{ color: #b00; font-weight: bold; }}
tr.done td:nth-child(4) {{ color: #070; }}
tr.pending td:nth-child(4), tr.interrupted td:nth-child(4) {{ color: #a60; }}
</style></head><body>
<h1>garmentgen batch</h1>
<p>{manifest} &middot; {total} jobs: {done} done, {failed} failed, {interrupted} interrupted, {pending} pending &middot; {created}</p>
<p><a href="summary.json">summary.json</a> &middot; <a href="summary.csv">summary.csv</a></p>
<table>
<tr><th></th><th>job</th><th>status</th><th>time</th><th>silhouette IoU</th><th>texture error</th><th>min angle (1st pct)</th><th>folded edges</th><th>template</th><th>error</th></tr>
{rows}</table>
</body></html>
)",
      fmt::arg("title", html_escape(s.manifest.filename().string())), fmt::arg("manifest", html_escape(s.manifest.string())),
      fmt::arg("total", s.jobs.size()), fmt::arg("done", s.count(JobStatus::kDone)),
      fmt::arg("failed", s.count(JobStatus::kFailed)), fmt::arg("interrupted", s.count(JobStatus::kInterrupted)),
      fmt::arg("pending", s.count(JobStatus::kPending)), fmt::arg("created", html_escape(s.created_utc)),
      fmt::arg("rows", rows));
  write_text_file(s.out_root / "index.html", html);
}

}  // namespace gg
