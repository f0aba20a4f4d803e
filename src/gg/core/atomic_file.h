// Writing outputs without leaving half-written files behind: write to a temporary file beside the
// destination, then rename it into place.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace gg {

// Calls write(tmp_path) and renames tmp_path to `path` if it returns without throwing; removes the
// temporary file otherwise. Throws IoError when the rename fails.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& write);

// Writes a whole string to `path` atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

// Reads a whole file; throws IoError naming the file when it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace gg
