#include "gg/batch/manifest.h"

#include <csv.h>

#include <algorithm>
#include <optional>
#include <set>
#include <system_error>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/process.h"

namespace gg {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::vector<std::string> kColumns = {"id", "image", "prompt", "template", "options", "out"};
// Options that are the job's own columns, not free options.
const std::set<std::string> kColumnOptions = {"image", "prompt", "template", "out"};

// One job as written: the line it starts on and its fields (CSV cells are strings).
struct RawJob {
  int line = 0;
  std::map<std::string, json> fields;
};

// A problem with one line; collected so that all bad lines can be counted.
struct LineError {
  int line;
  std::string message;
};

class BadLine : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string known_columns() {
  std::string k;
  for (const auto& c : kColumns) k += (k.empty() ? "" : ", ") + c;
  return k;
}

std::vector<RawJob> parse_jsonl(const std::string& text, std::vector<LineError>& errors) {
  std::vector<RawJob> jobs;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string line = trim(text.substr(pos, nl - pos));
    pos = nl + 1;
    ++line_no;
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line = trim(line.substr(3));
    if (line.empty()) continue;
    try {
      json j;
      try {
        j = json::parse(line);
      } catch (const json::parse_error& e) {
        std::string what = e.what();
        const auto colon = what.find("syntax error");
        throw BadLine("not valid JSON (" + (colon == std::string::npos ? what : what.substr(colon)) + ")");
      }
      if (!j.is_object()) throw BadLine("a job must be a JSON object");
      RawJob r;
      r.line = line_no;
      for (auto& [k, v] : j.items()) {
        if (std::find(kColumns.begin(), kColumns.end(), k) == kColumns.end()) {
          throw BadLine(fmt::format("unknown field '{}' (known: {})", k, known_columns()));
        }
        if (!v.is_null()) r.fields[k] = v;
      }
      jobs.push_back(std::move(r));
    } catch (const BadLine& e) {
      errors.push_back({line_no, e.what()});
    }
  }
  return jobs;
}

// libcsv callbacks collect the cells of the current row.
struct CsvState {
  std::vector<std::string> row;
  std::vector<std::pair<int, std::vector<std::string>>> rows;  // start line, cells
  int row_start = 0;
  bool in_row = false;
};

void csv_field(void* s, std::size_t n, void* data) {
  static_cast<CsvState*>(data)->row.emplace_back(static_cast<const char*>(s), n);
}
void csv_row(int, void* data) {
  auto* st = static_cast<CsvState*>(data);
  st->rows.emplace_back(st->row_start, std::move(st->row));
  st->row.clear();
  st->in_row = false;
}

std::vector<RawJob> parse_csv(const std::string& input, std::vector<LineError>& errors) {
  std::string text = input;
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  csv_parser p;
  if (csv_init(&p, CSV_STRICT | CSV_STRICT_FINI) != 0) throw std::runtime_error("csv_init failed");
  CsvState st;
  // Fed one physical line at a time so that each row knows the line it starts on (a quoted cell
  // may span lines).
  int line_no = 0;
  std::size_t pos = 0;
  std::optional<LineError> syntax;
  while (pos < text.size() && !syntax) {
    std::size_t nl = text.find('\n', pos);
    nl = nl == std::string::npos ? text.size() : nl + 1;
    ++line_no;
    const std::string line = text.substr(pos, nl - pos);
    pos = nl;
    if (!st.in_row && !trim(line).empty()) st.row_start = line_no, st.in_row = true;
    if (csv_parse(&p, line.data(), line.size(), csv_field, csv_row, &st) != line.size()) {
      syntax = LineError{line_no, fmt::format("malformed CSV ({})", csv_strerror(csv_error(&p)))};
    }
  }
  if (!syntax && csv_fini(&p, csv_field, csv_row, &st) != 0) {
    syntax = LineError{st.row_start, fmt::format("malformed CSV ({})", csv_strerror(csv_error(&p)))};
  }
  csv_free(&p);
  if (syntax) {
    errors.push_back(*syntax);
    return {};
  }
  std::vector<RawJob> jobs;
  if (st.rows.empty()) return jobs;
  const auto& [header_line, header] = st.rows.front();
  std::vector<std::string> columns;
  for (const std::string& h : header) {
    const std::string c = trim(h);
    if (std::find(kColumns.begin(), kColumns.end(), c) == kColumns.end()) {
      errors.push_back({header_line, fmt::format("unknown column '{}' (known: {})", c, known_columns())});
      return {};
    }
    if (std::find(columns.begin(), columns.end(), c) != columns.end()) {
      errors.push_back({header_line, fmt::format("column '{}' appears twice", c)});
      return {};
    }
    columns.push_back(c);
  }
  for (std::size_t r = 1; r < st.rows.size(); ++r) {
    const auto& [line, cells] = st.rows[r];
    if (cells.size() == 1 && trim(cells[0]).empty()) continue;
    if (cells.size() != columns.size()) {
      errors.push_back({line, fmt::format("{} cells, but the header has {} columns", cells.size(),
                                          columns.size())});
      continue;
    }
    RawJob j;
    j.line = line;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string v = trim(cells[c]);
      if (!v.empty()) j.fields[columns[c]] = v;
    }
    jobs.push_back(std::move(j));
  }
  return jobs;
}

std::string normalise_option_name(std::string n) {
  while (!n.empty() && n.front() == '-') n.erase(0, 1);
  std::replace(n.begin(), n.end(), '_', '-');
  return n;
}

std::string scalar_text(const std::string& name, const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number_float()) return fmt::format("{}", v.get<double>());
  throw BadLine(fmt::format("option '{}' takes a string or a number, not {}", name, v.dump()));
}

OptionKind option_kind(const GenerateSchema& schema, const std::string& name) {
  if (kColumnOptions.count(name)) {
    throw BadLine(fmt::format("option '{}' is a field of the job itself, not an option", name));
  }
  const auto it = schema.options.find(name);
  if (it == schema.options.end()) {
    throw BadLine(fmt::format("unknown option '{}' (generate has no --{})", name, name));
  }
  return it->second;
}

// An options object: {"iterations": 30, "sketch": true, "weight": {"sil": 2}}.
void append_json_options(const json& options, const GenerateSchema& schema, std::vector<std::string>& args) {
  for (const auto& [key, v] : options.items()) {
    const std::string name = normalise_option_name(key);
    const std::string flag = "--" + name;
    switch (option_kind(schema, name)) {
      case OptionKind::kFlag:
        if (!v.is_boolean()) throw BadLine(fmt::format("option '{}' is a flag: true or false", name));
        if (v.get<bool>()) args.push_back(flag);
        break;
      case OptionKind::kValue:
        args.push_back(flag);
        args.push_back(scalar_text(name, v));
        break;
      case OptionKind::kList:
        if (v.is_array()) {
          for (const json& e : v) args.push_back(flag), args.push_back(scalar_text(name, e));
        } else if (v.is_object()) {
          for (const auto& [k, e] : v.items()) args.push_back(flag), args.push_back(k + "=" + scalar_text(name, e));
        } else {
          args.push_back(flag);
          args.push_back(scalar_text(name, v));
        }
        break;
    }
  }
}

// Options written as generate's own words: "--iterations 30 --sketch --weight sil=2".
void append_word_options(const std::string& text, const GenerateSchema& schema, std::vector<std::string>& args) {
  std::vector<std::string> words;
  try {
    words = split_command(text);
  } catch (const InvalidInputError& e) {
    throw BadLine(fmt::format("options: {}", e.what()));
  }
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w.rfind("--", 0) != 0) throw BadLine(fmt::format("options: '{}' is not an option (--name)", w));
    const auto eq = w.find('=');
    const std::string name = normalise_option_name(w.substr(0, eq));
    const OptionKind kind = option_kind(schema, name);
    args.push_back("--" + name);
    if (eq != std::string::npos) {
      if (kind == OptionKind::kFlag) throw BadLine(fmt::format("option '{}' is a flag and takes no value", name));
      args.push_back(w.substr(eq + 1));
    } else if (kind != OptionKind::kFlag) {
      if (i + 1 >= words.size()) throw BadLine(fmt::format("option '{}' needs a value", name));
      args.push_back(words[++i]);
    }
  }
}

std::string field_text(const RawJob& r, const std::string& name) {
  const auto it = r.fields.find(name);
  if (it == r.fields.end()) return {};
  if (!it->second.is_string()) throw BadLine(fmt::format("'{}' must be a string", name));
  return it->second.get<std::string>();
}

bool safe_id(const std::string& id) {
  return !id.empty() && id != "." && id != ".." && id.front() != '.' &&
         id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") ==
             std::string::npos;
}

std::string id_from(const std::string& s) {
  std::string id;
  for (char c : s) id += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_') ? c : '_';
  while (!id.empty() && (id.front() == '.' || id.front() == '_')) id.erase(0, 1);
  while (!id.empty() && id.back() == '_') id.pop_back();
  return id;
}

BatchJob make_job(const RawJob& r, const fs::path& dir, const fs::path& out_root, const GenerateSchema& schema) {
  BatchJob job;
  job.line = r.line;
  job.image = field_text(r, "image");
  job.prompt = field_text(r, "prompt");
  job.template_spec = field_text(r, "template");
  job.id = field_text(r, "id");
  const std::string out = field_text(r, "out");
  if (job.image.empty() && schema.image_required) {
    throw BadLine(job.prompt.empty() ? "no image"
                                     : "no image (this generate needs a picture; 'prompt' is passed "
                                       "to the painter)");
  }
  if (!job.image.empty()) {
    std::error_code ec;
    const fs::path img = fs::path(job.image).is_absolute() ? fs::path(job.image) : dir / job.image;
    if (!fs::is_regular_file(img, ec)) throw BadLine(fmt::format("image '{}' not found", job.image));
  }
  if (!job.id.empty() && !safe_id(job.id)) {
    throw BadLine(fmt::format("id '{}' may hold only letters, digits, '.', '_' and '-'", job.id));
  }
  std::string out_rel = out;
  if (out_rel.empty()) {
    out_rel = !job.id.empty() ? job.id : id_from(fs::path(job.image).stem().string());
    if (out_rel.empty()) throw BadLine("no out, id or image name to name the job's output folder");
  }
  const fs::path out_path = fs::path(out_rel).lexically_normal();
  if (out_path.is_absolute()) {
    job.out = out_path;
  } else {
    const std::string first = out_path.begin()->string();
    if (first == ".." || first == "." || out_path.empty()) {
      throw BadLine(fmt::format("out '{}' must be a folder inside the output root (or absolute)", out));
    }
    const auto& reserved = reserved_out_names();
    if (std::find(reserved.begin(), reserved.end(), first) != reserved.end()) {
      throw BadLine(fmt::format("out '{}': '{}' is written by the batch itself", out, first));
    }
    job.out = (out_root / out_path).lexically_normal();
  }
  if (job.id.empty()) job.id = id_from(out_path.is_absolute() ? out_path.filename().string() : out_path.string());
  if (!safe_id(job.id)) throw BadLine(fmt::format("cannot make an id from out '{}'; give the job an id", out_rel));

  std::vector<std::string> args;
  if (!job.image.empty()) args = {"--image", job.image};
  if (!job.template_spec.empty()) args.insert(args.end(), {"--template", job.template_spec});
  if (!job.prompt.empty()) {
    if (!schema.options.count("prompt")) throw BadLine("'prompt' is not an option of this generate");
    args.insert(args.end(), {"--prompt", job.prompt});
  }
  if (const auto it = r.fields.find("options"); it != r.fields.end()) {
    const json& o = it->second;
    if (o.is_object()) {
      append_json_options(o, schema, args);
    } else if (o.is_string() && trim(o.get<std::string>()).rfind('{', 0) == 0) {
      json parsed;
      try {
        parsed = json::parse(o.get<std::string>());
      } catch (const json::parse_error&) {
        throw BadLine("options: not a valid JSON object");
      }
      if (!parsed.is_object()) throw BadLine("options: not a JSON object");
      append_json_options(parsed, schema, args);
    } else if (o.is_string()) {
      append_word_options(o.get<std::string>(), schema, args);
    } else {
      throw BadLine("options must be an object (or generate's own words as a string)");
    }
  }
  args.insert(args.end(), {"--out", job.out.string()});
  if (schema.check) {
    try {
      schema.check(args);
    } catch (const std::exception& e) {
      throw BadLine(e.what());
    }
  }
  job.args = std::move(args);
  return job;
}

}  // namespace

const std::vector<std::string>& reserved_out_names() {
  static const std::vector<std::string> names = {"jobs",         "logs",        "thumbs",    "shards",
                                                 "slurm",        "summary.json", "summary.csv", "index.html"};
  return names;
}

ManifestFormat detect_manifest_format(const fs::path& path, const std::string& text) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".csv") return ManifestFormat::kCsv;
  if (ext == ".jsonl" || ext == ".ndjson" || ext == ".json") return ManifestFormat::kJsonLines;
  std::size_t i = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  return i < text.size() && text[i] == '{' ? ManifestFormat::kJsonLines : ManifestFormat::kCsv;
}

Manifest parse_manifest(const std::string& text, ManifestFormat format, const fs::path& path,
                        const fs::path& out_root, const GenerateSchema& schema) {
  Manifest m;
  m.path = fs::absolute(path).lexically_normal();
  m.dir = m.path.parent_path();
  const fs::path root = fs::absolute(out_root).lexically_normal();
  std::vector<LineError> errors;
  const std::vector<RawJob> raw =
      format == ManifestFormat::kCsv ? parse_csv(text, errors) : parse_jsonl(text, errors);
  for (const RawJob& r : raw) {
    try {
      m.jobs.push_back(make_job(r, m.dir, root, schema));
    } catch (const BadLine& e) {
      errors.push_back({r.line, e.what()});
    }
  }
  // Ids and output folders must be distinct, and no job may write inside another's folder.
  std::map<std::string, int> ids;
  std::vector<std::pair<fs::path, int>> outs;
  for (const BatchJob& j : m.jobs) {
    const auto [it, fresh] = ids.emplace(j.id, j.line);
    if (!fresh) errors.push_back({j.line, fmt::format("id '{}' is also the id of line {}", j.id, it->second)});
    outs.emplace_back(j.out, j.line);
  }
  std::sort(outs.begin(), outs.end());
  for (std::size_t i = 1; i < outs.size(); ++i) {
    const auto& [a, la] = outs[i - 1];
    const auto& [b, lb] = outs[i];
    const auto rel = b.lexically_relative(a);
    if (a == b || (!rel.empty() && rel.begin()->string() != "..")) {
      errors.push_back({std::max(la, lb), fmt::format("out '{}' {} the out of line {}", b.string(),
                                                      a == b ? "is also" : "is inside", std::min(la, lb))});
    }
  }
  if (errors.empty() && m.jobs.empty()) errors.push_back({1, "no jobs"});
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end(), [](const LineError& x, const LineError& y) { return x.line < y.line; });
    std::string msg = fmt::format("{}: line {}: {}", path.string(), errors[0].line, errors[0].message);
    if (errors.size() > 1) {
      std::set<int> more;
      for (std::size_t i = 1; i < errors.size(); ++i) more.insert(errors[i].line);
      more.erase(errors[0].line);
      if (!more.empty()) {
        std::string lines;
        for (int l : more) lines += (lines.empty() ? "" : ", ") + std::to_string(l);
        msg += fmt::format("; {} more bad line{}: {}", more.size(), more.size() > 1 ? "s" : "", lines);
      }
    }
    throw InvalidInputError(msg);
  }
  return m;
}

Manifest read_manifest(const fs::path& path, const fs::path& out_root, const GenerateSchema& schema) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError(fmt::format("{}: is a directory", path.string()));
  if (!fs::exists(path, ec)) throw IoError(fmt::format("{}: no such file", path.string()));
  const std::string text = read_text_file(path);
  return parse_manifest(text, detect_manifest_format(path, text), path, out_root, schema);
}

}  // namespace gg
