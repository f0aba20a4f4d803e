#include "gg/serve/sniff_type.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

namespace gg::serve {

std::string sniff_image(std::string_view d) {
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (d.size() >= 8 && std::memcmp(d.data(), kPng, 8) == 0) return "png";
  if (d.size() >= 4 && static_cast<unsigned char>(d[0]) == 0xFF &&
      static_cast<unsigned char>(d[1]) == 0xD8 && static_cast<unsigned char>(d[2]) == 0xFF) {
    return "jpeg";
  }
  return "";
}

namespace {

bool is_obj_text(std::string_view d) {
  if (d.find('\0') != std::string_view::npos) return false;
  static constexpr std::array<std::string_view, 14> kKeywords = {
      "v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "mtllib", "usemtl", "#", "cstype"};
  bool has_vertex = false;
  int statements = 0;
  std::size_t pos = 0;
  while (pos < d.size()) {
    std::size_t end = d.find('\n', pos);
    if (end == std::string_view::npos) end = d.size();
    std::string_view line = d.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    line = line.substr(first);
    if (line[0] == '#') continue;
    std::string_view word = line.substr(0, std::min(line.find_first_of(" \t\r"), line.size()));
    if (std::find(kKeywords.begin(), kKeywords.end(), word) == kKeywords.end()) {
      // Unknown statements are allowed later in a file, not as its opening.
      if (statements < 8) return false;
    }
    if (word == "v") has_vertex = true;
    if (++statements > 64 && has_vertex) return true;
  }
  return has_vertex;
}

}  // namespace

std::string sniff_mesh(std::string_view d) {
  if (d.size() >= 12 && d.substr(0, 4) == "glTF") return "glb";
  if (d.size() >= 4 && (d.substr(0, 4) == "ply\n" || d.substr(0, 5) == "ply\r\n")) return "ply";
  if (is_obj_text(d)) return "obj";
  return "";
}

}  // namespace gg::serve
