#include "gg/sim/animated_glb.h"

#include <cstring>
#include <fstream>
#include <map>

#include <fmt/core.h>
#include <tiny_gltf.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"

namespace gg::sim {
namespace {

// Appends raw bytes to buffer 0 (4-byte aligned) and returns a buffer view over them.
int add_view(tinygltf::Model& m, const void* data, std::size_t bytes, int target) {
  auto& buf = m.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  const std::size_t offset = buf.size();
  buf.resize(offset + bytes);
  std::memcpy(buf.data() + offset, data, bytes);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = offset;
  v.byteLength = bytes;
  if (target) v.target = target;
  m.bufferViews.push_back(v);
  return static_cast<int>(m.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& m, int view, int component, std::size_t count, int type,
                 std::vector<double> mn = {}, std::vector<double> mx = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.count = count;
  a.type = type;
  a.minValues = std::move(mn);
  a.maxValues = std::move(mx);
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}

int add_vec3(tinygltf::Model& m, const std::vector<float>& xyz, int target) {
  const std::size_t n = xyz.size() / 3;
  std::vector<double> mn(3, std::numeric_limits<double>::infinity()),
      mx(3, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      mn[k] = std::min<double>(mn[k], xyz[3 * i + k]);
      mx[k] = std::max<double>(mx[k], xyz[3 * i + k]);
    }
  const int view = add_view(m, xyz.data(), xyz.size() * sizeof(float), target);
  return add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3, mn, mx);
}

int add_material(tinygltf::Model& m, const std::string& name, double r, double g, double b) {
  tinygltf::Material mat;
  mat.name = name;
  mat.doubleSided = true;
  mat.pbrMetallicRoughness.baseColorFactor = {r, g, b, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  m.materials.push_back(mat);
  return static_cast<int>(m.materials.size()) - 1;
}

}  // namespace

void write_animated_glb(const TriMesh& garment, const std::vector<MatX3d>& frames, double fps,
                        const MatX3d& body_V, const MatX3i& body_F,
                        const std::filesystem::path& path) {
  for (const MatX3d& X : frames) {
    if (X.rows() != garment.V.rows()) {
      throw InvalidInputError(fmt::format("{}: a frame has {} vertices, the garment {}",
                                          path.string(), X.rows(), garment.V.rows()));
    }
  }
  if (!(fps > 0)) throw InvalidInputError(path.string() + ": frame rate must be > 0");
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "garmentgen simulate";
  m.buffers.resize(1);

  // glTF has one index per vertex: split garment vertices at UV seams (one glTF vertex per
  // distinct (position, UV) pair).
  const bool uvs = garment.has_uvs();
  std::map<std::pair<int, int>, int> corner_vertex;
  std::vector<int> source;  // glTF vertex -> garment vertex
  std::vector<float> uv;
  std::vector<std::uint32_t> idx;
  for (int f = 0; f < garment.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = garment.F(f, k), t = uvs ? garment.FUV(f, k) : -1;
      auto [it, fresh] = corner_vertex.emplace(std::make_pair(v, t), int(source.size()));
      if (fresh) {
        source.push_back(v);
        if (uvs) {
          uv.push_back(static_cast<float>(garment.UV(t, 0)));
          uv.push_back(static_cast<float>(1.0 - garment.UV(t, 1)));
        }
      }
      idx.push_back(static_cast<std::uint32_t>(it->second));
    }
  const std::size_t nv = source.size();
  std::vector<float> base(3 * nv);
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) base[3 * i + k] = static_cast<float>(garment.V(source[i], k));

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = add_vec3(m, base, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (uvs) {
    const int view = add_view(m, uv.data(), uv.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["TEXCOORD_0"] =
        add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC2);
  }
  {
    const int view = add_view(m, idx.data(), idx.size() * sizeof(std::uint32_t),
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.indices =
        add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, idx.size(), TINYGLTF_TYPE_SCALAR);
  }
  prim.material = add_material(m, "garment", 0.75, 0.45, 0.35);
  std::vector<float> delta(3 * nv);
  for (const MatX3d& X : frames) {
    for (std::size_t i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k) {
        delta[3 * i + k] = static_cast<float>(X(source[i], k)) - base[3 * i + k];
      }
    prim.targets.push_back({{"POSITION", add_vec3(m, delta, TINYGLTF_TARGET_ARRAY_BUFFER)}});
  }
  tinygltf::Mesh gmesh;
  gmesh.name = "garment";
  gmesh.primitives.push_back(prim);
  gmesh.weights.assign(frames.size(), 0.0);
  m.meshes.push_back(gmesh);
  tinygltf::Node gnode;
  gnode.name = "garment";
  gnode.mesh = 0;
  m.nodes.push_back(gnode);

  if (body_V.rows() > 0 && body_F.rows() > 0) {
    std::vector<float> bv(3 * body_V.rows());
    for (int i = 0; i < body_V.rows(); ++i)
      for (int k = 0; k < 3; ++k) bv[3 * i + k] = static_cast<float>(body_V(i, k));
    std::vector<std::uint32_t> bi(3 * body_F.rows());
    for (int f = 0; f < body_F.rows(); ++f)
      for (int k = 0; k < 3; ++k) bi[3 * f + k] = static_cast<std::uint32_t>(body_F(f, k));
    tinygltf::Primitive bp;
    bp.mode = TINYGLTF_MODE_TRIANGLES;
    bp.attributes["POSITION"] = add_vec3(m, bv, TINYGLTF_TARGET_ARRAY_BUFFER);
    const int view = add_view(m, bi.data(), bi.size() * sizeof(std::uint32_t),
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    bp.indices =
        add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, bi.size(), TINYGLTF_TYPE_SCALAR);
    bp.material = add_material(m, "body", 0.8, 0.8, 0.82);
    tinygltf::Mesh bmesh;
    bmesh.name = "body";
    bmesh.primitives.push_back(bp);
    m.meshes.push_back(bmesh);
    tinygltf::Node bnode;
    bnode.name = "body";
    bnode.mesh = 1;
    m.nodes.push_back(bnode);
  }

  if (!frames.empty()) {
    const std::size_t nf = frames.size();
    std::vector<float> times(nf), weights(nf * nf, 0.f);
    for (std::size_t f = 0; f < nf; ++f) {
      times[f] = static_cast<float>((f + 1) / fps);
      weights[f * nf + f] = 1.f;
    }
    const int tview = add_view(m, times.data(), times.size() * sizeof(float), 0);
    const int t = add_accessor(m, tview, TINYGLTF_COMPONENT_TYPE_FLOAT, nf, TINYGLTF_TYPE_SCALAR,
                               {times.front()}, {times.back()});
    const int wview = add_view(m, weights.data(), weights.size() * sizeof(float), 0);
    const int w =
        add_accessor(m, wview, TINYGLTF_COMPONENT_TYPE_FLOAT, nf * nf, TINYGLTF_TYPE_SCALAR);
    tinygltf::Animation anim;
    anim.name = "drape";
    tinygltf::AnimationSampler s;
    s.input = t;
    s.output = w;
    s.interpolation = "LINEAR";
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = 0;
    c.target_node = 0;
    c.target_path = "weights";
    anim.channels.push_back(c);
    m.animations.push_back(anim);
  }
  tinygltf::Scene scene;
  scene.name = "simulation";
  for (int i = 0; i < static_cast<int>(m.nodes.size()); ++i) scene.nodes.push_back(i);
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream os(tmp, std::ios::binary);
    tinygltf::TinyGLTF writer;
    if (!os || !writer.WriteGltfSceneToStream(&m, os, false, true)) {
      throw IoError(path.string() + ": cannot write");
    }
  });
}

}  // namespace gg::sim
