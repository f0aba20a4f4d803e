#include "gg/serve/job_store.h"

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <fmt/core.h>

#include "gg/core/atomic_file.h"
#include "gg/core/log.h"
#include "gg/deform/deform_config.h"
#include "gg/serve/child_process.h"
#include "gg/serve/safe_name.h"

namespace gg::serve {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string new_id() {
  std::random_device rd;
  const std::uint64_t v = (std::uint64_t(rd()) << 32) ^ std::uint64_t(rd());
  return fmt::format("{:016x}", v);
}

long long integer_in(const json& v, const std::string& key, long long lo, long long hi) {
  if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>())) {
    throw InvalidInputError(fmt::format("options: '{}' must be an integer", key));
  }
  const double d = v.get<double>();
  if (d < double(lo) || d > double(hi)) {
    throw InvalidInputError(fmt::format("options: '{}' must be between {} and {}", key, lo, hi));
  }
  return static_cast<long long>(d);
}

double number_in(const json& v, const std::string& key, double lo, double hi) {
  if (!v.is_number()) throw InvalidInputError(fmt::format("options: '{}' must be a number", key));
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi) {
    throw InvalidInputError(fmt::format("options: '{}' must be between {} and {}", key, lo, hi));
  }
  return d;
}

// The last "garmentgen: ..." line a failed run wrote, with the job folder taken out of file names.
std::string error_from_log(const fs::path& log, const fs::path& job_dir) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.rfind("garmentgen: ", 0) == 0) last = line.substr(12);
  }
  if (last.rfind("error: ", 0) == 0) last = last.substr(7);
  const std::string prefix = job_dir.string() + "/";
  for (std::size_t p; (p = last.find(prefix)) != std::string::npos;) last.erase(p, prefix.size());
  return last;
}

// A process group a crashed server left running for this job: its leader's command line names
// the job's folder, jobs/<id>/ (so a reused pid is left alone). Stopped with SIGKILL; waits up to 2 s.
void stop_leftover(long long pid, const fs::path& job_dir) {
  if (pid <= 1) return;
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  const std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (cmdline.find("jobs/" + job_dir.filename().string() + "/") == std::string::npos) return;
  warn("serve: stopping process group {} that an earlier server left running for {}", pid, job_dir.string());
  kill(-static_cast<pid_t>(pid), SIGKILL);
  for (int i = 0; i < 100 && kill(static_cast<pid_t>(pid), 0) == 0; ++i) {
    std::ifstream st("/proc/" + std::to_string(pid) + "/stat");
    std::string p, comm, state;
    st >> p >> comm >> state;
    if (!st || state == "Z") break;  // gone, or a zombie of another parent
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

json output_files(const fs::path& out) {
  json files = json::array();
  std::error_code ec;
  if (!fs::is_directory(out, ec)) return files;
  for (auto it = fs::recursive_directory_iterator(out, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it.depth() > 1) continue;
    if (it->is_regular_file(ec)) files.push_back(fs::relative(it->path(), out, ec).generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

std::vector<std::string> generate_arguments(const json& options) {
  if (!options.is_object()) throw InvalidInputError("options: must be a JSON object");
  static const std::vector<std::string> kKeys = {"iterations", "seed", "texture_size", "weights",
                                                 "sketch", "guide_thickness", "prompt", "body"};
  // The garment draped on the built-in body unless "body": "none": what "touch the cloth" starts
  // from. The studio's drape is shorter than generate's (the live session goes on settling it).
  const std::vector<std::string> body_args = {"--body", "default", "--drape-frames", std::to_string(kStudioDrapeFrames)};
  std::vector<std::string> args;
  if (!options.contains("body")) args = body_args;
  for (const auto& [key, v] : options.items()) {
    if (key == "iterations") {
      args.insert(args.end(), {"--iterations", std::to_string(integer_in(v, key, 1, 20000))});
    } else if (key == "seed") {
      args.insert(args.end(), {"--seed", std::to_string(integer_in(v, key, 0, 1LL << 53))});
    } else if (key == "texture_size") {
      const long long n = integer_in(v, key, 0, 4096);
      if (n != 0 && n < 16) throw InvalidInputError("options: 'texture_size' must be 0 or 16 to 4096");
      args.insert(args.end(), {"--texture-size", std::to_string(n)});
    } else if (key == "weights") {
      if (!v.is_object()) throw InvalidInputError("options: 'weights' must be an object of name: number");
      const auto& names = deform_weight_names();
      for (const auto& [name, w] : v.items()) {
        if (std::find(names.begin(), names.end(), name) == names.end()) {
          std::string known;
          for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
          throw InvalidInputError(fmt::format("options: unknown weight '{}' (known: {})", name, known));
        }
        args.insert(args.end(), {"--weight", fmt::format("{}={}", name, number_in(w, "weights." + name, 0.0, 1e6))});
      }
    } else if (key == "sketch") {
      if (!v.is_boolean()) throw InvalidInputError("options: 'sketch' must be true or false");
      if (v.get<bool>()) args.push_back("--sketch");
    } else if (key == "guide_thickness") {
      args.insert(args.end(), {"--guide-thickness", fmt::format("{}", number_in(v, key, 1e-3, 10.0))});
    } else if (key == "body") {
      // Only the built-in body: a page must not name files on the server.
      if (!v.is_string() || (v.get<std::string>() != "default" && v.get<std::string>() != "none")) {
        throw InvalidInputError("options: 'body' must be \"default\" (fit the built-in body and drape on it) or \"none\"");
      }
      if (v.get<std::string>() == "default") args.insert(args.end(), body_args.begin(), body_args.end());
    } else if (key == "prompt") {
      if (!v.is_string() || v.get<std::string>().size() > 500) {
        throw InvalidInputError("options: 'prompt' must be a string of at most 500 characters");
      }
      args.insert(args.end(), {"--prompt", v.get<std::string>()});
    } else {
      std::string known;
      for (const auto& k : kKeys) known += (known.empty() ? "" : ", ") + k;
      throw InvalidInputError(fmt::format("options: unknown key '{}' (known: {})", key, known));
    }
  }
  return args;
}

JobStore::JobStore(JobStoreOptions options) : options_(std::move(options)) {
  std::error_code ec;
  fs::create_directories(options_.workspace / "jobs", ec);
  if (ec) throw IoError(fmt::format("{}: cannot create the workspace ({})", options_.workspace.string(), ec.message()));
  load_existing();
  worker_ = std::thread([this] { worker(); });
}

JobStore::~JobStore() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

fs::path JobStore::job_dir(const std::string& id) const { return options_.workspace / "jobs" / id; }
fs::path JobStore::output_dir(const std::string& id) const { return job_dir(id) / "out"; }
fs::path JobStore::live_dir(const std::string& id) const { return job_dir(id) / "live"; }

json JobStore::to_json(const Job& j) const {
  json o;
  o["id"] = j.id;
  o["status"] = j.status;
  o["stage"] = j.stage;
  o["progress"] = j.progress;
  o["error"] = j.error.empty() ? json(nullptr) : json(j.error);
  o["iteration"] = j.iteration;
  o["iterations"] = j.iterations;
  o["terms"] = j.terms.is_null() ? json::object() : j.terms;
  o["previews"] = j.previews;
  o["created"] = j.created;
  o["started"] = j.started;
  o["finished"] = j.finished;
  o["template"] = j.template_spec;
  o["options"] = j.options;
  o["files"] = j.status == "done" ? output_files(output_dir(j.id)) : json::array();
  return o;
}

void JobStore::persist(const Job& j) const {
  json o = to_json(j);
  o.erase("files");
  o["image_file"] = j.image_file;
  o["template_file"] = j.template_file;
  if (j.status == "running" && j.pid > 0) o["pid"] = j.pid;
  write_text_file(job_dir(j.id) / "job.json", o.dump(2) + "\n");
}

void JobStore::load_existing() {
  std::error_code ec;
  std::vector<Job> loaded;
  for (const auto& entry : fs::directory_iterator(options_.workspace / "jobs", ec)) {
    const std::string id = entry.path().filename().string();
    if (!is_job_id(id) || !fs::exists(entry.path() / "job.json")) continue;
    try {
      const json o = json::parse(read_text_file(entry.path() / "job.json"));
      Job j;
      j.id = id;
      j.status = o.at("status").get<std::string>();
      j.stage = o.value("stage", "");
      j.progress = o.value("progress", 0.0);
      if (o.contains("error") && o["error"].is_string()) j.error = o["error"].get<std::string>();
      j.created = o.value("created", 0.0);
      j.started = o.value("started", 0.0);
      j.finished = o.value("finished", 0.0);
      j.template_spec = o.value("template", "auto");
      j.options = o.value("options", json::object());
      j.image_file = o.at("image_file").get<std::string>();
      j.template_file = o.value("template_file", "");
      j.iterations = o.value("iterations", 0);
      j.iteration = o.value("iteration", -1);
      if (j.status == "done") j.terms = o.value("terms", json::object());
      if (j.status == "running") stop_leftover(o.value("pid", 0LL), entry.path());
      if (j.status == "running" || j.status == "queued") {
        j.status = "queued";  // interrupted: run again from the start
        j.stage.clear();
        j.progress = 0.0;
      } else if (j.status != "done" && j.status != "failed") {
        continue;
      }
      loaded.push_back(std::move(j));
    } catch (const std::exception& e) {
      warn("serve: skipping job {}: {}", id, e.what());
    }
  }
  std::sort(loaded.begin(), loaded.end(), [](const Job& a, const Job& b) { return a.created < b.created; });
  for (Job& j : loaded) {
    if (j.status == "queued") queue_.push_back(j.id);
    jobs_[j.id] = std::move(j);
  }
}

std::string JobStore::submit(const JobInput& in) {
  const std::vector<std::string> extra = generate_arguments(in.options);  // validates
  Job j;
  {
    std::lock_guard lock(mutex_);
    if (queue_.size() >= options_.max_queued) {
      throw QueueFullError(fmt::format("the job queue is full ({} jobs waiting); try again later", queue_.size()));
    }
    do {
      j.id = new_id();
    } while (jobs_.count(j.id) || fs::exists(job_dir(j.id)));
  }
  const fs::path dir = job_dir(j.id);
  std::error_code ec;
  fs::create_directories(dir / "input", ec);
  fs::create_directories(dir / "live", ec);
  if (ec) throw IoError(fmt::format("{}: cannot create the job folder ({})", dir.string(), ec.message()));
  j.image_file = std::string("input/image.") + (in.image_type == "jpeg" ? "jpg" : "png");
  write_atomically(dir / j.image_file, [&](const fs::path& tmp) {
    std::ofstream(tmp, std::ios::binary).write(in.image.data(), std::streamsize(in.image.size()));
  });
  if (!in.template_file.empty()) {
    j.template_file = "input/template." + in.template_type;
    j.template_spec = "upload";
    write_atomically(dir / j.template_file, [&](const fs::path& tmp) {
      std::ofstream(tmp, std::ios::binary).write(in.template_file.data(), std::streamsize(in.template_file.size()));
    });
  } else {
    j.template_spec = in.template_name;
  }
  j.options = in.options;
  j.created = now_s();
  persist(j);
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(j.id);
    jobs_[j.id] = j;
  }
  changed_.notify_all();
  return j.id;
}

std::optional<json> JobStore::get(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return to_json(it->second);
}

json JobStore::list() const {
  std::lock_guard lock(mutex_);
  std::vector<const Job*> all;
  for (const auto& [id, j] : jobs_) all.push_back(&j);
  std::sort(all.begin(), all.end(), [](const Job* a, const Job* b) { return a->created > b->created; });
  json out = json::array();
  for (const Job* j : all) out.push_back(to_json(*j));
  return out;
}

bool JobStore::remove(const std::string& id) {
  std::unique_lock lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  if (it->second.status == "running") {
    // The worker stops the child, then erases the job; wait for that.
    it->second.cancelled = true;
    changed_.notify_all();
    changed_.wait(lock, [&] { return !jobs_.count(id); });
  } else {
    queue_.erase(std::remove(queue_.begin(), queue_.end(), id), queue_.end());
    jobs_.erase(it);
  }
  lock.unlock();
  std::error_code ec;
  fs::remove_all(job_dir(id), ec);
  changed_.notify_all();
  return true;
}

std::optional<std::pair<json, std::uint64_t>> JobStore::wait_change(const std::string& id, std::uint64_t version,
                                                                   std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] {
    const auto it = jobs_.find(id);
    return stopping_ || it == jobs_.end() || it->second.version != version;
  });
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return std::make_pair(to_json(it->second), it->second.version);
}

void JobStore::worker() {
  for (;;) {
    std::string id;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
      Job& j = jobs_.at(id);
      j.status = "running";
      j.stage = "starting";
      j.started = now_s();
      ++j.version;
      persist(j);
    }
    changed_.notify_all();
    run(id);
  }
}

void JobStore::run(const std::string& id) {
  const fs::path dir = job_dir(id);
  std::error_code ec;
  // Leftovers of an interrupted run: generate's staging folders, old outputs and progress.
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().filename().string().front() == '.') fs::remove_all(entry.path(), ec);
  }
  fs::remove_all(output_dir(id), ec);
  fs::remove(dir / "progress.jsonl", ec);
  fs::remove(dir / "log.txt", ec);
  fs::remove(live_dir(id) / "preview.png", ec);
  fs::create_directories(live_dir(id), ec);

  std::vector<std::string> argv;
  {
    std::lock_guard lock(mutex_);
    const Job& j = jobs_.at(id);
    argv = {options_.garmentgen.string(), "generate", "--image", (dir / j.image_file).string(),
            "--template", j.template_file.empty() ? j.template_spec : (dir / j.template_file).string(),
            "--out", output_dir(id).string(), "--progress-json", (dir / "progress.jsonl").string(),
            "--preview", (live_dir(id) / "preview.png").string()};
    const auto extra = generate_arguments(j.options);
    argv.insert(argv.end(), extra.begin(), extra.end());
  }

  std::optional<ChildProcess> child;
  std::string start_error;
  try {
    child.emplace(argv, dir / "log.txt");
    std::lock_guard lock(mutex_);
    Job& j = jobs_.at(id);
    j.pid = child->pid();
    persist(j);
  } catch (const std::exception& e) {
    start_error = e.what();
  }
  std::ifstream progress;
  std::string pending;
  auto read_progress = [&] {
    if (!progress.is_open()) progress.open(dir / "progress.jsonl");
    if (!progress.is_open()) return;
    progress.clear();
    std::string chunk((std::istreambuf_iterator<char>(progress)), std::istreambuf_iterator<char>());
    pending += chunk;
    std::size_t nl;
    bool any = false;
    std::lock_guard lock(mutex_);
    Job& j = jobs_.at(id);
    while ((nl = pending.find('\n')) != std::string::npos) {
      const std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      const json p = json::parse(line, nullptr, false);
      if (p.is_discarded() || !p.is_object()) continue;
      const std::string stage = p.value("stage", j.stage);
      const bool new_stage = stage != j.stage;
      j.stage = stage;
      j.progress = std::clamp(p.value("progress", j.progress), 0.0, 1.0);
      j.iteration = p.value("iteration", j.iteration);
      j.iterations = p.value("iterations", j.iterations);
      if (p.contains("terms")) j.terms = p["terms"];
      j.previews = p.value("previews", j.previews);
      any = true;
      if (new_stage) persist(j);
    }
    if (any) ++jobs_.at(id).version;
  };

  int code = -1;
  bool cancelled = false, stopping = false;
  while (child) {
    if (const auto c = child->poll()) {
      code = *c;
      break;
    }
    {
      std::lock_guard lock(mutex_);
      cancelled = jobs_.at(id).cancelled;
      stopping = stopping_;
    }
    if (cancelled || stopping) {
      code = child->stop();
      break;
    }
    read_progress();
    changed_.notify_all();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!cancelled && !stopping && child) read_progress();

  {
    std::lock_guard lock(mutex_);
    Job& j = jobs_.at(id);
    j.pid = 0;
    // A DELETE that arrived after the child ended still waits for the job to go.
    if (cancelled || j.cancelled) {
      jobs_.erase(id);
    } else if (stopping) {
      j.status = "queued";  // picked up again by the next server
      j.stage.clear();
      j.progress = 0.0;
      persist(j);
    } else {
      j.finished = now_s();
      if (code == 0 && fs::exists(output_dir(id) / "garment.glb")) {
        j.status = "done";
        j.stage = "done";
        j.progress = 1.0;
      } else {
        j.status = "failed";
        j.error = !start_error.empty() ? start_error : error_from_log(dir / "log.txt", dir);
        if (j.error.empty()) {
          j.error = code > 128 ? fmt::format("generate crashed (signal {})", code - 128)
                               : fmt::format("generate failed (exit {})", code);
        }
      }
      ++j.version;
      persist(j);
    }
  }
  changed_.notify_all();
}

}  // namespace gg::serve
