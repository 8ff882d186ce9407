// hrad beside RenderPark on RenderPark's own MGF scenes (../shared/scenes/mgf, outside the
// repository: skipped where absent), at hrad's defaults, one-sided as RenderPark solves them.
// RenderPark's area-mean radiosity per channel is from ../shared/reference/peers.md (its Galerkin
// hierarchical radiosity at its defaults), printed to 5 digits.
//
// Tolerances: on cube.mgf (66 faces, walls lit by one ceiling lamp) hrad's mean is 0.2% above
// RenderPark's in every channel; 1% is what a difference in reading breaks (before RenderPark's
// Rd + Rs rule was adopted, red was 7% above). On office2 (422 faces, furniture under the lamps)
// hrad is measured 2.7%, 2.0% and 1.0% above, a difference of the two methods' discretisations
// (their equal-error study is experiments/); the bound there is 3%.
#include <gtest/gtest.h>

#include <string>

#include "kernels/conditioning.h"
#include "scene/scene.h"
#include "solvers/options.h"
#include "tests/shared_data.h"

namespace hrad {
namespace {

RGB area_mean(const Scene& scene, const Solution& s) {
  RGB sum = RGB::Zero();
  double area = 0;
  for (std::size_t f = 0; f < scene.faces.size(); ++f) {
    sum += scene.faces[f].area * s.face_B[f];
    area += scene.faces[f].area;
  }
  return sum / area;
}

void expect_renderpark_mean(const std::string& name, const RGB& renderpark, double tolerance) {
  const std::string path = testing::shared_path("scenes/mgf/" + name + ".mgf");
  HRAD_SKIP_UNLESS_PRESENT(path);
  ImportOptions import;
  import.one_sided = true;
  Scene scene = load_scene(path, import);
  conform_scene(scene);
  const Solution s = solve(scene, SolveOptions());
  ASSERT_TRUE(s.trusted());
  const RGB mean = area_mean(scene, s);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(mean[c] / renderpark[c], 1, tolerance)
        << name << " channel " << c << ": hrad " << mean[c] << ", RenderPark " << renderpark[c];
  }
}

TEST(RenderParkScenes, CubeMeanRadiosityIsRenderParksWithinOnePercent) {
  expect_renderpark_mean("cube", RGB(2.5202, 2.1959, 2.1234), 0.01);
}

TEST(RenderParkScenes, Office2MeanRadiosityIsRenderParksWithinThreePercent) {
  expect_renderpark_mean("office2", RGB(0.40448, 0.35930, 0.27786), 0.03);
}

}  // namespace
}  // namespace hrad
