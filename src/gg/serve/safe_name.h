// Validation of the names that arrive in URL paths (job ids, output file names, template names)
// before they come near the file system: no "..", no absolute paths, no encoded or doubled
// slashes, only a small character set.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace gg::serve {

// A job id: exactly 16 lower-case hexadecimal digits.
bool is_job_id(const std::string& s);

// A relative file name inside a job's outputs: one or two components ("garment.glb",
// "renders/textured.png"), each [A-Za-z0-9][A-Za-z0-9._-]* of at most 100 characters, not
// containing "..".
bool is_output_name(const std::string& s);

// `root / name` when it is an existing regular file whose canonical path lies inside the
// canonical `root` (so symbolic links cannot lead out); nothing otherwise.
std::optional<std::filesystem::path> resolve_inside(const std::filesystem::path& root,
                                                    const std::string& name);

}  // namespace gg::serve
