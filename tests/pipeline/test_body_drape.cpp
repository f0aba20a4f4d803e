// generate --body's fit and drape on a flat garment: the built-in templates lie flat (0.14 m deep),
// and fitted and draped as they are the drape fell through the body. Given a body's depth first,
// the garment stays on the body.
#include <gtest/gtest.h>

#include "gg/io/mesh_io.h"
#include "gg/pipeline/body_drape.h"
#include "gg/pipeline/template_library.h"
#include "test_temp_dir.h"

TEST(BodyDrape, AFlatGarmentIsWornWithABodysDepthAndStaysOnTheBody) {
  gg::test::TempDir dir;
  const gg::TriMesh shirt = gg::builtin_template("tshirt");  // metres, 0.14 m deep
  const double top = shirt.V.col(1).maxCoeff(), depth = shirt.V.col(2).maxCoeff() - shirt.V.col(2).minCoeff();
  ASSERT_LT(depth, 0.2);
  gg::DrapeOptions o;
  o.body = "default";
  o.frames = 12;  // half a second: a garment the body does not hold has fallen 1.2 m by then
  const nlohmann::json r = gg::fit_and_drape(shirt, dir.path(), o);
  EXPECT_NEAR(r["depth"]["garment_m"].get<double>(), depth, 1e-9);
  EXPECT_DOUBLE_EQ(r["depth"]["worn_m"].get<double>(), o.wearable_depth_m);
  const gg::TriMesh draped = gg::read_mesh(dir / "draped.obj");
  ASSERT_EQ(draped.V.rows(), shirt.V.rows());
  EXPECT_GT(draped.V.col(1).maxCoeff(), top - 0.15) << "the shoulders rest on the body (free fall: 1.2 m)";
  const double d = draped.V.col(2).maxCoeff() - draped.V.col(2).minCoeff();
  EXPECT_GT(d, 0.2) << "worn around the body, not flat";
  EXPECT_LT(r["drape"]["penetrating_fraction"].get<double>(), 0.02);
}
