// The live cloth session behind "touch the cloth": frame encoding, pins without a body, grab and
// release, and bad grabs refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <thread>

#include "gg/core/errors.h"
#include "gg/mesh/primitives.h"
#include "gg/pipeline/template_library.h"
#include "gg/serve/cloth_session.h"

using namespace gg::serve;

namespace {

Eigen::Vector3d vertex_of(const std::string& frame, int v) {
  float p[3];
  std::memcpy(p, frame.data() + 16 + 12 * std::size_t(v), sizeof p);
  return {p[0], p[1], p[2]};
}

// The T-shirt over a "body": shoulders, an ellipsoid inside it (wider than the neck opening) just
// under its top.
struct ShirtOnBody {
  gg::TriMesh shirt, body;
  Eigen::RowVector3d centre, radii;
};
ShirtOnBody shirt_on_body() {
  ShirtOnBody r;
  r.shirt = gg::builtin_template("tshirt");
  const Eigen::RowVector3d lo = r.shirt.V.colwise().minCoeff(), hi = r.shirt.V.colwise().maxCoeff();
  r.radii = Eigen::RowVector3d(0.3, 0.1, 0.75 * 0.5 * (hi.z() - lo.z()));
  r.body = gg::make_icosphere(1.0, 3);
  r.centre = Eigen::RowVector3d(0.5 * (lo.x() + hi.x()), hi.y() - 0.12, 0.5 * (lo.z() + hi.z()));
  for (Eigen::Index v = 0; v < r.body.V.rows(); ++v) r.body.V.row(v) = r.body.V.row(v).cwiseProduct(r.radii) + r.centre;
  return r;
}

// Waits for frames until `count` more have been stepped; returns the last.
std::pair<std::uint64_t, std::string> frames_on(ClothSession& s, std::uint64_t seen, int count) {
  std::optional<std::pair<std::uint64_t, std::string>> f;
  const std::uint64_t until = seen + std::uint64_t(count);
  while (seen < until) {
    f = s.wait_frame(seen, std::chrono::milliseconds(5000));
    if (!f) break;
    seen = f->first;
  }
  EXPECT_TRUE(f.has_value());
  return f ? *f : std::make_pair(seen, std::string());
}

}  // namespace

TEST(ServeCloth, FramesGrabAndRelease) {
  const gg::TriMesh shirt = gg::builtin_template("tshirt");
  ClothSession s(shirt, gg::TriMesh{}, ClothSessionOptions{});
  const auto d = s.description();
  const int n = d["vertices"].get<int>();
  ASSERT_GT(n, 100);
  EXPECT_LE(n, shirt.V.rows());  // welded (a mesh split at UV seams would have fewer)
  EXPECT_EQ(d["corners"].size(), 3 * std::size_t(shirt.F.rows()));
  EXPECT_EQ(d["uvs"].size(), 6 * std::size_t(shirt.F.rows()));
  EXPECT_EQ(d["positions"].size(), 3 * std::size_t(n));
  EXPECT_FALSE(d["pinned"].empty());  // no body: pinned at the top
  for (const auto& c : d["corners"]) ASSERT_LT(c.get<int>(), n);

  auto f = s.wait_frame(0, std::chrono::milliseconds(5000));
  ASSERT_TRUE(f.has_value());
  ASSERT_EQ(f->second.size(), 16 + 12 * std::size_t(n));
  std::uint32_t header[2];
  std::memcpy(header, f->second.data(), sizeof header);
  EXPECT_EQ(header[0], f->first);
  EXPECT_EQ(header[1], std::uint32_t(n));

  // The lowest vertex, pulled 15 cm sideways, follows.
  int low = 0;
  for (int v = 0; v < n; ++v)
    if (d["positions"][3 * v + 1].get<double>() < d["positions"][3 * low + 1].get<double>()) low = v;
  const Eigen::Vector3d start = vertex_of(f->second, low);
  const Eigen::Vector3d target = start + Eigen::Vector3d(0.15, 0.0, 0.0);
  s.grab(low, target);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  f = s.wait_frame(f->first, std::chrono::milliseconds(5000));
  ASSERT_TRUE(f.has_value());
  EXPECT_LT((vertex_of(f->second, low) - target).norm(), 0.03);
  EXPECT_EQ(s.stats()["grabbed"].get<int>(), low);

  // Released, it no longer stays at the target.
  s.release();
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  f = s.wait_frame(f->first, std::chrono::milliseconds(5000));
  ASSERT_TRUE(f.has_value());
  EXPECT_GT((vertex_of(f->second, low) - target).norm(), 0.03);
  EXPECT_EQ(s.stats()["grabbed"].get<int>(), -1);
  EXPECT_GT(s.stats()["frames"].get<int>(), 10);

  EXPECT_THROW(s.grab(-1, target), gg::InvalidInputError);
  EXPECT_THROW(s.grab(n, target), gg::InvalidInputError);
  EXPECT_THROW(s.grab(0, Eigen::Vector3d(NAN, 0, 0)), gg::InvalidInputError);
  s.stop();
  EXPECT_FALSE(s.wait_frame(f->first + 1000, std::chrono::milliseconds(100)).has_value());
}

TEST(ServeCloth, WithABodyTheGarmentRestsOnItUnpinned) {
  // Nothing is pinned, so only the body holds the shirt up; without the collider it would fall
  // metres in the same time.
  const ShirtOnBody sb = shirt_on_body();
  const gg::TriMesh& body = sb.body;
  const Eigen::RowVector3d centre = sb.centre, radii = sb.radii;
  ClothSession s(sb.shirt, body, ClothSessionOptions{});
  const auto d = s.description();
  EXPECT_TRUE(d["pinned"].empty());
  ASSERT_TRUE(d["body"].is_object());
  EXPECT_EQ(d["body"]["faces"].size(), 3 * std::size_t(body.F.rows()));
  const int n = d["vertices"].get<int>();
  double top0 = -1e9;
  for (int v = 0; v < n; ++v) top0 = std::max(top0, d["positions"][3 * v + 1].get<double>());
  std::uint64_t seen = 0;
  std::optional<std::pair<std::uint64_t, std::string>> f;
  while (seen < 60) {  // one simulated second at 60 frames per second
    f = s.wait_frame(seen, std::chrono::milliseconds(5000));
    ASSERT_TRUE(f.has_value());
    seen = f->first;
  }
  double top = -1e9;
  int inside = 0;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d p = vertex_of(f->second, v);
    top = std::max(top, p.y());
    if ((p.transpose() - centre).cwiseQuotient(radii).norm() < 0.9) ++inside;
  }
  EXPECT_GT(top, top0 - 0.25) << "the shoulders rest on the body (free fall: 4.9 m in a second)";
  EXPECT_LT(inside, n / 100) << "vertices inside the body";
  s.stop();
}

TEST(ServeCloth, SessionsAreBounded) {
  const gg::TriMesh shirt = gg::builtin_template("tank-top");
  ClothSessions sessions(1, 30.0);
  const std::string a = sessions.create(shirt, gg::TriMesh{}, ClothSessionOptions{});
  EXPECT_TRUE(sessions.get(a));
  EXPECT_THROW(sessions.create(shirt, gg::TriMesh{}, ClothSessionOptions{}), TooManySessionsError);
  EXPECT_TRUE(sessions.remove(a));
  EXPECT_FALSE(sessions.get(a));
  EXPECT_FALSE(sessions.remove(a));
  EXPECT_NO_THROW(sessions.create(shirt, gg::TriMesh{}, ClothSessionOptions{}));
}

TEST(ServeCloth, OnTheBodyADragMovesTheClothWhichSettlesAfterRelease) {
  const ShirtOnBody sb = shirt_on_body();
  ClothSession s(sb.shirt, sb.body, ClothSessionOptions{});
  const int n = s.num_vertices();
  // Resting on the body: fewer than 2% of the vertices move (within 6 simulated seconds).
  auto settled = [&](std::pair<std::uint64_t, std::string>& f, int max_frames) {
    for (int k = 0; k < max_frames; k += 10) {
      f = frames_on(s, f.first, 10);
      if (s.stats()["moving_vertices"].get<int>() < n / 50) return true;
    }
    return false;
  };
  std::pair<std::uint64_t, std::string> f{0, {}};
  ASSERT_TRUE(settled(f, 360)) << s.stats().dump();
  // A vertex low on the front, pinched and pulled 5 cm away from the body (on a smooth ellipsoid
  // a long sideways pull slides the whole shirt off it).
  int v = 0;
  double best = 1e9;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = vertex_of(f.second, i);
    const double score = std::abs(p.y() - (sb.centre.y() - 0.3)) + std::abs(p.x()) - 2 * p.z();
    if (score < best) best = score, v = i;
  }
  std::vector<Eigen::Vector3d> before(n);
  for (int i = 0; i < n; ++i) before[i] = vertex_of(f.second, i);
  const Eigen::Vector3d target = before[v] + Eigen::Vector3d(0.0, 0.0, 0.05);
  s.grab(v, target);
  f = frames_on(s, f.first, 40);
  EXPECT_LT((vertex_of(f.second, v) - target).norm(), 0.01) << "the grabbed vertex follows the target";
  int moved = 0;
  for (int i = 0; i < n; ++i)
    if (i != v && (vertex_of(f.second, i) - before[i]).norm() > 0.01) ++moved;
  EXPECT_GT(moved, 20) << "the cloth around it comes along";
  EXPECT_LT(moved, n / 2) << "not the whole garment";
  s.release();
  EXPECT_TRUE(settled(f, 480)) << "settles after release: " << s.stats().dump();
  EXPECT_GT((vertex_of(f.second, v) - target).norm(), 0.02) << "released, it went back towards the body";
  EXPECT_GT(vertex_of(f.second, 0).y(), -1.0) << "still on the body";
  s.stop();
}
