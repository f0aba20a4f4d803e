#include "gg/batch/job_record.h"

#include <unistd.h>

#include <ctime>
#include <system_error>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"

namespace gg {
namespace fs = std::filesystem;
using nlohmann::json;

const char* to_string(JobStatus s) {
  switch (s) {
    case JobStatus::kPending: return "pending";
    case JobStatus::kDone: return "done";
    case JobStatus::kFailed: return "failed";
    case JobStatus::kInterrupted: return "interrupted";
  }
  return "pending";
}

JobStatus job_status_from_string(const std::string& s) {
  for (JobStatus st : {JobStatus::kPending, JobStatus::kDone, JobStatus::kFailed, JobStatus::kInterrupted}) {
    if (s == to_string(st)) return st;
  }
  throw InvalidInputError(fmt::format("unknown job status '{}'", s));
}

fs::path job_record_path(const fs::path& out_root, const std::string& id) {
  return out_root / "jobs" / (id + ".json");
}

std::optional<JobRecord> read_job_record(const fs::path& out_root, const std::string& id) {
  const fs::path p = job_record_path(out_root, id);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  try {
    const json j = json::parse(read_text_file(p));
    JobRecord r;
    r.id = j.at("id").get<std::string>();
    if (r.id != id) return std::nullopt;
    r.status = job_status_from_string(j.at("status").get<std::string>());
    r.exit_code = j.value("exit_code", -1);
    r.signal = j.value("signal", "");
    r.timed_out = j.value("timed_out", false);
    r.error = j.value("error", "");
    r.seconds = j.value("seconds", 0.0);
    r.attempts = j.value("attempts", 0);
    r.started_utc = j.value("started_utc", "");
    r.finished_utc = j.value("finished_utc", "");
    r.host = j.value("host", "");
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void write_job_record(const fs::path& out_root, const JobRecord& r) {
  json j;
  j["id"] = r.id;
  j["status"] = to_string(r.status);
  j["exit_code"] = r.exit_code;
  if (!r.signal.empty()) j["signal"] = r.signal;
  j["timed_out"] = r.timed_out;
  j["error"] = r.error;
  j["seconds"] = r.seconds;
  j["attempts"] = r.attempts;
  j["started_utc"] = r.started_utc;
  j["finished_utc"] = r.finished_utc;
  j["host"] = r.host;
  const fs::path p = job_record_path(out_root, r.id);
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  write_text_file(p, j.dump(2) + "\n");
}

bool result_is_complete(const fs::path& out) {
  std::error_code ec;
  const fs::path report = out / "report.json";
  if (!fs::is_regular_file(report, ec)) return false;
  try {
    const json j = json::parse(read_text_file(report));
    if (!j.is_object() || !j.contains("fit") || !j["fit"].contains("silhouette_iou")) return false;
    std::vector<std::string> files = {"garment.glb", "report.html"};
    if (j.contains("texture")) files.insert(files.end(), {"garment.obj", "texture.png"});
    for (const std::string& f : files) {
      if (!fs::is_regular_file(out / f, ec)) return false;
    }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace gg
