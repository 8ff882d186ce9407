// The Cornell Box imported two-sided (every face two patches back to back, as an OBJ export of
// arbitrary orientation is read with --two-sided): the Monte Carlo reference, a flat solve and the
// hierarchical solve must agree on the fronts. Every two-sided error figure rests on the path
// tracer's handling of a surface's two sides; a third method holds it to the other two.
// Measured when written (area-mean luminance of the non-emitting fronts): Monte Carlo 0.24137
// (1,024 paths a point), flat 8 x 8 0.24188, hierarchical 0.24126; one-sided 0.24897 (Monte
// Carlo), 0.24918 (flat), 0.24836 (hierarchical): the two-sided fronts are 3% darker in all
// three. (The issue that asked for this test had the reference's fronts 7% below the one-sided
// answer; measured by this mean they are 3.1% below, with the other two methods.)
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "reference/reference.h"
#include "kernels/conditioning.h"
#include "scene/scene.h"
#include "solvers/options.h"

namespace hrad {
namespace {

double luminance(const RGB& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

bool counted(const Scene& scene, const Face& f) {
  return f.side == 0 && !(scene.materials[static_cast<size_t>(f.material)].Ke.maxCoeff() > 0);
}

// The area mean of the luminance over the fronts that do not emit, by face.
double front_mean(const Scene& scene, const Solution& s) {
  double sum = 0, area = 0;
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    if (!counted(scene, scene.faces[f])) continue;
    sum += scene.faces[f].area * luminance(s.face_B[f]);
    area += scene.faces[f].area;
  }
  return sum / area;
}

TEST(TwoSidedSlow, CornellBoxFrontsAgreeInMonteCarloFlatAndHierarchical) {
  ImportOptions io;
  io.two_sided = true;
  Scene scene = load_scene(std::string(HRAD_SOURCE_DIR) + "/scenes/cornell_box.obj", io);
  conform_scene(scene);
  ReferenceOptions ro;
  ro.points.total = 2048;
  ro.montecarlo.samples = 512;
  const Reference mc = make_montecarlo_reference(scene, ro);
  // The same mean over the reference's points (each weighed by its share of its patch's area)
  // and its standard error from the points' own.
  double sum = 0, weight = 0, variance = 0;
  for (size_t k = 0; k < mc.points.size(); ++k) {
    const Patch& p = scene.patches[static_cast<size_t>(mc.points.patch[k])];
    if (!counted(scene, scene.faces[static_cast<size_t>(p.face)])) continue;
    const double w = mc.points.weight[k];
    sum += w * luminance(mc.B[k]);
    weight += w;
    variance += w * w * mc.standard_error_luminance[k] * mc.standard_error_luminance[k];
  }
  const double mc_mean = sum / weight, mc_error = std::sqrt(variance) / weight;

  SolveOptions flat;
  flat.method = Method::flat;
  set_option(flat, "--flat-subdiv", int64_t{8});
  const double flat_mean = front_mean(scene, solve(scene, flat));
  const double hier_mean = front_mean(scene, solve(scene, SolveOptions{}));
  // Three standard errors of the Monte Carlo mean (a 0.3% chance of a false failure for a
  // normal estimate) plus the methods' own discretisation: flat 8 x 8 and the hierarchy at its
  // defaults are within 0.3% of each other here and of a 1,024-path reference one-sided (the
  // constant elements' error on the area mean); 1% covers both.
  EXPECT_NEAR(hier_mean / mc_mean, 1, 3 * mc_error / mc_mean + 0.01)
      << "hierarchical " << hier_mean << ", Monte Carlo " << mc_mean << " +- " << mc_error;
  EXPECT_NEAR(flat_mean / mc_mean, 1, 3 * mc_error / mc_mean + 0.01)
      << "flat " << flat_mean << ", Monte Carlo " << mc_mean << " +- " << mc_error;
  EXPECT_NEAR(hier_mean / flat_mean, 1, 0.01) << hier_mean << " vs " << flat_mean;
}

}  // namespace
}  // namespace hrad
