#include <gtest/gtest.h>

#include <limits>

#include "gg/core/errors.h"
#include "gg/mesh/units.h"

namespace gg {
namespace {

TEST(Units, InfersTheUnitThatMakesAGarmentPlausible) {
  EXPECT_EQ(infer_unit_from_extent(0.72), LengthUnit::kMetre);       // T-shirt in metres
  EXPECT_EQ(infer_unit_from_extent(1.75), LengthUnit::kMetre);       // body in metres
  EXPECT_EQ(infer_unit_from_extent(72.0), LengthUnit::kCentimetre);  // DiffAvatar-style
  EXPECT_EQ(infer_unit_from_extent(175.0), LengthUnit::kCentimetre);
  EXPECT_EQ(infer_unit_from_extent(7.2), LengthUnit::kDecimetre);
  EXPECT_EQ(infer_unit_from_extent(720.0), LengthUnit::kMillimetre);
  EXPECT_EQ(infer_unit_from_extent(1750.0), LengthUnit::kMillimetre);
  EXPECT_EQ(infer_unit_from_extent(17.5), LengthUnit::kDecimetre);  // MakeHuman body in dm
  EXPECT_EQ(infer_unit_from_extent(2.0), LengthUnit::kMetre);       // the normalised frame
  EXPECT_EQ(infer_unit_from_extent(30.0), LengthUnit::kCentimetre);
  EXPECT_EQ(infer_unit_from_extent(0.3), LengthUnit::kMetre);
}

TEST(Units, ImplausibleExtentsFallBackToMetresAndSaySo) {
  bool plausible = true;
  EXPECT_EQ(infer_unit_from_extent(1e7, &plausible), LengthUnit::kMetre);
  EXPECT_FALSE(plausible);
  EXPECT_EQ(infer_unit_from_extent(std::numeric_limits<double>::quiet_NaN(), &plausible),
            LengthUnit::kMetre);
  EXPECT_FALSE(plausible);
  EXPECT_EQ(infer_unit_from_extent(0.0, &plausible), LengthUnit::kMetre);
  EXPECT_FALSE(plausible);
  infer_unit_from_extent(50.0, &plausible);
  EXPECT_TRUE(plausible);
}

TEST(Units, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(parse_unit("cm"), LengthUnit::kCentimetre);
  EXPECT_EQ(parse_unit("Metres"), LengthUnit::kMetre);
  EXPECT_EQ(parse_unit("mm"), LengthUnit::kMillimetre);
  EXPECT_EQ(parse_unit("dm"), LengthUnit::kDecimetre);
  EXPECT_FALSE(parse_unit("inch"));
  EXPECT_FALSE(parse_unit(""));
  EXPECT_DOUBLE_EQ(metres_per_unit(LengthUnit::kCentimetre), 0.01);
  EXPECT_EQ(unit_name(LengthUnit::kDecimetre), "dm");
}

TEST(Units, ChooseUnitPrefersTheGivenOne) {
  const UnitChoice given = choose_unit("mm", 0.7, "--units");
  EXPECT_EQ(given.unit, LengthUnit::kMillimetre);
  EXPECT_FALSE(given.inferred);
  const UnitChoice inferred = choose_unit("", 70.0, "--units");
  EXPECT_EQ(inferred.unit, LengthUnit::kCentimetre);
  EXPECT_TRUE(inferred.inferred);
  EXPECT_THROW(choose_unit("feet", 1.0, "--units"), InvalidInputError);
}

}  // namespace
}  // namespace gg
