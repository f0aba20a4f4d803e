#include "gg/io/obj.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <vector>

#include <cerrno>

#include <fmt/core.h>
#include <tiny_obj_loader.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

// tinyobjloader stops a line at NUL and silently turns unparsable numbers (including "nan") into
// 0, so the text is checked here first and the coordinates are parsed exactly with from_chars.
// tinyobjloader then parses the rest (faces, groups, materials, the .mtl) through its callbacks.
void check_is_text(std::string_view text, const std::string& source) {
  long line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    const bool control = c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' &&
                         c != '\v' && c != 0x1a;  // 0x1a: DOS end-of-file marker
    if (control || c == 0x7f) {
      throw InvalidInputError(fmt::format(
          "{}: not an OBJ text file (binary byte 0x{:02x} on line {})", source, c, line));
    }
  }
}

bool is_space(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (is_space(s.front()) || s.front() == '\f' || s.front() == '\v'))
    s.remove_prefix(1);
  while (!s.empty() && (is_space(s.back()) || s.back() == '\f' || s.back() == '\v'))
    s.remove_suffix(1);
  return s;
}

struct Coordinates {
  std::vector<double> v, vt, vn;  // flattened: 3, 2 and 3 per element
};

// Parses the numbers of one v/vt/vn line into out[0..max); returns how many there were.
int parse_numbers(std::string_view rest, double* out, int max, const std::string& source,
                  long line) {
  int n = 0;
  size_t i = 0;
  while (i < rest.size()) {
    while (i < rest.size() && (is_space(rest[i]) || rest[i] == '\f' || rest[i] == '\v')) ++i;
    if (i >= rest.size()) break;
    size_t j = i;
    while (j < rest.size() && !is_space(rest[j]) && rest[j] != '\f' && rest[j] != '\v') ++j;
    std::string_view tok = rest.substr(i, j - i);
    i = j;
    if (tok.front() == '#') break;  // trailing comment
    std::string_view num = tok;
    if (num.size() > 1 && num.front() == '+') num.remove_prefix(1);
    double x = 0.0;
    const auto [ptr, ec] = std::from_chars(num.data(), num.data() + num.size(), x);
    if (ec == std::errc::result_out_of_range) {
      x = HUGE_VAL;  // reported as infinite below
    } else if (ec != std::errc() || ptr != num.data() + num.size()) {
      throw InvalidInputError(fmt::format("{}: line {}: '{}' is not a number", source, line,
                                          std::string(tok.substr(0, 40))));
    }
    if (!std::isfinite(x)) {
      throw InvalidInputError(
          fmt::format("{}: line {}: NaN or infinite coordinate '{}'", source, line,
                      std::string(tok.substr(0, 40))));
    }
    if (n < max) out[n] = x;
    ++n;
  }
  return n;
}

// tinyobjloader parses face indices into int with wrap-around ("4294967299" becomes 3): every
// index of an f/l/p line must be an integer that fits, checked here before it gets there.
void check_indices(std::string_view rest, const std::string& source, long line) {
  std::size_t i = 0;
  while (i < rest.size()) {
    const char c = rest[i];
    if (c == '#') break;
    if (c == '-' || c == '+' || (c >= '0' && c <= '9')) {
      std::size_t j = i + 1;
      while (j < rest.size() && rest[j] >= '0' && rest[j] <= '9') ++j;
      long long v = 0;
      const char* b = rest.data() + i + (c == '+' ? 1 : 0);
      const auto [ptr, ec] = std::from_chars(b, rest.data() + j, v);
      if (ec == std::errc::result_out_of_range || (ec == std::errc() && (v > 2147483647LL || v < -2147483647LL))) {
        throw InvalidInputError(fmt::format("{}: line {}: index '{}' is out of range", source, line,
                                            std::string(rest.substr(i, std::min<std::size_t>(j - i, 40)))));
      }
      i = j;
    } else {
      ++i;
    }
  }
}

// Splits lines exactly like tinyobjloader (\n, \r\n or a lone \r) and parses v / vt / vn.
Coordinates scan_coordinates(std::string_view text, const std::string& source) {
  Coordinates c;
  long line = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = pos;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
    std::string_view l = text.substr(pos, end - pos);
    pos = end;
    if (pos < text.size()) {
      if (text[pos] == '\r' && pos + 1 < text.size() && text[pos + 1] == '\n') ++pos;
      ++pos;
    }
    ++line;
    while (!l.empty() && is_space(l.front())) l.remove_prefix(1);
    if (l.size() >= 2 && (l[0] == 'f' || l[0] == 'l' || l[0] == 'p') && is_space(l[1])) {
      check_indices(l.substr(2), source, line);
      continue;
    }
    if (l.size() < 2 || l[0] != 'v') continue;
    double x[3] = {0.0, 0.0, 0.0};
    if (is_space(l[1])) {
      if (parse_numbers(l.substr(2), x, 3, source, line) < 3) {
        throw InvalidInputError(
            fmt::format("{}: line {}: a vertex needs three coordinates", source, line));
      }
      c.v.insert(c.v.end(), x, x + 3);
    } else if (l.size() >= 3 && l[1] == 't' && is_space(l[2])) {
      if (parse_numbers(l.substr(3), x, 2, source, line) < 1) {
        throw InvalidInputError(
            fmt::format("{}: line {}: a texture coordinate needs a value", source, line));
      }
      c.vt.insert(c.vt.end(), x, x + 2);
    } else if (l.size() >= 3 && l[1] == 'n' && is_space(l[2])) {
      if (parse_numbers(l.substr(3), x, 3, source, line) < 3) {
        throw InvalidInputError(
            fmt::format("{}: line {}: a normal needs three coordinates", source, line));
      }
      c.vn.insert(c.vn.end(), x, x + 3);
    }
  }
  return c;
}

// Everything the tinyobjloader callbacks collect, in file order.
struct Builder {
  int nv = 0, nvt = 0, nvn = 0;  // elements seen so far (relative indices count from here)
  // One entry per polygon corner; resolved 0-based indices, kNone where the corner has none.
  std::vector<int> cv, cvt, cvn;
  std::vector<int> poly_start{0};
  std::vector<int> poly_group, poly_material;
  int degenerate = 0;
  bool zero_vertex_index = false;
  // First relative (negative) index that points before the first element, as written.
  int bad_relative_v = 0, bad_relative_vt = 0, bad_relative_vn = 0;

  std::map<std::string, int> group_index, material_index;
  std::vector<std::string> group_names, material_names;
  int current_group = -1, current_material = -1;

  static constexpr int kNone = -2147483647 - 1;

  static int resolve(int raw, int count) {
    if (raw > 0) return raw - 1;
    if (raw < 0) return count + raw;
    return kNone;
  }
  int name_to_index(const std::string& name, std::map<std::string, int>& index,
                    std::vector<std::string>& names) {
    const auto [it, inserted] = index.emplace(name, static_cast<int>(names.size()));
    if (inserted) names.push_back(name);
    return it->second;
  }
};

void on_vertex(void* b, tinyobj::real_t, tinyobj::real_t, tinyobj::real_t, tinyobj::real_t) {
  static_cast<Builder*>(b)->nv++;
}
void on_normal(void* b, tinyobj::real_t, tinyobj::real_t, tinyobj::real_t) {
  static_cast<Builder*>(b)->nvn++;
}
void on_texcoord(void* b, tinyobj::real_t, tinyobj::real_t, tinyobj::real_t) {
  static_cast<Builder*>(b)->nvt++;
}
void on_face(void* user, tinyobj::index_t* idx, int n) {
  auto& b = *static_cast<Builder*>(user);
  if (n < 3) {
    ++b.degenerate;
    return;
  }
  for (int k = 0; k < n; ++k) {
    if (idx[k].vertex_index == 0) b.zero_vertex_index = true;
    b.cv.push_back(Builder::resolve(idx[k].vertex_index, b.nv));
    b.cvt.push_back(Builder::resolve(idx[k].texcoord_index, b.nvt));
    b.cvn.push_back(Builder::resolve(idx[k].normal_index, b.nvn));
    auto note = [](int raw, int resolved, int& first) {
      if (raw < 0 && resolved < 0 && first == 0) first = raw;
    };
    note(idx[k].vertex_index, b.cv.back(), b.bad_relative_v);
    note(idx[k].texcoord_index, b.cvt.back(), b.bad_relative_vt);
    note(idx[k].normal_index, b.cvn.back(), b.bad_relative_vn);
  }
  b.poly_start.push_back(static_cast<int>(b.cv.size()));
  b.poly_group.push_back(b.current_group);
  b.poly_material.push_back(b.current_material);
}
void on_usemtl(void* user, const char* name, int) {
  auto& b = *static_cast<Builder*>(user);
  b.current_material =
      b.name_to_index(std::string(trim(name)), b.material_index, b.material_names);
}
void on_group(void* user, const char** names, int n) {
  auto& b = *static_cast<Builder*>(user);
  std::string name;
  for (int i = 0; i < n; ++i) {
    if (i > 0) name.push_back(' ');
    name.append(names[i]);
  }
  if (name.empty()) name = "default";
  b.current_group = b.name_to_index(name, b.group_index, b.group_names);
}
void on_object(void* user, const char* name) {
  auto& b = *static_cast<Builder*>(user);
  std::string s(trim(name));
  if (s.empty()) s = "default";
  b.current_group = b.name_to_index(s, b.group_index, b.group_names);
}

// Reads .mtl files from one folder; a missing or unreadable library is a warning, not an error.
class MtlReader : public tinyobj::MaterialReader {
 public:
  MtlReader(fs::path dir, std::string source) : dir_(std::move(dir)), source_(std::move(source)) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* index, std::string* warn,
                  std::string* err) override {
    const fs::path p = dir_ / name;
    std::string text;
    try {
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) throw IoError("missing");
      text = read_text_file(p);
      check_is_text(text, p.string());
    } catch (const Error&) {
      gg::warn("{}: cannot read material library '{}'; continuing without it", source_, name);
      return false;
    }
    std::istringstream in(text);
    tinyobj::LoadMtl(index, materials, &in, warn, err);
    materials_ = *materials;
    return true;
  }

  const std::vector<tinyobj::material_t>& materials() const { return materials_; }

 private:
  fs::path dir_;
  std::string source_;
  std::vector<tinyobj::material_t> materials_;
};

// "12 faces reference vertex 4031, but the file has 4000 vertices" (indices 1-based as in the
// file), or nothing when every corner is in range.
void check_range(const Builder& b, const std::vector<int>& corner, int count, int bad_relative,
                 const std::string& source, const char* what, const char* plural) {
  long bad = 0;
  long example = 0;
  for (size_t p = 0; p + 1 < b.poly_start.size(); ++p) {
    for (int k = b.poly_start[p]; k < b.poly_start[p + 1]; ++k) {
      const int i = corner[k];
      if (i != Builder::kNone && (i < 0 || i >= count)) {
        if (bad == 0) example = i < 0 ? bad_relative : static_cast<long>(i) + 1;
        ++bad;
        break;
      }
    }
  }
  if (bad > 0) {
    throw InvalidInputError(fmt::format("{}: {} {} {} {}, but the file has {} {}", source, bad,
                                        bad == 1 ? "face references" : "faces reference", what,
                                        example, count, plural));
  }
}

// Whether every corner of every polygon has an index in `corner`; warns when only some do.
bool all_corners_have(const std::vector<int>& corner, const std::string& source,
                      const char* what) {
  size_t with = 0;
  for (int i : corner) with += (i != Builder::kNone);
  if (with > 0 && with < corner.size()) {
    gg::warn("{}: only some face corners have {}; ignoring them", source, what);
  }
  return !corner.empty() && with == corner.size();
}

std::string generic(const fs::path& p) { return p.generic_string(); }

}  // namespace

TriMesh read_obj_from_memory(std::string_view text, const std::string& source,
                             const fs::path& mtl_dir) {
  check_is_text(text, source);
  const Coordinates coords = scan_coordinates(text, source);

  tinyobj::callback_t cb;
  cb.vertex_cb = on_vertex;
  cb.normal_cb = on_normal;
  cb.texcoord_cb = on_texcoord;
  cb.index_cb = on_face;
  cb.usemtl_cb = on_usemtl;
  cb.group_cb = on_group;
  cb.object_cb = on_object;
  Builder b;
  MtlReader mtl(mtl_dir, source);
  std::string warn, err;
  std::istringstream in{std::string(text)};
  const bool ok = tinyobj::LoadObjWithCallback(in, cb, &b, mtl_dir.empty() ? nullptr : &mtl,
                                               &warn, &err);
  if (!ok) throw InvalidInputError(fmt::format("{}: {}", source, trim(err)));
  std::istringstream warnings(warn);
  for (std::string line; std::getline(warnings, line);) {
    if (!line.empty() && line.find("Failed to load material file") == std::string::npos)
      gg::warn("{}: {}", source, line);
  }
  if (b.degenerate > 0) {
    gg::warn("{}: skipped {} faces with fewer than three vertices", source, b.degenerate);
  }
  if (static_cast<size_t>(b.nv) * 3 != coords.v.size() ||
      static_cast<size_t>(b.nvt) * 2 != coords.vt.size() ||
      static_cast<size_t>(b.nvn) * 3 != coords.vn.size()) {
    throw InvalidInputError(fmt::format("{}: inconsistent vertex lines", source));
  }
  if (b.zero_vertex_index) {
    throw InvalidInputError(
        fmt::format("{}: a face has vertex index 0 or a non-numeric index (OBJ indices start "
                    "at 1)",
                    source));
  }

  TriMesh m;
  m.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      coords.v.data(), b.nv, 3);
  check_range(b, b.cv, b.nv, b.bad_relative_v, source, "vertex", "vertices");
  const bool uv = all_corners_have(b.cvt, source, "texture coordinates");
  const bool nrm = all_corners_have(b.cvn, source, "normals");
  if (uv) check_range(b, b.cvt, b.nvt, b.bad_relative_vt, source, "texture coordinate", "texture coordinates");
  if (nrm) check_range(b, b.cvn, b.nvn, b.bad_relative_vn, source, "normal", "normals");

  const size_t polys = b.poly_start.size() - 1;
  size_t tris = 0;
  for (size_t p = 0; p < polys; ++p) tris += b.poly_start[p + 1] - b.poly_start[p] - 2;
  m.F.resize(static_cast<Eigen::Index>(tris), 3);
  if (uv) m.FUV.resize(m.F.rows(), 3);
  if (nrm) m.FN.resize(m.F.rows(), 3);
  const bool groups = !b.group_names.empty();
  const bool materials = !b.material_names.empty();
  if (groups) m.face_group.resize(m.F.rows());
  if (materials) m.face_material.resize(m.F.rows());
  bool ungrouped = false;
  Eigen::Index t = 0;
  for (size_t p = 0; p < polys; ++p) {
    const int s = b.poly_start[p];
    for (int k = s + 1; k + 1 < b.poly_start[p + 1]; ++k, ++t) {  // fan around the first corner
      m.F.row(t) << b.cv[s], b.cv[k], b.cv[k + 1];
      if (uv) m.FUV.row(t) << b.cvt[s], b.cvt[k], b.cvt[k + 1];
      if (nrm) m.FN.row(t) << b.cvn[s], b.cvn[k], b.cvn[k + 1];
      if (groups) m.face_group(t) = b.poly_group[p];
      if (materials) m.face_material(t) = b.poly_material[p];
      ungrouped |= b.poly_group[p] < 0;
    }
  }
  if (groups) {
    m.group_names = b.group_names;
    if (ungrouped) {  // faces before the first g/o line
      const int d = static_cast<int>(m.group_names.size());
      m.group_names.push_back("default");
      for (Eigen::Index f = 0; f < m.face_group.size(); ++f)
        if (m.face_group(f) < 0) m.face_group(f) = d;
    }
  }
  if (materials) m.material_names = b.material_names;
  if (uv) {
    m.UV = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(
        coords.vt.data(), b.nvt, 2);
  }
  if (nrm) {
    m.N = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
        coords.vn.data(), b.nvn, 3);
  }

  // The texture of the first used material that has one, else of any material.
  const auto& mats = mtl.materials();
  std::string tex;
  for (const auto& name : m.material_names) {
    for (const auto& mat : mats)
      if (mat.name == name && !mat.diffuse_texname.empty() && tex.empty())
        tex = mat.diffuse_texname;
  }
  for (const auto& mat : mats)
    if (tex.empty() && !mat.diffuse_texname.empty()) tex = mat.diffuse_texname;
  if (!tex.empty()) {
    std::replace(tex.begin(), tex.end(), '\\', '/');
    m.texture_path = (mtl_dir / tex).lexically_normal();
  }

  validate(m, source);
  return m;
}

TriMesh read_obj(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw IoError(fmt::format("{}: is a directory, not an OBJ file", path.string()));
  }
  const std::string text = read_text_file(path);
  fs::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  return read_obj_from_memory(text, path.string(), dir);
}

namespace {

fs::path relative_to(const fs::path& file, const fs::path& base_file) {
  const fs::path t = fs::absolute(file).lexically_normal();
  const fs::path d = fs::absolute(base_file).parent_path().lexically_normal();
  const fs::path r = t.lexically_relative(d);
  return r.empty() ? t : r;
}

void write_string(const fs::path& tmp, const std::string& text, const fs::path& path) {
  std::ofstream out(tmp, std::ios::binary);
  if (!out) throw IoError(fmt::format("{}: cannot open for writing ({})", path.string(), errno_text(errno)));
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw IoError(fmt::format("{}: write failed", path.string()));
}

}  // namespace

void write_obj(const TriMesh& m, const fs::path& path, const ObjWriteOptions& opt) {
  validate(m, path.string());
  const fs::path texture = opt.texture_path.empty() ? m.texture_path : opt.texture_path;
  const bool uv = opt.write_uvs && m.has_uvs();
  const bool nrm = opt.write_normals && m.has_normals();
  const bool materials = !m.material_names.empty() && m.face_material.size() == m.F.rows();
  const bool groups = !m.group_names.empty() && m.face_group.size() == m.F.rows();
  const bool write_mtl = materials || !texture.empty();
  fs::path mtl_path = path;
  mtl_path.replace_extension(".mtl");

  if (write_mtl) {
    std::string mtl = "# garmentgen " GG_VERSION "\n";
    std::vector<std::string> names = m.material_names;
    if (!materials) names = {"material0"};
    for (const auto& name : names) {
      mtl += fmt::format("newmtl {}\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\n", name);
      if (!texture.empty()) mtl += fmt::format("map_Kd {}\n", generic(relative_to(texture, path)));
      mtl += "\n";
    }
    write_text_file(mtl_path, mtl);
  }

  std::string out;
  out.reserve(static_cast<size_t>(m.V.rows() * 40 + m.UV.rows() * 30 + m.F.rows() * 40 + 256));
  auto it = std::back_inserter(out);
  fmt::format_to(it, "# garmentgen " GG_VERSION "\n");
  if (write_mtl) fmt::format_to(it, "mtllib {}\n", mtl_path.filename().string());
  // fmt's shortest round-trip formatting: reading the text back gives the same doubles.
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    fmt::format_to(it, "v {} {} {}\n", m.V(i, 0), m.V(i, 1), m.V(i, 2));
  if (uv)
    for (Eigen::Index i = 0; i < m.UV.rows(); ++i)
      fmt::format_to(it, "vt {} {}\n", m.UV(i, 0), m.UV(i, 1));
  if (nrm)
    for (Eigen::Index i = 0; i < m.N.rows(); ++i)
      fmt::format_to(it, "vn {} {} {}\n", m.N(i, 0), m.N(i, 1), m.N(i, 2));
  if (!opt.object_name.empty()) fmt::format_to(it, "o {}\n", opt.object_name);
  if (nrm) fmt::format_to(it, "s 1\n");
  if (write_mtl && !materials) fmt::format_to(it, "usemtl material0\n");
  int group = -1, material = -1;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    if (groups && m.face_group(f) != group) {
      group = m.face_group(f);
      if (group >= 0 && group < static_cast<int>(m.group_names.size()))
        fmt::format_to(it, "g {}\n", m.group_names[group]);
    }
    if (materials && m.face_material(f) != material && m.face_material(f) >= 0 &&
        m.face_material(f) < static_cast<int>(m.material_names.size())) {
      material = m.face_material(f);
      fmt::format_to(it, "usemtl {}\n", m.material_names[material]);
    }
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      const int v = m.F(f, k) + 1;
      if (uv && nrm) {
        fmt::format_to(it, " {}/{}/{}", v, m.FUV(f, k) + 1, m.FN(f, k) + 1);
      } else if (uv) {
        fmt::format_to(it, " {}/{}", v, m.FUV(f, k) + 1);
      } else if (nrm) {
        fmt::format_to(it, " {}//{}", v, m.FN(f, k) + 1);
      } else {
        fmt::format_to(it, " {}", v);
      }
    }
    out += '\n';
  }
  write_atomically(path, [&](const fs::path& tmp) { write_string(tmp, out, path); });
}

}  // namespace gg
