#include "gg/serve/safe_name.h"

#include <algorithm>

namespace gg::serve {
namespace fs = std::filesystem;

bool is_job_id(const std::string& s) {
  return s.size() == 16 &&
         std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

namespace {

bool is_component(const std::string& c) {
  if (c.empty() || c.size() > 100 || c.find("..") != std::string::npos) return false;
  auto ok = [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
           ch == '.' || ch == '_' || ch == '-';
  };
  const char first = c.front();
  return std::all_of(c.begin(), c.end(), ok) && first != '.' && first != '-';
}

}  // namespace

bool is_output_name(const std::string& s) {
  const std::size_t slash = s.find('/');
  if (slash == std::string::npos) return is_component(s);
  const std::string dir = s.substr(0, slash), rest = s.substr(slash + 1);
  return rest.find('/') == std::string::npos && is_component(dir) && is_component(rest);
}

std::optional<fs::path> resolve_inside(const fs::path& root, const std::string& name) {
  std::error_code ec;
  const fs::path croot = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path file = fs::canonical(croot / name, ec);
  if (ec || !fs::is_regular_file(file, ec)) return std::nullopt;
  const auto [r, f] = std::mismatch(croot.begin(), croot.end(), file.begin(), file.end());
  if (r != croot.end()) return std::nullopt;
  return file;
}

}  // namespace gg::serve
