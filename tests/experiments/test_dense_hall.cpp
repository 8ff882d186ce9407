// The dense halls (experiments/dense_hall.h): the face count the formula gives is what the
// importer loads, the text follows from the parameters, and conditioning cuts the one floor
// face along every box into a number of pieces linear in the segments, leaving out exactly the
// boxes' footprints and the ceiling under the lamps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "experiments/dense_hall.h"
#include "kernels/conditioning.h"
#include "scene/obj_import.h"
#include "scene/scene.h"
#include "util/check.h"

namespace hrad {
namespace {

Scene load(const DenseHallParams& p) {
  const std::string mtl = dense_hall_mtl();
  return import_obj(NamedText{"dense.obj", dense_hall_obj(p, "dense.mtl")},
                    [&](const std::string&, std::string*) {
                      return std::optional<NamedText>(NamedText{"dense.mtl", mtl});
                    });
}

TEST(DenseHall, FaceCountsAndTextFollowFromTheParameters) {
  EXPECT_EQ(dense_hall_k_for_faces(2000), 20);
  EXPECT_EQ(dense_hall_faces({20, 1, 1}), 2031);
  EXPECT_EQ(dense_hall_faces({141, 1, 1}), 100636);
  EXPECT_EQ(dense_hall_k_for_faces(100000), 141);
  const DenseHallParams p{12, 7, 1};
  EXPECT_EQ(dense_hall_obj(p, "a.mtl"), dense_hall_obj(p, "a.mtl"));
  EXPECT_NE(dense_hall_obj(p, "a.mtl"), dense_hall_obj({12, 8, 1}, "a.mtl"));
  EXPECT_EQ(static_cast<long>(load(p).faces.size()), dense_hall_faces(p));
  EXPECT_THROW(dense_hall_obj({0, 1, 1}, "a.mtl"), InputError);
  EXPECT_THROW(dense_hall_obj({4, 1, 1.5}, "a.mtl"), InputError);
}

// A random autopartition of n disjoint segments has O(n log n) pieces expected (Paterson and
// Yao 1990); on these floors it makes about 3 a segment (3.0 at k = 45, 3.1 at k = 141). Cut
// in the order of the cutting patches the jittered k = 45 floor made 12 a segment, and the
// k = 141 one 27 (2.3 million pieces): the bound of 4 fails there.
TEST(DenseHall, ConditioningMakesPiecesLinearInTheSegments) {
  for (const long k : {20L, 45L}) {
    Scene scene = load({k, 1, 1});
    const ConformReport& r = conform_scene(scene);
    const double pieces = static_cast<double>(r.patches_after + r.pieces_dropped);
    // Left out: the footprints (side floor(sqrt(0.6) cell) mm) and the ceiling under each lamp
    // (floor(0.25 lamp cell) mm), to the rounding of the pieces' areas.
    const long cell = 100000 / k, side = static_cast<long>(std::sqrt(0.6) * cell);
    const long l = std::max(1L, k / 4), lamp = static_cast<long>(0.25 * (100000 / l));
    // Every box outline on the floor and every lamp's on the ceiling (boxes pushed to touch
    // add contacts between their sides).
    EXPECT_GE(r.segments, static_cast<size_t>(4 * (k * k + l * l))) << k;
    EXPECT_LT(pieces / static_cast<double>(r.segments), 4.0) << k;
    const double expected = 1e-6 * (double(k * k) * double(side * side) + double(l * l) * double(lamp * lamp));
    EXPECT_NEAR(r.area_dropped, expected, 1e-9 * r.area_before) << k;
    EXPECT_EQ(r.slivers_dropped, 0u) << k;
  }
}

}  // namespace
}  // namespace hrad
