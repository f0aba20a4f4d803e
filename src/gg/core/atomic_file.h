// Writing outputs without leaving half-written files behind: write to a temporary file beside the
// destination, then rename it into place.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace gg {

// Calls write(tmp_path) and renames tmp_path to `path` if it returns without throwing; removes the
// temporary file otherwise. Throws IoError when the rename fails.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& write);

// strerror(e) as it reads after "<file>: ": "permission denied", "no such file or directory".
std::string errno_text(int e);

// Writes a whole string to `path` atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

// Reads a whole file; throws IoError naming the file when it cannot be read, saying why: "no such
// file", "is a directory", "permission denied", "not a regular file" (a FIFO or a device is never
// opened for reading, so it cannot make garmentgen wait forever).
std::string read_text_file(const std::filesystem::path& path);
// The same, as bytes (images and other binary inputs).
std::vector<unsigned char> read_binary_file(const std::filesystem::path& path);

// Throws the IoError read_text_file would throw unless `path` is a readable regular file (for
// readers that open files through a library).
void check_regular_file(const std::filesystem::path& path);

}  // namespace gg
