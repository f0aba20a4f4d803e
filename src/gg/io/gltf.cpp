#include "gg/io/gltf.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tiny_gltf.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/image_io.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

// Keeps the encoded image bytes instead of decoding them: a broken texture must not make the
// mesh unreadable, and read_gltf_base_color decodes with OpenCV on demand.
bool keep_encoded(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                  const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + std::max(size, 0));
  image->as_is = true;
  image->width = image->height = -1;
  return true;
}

// URIs a glTF may use: data: URIs, and relative references that stay inside the glTF's own folder.
// Anything else (absolute paths, "../", schemes such as file: or http:, backslashes) is refused
// before the file it names is touched. Returns the reason, or "" when the URI is fine.
std::string uri_problem(const std::string& uri) {
  if (uri.rfind("data:", 0) == 0) return {};
  std::string d;  // percent-decoded, as tinygltf decodes it before opening the file
  for (std::size_t i = 0; i < uri.size(); ++i) {
    const auto hex = [](char c) {
      return std::isxdigit(static_cast<unsigned char>(c)) ? (std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : (std::tolower(c) - 'a' + 10)) : -1;
    };
    if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
      d += char(hex(uri[i + 1]) * 16 + hex(uri[i + 2]));
      i += 2;
    } else {
      d += uri[i];
    }
  }
  for (const std::string& candidate : {uri, d}) {
    if (candidate.empty()) return "an empty file name";
    if (candidate.find('\0') != std::string::npos || candidate.find('\\') != std::string::npos)
      return "a file name with a backslash or NUL";
    if (candidate.front() == '/' || candidate.front() == '~') return "an absolute path";
    const std::size_t colon = candidate.find(':'), slash = candidate.find('/');
    if (colon != std::string::npos && (slash == std::string::npos || colon < slash))
      return "a URI scheme other than data:";
    for (const fs::path& c : fs::path(candidate)) {
      if (c == "..") return "a path that climbs out of the glTF's folder";
    }
  }
  return {};
}

// The JSON of a .gltf, or of a .glb's first chunk; empty when it cannot be found (tinygltf then
// reports what is wrong).
std::string gltf_json_text(const fs::path& path, bool binary) {
  std::ifstream in(path, std::ios::binary);
  if (!binary) {
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  unsigned char head[20];
  if (!in.read(reinterpret_cast<char*>(head), sizeof head)) return {};
  const auto u32 = [&](int at) {
    return std::uint32_t(head[at]) | std::uint32_t(head[at + 1]) << 8 | std::uint32_t(head[at + 2]) << 16 |
           std::uint32_t(head[at + 3]) << 24;
  };
  if (std::memcmp(head, "glTF", 4) != 0 || u32(16) != 0x4E4F534Au) return {};
  const std::uint32_t length = u32(12);
  std::error_code ec;
  const auto file_size = fs::file_size(path, ec);
  if (ec || length > file_size) return {};
  std::string json(length, '\0');
  if (!in.read(json.data(), std::streamsize(length))) return {};
  return json;
}

// Refuses a model whose buffers or images name files outside its folder (InvalidInputError).
void check_uris(const fs::path& path, bool binary) {
  const nlohmann::json j = nlohmann::json::parse(gltf_json_text(path, binary), nullptr, false);
  if (!j.is_object()) return;
  for (const char* kind : {"buffers", "images"}) {
    const auto it = j.find(kind);
    if (it == j.end() || !it->is_array()) continue;
    for (std::size_t i = 0; i < it->size(); ++i) {
      const auto& item = (*it)[i];
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string uri = item["uri"].get<std::string>();
      const std::string why = uri_problem(uri);
      if (why.empty()) continue;
      const std::string shown = uri.size() > 80 ? uri.substr(0, 77) + "..." : uri;
      throw InvalidInputError(fmt::format(
          "{}: {} {} refers to '{}' ({}); only data: URIs and relative paths inside the glTF's folder are read",
          path.string(), std::string(kind).substr(0, std::strlen(kind) - 1), i, shown, why));
    }
  }
}

// File access for tinygltf: no path expansion, and nothing outside the glTF's folder is opened,
// even through a symbolic link (a second line of defence behind check_uris).
struct Sandbox {
  fs::path folder;  // canonical
};

bool sandbox_contains(const Sandbox& box, const std::string& file) {
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(fs::path(file), ec);
  if (ec) return false;
  const fs::path rel = real.lexically_relative(box.folder);
  return !rel.empty() && *rel.begin() != "..";
}

tinygltf::FsCallbacks sandbox_callbacks(Sandbox* box) {
  tinygltf::FsCallbacks cb;
  cb.ExpandFilePath = [](const std::string& p, void*) { return p; };
  cb.FileExists = [](const std::string& p, void* ud) {
    std::error_code ec;
    return sandbox_contains(*static_cast<Sandbox*>(ud), p) && fs::is_regular_file(p, ec);
  };
  cb.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err, const std::string& p, void* ud) {
    if (!sandbox_contains(*static_cast<Sandbox*>(ud), p)) {
      if (err) *err = "outside the glTF's folder";
      return false;
    }
    return tinygltf::ReadWholeFile(out, err, p, nullptr);
  };
  cb.WriteWholeFile = [](std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "the reader writes nothing";
    return false;
  };
  cb.user_data = box;
  return cb;
}

tinygltf::Model load_model(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw IoError(fmt::format("{}: is a directory", path.string()));
  if (!fs::exists(st)) throw IoError(fmt::format("{}: cannot open file (no such file)", path.string()));
  if (!fs::is_regular_file(st)) throw IoError(fmt::format("{}: not a regular file", path.string()));
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) {
      throw IoError(fmt::format("{}: cannot open file ({})", path.string(),
                                errno == EACCES ? "permission denied" : std::strerror(errno)));
    }
  }
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const bool binary = ext == ".glb";
  check_uris(path, binary);
  Sandbox box{fs::weakly_canonical(fs::absolute(path).parent_path(), ec)};
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_encoded, nullptr);
  loader.SetFsCallbacks(sandbox_callbacks(&box));
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    for (char& c : err) {
      if (c == '\n') c = ';';
    }
    throw InvalidInputError(fmt::format("{}: not a valid glTF file ({})", path.string(),
                                        err.empty() ? "unknown error" : err));
  }
  std::istringstream w(warn);
  for (std::string line; std::getline(w, line);)
    if (!line.empty()) gg::warn("{}: {}", path.string(), line);
  return model;
}

int num_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}

int component_size(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
    default: return 0;
  }
}

template <typename T>
double load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<double>(v);
}

// One component, with the glTF normalisation rules for normalized integer accessors.
double read_component(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double v = load<int8_t>(p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      const double v = load<uint8_t>(p);
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      const double v = load<int16_t>(p);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const double v = load<uint16_t>(p);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: return load<int32_t>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<uint32_t>(p);
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return load<double>(p);
    default: return 0.0;
  }
}

// Reads accessor `index` as count x `comps` doubles, checking every offset against the buffer.
std::vector<double> read_accessor(const tinygltf::Model& model, int index, int comps,
                                  const std::string& source, const char* what) {
  auto bad = [&](const std::string& why) {
    return InvalidInputError(fmt::format("{}: {} accessor {}: {}", source, what, index, why));
  };
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) throw bad("does not exist");
  const tinygltf::Accessor& a = model.accessors[index];
  if (a.sparse.isSparse) throw bad("sparse accessors are not supported");
  if (num_components(a.type) != comps) {
    throw bad(fmt::format("expected {} components per element", comps));
  }
  const int cs = component_size(a.componentType);
  if (cs == 0) throw bad("unknown component type");
  const size_t elem = static_cast<size_t>(cs) * comps;
  std::vector<double> out;
  if (a.bufferView < 0) {  // glTF: no buffer view means all zeros
    if (a.count > (1u << 28)) throw bad("too many elements");
    out.assign(a.count * comps, 0.0);
    return out;
  }
  if (a.bufferView >= static_cast<int>(model.bufferViews.size())) throw bad("bad buffer view");
  const tinygltf::BufferView& bv = model.bufferViews[a.bufferView];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size())) {
    throw bad("bad buffer");
  }
  const auto& data = model.buffers[bv.buffer].data;
  const size_t stride = bv.byteStride ? bv.byteStride : elem;
  if (stride < elem) throw bad("byte stride smaller than an element");
  if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset) {
    throw bad("buffer view exceeds its buffer");
  }
  if (a.count > 0) {
    const size_t limit = bv.byteLength;
    if (a.byteOffset > limit || (a.count - 1) > (limit - a.byteOffset) / stride ||
        a.byteOffset + (a.count - 1) * stride + elem > limit) {
      throw bad("reads past the end of its buffer view");
    }
  }
  out.resize(a.count * comps);
  const unsigned char* base = data.data() + bv.byteOffset + a.byteOffset;
  for (size_t i = 0; i < a.count; ++i) {
    for (int c = 0; c < comps; ++c) {
      out[i * comps + c] = read_component(base + i * stride + static_cast<size_t>(c) * cs,
                                          a.componentType, a.normalized);
    }
  }
  return out;
}

Eigen::Matrix4d node_transform(const tinygltf::Node& n) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = n.matrix[c * 4 + r];  // column-major
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3) t.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) {
    t.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized());
  }
  if (n.scale.size() == 3) t.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  return t.matrix();
}

struct Collected {
  std::vector<double> V, UV, N, weld;
  std::vector<int> F, material, group;
  std::vector<std::string> group_names;
  bool all_uv = true, all_normals = true, any_uv = false, any_normals = false;
  bool all_weld = true, any_weld = false;
};

void add_mesh(const tinygltf::Model& model, int mesh_index, const Eigen::Matrix4d& M,
              const std::string& group_name, Collected& c, const std::string& source) {
  if (mesh_index < 0 || mesh_index >= static_cast<int>(model.meshes.size())) {
    throw InvalidInputError(fmt::format("{}: a node references mesh {}, which does not exist",
                                        source, mesh_index));
  }
  const tinygltf::Mesh& mesh = model.meshes[mesh_index];
  const Eigen::Matrix3d L = M.topLeftCorner<3, 3>();
  const Eigen::Matrix3d NM = L.inverse().transpose();
  const bool flip = L.determinant() < 0;
  const int group = static_cast<int>(c.group_names.size());
  c.group_names.push_back(group_name);
  for (const tinygltf::Primitive& p : mesh.primitives) {
    if (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES) {
      gg::warn("{}: skipping a primitive of mesh {} that is not a triangle list", source,
               mesh_index);
      continue;
    }
    const auto pos = p.attributes.find("POSITION");
    if (pos == p.attributes.end()) {
      throw InvalidInputError(fmt::format("{}: a primitive of mesh {} has no POSITION", source,
                                          mesh_index));
    }
    const std::vector<double> P = read_accessor(model, pos->second, 3, source, "POSITION");
    const size_t n = P.size() / 3;
    if (n > static_cast<size_t>(std::numeric_limits<int>::max()) - c.V.size() / 3) {
      throw InvalidInputError(fmt::format("{}: too many vertices", source));
    }
    const int base = static_cast<int>(c.V.size() / 3);
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector4d q = M * Eigen::Vector4d(P[3 * i], P[3 * i + 1], P[3 * i + 2], 1.0);
      c.V.insert(c.V.end(), {q.x(), q.y(), q.z()});
    }
    const auto tex = p.attributes.find("TEXCOORD_0");
    if (tex != p.attributes.end()) {
      const std::vector<double> T = read_accessor(model, tex->second, 2, source, "TEXCOORD_0");
      if (T.size() / 2 != n) {
        throw InvalidInputError(fmt::format("{}: TEXCOORD_0 and POSITION counts differ", source));
      }
      for (size_t i = 0; i < n; ++i) c.UV.insert(c.UV.end(), {T[2 * i], 1.0 - T[2 * i + 1]});
      c.any_uv = true;
    } else {
      c.UV.resize(c.UV.size() + 2 * n, 0.0);
      c.all_uv = false;
    }
    const auto nrm = p.attributes.find("NORMAL");
    if (nrm != p.attributes.end()) {
      const std::vector<double> Nn = read_accessor(model, nrm->second, 3, source, "NORMAL");
      if (Nn.size() / 3 != n) {
        throw InvalidInputError(fmt::format("{}: NORMAL and POSITION counts differ", source));
      }
      for (size_t i = 0; i < n; ++i) {
        Eigen::Vector3d v = NM * Eigen::Vector3d(Nn[3 * i], Nn[3 * i + 1], Nn[3 * i + 2]);
        if (v.norm() > 0) v.normalize();
        c.N.insert(c.N.end(), {v.x(), v.y(), v.z()});
      }
      c.any_normals = true;
    } else {
      c.N.resize(c.N.size() + 3 * n, 0.0);
      c.all_normals = false;
    }
    const auto wid = p.attributes.find(kGarmentVertexAttribute);
    if (wid != p.attributes.end()) {
      const std::vector<double> W = read_accessor(model, wid->second, 1, source, kGarmentVertexAttribute);
      if (W.size() != n) {
        throw InvalidInputError(fmt::format("{}: {} and POSITION counts differ", source, kGarmentVertexAttribute));
      }
      c.weld.insert(c.weld.end(), W.begin(), W.end());
      c.any_weld = true;
    } else {
      c.weld.resize(c.weld.size() + n, -1.0);
      c.all_weld = false;
    }
    std::vector<double> I;
    if (p.indices >= 0) {
      I = read_accessor(model, p.indices, 1, source, "indices");
      const int ct = model.accessors[p.indices].componentType;
      if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        throw InvalidInputError(fmt::format("{}: indices must be unsigned integers", source));
      }
    } else {
      I.resize(n);
      for (size_t i = 0; i < n; ++i) I[i] = static_cast<double>(i);
    }
    if (I.size() % 3 != 0) {
      gg::warn("{}: index count {} is not a multiple of 3; ignoring the rest", source, I.size());
    }
    size_t bad = 0;
    double example = 0;
    for (size_t t = 0; t + 2 < I.size(); t += 3) {
      if (I[t] >= n || I[t + 1] >= n || I[t + 2] >= n) {
        if (bad++ == 0) example = std::max({I[t], I[t + 1], I[t + 2]});
        continue;
      }
      const int a = base + static_cast<int>(I[t]);
      const int b = base + static_cast<int>(I[t + 1]);
      const int d = base + static_cast<int>(I[t + 2]);
      if (flip) {
        c.F.insert(c.F.end(), {a, d, b});
      } else {
        c.F.insert(c.F.end(), {a, b, d});
      }
      c.material.push_back(p.material);
      c.group.push_back(group);
    }
    if (bad > 0) {
      throw InvalidInputError(fmt::format(
          "{}: {} triangles of mesh {} reference vertex {}, but the primitive has {} vertices",
          source, bad, mesh_index, static_cast<long long>(example), n));
    }
  }
}

std::string node_name(const tinygltf::Model& model, int node) {
  const auto& n = model.nodes[node];
  if (!n.name.empty()) return n.name;
  if (!model.meshes[n.mesh].name.empty()) return model.meshes[n.mesh].name;
  return fmt::format("mesh{}", n.mesh);
}

void visit(const tinygltf::Model& model, int node, const Eigen::Matrix4d& parent, Collected& c,
           std::unordered_set<int>& seen, const std::string& source) {
  if (node < 0 || node >= static_cast<int>(model.nodes.size())) {
    throw InvalidInputError(fmt::format("{}: node {} does not exist", source, node));
  }
  if (!seen.insert(node).second) {
    throw InvalidInputError(fmt::format("{}: node {} appears twice in the hierarchy", source, node));
  }
  const tinygltf::Node& n = model.nodes[node];
  const Eigen::Matrix4d M = parent * node_transform(n);
  if (n.mesh >= 0) {
    if (n.mesh >= static_cast<int>(model.meshes.size())) {
      throw InvalidInputError(fmt::format("{}: node {} references a missing mesh", source, node));
    }
    add_mesh(model, n.mesh, M, node_name(model, node), c, source);
  }
  for (int child : n.children) visit(model, child, M, c, seen, source);
}

// The image index of the base colour texture of the first material (used first) that has one.
int base_color_image(const tinygltf::Model& model, const std::vector<int>& used_materials) {
  auto image_of = [&](int m) {
    if (m < 0 || m >= static_cast<int>(model.materials.size())) return -1;
    const int t = model.materials[m].pbrMetallicRoughness.baseColorTexture.index;
    if (t < 0 || t >= static_cast<int>(model.textures.size())) return -1;
    const int s = model.textures[t].source;
    return s >= 0 && s < static_cast<int>(model.images.size()) ? s : -1;
  };
  for (int m : used_materials)
    if (image_of(m) >= 0) return image_of(m);
  for (int m = 0; m < static_cast<int>(model.materials.size()); ++m)
    if (image_of(m) >= 0) return image_of(m);
  return -1;
}

// Welds the glTF vertices of `m` (FUV = FN = F on entry) by their _GARMENT_VERTEX values `ids`.
void weld_by_vertex_index(TriMesh& m, const std::vector<double>& ids, const std::string& source) {
  std::vector<long long> values;
  values.reserve(ids.size());
  for (double d : ids) {
    if (!(d >= 0.0) || d != std::floor(d) || d > double(std::numeric_limits<int>::max())) {
      throw InvalidInputError(fmt::format("{}: {} holds {}, not a vertex index", source, kGarmentVertexAttribute, d));
    }
    values.push_back(static_cast<long long>(d));
  }
  std::vector<long long> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::unordered_map<long long, int> row;
  for (size_t i = 0; i < sorted.size(); ++i) row[sorted[i]] = static_cast<int>(i);
  MatX3d V(static_cast<Eigen::Index>(sorted.size()), 3);
  std::vector<bool> set(sorted.size(), false);
  const double tol = 1e-5 * std::max(1.0, (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm());
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const int r = row[values[static_cast<size_t>(i)]];
    if (!set[static_cast<size_t>(r)]) {
      V.row(r) = m.V.row(i);
      set[static_cast<size_t>(r)] = true;
    } else if ((V.row(r) - m.V.row(i)).norm() > tol) {
      throw InvalidInputError(fmt::format("{}: glTF vertices with {} {} lie at different positions",
                                          source, kGarmentVertexAttribute, values[static_cast<size_t>(i)]));
    }
  }
  const MatX3i glTF_F = m.F;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) m.F(f, k) = row[values[static_cast<size_t>(glTF_F(f, k))]];
  if (m.UV.rows() > 0) m.FUV = glTF_F;
  if (m.N.rows() > 0) m.FN = glTF_F;
  m.V = std::move(V);
}

// nlohmann::json -> tinygltf::Value (extras).
tinygltf::Value to_value(const nlohmann::json& j) {
  if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
  if (j.is_number_integer()) return tinygltf::Value(static_cast<int>(j.get<long long>()));
  if (j.is_number()) return tinygltf::Value(j.get<double>());
  if (j.is_string()) return tinygltf::Value(j.get<std::string>());
  if (j.is_array()) {
    tinygltf::Value::Array a;
    for (const auto& e : j) a.push_back(to_value(e));
    return tinygltf::Value(std::move(a));
  }
  if (j.is_object()) {
    tinygltf::Value::Object o;
    for (const auto& [k, v] : j.items()) o[k] = to_value(v);
    return tinygltf::Value(std::move(o));
  }
  return tinygltf::Value();
}

}  // namespace

TriMesh read_gltf(const fs::path& path) {
  const std::string source = path.string();
  const tinygltf::Model model = load_model(path);
  Collected c;
  std::unordered_set<int> seen;
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  int scene = model.defaultScene;
  if (scene < 0 && !model.scenes.empty()) scene = 0;
  if (scene >= static_cast<int>(model.scenes.size())) {
    throw InvalidInputError(fmt::format("{}: default scene {} does not exist", source, scene));
  }
  if (scene >= 0) {
    for (int n : model.scenes[scene].nodes) visit(model, n, I, c, seen, source);
  } else if (!model.nodes.empty()) {  // no scene: every root node
    std::vector<bool> child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int ch : n.children)
        if (ch >= 0 && ch < static_cast<int>(child.size())) child[ch] = true;
    for (int n = 0; n < static_cast<int>(model.nodes.size()); ++n)
      if (!child[n]) visit(model, n, I, c, seen, source);
  } else {  // no nodes at all: the meshes as they are
    for (int m = 0; m < static_cast<int>(model.meshes.size()); ++m) {
      add_mesh(model, m, I, model.meshes[m].name.empty() ? fmt::format("mesh{}", m)
                                                          : model.meshes[m].name,
               c, source);
    }
  }

  TriMesh m;
  const auto nv = static_cast<Eigen::Index>(c.V.size() / 3);
  const auto nf = static_cast<Eigen::Index>(c.F.size() / 3);
  using RowX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  using RowX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
  m.V = Eigen::Map<const RowX3d>(c.V.data(), nv, 3);
  m.F = Eigen::Map<const RowX3i>(c.F.data(), nf, 3);
  if (c.any_uv && !c.all_uv) gg::warn("{}: only some primitives have TEXCOORD_0; ignoring UVs", source);
  if (c.any_normals && !c.all_normals) gg::warn("{}: only some primitives have normals; ignoring them", source);
  if (c.any_uv && c.all_uv && nf > 0) {
    m.UV = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(c.UV.data(), nv, 2);
    m.FUV = m.F;
  }
  if (c.any_normals && c.all_normals && nf > 0) {
    m.N = Eigen::Map<const RowX3d>(c.N.data(), nv, 3);
    m.FN = m.F;
  }
  if (c.any_weld && c.all_weld && nf > 0) weld_by_vertex_index(m, c.weld, source);
  if (c.group_names.size() > 1) {
    m.group_names = c.group_names;
    m.face_group = Eigen::Map<const Eigen::VectorXi>(c.group.data(), nf);
  }
  std::vector<int> used;
  for (int mat : c.material)
    if (mat >= 0 && std::find(used.begin(), used.end(), mat) == used.end()) used.push_back(mat);
  if (!used.empty()) {
    for (size_t i = 0; i < model.materials.size(); ++i) {
      m.material_names.push_back(model.materials[i].name.empty() ? fmt::format("material{}", i)
                                                                 : model.materials[i].name);
    }
    m.face_material.resize(nf);
    for (Eigen::Index f = 0; f < nf; ++f) {
      const int mat = c.material[f];
      m.face_material(f) = mat < static_cast<int>(model.materials.size()) ? mat : -1;
    }
  }
  const int img = base_color_image(model, used);
  if (img >= 0) {
    const std::string& uri = model.images[img].uri;
    if (!uri.empty() && uri.rfind("data:", 0) != 0) {
      m.texture_path = (path.parent_path() / uri).lexically_normal();
    }
  }
  validate(m, source);
  return m;
}

cv::Mat read_gltf_base_color(const fs::path& path) {
  const tinygltf::Model model = load_model(path);
  std::vector<int> used;
  for (const auto& mesh : model.meshes)
    for (const auto& p : mesh.primitives)
      if (p.material >= 0) used.push_back(p.material);
  const int img = base_color_image(model, used);
  if (img < 0) return {};
  const auto& bytes = model.images[img].image;
  if (bytes.empty()) {
    throw IoError(fmt::format("{}: cannot read its base colour image '{}'", path.string(),
                              model.images[img].uri));
  }
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U,
                                   const_cast<unsigned char*>(bytes.data())),
                           cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    decoded.release();
  }
  if (decoded.empty()) {
    throw InvalidInputError(fmt::format("{}: its base colour image cannot be decoded", path.string()));
  }
  if (decoded.depth() == CV_16U) decoded.convertTo(decoded, CV_8U, 1.0 / 257.0);
  return decoded;
}

namespace {

// The encoded image bytes and MIME type of the texture to embed, if any.
bool texture_bytes(const TriMesh& mesh, const GlbWriteOptions& opt, const fs::path& out,
                   std::vector<unsigned char>* bytes, std::string* mime) {
  *mime = "image/png";
  if (!opt.texture.empty()) {
    try {
      if (!cv::imencode(".png", opt.texture, *bytes)) throw IoError("encode");
    } catch (const std::exception&) {
      throw InvalidInputError(fmt::format("{}: the texture cannot be encoded as PNG", out.string()));
    }
    return true;
  }
  fs::path file = opt.texture_path;
  if (file.empty()) {
    if (mesh.texture_path.empty()) return false;
    std::error_code ec;
    if (!fs::is_regular_file(mesh.texture_path, ec)) {
      gg::warn("{}: texture {} not found; writing without it", out.string(),
               mesh.texture_path.string());
      return false;
    }
    file = mesh.texture_path;
  }
  const std::string data = read_text_file(file);
  static const unsigned char png[] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  static const unsigned char jpg[] = {0xff, 0xd8, 0xff};
  if (data.size() > 8 && std::memcmp(data.data(), png, 8) == 0) {
    bytes->assign(data.begin(), data.end());  // embed PNG/JPEG files as they are
  } else if (data.size() > 3 && std::memcmp(data.data(), jpg, 3) == 0) {
    bytes->assign(data.begin(), data.end());
    *mime = "image/jpeg";
  } else {
    const cv::Mat img = read_image_rgba(file);
    cv::imencode(".png", img, *bytes);
  }
  return true;
}

struct CornerKey {
  int v, t, n;
  bool operator==(const CornerKey& o) const { return v == o.v && t == o.t && n == o.n; }
};
struct CornerHash {
  size_t operator()(const CornerKey& k) const {
    uint64_t h = static_cast<uint32_t>(k.v);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<uint32_t>(k.t);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<uint32_t>(k.n);
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

template <typename T>
void append(std::vector<unsigned char>& buf, const T& v) {
  const auto* p = reinterpret_cast<const unsigned char*>(&v);
  buf.insert(buf.end(), p, p + sizeof(T));
}

void pad4(std::vector<unsigned char>& buf) {
  while (buf.size() % 4 != 0) buf.push_back(0);
}

int add_view(tinygltf::Model& model, size_t offset, size_t length, int target) {
  tinygltf::BufferView bv;
  bv.buffer = 0;
  bv.byteOffset = offset;
  bv.byteLength = length;
  bv.target = target;
  model.bufferViews.push_back(bv);
  return static_cast<int>(model.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& model, int view, int ct, int type, size_t count) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = ct;
  a.type = type;
  a.count = count;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size() - 1);
}

}  // namespace

void write_glb(const TriMesh& mesh, const fs::path& path, const GlbWriteOptions& opt) {
  validate(mesh, path.string());
  const bool uv = mesh.has_uvs();
  const bool nrm = opt.write_normals && mesh.has_normals();

  // One glTF vertex per distinct (position, uv, normal) corner, numbered in first-use order.
  std::unordered_map<CornerKey, int, CornerHash> index;
  index.reserve(static_cast<size_t>(mesh.F.rows()) * 2);
  std::vector<CornerKey> verts;
  std::vector<uint32_t> tri(static_cast<size_t>(mesh.F.rows()) * 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const CornerKey key{mesh.F(f, k), uv ? mesh.FUV(f, k) : -1, nrm ? mesh.FN(f, k) : -1};
      const auto [it, inserted] = index.emplace(key, static_cast<int>(verts.size()));
      if (inserted) verts.push_back(key);
      tri[static_cast<size_t>(f) * 3 + k] = static_cast<uint32_t>(it->second);
    }
  }
  const size_t n = verts.size();

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "garmentgen " GG_VERSION;
  std::vector<unsigned char>& buf = model.buffers.emplace_back().data;
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;

  size_t off = buf.size();
  for (uint32_t i : tri) append(buf, i);
  prim.indices = add_accessor(
      model, add_view(model, off, buf.size() - off, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, tri.size());

  off = buf.size();
  std::vector<double> lo(3, std::numeric_limits<double>::max());
  std::vector<double> hi(3, std::numeric_limits<double>::lowest());
  for (const auto& c : verts) {
    for (int d = 0; d < 3; ++d) {
      const float x = static_cast<float>(mesh.V(c.v, d));
      append(buf, x);
      lo[d] = std::min(lo[d], static_cast<double>(x));
      hi[d] = std::max(hi[d], static_cast<double>(x));
    }
  }
  int acc = add_accessor(model, add_view(model, off, buf.size() - off, TINYGLTF_TARGET_ARRAY_BUFFER),
                         TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  model.accessors[acc].minValues = lo;
  model.accessors[acc].maxValues = hi;
  prim.attributes["POSITION"] = acc;

  if (nrm) {
    off = buf.size();
    for (const auto& c : verts) {
      Eigen::Vector3d v = mesh.N.row(c.n).transpose();
      // glTF requires unit normals; a zero or non-finite one gets +Z.
      v = (v.allFinite() && v.norm() > 1e-12) ? v.normalized() : Eigen::Vector3d::UnitZ();
      for (int d = 0; d < 3; ++d) append(buf, static_cast<float>(v(d)));
    }
    prim.attributes["NORMAL"] = add_accessor(
        model, add_view(model, off, buf.size() - off, TINYGLTF_TARGET_ARRAY_BUFFER),
        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  }
  if (uv) {
    off = buf.size();
    for (const auto& c : verts) {
      append(buf, static_cast<float>(mesh.UV(c.t, 0)));
      append(buf, static_cast<float>(1.0 - mesh.UV(c.t, 1)));  // glTF: origin top-left
    }
    prim.attributes["TEXCOORD_0"] = add_accessor(
        model, add_view(model, off, buf.size() - off, TINYGLTF_TARGET_ARRAY_BUFFER),
        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
  }

  {
    const bool mapped = opt.vertex_index.size() == mesh.V.rows();
    if (opt.vertex_index.size() != 0 && !mapped) {
      throw InvalidInputError(fmt::format("{}: vertex_index has {} entries for {} vertices", path.string(),
                                          opt.vertex_index.size(), mesh.V.rows()));
    }
    off = buf.size();
    for (const auto& c : verts) append(buf, static_cast<float>(mapped ? opt.vertex_index(c.v) : c.v));
    prim.attributes[kGarmentVertexAttribute] = add_accessor(
        model, add_view(model, off, buf.size() - off, TINYGLTF_TARGET_ARRAY_BUFFER),
        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, n);
  }

  tinygltf::Material mat;
  mat.name = opt.material_name;
  mat.doubleSided = true;  // garments are thin shells seen from both sides
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  std::vector<unsigned char> image;
  std::string mime;
  if (texture_bytes(mesh, opt, path, &image, &mime)) {
    if (!uv) {
      gg::warn("{}: the mesh has no UVs; writing it without its texture", path.string());
    } else {
      off = buf.size();
      buf.insert(buf.end(), image.begin(), image.end());
      tinygltf::Image img;
      img.mimeType = mime;
      img.bufferView = add_view(model, off, image.size(), 0);
      pad4(buf);
      model.images.push_back(img);
      tinygltf::Sampler s;
      s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
      s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
      s.wrapS = s.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
      model.samplers.push_back(s);
      tinygltf::Texture tex;
      tex.source = 0;
      tex.sampler = 0;
      model.textures.push_back(tex);
      mat.pbrMetallicRoughness.baseColorTexture.index = 0;
    }
  }
  model.materials.push_back(mat);
  prim.material = 0;

  tinygltf::Mesh gm;
  gm.name = opt.mesh_name;
  gm.primitives.push_back(prim);
  if (!opt.mesh_extras.is_null()) gm.extras = to_value(opt.mesh_extras);
  model.meshes.push_back(gm);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = opt.mesh_name;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.name = opt.scene_name;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream os;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, os, false, true)) {
    throw IoError(fmt::format("{}: cannot serialise glTF", path.string()));
  }
  const std::string bytes = os.str();
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw IoError(fmt::format("{}: cannot open for writing", path.string()));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw IoError(fmt::format("{}: write failed", path.string()));
  });
}

}  // namespace gg
