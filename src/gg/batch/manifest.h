// Batch manifests: one `generate` job per JSON Lines line or CSV row (columns id, image, prompt,
// template, options, out), read and checked as a whole before any job runs, so that every bad
// line is reported with its line number and nothing starts on a half-valid manifest.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace gg {

// How an option of generate takes its value on the command line.
enum class OptionKind {
  kFlag,   // --sketch: JSON true adds it, false leaves it out
  kValue,  // --iterations 30: one string or number
  kList,   // --weight sil=2 --weight lap=5: a value, an array, or an object of NAME: VALUE
};

// What generate accepts. The CLI derives it from generate's own parser, so that the batch never
// keeps a second list of options: option long names without "--", whether --image is required,
// and a check that throws std::exception with a readable message when generate's parser refuses
// an argument list (types, ranges, exclusive options).
struct GenerateSchema {
  std::map<std::string, OptionKind> options;
  bool image_required = true;
  std::function<void(const std::vector<std::string>& args)> check;  // args after "generate"
};

struct BatchJob {
  int line = 0;               // 1-based line of the manifest where the job starts
  std::string id;             // unique within the manifest; letters, digits, '.', '_', '-'
  std::string image;          // as written; relative paths are relative to the manifest's folder
  std::string template_spec;  // empty: generate's default
  std::string prompt;
  std::filesystem::path out;  // absolute
  // generate's arguments (after the subcommand), --image ... --out included; relative paths in
  // them resolve against the manifest's folder, which is the job's working directory.
  std::vector<std::string> args;
};

struct Manifest {
  std::filesystem::path path;  // absolute
  std::filesystem::path dir;   // the folder relative paths resolve against
  std::vector<BatchJob> jobs;  // in manifest order
};

enum class ManifestFormat { kJsonLines, kCsv };

// .csv is CSV; .jsonl, .ndjson and .json are JSON Lines; otherwise the first non-blank character
// decides ('{' for JSON Lines).
ManifestFormat detect_manifest_format(const std::filesystem::path& path, const std::string& text);

// Reads and validates a manifest. Jobs' `out` folders are relative to out_root (absolute ones
// are kept); without `out` a job writes to its id, and without `id` the id is derived from `out`
// or the image's file name. Throws InvalidInputError, one line naming the manifest, the first bad
// line and its problem, and the numbers of any further bad lines:
//   "jobs.jsonl: line 3: unknown option 'iters' (generate has no --iters); 2 more bad lines: 5, 9"
Manifest read_manifest(const std::filesystem::path& path, const std::filesystem::path& out_root,
                       const GenerateSchema& schema);

// The same on text already read (`path` names it in messages and sets the folder).
Manifest parse_manifest(const std::string& text, ManifestFormat format,
                        const std::filesystem::path& path, const std::filesystem::path& out_root,
                        const GenerateSchema& schema);

// Names inside out_root that the batch itself writes, which a job's `out` may not use.
const std::vector<std::string>& reserved_out_names();

}  // namespace gg
