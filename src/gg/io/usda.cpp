#include "gg/io/usda.h"

#include <cctype>
#include <charconv>
#include <string_view>
#include <vector>

#include <fmt/core.h>
#include <fmt/format.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

// Shortest text that reads back to the same float (USD stores point3f etc. as 32-bit floats).
std::string num(double v) { return fmt::format("{}", static_cast<float>(v)); }

template <class Row>
void tuple_list(std::string& out, const Row& rows, int cols) {
  out += "[";
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    if (i) out += ", ";
    out += "(";
    for (int c = 0; c < cols; ++c) {
      if (c) out += ", ";
      out += num(rows(i, c));
    }
    out += ")";
  }
  out += "]";
}

void int_list(std::string& out, const MatX3i& F) {
  out += "[";
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) out += (f || k ? ", " : "") + std::to_string(F(f, k));
  out += "]";
}

}  // namespace

void write_usda(const TriMesh& m, const fs::path& path, const UsdaWriteOptions& o) {
  validate(m, path.string());
  const std::string& p = o.prim_name;
  std::string s = fmt::format(
      "#usda 1.0\n(\n    defaultPrim = \"{}\"\n    doc = \"garmentgen " GG_VERSION "\"\n"
      "    metersPerUnit = {}\n    upAxis = \"Y\"\n)\n\n"
      "def Xform \"{}\" (\n    kind = \"component\"\n)\n{{\n",
      p, o.meters_per_unit, p);
  s += "    def Mesh \"mesh\" (\n        prepend apiSchemas = [\"MaterialBindingAPI\"]\n    )\n    {\n";
  s += "        uniform bool doubleSided = 1\n        uniform token orientation = \"rightHanded\"\n";
  s += "        uniform token subdivisionScheme = \"none\"\n";
  s += "        int[] faceVertexCounts = [";
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) s += f ? ", 3" : "3";
  s += "]\n        int[] faceVertexIndices = ";
  int_list(s, m.F);
  s += "\n        point3f[] points = ";
  tuple_list(s, m.V, 3);
  s += "\n";
  if (m.has_normals()) {
    // One normal per vertex when FN agrees with F up to a per-vertex choice; else face-varying.
    Eigen::VectorXi of = Eigen::VectorXi::Constant(m.V.rows(), -1);
    bool per_vertex = true;
    for (Eigen::Index f = 0; f < m.F.rows() && per_vertex; ++f)
      for (int k = 0; k < 3; ++k) {
        int& n = of(m.F(f, k));
        if (n < 0) n = m.FN(f, k);
        else if ((m.N.row(n) - m.N.row(m.FN(f, k))).norm() > 1e-9) per_vertex = false;
      }
    MatX3d N;
    if (per_vertex) {
      N.resize(m.V.rows(), 3);
      for (Eigen::Index i = 0; i < m.V.rows(); ++i)
        N.row(i) = of(i) >= 0 ? Eigen::RowVector3d(m.N.row(of(i))) : Eigen::RowVector3d(0, 0, 1);
    } else {
      N.resize(m.F.rows() * 3, 3);
      for (Eigen::Index f = 0; f < m.F.rows(); ++f)
        for (int k = 0; k < 3; ++k) N.row(3 * f + k) = m.N.row(m.FN(f, k));
    }
    s += "        normal3f[] normals = ";
    tuple_list(s, N, 3);
    s += fmt::format(" (\n            interpolation = \"{}\"\n        )\n", per_vertex ? "vertex" : "faceVarying");
  }
  if (m.has_uvs()) {
    s += "        texCoord2f[] primvars:st = ";
    tuple_list(s, m.UV, 2);
    s += " (\n            interpolation = \"faceVarying\"\n        )\n        int[] primvars:st:indices = ";
    int_list(s, m.FUV);
    s += "\n";
  }
  s += fmt::format("        rel material:binding = </{}/material>\n    }}\n\n", p);
  s += fmt::format(
      "    def Material \"material\"\n    {{\n"
      "        token outputs:surface.connect = </{0}/material/surface.outputs:surface>\n\n"
      "        def Shader \"surface\"\n        {{\n"
      "            uniform token info:id = \"UsdPreviewSurface\"\n",
      p);
  const bool textured = !o.texture_path.empty() && m.has_uvs();
  if (textured) {
    s += fmt::format("            color3f inputs:diffuseColor.connect = </{}/material/texture.outputs:rgb>\n", p);
  } else {
    s += "            color3f inputs:diffuseColor = (0.8, 0.8, 0.8)\n";
  }
  s += "            float inputs:metallic = 0\n            float inputs:roughness = 1\n"
       "            token outputs:surface\n        }\n";
  if (textured) {
    s += fmt::format(
        "\n        def Shader \"st_reader\"\n        {{\n"
        "            uniform token info:id = \"UsdPrimvarReader_float2\"\n"
        "            string inputs:varname = \"st\"\n"
        "            float2 outputs:result\n        }}\n\n"
        "        def Shader \"texture\"\n        {{\n"
        "            uniform token info:id = \"UsdUVTexture\"\n"
        "            asset inputs:file = @{1}@\n"
        "            float2 inputs:st.connect = </{0}/material/st_reader.outputs:result>\n"
        "            token inputs:sourceColorSpace = \"sRGB\"\n"
        "            token inputs:wrapS = \"clamp\"\n            token inputs:wrapT = \"clamp\"\n"
        "            float3 outputs:rgb\n        }}\n",
        p, o.texture_path.generic_string());
  }
  s += "    }\n}\n";
  write_text_file(path, s);
}

namespace {

// A minimal scanner over the subset write_usda produces (and simple files like it).
struct Scanner {
  std::string_view text;
  std::string source;

  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInputError(fmt::format("{}: {}", source, what));
  }
  // The position just after the first `key` followed by optional spaces and '='.
  std::size_t find_assignment(std::string_view key, std::size_t from = 0) const {
    for (std::size_t at = text.find(key, from); at != std::string_view::npos; at = text.find(key, at + 1)) {
      const bool starts = at == 0 || std::isspace(static_cast<unsigned char>(text[at - 1]));
      std::size_t i = at + key.size();
      while (i < text.size() && text[i] == ' ') ++i;
      if (starts && i < text.size() && text[i] == '=') return i + 1;
    }
    return std::string_view::npos;
  }
  // Numbers of the bracketed list after `key =`, parentheses ignored.
  std::vector<double> numbers(std::string_view key, std::size_t from, bool* found) const {
    std::vector<double> out;
    const std::size_t at = find_assignment(key, from);
    *found = at != std::string_view::npos;
    if (!*found) return out;
    std::size_t i = text.find('[', at);
    const std::size_t end = text.find(']', at);
    if (i == std::string_view::npos || end == std::string_view::npos || end < i) fail(fmt::format("{} is not a list", key));
    for (++i; i < end;) {
      const char c = text[i];
      if (c == '-' || c == '+' || c == '.' || std::isdigit(static_cast<unsigned char>(c))) {
        double v = 0;
        const auto r = std::from_chars(text.data() + i, text.data() + end, v);
        if (r.ec != std::errc()) fail(fmt::format("bad number in {}", key));
        out.push_back(v);
        i = std::size_t(r.ptr - text.data());
      } else if (c == ',' || c == '(' || c == ')' || std::isspace(static_cast<unsigned char>(c))) {
        ++i;
      } else {
        fail(fmt::format("unexpected '{}' in {}", c, key));
      }
    }
    return out;
  }
  // The interpolation metadata in the parentheses right after the list of `key`.
  std::string interpolation(std::string_view key, std::size_t from) const {
    const std::size_t at = find_assignment(key, from);
    if (at == std::string_view::npos) return {};
    const std::size_t end = text.find(']', at);
    std::size_t i = end + 1;
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i >= text.size() || text[i] != '(') return {};
    const std::size_t close = text.find(')', i);
    const std::string_view meta = text.substr(i, close - i);
    const std::size_t q = meta.find("interpolation");
    if (q == std::string_view::npos) return {};
    const std::size_t a = meta.find('"', q), b = meta.find('"', a + 1);
    return std::string(meta.substr(a + 1, b - a - 1));
  }
  std::string quoted_after(std::string_view key, char open = '"', char close = '"') const {
    const std::size_t at = find_assignment(key);
    if (at == std::string_view::npos) return {};
    const std::size_t a = text.find(open, at), b = text.find(close, a + 1);
    if (a == std::string_view::npos || b == std::string_view::npos) return {};
    return std::string(text.substr(a + 1, b - a - 1));
  }
};

}  // namespace

TriMesh read_usda(const fs::path& path, UsdaInfo* info) {
  const std::string text = read_text_file(path);
  Scanner sc{text, path.string()};
  if (text.rfind("#usda", 0) != 0) sc.fail("not a text USD file (no #usda header)");
  const std::size_t mesh_at = text.find("def Mesh");
  if (mesh_at == std::string::npos) sc.fail("no Mesh prim");
  bool ok_p = false, ok_c = false, ok_i = false, ok_n = false, ok_st = false, ok_sti = false;
  const std::vector<double> P = sc.numbers("point3f[] points", mesh_at, &ok_p);
  const std::vector<double> C = sc.numbers("int[] faceVertexCounts", mesh_at, &ok_c);
  const std::vector<double> I = sc.numbers("int[] faceVertexIndices", mesh_at, &ok_i);
  const std::vector<double> N = sc.numbers("normal3f[] normals", mesh_at, &ok_n);
  const std::vector<double> ST = sc.numbers("texCoord2f[] primvars:st", mesh_at, &ok_st);
  const std::vector<double> STI = sc.numbers("int[] primvars:st:indices", mesh_at, &ok_sti);
  if (!ok_p || !ok_c || !ok_i) sc.fail("the Mesh has no points, faceVertexCounts or faceVertexIndices");
  if (P.size() % 3) sc.fail("points are not 3-vectors");
  TriMesh m;
  m.V.resize(Eigen::Index(P.size() / 3), 3);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) << P[3 * i], P[3 * i + 1], P[3 * i + 2];
  // Fan-triangulate; remember each triangle corner's face-varying slot.
  std::vector<int> tri, slot;
  std::size_t k = 0;
  for (double cd : C) {
    const int c = int(cd);
    if (c < 3 || k + std::size_t(c) > I.size()) sc.fail("faceVertexCounts do not match faceVertexIndices");
    for (int j = 1; j + 1 < c; ++j) {
      for (std::size_t s : {k, k + std::size_t(j), k + std::size_t(j) + 1}) {
        tri.push_back(int(I[s]));
        slot.push_back(int(s));
      }
    }
    k += std::size_t(c);
  }
  if (k != I.size()) sc.fail("faceVertexCounts do not match faceVertexIndices");
  const Eigen::Index nf = Eigen::Index(tri.size() / 3);
  m.F.resize(nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int j = 0; j < 3; ++j) m.F(f, j) = tri[std::size_t(3 * f + j)];
  auto corner_index = [&](const std::string& interp, std::size_t count, std::size_t stride, const char* what) {
    MatX3i out(nf, 3);
    for (Eigen::Index f = 0; f < nf; ++f)
      for (int j = 0; j < 3; ++j) {
        const std::size_t c = std::size_t(3 * f + j);
        out(f, j) = interp == "faceVarying" ? slot[c] : tri[c];
      }
    if (count / stride < (interp == "faceVarying" ? I.size() : std::size_t(m.V.rows())))
      sc.fail(fmt::format("too few {} for their interpolation", what));
    return out;
  };
  if (ok_n && !N.empty()) {
    m.N.resize(Eigen::Index(N.size() / 3), 3);
    for (Eigen::Index i = 0; i < m.N.rows(); ++i) m.N.row(i) << N[3 * i], N[3 * i + 1], N[3 * i + 2];
    m.FN = corner_index(sc.interpolation("normal3f[] normals", mesh_at), N.size(), 3, "normals");
  }
  if (ok_st && !ST.empty()) {
    m.UV.resize(Eigen::Index(ST.size() / 2), 2);
    for (Eigen::Index i = 0; i < m.UV.rows(); ++i) m.UV.row(i) << ST[2 * i], ST[2 * i + 1];
    const std::string interp = sc.interpolation("texCoord2f[] primvars:st", mesh_at);
    if (ok_sti) {
      m.FUV.resize(nf, 3);
      for (Eigen::Index f = 0; f < nf; ++f)
        for (int j = 0; j < 3; ++j) {
          const std::size_t c = std::size_t(3 * f + j);
          const std::size_t s = interp == "faceVarying" ? std::size_t(slot[c]) : std::size_t(tri[c]);
          if (s >= STI.size()) sc.fail("primvars:st:indices is too short");
          m.FUV(f, j) = int(STI[s]);
        }
    } else {
      m.FUV = corner_index(interp, ST.size(), 2, "primvars:st values");
    }
  }
  validate(m, path.string());
  if (info) {
    const std::string mpu = [&] {
      const std::size_t at = sc.find_assignment("metersPerUnit");
      if (at == std::string::npos) return std::string();
      std::size_t e = at;
      while (e < text.size() && text[e] != '\n') ++e;
      return std::string(text.substr(at, e - at));
    }();
    info->meters_per_unit = mpu.empty() ? 0.0 : std::stod(mpu);
    info->up_axis = sc.quoted_after("upAxis");
    info->texture = sc.quoted_after("asset inputs:file", '@', '@');
    info->surface_shader = sc.quoted_after("uniform token info:id");
  }
  return m;
}

}  // namespace gg
