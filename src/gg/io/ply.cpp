#include "gg/io/ply.h"

#include <bit>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include <cerrno>

#include <fmt/core.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

enum class Type { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

int type_size(Type t) {
  switch (t) {
    case Type::kI8:
    case Type::kU8: return 1;
    case Type::kI16:
    case Type::kU16: return 2;
    case Type::kI32:
    case Type::kU32:
    case Type::kF32: return 4;
    case Type::kF64: return 8;
  }
  return 1;
}

bool is_integer(Type t) { return t != Type::kF32 && t != Type::kF64; }

bool parse_type(std::string_view s, Type* t) {
  static const std::pair<std::string_view, Type> names[] = {
      {"char", Type::kI8},    {"int8", Type::kI8},     {"uchar", Type::kU8},
      {"uint8", Type::kU8},   {"short", Type::kI16},   {"int16", Type::kI16},
      {"ushort", Type::kU16}, {"uint16", Type::kU16},  {"int", Type::kI32},
      {"int32", Type::kI32},  {"uint", Type::kU32},    {"uint32", Type::kU32},
      {"float", Type::kF32},  {"float32", Type::kF32}, {"double", Type::kF64},
      {"float64", Type::kF64}};
  for (const auto& [name, type] : names) {
    if (s == name) {
      *t = type;
      return true;
    }
  }
  return false;
}

struct Property {
  std::string name;
  Type type = Type::kF32;
  bool is_list = false;
  Type count_type = Type::kU8;
};

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> props;
};

enum class Format { kAscii, kLittle, kBig };

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> w;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) w.push_back(line.substr(i, j - i));
    i = j;
  }
  return w;
}

// Reads values from the body, binary or ASCII, never past its end.
class Reader {
 public:
  Reader(std::string_view body, Format format, const std::string& source)
      : p_(body.data()), end_(body.data() + body.size()), format_(format), source_(source) {}

  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  bool ascii() const { return format_ == Format::kAscii; }

  [[noreturn]] void truncated(const char* what) const {
    throw InvalidInputError(
        fmt::format("{}: the file is truncated or malformed (while reading {})", source_, what));
  }

  double read(Type t, const char* what) {
    if (ascii()) return read_ascii(t, what);
    const int n = type_size(t);
    if (remaining() < static_cast<size_t>(n)) truncated(what);
    unsigned char b[8];
    std::memcpy(b, p_, static_cast<size_t>(n));
    p_ += n;
    const bool swap = (format_ == Format::kBig) != (std::endian::native == std::endian::big);
    if (swap)
      for (int i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    switch (t) {
      case Type::kI8: return static_cast<int8_t>(b[0]);
      case Type::kU8: return b[0];
      case Type::kI16: return load<int16_t>(b);
      case Type::kU16: return load<uint16_t>(b);
      case Type::kI32: return load<int32_t>(b);
      case Type::kU32: return load<uint32_t>(b);
      case Type::kF32: return load<float>(b);
      case Type::kF64: return load<double>(b);
    }
    return 0.0;
  }

 private:
  template <typename T>
  static double load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return static_cast<double>(v);
  }

  double read_ascii(Type t, const char* what) {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
    const char* s = p_;
    while (p_ < end_ && !(*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
    if (s == p_) truncated(what);
    const char* b = s;
    if (*b == '+' && p_ - b > 1) ++b;
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(b, p_, v);
    if (ec == std::errc::result_out_of_range) {
      v = HUGE_VAL;
    } else if (ec != std::errc() || ptr != p_) {
      throw InvalidInputError(fmt::format("{}: '{}' is not a number (while reading {})", source_,
                                          std::string(s, std::min<size_t>(p_ - s, 40)), what));
    }
    if (is_integer(t) && v != std::floor(v)) {
      throw InvalidInputError(fmt::format("{}: '{}' is not an integer (while reading {})",
                                          source_, std::string(s, std::min<size_t>(p_ - s, 40)),
                                          what));
    }
    return v;
  }

  const char* p_;
  const char* end_;
  Format format_;
  const std::string& source_;
};

// The smallest number of bytes one instance of `e` can take, to reject absurd counts up front.
size_t min_bytes(const Element& e, Format f) {
  size_t n = 0;
  for (const auto& p : e.props) {
    if (f == Format::kAscii) {
      n += 2;  // one digit and a separator
    } else {
      n += static_cast<size_t>(type_size(p.is_list ? p.count_type : p.type));
    }
  }
  return n;
}

}  // namespace

TriMesh read_ply_from_memory(std::string_view data, const std::string& source) {
  // --- header
  size_t pos = 0;
  auto next_line = [&](std::string_view* line) {
    if (pos >= data.size()) return false;
    size_t e = data.find('\n', pos);
    if (e == std::string_view::npos) e = data.size();
    *line = data.substr(pos, e - pos);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    pos = e < data.size() ? e + 1 : e;
    return true;
  };
  auto bad_header = [&](const std::string& why) -> InvalidInputError {
    return InvalidInputError(fmt::format("{}: bad PLY header: {}", source, why));
  };
  std::string_view line;
  if (!next_line(&line) || line != "ply") {
    throw InvalidInputError(fmt::format("{}: not a PLY file (it must start with 'ply')", source));
  }
  bool have_format = false, ended = false;
  Format format = Format::kAscii;
  std::vector<Element> elements;
  while (next_line(&line)) {
    const auto w = split_words(line);
    if (w.empty()) continue;
    if (w[0] == "end_header") {
      ended = true;
      break;
    }
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() < 2) throw bad_header("format line without a format");
      if (w[1] == "ascii") {
        format = Format::kAscii;
      } else if (w[1] == "binary_little_endian") {
        format = Format::kLittle;
      } else if (w[1] == "binary_big_endian") {
        format = Format::kBig;
      } else {
        throw bad_header(fmt::format("unknown format '{}'", std::string(w[1].substr(0, 40))));
      }
      have_format = true;
    } else if (w[0] == "element") {
      if (w.size() < 3) throw bad_header("element line needs a name and a count");
      long long count = -1;
      const auto [ptr, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), count);
      if (ec != std::errc() || ptr != w[2].data() + w[2].size() || count < 0 ||
          count > INT_MAX) {
        throw bad_header(fmt::format("bad element count '{}'", std::string(w[2].substr(0, 40))));
      }
      elements.push_back({std::string(w[1]), count, {}});
    } else if (w[0] == "property") {
      if (elements.empty()) throw bad_header("property before any element");
      Property p;
      if (w.size() >= 5 && w[1] == "list") {
        p.is_list = true;
        if (!parse_type(w[2], &p.count_type) || !parse_type(w[3], &p.type) ||
            !is_integer(p.count_type)) {
          throw bad_header(fmt::format("bad list property '{}'", std::string(line.substr(0, 80))));
        }
        p.name = std::string(w[4]);
      } else if (w.size() >= 3 && w[1] != "list") {
        if (!parse_type(w[1], &p.type)) {
          throw bad_header(fmt::format("unknown type '{}'", std::string(w[1].substr(0, 40))));
        }
        p.name = std::string(w[2]);
      } else {
        throw bad_header(fmt::format("bad property line '{}'", std::string(line.substr(0, 80))));
      }
      elements.back().props.push_back(p);
    } else {
      throw bad_header(fmt::format("unexpected line '{}'", std::string(line.substr(0, 80))));
    }
  }
  if (!ended) throw bad_header("no end_header line");
  if (!have_format) throw bad_header("no format line");

  // --- body
  Reader r(data.substr(pos), format, source);
  std::vector<double> V, N, UV;     // per-vertex, flattened
  std::vector<int> corners;          // polygon corners
  std::vector<int> poly_start{0};
  std::vector<double> corner_uv;     // per-corner texcoords (face "texcoord" lists)
  bool corner_uv_ok = true;
  bool have_vertex = false, have_face = false, has_normals = false, has_uv = false;
  long long degenerate = 0;

  for (const Element& e : elements) {
    const size_t need = min_bytes(e, format);
    if (need > 0 && static_cast<unsigned long long>(e.count) > r.remaining() / need + 1) {
      r.truncated(e.name.c_str());
    }
    if (e.name == "vertex" && !have_vertex) {
      have_vertex = true;
      int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, iu = -1, iv = -1;
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
        const auto& p = e.props[k];
        if (p.is_list) continue;
        const std::string& n = p.name;
        if (n == "x") ix = k;
        if (n == "y") iy = k;
        if (n == "z") iz = k;
        if (n == "nx") inx = k;
        if (n == "ny") iny = k;
        if (n == "nz") inz = k;
        if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") iu = k;
        if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") iv = k;
      }
      if (ix < 0 || iy < 0 || iz < 0) {
        throw InvalidInputError(fmt::format("{}: the vertex element has no x, y, z", source));
      }
      has_normals = inx >= 0 && iny >= 0 && inz >= 0;
      has_uv = iu >= 0 && iv >= 0;
      V.reserve(static_cast<size_t>(e.count) * 3);
      std::vector<double> row(e.props.size());
      for (long long i = 0; i < e.count; ++i) {
        for (size_t k = 0; k < e.props.size(); ++k) {
          const auto& p = e.props[k];
          if (p.is_list) {  // unusual on vertices; read and drop
            const double n = r.read(p.count_type, "a vertex list");
            if (n < 0 || n > static_cast<double>(r.remaining())) r.truncated("a vertex list");
            for (long long j = 0; j < static_cast<long long>(n); ++j) r.read(p.type, "a vertex list");
            row[k] = 0.0;
          } else {
            row[k] = r.read(p.type, "vertices");
          }
        }
        V.insert(V.end(), {row[ix], row[iy], row[iz]});
        if (has_normals) N.insert(N.end(), {row[inx], row[iny], row[inz]});
        if (has_uv) UV.insert(UV.end(), {row[iu], row[iv]});
      }
    } else if (e.name == "face" && !have_face) {
      have_face = true;
      int iidx = -1, itex = -1;
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
        const auto& p = e.props[k];
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) iidx = k;
        if (p.is_list && p.name == "texcoord" && !is_integer(p.type)) itex = k;
      }
      if (iidx < 0) {
        throw InvalidInputError(
            fmt::format("{}: the face element has no vertex_indices list", source));
      }
      if (!is_integer(e.props[iidx].type)) {
        throw InvalidInputError(fmt::format("{}: face vertex indices must be integers", source));
      }
      corner_uv_ok = itex >= 0;
      std::vector<int> poly;
      std::vector<double> tex;
      for (long long i = 0; i < e.count; ++i) {
        poly.clear();
        tex.clear();
        for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
          const auto& p = e.props[k];
          if (!p.is_list) {
            r.read(p.type, "faces");
            continue;
          }
          const double n = r.read(p.count_type, "a face list");
          const size_t item = r.ascii() ? 2 : static_cast<size_t>(type_size(p.type));
          if (n < 0 || n > static_cast<double>(r.remaining() / item + 1)) {
            r.truncated("a face list (its count exceeds the file size)");
          }
          for (long long j = 0; j < static_cast<long long>(n); ++j) {
            const double x = r.read(p.type, "a face list");
            if (k == iidx) {
              poly.push_back(x >= INT_MIN && x <= INT_MAX ? static_cast<int>(x) : INT_MAX);
            } else if (k == itex) {
              tex.push_back(x);
            }
          }
        }
        if (poly.size() < 3) {
          ++degenerate;
          continue;
        }
        if (corner_uv_ok && tex.size() == 2 * poly.size()) {
          corner_uv.insert(corner_uv.end(), tex.begin(), tex.end());
        } else {
          corner_uv_ok = false;
        }
        corners.insert(corners.end(), poly.begin(), poly.end());
        poly_start.push_back(static_cast<int>(corners.size()));
      }
    } else {  // any other element: read and drop
      for (long long i = 0; i < e.count && !e.props.empty(); ++i) {
        for (const auto& p : e.props) {
          if (!p.is_list) {
            r.read(p.type, e.name.c_str());
            continue;
          }
          const double n = r.read(p.count_type, e.name.c_str());
          const size_t item = r.ascii() ? 2 : static_cast<size_t>(type_size(p.type));
          if (n < 0 || n > static_cast<double>(r.remaining() / item + 1)) r.truncated(e.name.c_str());
          for (long long j = 0; j < static_cast<long long>(n); ++j) r.read(p.type, e.name.c_str());
        }
      }
    }
  }
  if (!have_vertex) throw InvalidInputError(fmt::format("{}: no vertex element", source));
  if (degenerate > 0) {
    gg::warn("{}: skipped {} faces with fewer than three vertices", source, degenerate);
  }

  TriMesh m;
  const auto nv = static_cast<Eigen::Index>(V.size() / 3);
  m.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(V.data(), nv, 3);
  size_t tris = 0;
  const size_t polys = poly_start.size() - 1;
  for (size_t p = 0; p < polys; ++p) tris += poly_start[p + 1] - poly_start[p] - 2;
  m.F.resize(static_cast<Eigen::Index>(tris), 3);
  const bool per_corner_uv = corner_uv_ok && polys > 0 && !has_uv;
  if (per_corner_uv) m.FUV.resize(m.F.rows(), 3);
  Eigen::Index t = 0;
  for (size_t p = 0; p < polys; ++p) {
    const int s = poly_start[p];
    for (int k = s + 1; k + 1 < poly_start[p + 1]; ++k, ++t) {
      m.F.row(t) << corners[s], corners[k], corners[k + 1];
      if (per_corner_uv) m.FUV.row(t) << s, k, k + 1;
    }
  }
  if (has_uv) {
    m.UV = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(UV.data(), nv, 2);
    m.FUV = m.F;
  } else if (per_corner_uv) {
    m.UV = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(
        corner_uv.data(), static_cast<Eigen::Index>(corner_uv.size() / 2), 2);
  }
  if (has_normals) {
    m.N = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(N.data(), nv, 3);
    m.FN = m.F;
  }
  validate(m, source);
  return m;
}

TriMesh read_ply(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw IoError(fmt::format("{}: is a directory, not a PLY file", path.string()));
  }
  return read_ply_from_memory(read_text_file(path), path.string());
}

void write_ply(const TriMesh& m, const fs::path& path) {
  validate(m, path.string());
  // Per-vertex UVs exist only when each vertex has a single UV value.
  bool uv = m.has_uvs();
  Eigen::MatrixX2d vuv;
  if (uv) {
    vuv.setConstant(m.V.rows(), 2, std::nan(""));
    for (Eigen::Index f = 0; f < m.F.rows() && uv; ++f) {
      for (int k = 0; k < 3; ++k) {
        const auto t = m.UV.row(m.FUV(f, k));
        auto dst = vuv.row(m.F(f, k));
        if (std::isnan(dst(0))) {
          dst = t;
        } else if (dst != t) {
          uv = false;
          gg::warn("{}: the mesh has UV seams; PLY stores per-vertex UVs, so none are written",
                   path.string());
          break;
        }
      }
    }
  }
  std::string out = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment garmentgen " GG_VERSION
      "\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\n{}"
      "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
      m.V.rows(), uv ? "property double u\nproperty double v\n" : "", m.F.rows());
  auto put = [&out](auto value) {
    static_assert(std::endian::native == std::endian::little, "little-endian host expected");
    char b[sizeof(value)];
    std::memcpy(b, &value, sizeof(value));
    out.append(b, sizeof(value));
  };
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    put(m.V(i, 0));
    put(m.V(i, 1));
    put(m.V(i, 2));
    if (uv) {
      put(std::isnan(vuv(i, 0)) ? 0.0 : vuv(i, 0));  // unreferenced vertices get (0, 0)
      put(std::isnan(vuv(i, 1)) ? 0.0 : vuv(i, 1));
    }
  }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    put(static_cast<uint8_t>(3));
    put(static_cast<int32_t>(m.F(f, 0)));
    put(static_cast<int32_t>(m.F(f, 1)));
    put(static_cast<int32_t>(m.F(f, 2)));
  }
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream os(tmp, std::ios::binary);
    if (!os) throw IoError(fmt::format("{}: cannot open for writing ({})", path.string(), errno_text(errno)));
    os.write(out.data(), static_cast<std::streamsize>(out.size()));
    os.close();
    if (!os) throw IoError(fmt::format("{}: write failed", path.string()));
  });
}

}  // namespace gg
