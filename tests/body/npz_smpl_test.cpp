// The .npz loader and SMPL evaluation against a synthetic model written here (a tiny zip writer,
// stored and deflated entries) and an independent LBS computation.
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "gg/body/npz.h"
#include "gg/body/smpl_model.h"
#include "gg/core/errors.h"
#include "test_temp_dir.h"

namespace gg::body {
namespace {
namespace fs = std::filesystem;

struct Entry {
  std::string name;
  std::vector<std::uint8_t> bytes;
  bool deflate = false;
};

void put16(std::vector<std::uint8_t>& b, unsigned v) {
  b.push_back(v & 0xff);
  b.push_back((v >> 8) & 0xff);
}
void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b.push_back((v >> (8 * k)) & 0xff);
}

std::vector<std::uint8_t> deflate_raw(const std::vector<std::uint8_t>& in) {
  z_stream s{};
  EXPECT_EQ(deflateInit2(&s, 6, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::vector<std::uint8_t> out(deflateBound(&s, in.size()) + 16);
  s.next_in = const_cast<Bytef*>(in.data());
  s.avail_in = static_cast<uInt>(in.size());
  s.next_out = out.data();
  s.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&s, Z_FINISH), Z_STREAM_END);
  out.resize(s.total_out);
  deflateEnd(&s);
  return out;
}

// A minimal zip writer (what np.savez / np.savez_compressed produce, without zip64).
std::vector<std::uint8_t> make_zip(const std::vector<Entry>& entries) {
  std::vector<std::uint8_t> z, cd;
  for (const Entry& e : entries) {
    const std::uint32_t crc = static_cast<std::uint32_t>(crc32(0, e.bytes.data(), static_cast<uInt>(e.bytes.size())));
    const std::vector<std::uint8_t> data = e.deflate ? deflate_raw(e.bytes) : e.bytes;
    const std::uint32_t off = static_cast<std::uint32_t>(z.size());
    put32(z, 0x04034b50);
    put16(z, 20);
    put16(z, 0);
    put16(z, e.deflate ? 8 : 0);
    put16(z, 0);
    put16(z, 0x21);
    put32(z, crc);
    put32(z, static_cast<std::uint32_t>(data.size()));
    put32(z, static_cast<std::uint32_t>(e.bytes.size()));
    put16(z, static_cast<unsigned>(e.name.size()));
    put16(z, 0);
    z.insert(z.end(), e.name.begin(), e.name.end());
    z.insert(z.end(), data.begin(), data.end());
    put32(cd, 0x02014b50);
    put16(cd, 20);
    put16(cd, 20);
    put16(cd, 0);
    put16(cd, e.deflate ? 8 : 0);
    put16(cd, 0);
    put16(cd, 0x21);
    put32(cd, crc);
    put32(cd, static_cast<std::uint32_t>(data.size()));
    put32(cd, static_cast<std::uint32_t>(e.bytes.size()));
    put16(cd, static_cast<unsigned>(e.name.size()));
    put16(cd, 0);
    put16(cd, 0);
    put16(cd, 0);
    put16(cd, 0);
    put32(cd, 0);
    put32(cd, off);
    cd.insert(cd.end(), e.name.begin(), e.name.end());
  }
  const std::uint32_t cd_off = static_cast<std::uint32_t>(z.size());
  z.insert(z.end(), cd.begin(), cd.end());
  put32(z, 0x06054b50);
  put16(z, 0);
  put16(z, 0);
  put16(z, static_cast<unsigned>(entries.size()));
  put16(z, static_cast<unsigned>(entries.size()));
  put32(z, static_cast<std::uint32_t>(cd.size()));
  put32(z, cd_off);
  put16(z, 0);
  return z;
}

// .npy bytes of `values` (row-major) with the given dtype and order.
std::vector<std::uint8_t> npy(const std::vector<double>& values, const std::vector<size_t>& shape,
                              const std::string& dtype, bool fortran = false) {
  std::string sh = "(";
  for (size_t d : shape) sh += std::to_string(d) + ", ";
  if (shape.size() > 1) sh.resize(sh.size() - 2);
  else if (shape.size() == 1) sh.resize(sh.size() - 1);
  sh += ")";
  std::string h = "{'descr': '" + dtype + "', 'fortran_order': " + (fortran ? "True" : "False") +
                  ", 'shape': " + sh + ", }";
  while ((10 + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  std::vector<std::uint8_t> b = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
  put16(b, static_cast<unsigned>(h.size()));
  b.insert(b.end(), h.begin(), h.end());
  // Element order in the file.
  std::vector<double> ordered = values;
  if (fortran && shape.size() == 2) {
    for (size_t i = 0; i < shape[0]; ++i)
      for (size_t j = 0; j < shape[1]; ++j) ordered[j * shape[0] + i] = values[i * shape[1] + j];
  }
  for (double v : ordered) {
    std::uint8_t tmp[8];
    size_t n = 0;
    if (dtype == "<f8") { std::memcpy(tmp, &v, 8); n = 8; }
    else if (dtype == "<f4") { const float f = static_cast<float>(v); std::memcpy(tmp, &f, 4); n = 4; }
    else if (dtype == "<i8") { const std::int64_t i = static_cast<std::int64_t>(v); std::memcpy(tmp, &i, 8); n = 8; }
    else if (dtype == "<i4") { const std::int32_t i = static_cast<std::int32_t>(v); std::memcpy(tmp, &i, 4); n = 4; }
    else if (dtype == "<u4") { const std::uint32_t i = static_cast<std::uint32_t>(static_cast<std::int64_t>(v)); std::memcpy(tmp, &i, 4); n = 4; }
    b.insert(b.end(), tmp, tmp + n);
  }
  return b;
}

struct Synthetic {
  int nv = 24, nj = 4, nb = 3;
  std::vector<int> parents = {-1, 0, 1, 0};
  Eigen::MatrixXd vt, shapedirs /* 3V x B */, posedirs /* 3V x 27 */, jreg, weights;
  Eigen::MatrixXi f;
};

Synthetic make_synthetic() {
  Synthetic s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), p(0.1, 1);
  s.vt.resize(s.nv, 3);
  for (int i = 0; i < s.nv; ++i) s.vt.row(i) << u(rng), u(rng) + 0.1 * i, u(rng);
  s.shapedirs.resize(3 * s.nv, s.nb);
  for (int i = 0; i < s.shapedirs.size(); ++i) s.shapedirs.data()[i] = 0.05 * u(rng);
  s.posedirs.resize(3 * s.nv, 9 * (s.nj - 1));
  for (int i = 0; i < s.posedirs.size(); ++i) s.posedirs.data()[i] = 0.02 * u(rng);
  s.jreg = Eigen::MatrixXd::Zero(s.nj, s.nv);
  for (int j = 0; j < s.nj; ++j) {
    for (int k = 0; k < 5; ++k) s.jreg(j, (j * 5 + k) % s.nv) = p(rng);
    s.jreg.row(j) /= s.jreg.row(j).sum();
  }
  s.weights.resize(s.nv, s.nj);
  for (int i = 0; i < s.nv; ++i) {
    for (int j = 0; j < s.nj; ++j) s.weights(i, j) = p(rng);
    s.weights.row(i) /= s.weights.row(i).sum();
  }
  s.f.resize(s.nv - 2, 3);
  for (int i = 0; i + 2 < s.nv; ++i) s.f.row(i) << i, i + 1, i + 2;
  return s;
}

std::vector<double> rows(const Eigen::MatrixXd& M) {
  std::vector<double> v;
  for (int i = 0; i < M.rows(); ++i)
    for (int j = 0; j < M.cols(); ++j) v.push_back(M(i, j));
  return v;
}

// Entries of the synthetic model: float32 and float64, C and Fortran order, uint32 and int64 indices.
std::vector<Entry> model_entries(const Synthetic& s, bool deflate) {
  std::vector<double> kt;
  for (int j = 0; j < s.nj; ++j) kt.push_back(j == 0 ? 4294967295.0 : s.parents[static_cast<size_t>(j)]);
  for (int j = 0; j < s.nj; ++j) kt.push_back(j);
  Eigen::MatrixXd fd = s.f.cast<double>();
  const size_t nv = static_cast<size_t>(s.nv), nj = static_cast<size_t>(s.nj);
  return {
      {"v_template.npy", npy(rows(s.vt), {nv, 3}, "<f8"), deflate},
      {"shapedirs.npy", npy(rows(s.shapedirs), {nv, 3, static_cast<size_t>(s.nb)}, "<f8"), deflate},
      {"posedirs.npy", npy(rows(s.posedirs), {nv, 3, 9 * (nj - 1)}, "<f8"), false},
      {"J_regressor.npy", npy(rows(s.jreg), {nj, nv}, "<f8", true), deflate},
      {"weights.npy", npy(rows(s.weights), {nv, nj}, "<f8", true), deflate},
      {"kintree_table.npy", npy(kt, {2, nj}, "<u4"), false},
      {"f.npy", npy(rows(fd), {static_cast<size_t>(s.f.rows()), 3}, "<i8"), deflate},
  };
}

fs::path write_file(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const fs::path p = gg::test::fresh_temp_dir("gg_body_test_" + name) / name;
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                           static_cast<std::streamsize>(bytes.size()));
  return p;
}

// SMPL evaluated independently: Eigen::AngleAxis rotations, 4x4 transforms, explicit loops.
Eigen::MatrixXd reference_lbs(const Synthetic& s, const Eigen::VectorXd& betas,
                              const std::vector<Eigen::Vector3d>& pose) {
  Eigen::MatrixXd v = s.vt;
  for (int i = 0; i < s.nv; ++i)
    for (int k = 0; k < 3; ++k)
      for (int b = 0; b < betas.size(); ++b) v(i, k) += s.shapedirs(3 * i + k, b) * betas[b];
  const Eigen::MatrixXd J = s.jreg * v;
  std::vector<Eigen::Matrix3d> R;
  for (const auto& r : pose) {
    R.push_back(r.norm() > 0 ? Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix()
                             : Eigen::Matrix3d::Identity());
  }
  for (int i = 0; i < s.nv; ++i)
    for (int k = 0; k < 3; ++k)
      for (int j = 1; j < s.nj; ++j)
        for (int a = 0; a < 3; ++a)
          for (int c = 0; c < 3; ++c) {
            const double d = R[static_cast<size_t>(j)](a, c) - (a == c ? 1.0 : 0.0);
            v(i, k) += s.posedirs(3 * i + k, 9 * (j - 1) + 3 * a + c) * d;
          }
  std::vector<Eigen::Matrix4d> G(static_cast<size_t>(s.nj));
  for (int j = 0; j < s.nj; ++j) {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    local.topLeftCorner<3, 3>() = R[static_cast<size_t>(j)];
    const int par = s.parents[static_cast<size_t>(j)];
    const Eigen::RowVector3d off = par < 0 ? Eigen::RowVector3d(J.row(j)) : Eigen::RowVector3d(J.row(j) - J.row(par));
    local.topRightCorner<3, 1>() = off.transpose();
    G[static_cast<size_t>(j)] = par < 0 ? local : Eigen::Matrix4d(G[static_cast<size_t>(par)] * local);
  }
  Eigen::MatrixXd out(s.nv, 3);
  for (int i = 0; i < s.nv; ++i) {
    Eigen::Vector4d acc = Eigen::Vector4d::Zero();
    for (int j = 0; j < s.nj; ++j) {
      Eigen::Matrix4d unrest = Eigen::Matrix4d::Identity();
      unrest.topRightCorner<3, 1>() = -J.row(j).transpose();
      acc += s.weights(i, j) * (G[static_cast<size_t>(j)] * unrest) * Eigen::Vector4d(v(i, 0), v(i, 1), v(i, 2), 1.0);
    }
    out.row(i) = acc.head<3>().transpose();
  }
  return out;
}

TEST(Npz, StoredAndDeflatedModelsReproduceIndependentLbs) {
  const Synthetic s = make_synthetic();
  const Eigen::Vector3d t(0.1, -0.2, 0.3);
  for (bool deflate : {false, true}) {
    const fs::path p = write_file(deflate ? "deflated.npz" : "stored.npz", make_zip(model_entries(s, deflate)));
    const SmplModel m = load_smpl_npz(p);
    fs::remove_all(p.parent_path());
    ASSERT_EQ(m.num_vertices(), s.nv);
    ASSERT_EQ(m.num_joints(), s.nj);
    ASSERT_EQ(m.num_betas(), s.nb);
    EXPECT_EQ(m.parents, s.parents);
    EXPECT_EQ(m.F, s.f);
    Eigen::VectorXd betas(2);
    betas << 0.7, -1.2;
    std::vector<Eigen::Vector3d> pose = {{0.1, 0.2, -0.3}, {0.5, -0.1, 0.2}, {-0.4, 0.3, 0.6}, {0.0, -0.7, 0.1}};
    const SmplOutput o = smpl_forward(m, betas, pose, t);
    const Eigen::MatrixXd ref = reference_lbs(s, betas, pose);
    EXPECT_LT((o.V.rowwise() - t.transpose() - ref).cwiseAbs().maxCoeff(), 1e-12);
    // Rest pose with zero betas is the template.
    const SmplOutput r = smpl_forward(m, Eigen::VectorXd(), std::vector<Eigen::Vector3d>(4, Eigen::Vector3d::Zero()));
    EXPECT_LT((r.V - s.vt).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Npz, ParsesDtypesAndOrders) {
  const std::vector<double> vals = {1, 2, 3, 4, 5, 6};
  for (const char* dt : {"<f4", "<f8", "<i4", "<i8", "<u4"}) {
    for (bool fortran : {false, true}) {
      const auto b = npy(vals, {2, 3}, dt, fortran);
      const NpyArray a = parse_npy(b.data(), b.size(), "x.npy");
      EXPECT_EQ(a.shape, (std::vector<size_t>{2, 3}));
      EXPECT_EQ(a.data, vals) << dt << " fortran " << fortran;
    }
  }
}

TEST(Npz, CorruptFilesFailWithOneClearError) {
  const Synthetic s = make_synthetic();
  // Truncated array data.
  auto entries = model_entries(s, false);
  entries[0].bytes.resize(entries[0].bytes.size() - 8);
  fs::path p = write_file("truncated.npz", make_zip(entries));
  try {
    load_smpl_npz(p);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("v_template"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bytes"), std::string::npos) << e.what();
  }
  fs::remove_all(p.parent_path());
  // A deflated entry whose data was damaged (CRC / inflate failure).
  auto bytes = make_zip(model_entries(s, true));
  bytes[200] ^= 0x5a;
  bytes[201] ^= 0xa5;
  p = write_file("damaged.npz", bytes);
  EXPECT_THROW(load_smpl_npz(p), InvalidInputError);
  fs::remove_all(p.parent_path());
  // Not a zip at all.
  p = write_file("text.npz", std::vector<std::uint8_t>(100, 'x'));
  EXPECT_THROW(load_smpl_npz(p), InvalidInputError);
  fs::remove_all(p.parent_path());
  // A missing array.
  entries = model_entries(s, false);
  entries.erase(entries.begin() + 4);
  p = write_file("missing.npz", make_zip(entries));
  try {
    load_smpl_npz(p);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("weights"), std::string::npos) << e.what();
  }
  fs::remove_all(p.parent_path());
  // Unsupported dtype, bad magic, a face index out of range.
  auto c8 = npy({1, 2}, {2}, "<f8");
  const std::string f8 = "<f8";
  const auto at = std::search(c8.begin(), c8.end(), f8.begin(), f8.end());
  ASSERT_NE(at, c8.end());
  std::memcpy(&*at, "<c8", 3);
  EXPECT_THROW(parse_npy(c8.data(), c8.size(), "c.npy"), InvalidInputError);
  auto bad = npy({1, 2}, {2}, "<f8");
  bad[1] = 'X';
  EXPECT_THROW(parse_npy(bad.data(), bad.size(), "m.npy"), InvalidInputError);
  entries = model_entries(s, false);
  Synthetic s2 = s;
  s2.f(0, 0) = 999;
  entries[6] = {"f.npy", npy(rows(s2.f.cast<double>()), {static_cast<size_t>(s.f.rows()), 3}, "<i8"), false};
  p = write_file("badface.npz", make_zip(entries));
  EXPECT_THROW(load_smpl_npz(p), InvalidInputError);
  fs::remove_all(p.parent_path());
}

}  // namespace
}  // namespace gg::body
