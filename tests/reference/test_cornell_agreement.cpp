// The two independent references of the Cornell Box agree: the Monte Carlo estimate and a
// fine flat solution, within the Monte Carlo noise plus the flat mesh's discretisation error.
//
// The bound, in luminance L1 over the evaluation points (weights w, sums over points):
//   D     = sum w |B_mc - B_2n| / sum w |B_2n|       what is measured
//   noise = sum w sqrt(2/pi) se / sum w |B_2n|       E|X| for X ~ N(0, se^2): the MC part
//   disc  = sum w |B_n - B_2n| / sum w |B_2n|        the flat part, from meshes n and 2n
// Since E|X + e| <= E|X| + |e| for the MC noise X and the flat error e at a point, E[D] <=
// noise + sum w|e| / sum w|B_2n|. The flat error at a point (piecewise constant elements: the
// variation of B over an element, O(h), plus the element value's own error) converges at
// least at first order, so |e_2n| ~ |B_n - B_2n| / (2^p - 1) <= |B_n - B_2n| for p >= 1; disc
// bounds it. D fluctuates about its mean by at most sqrt(sum w^2 se^2) / sum w|B_2n| (each
// |X + e| has variance <= se^2), and four of those make the margin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "reference/error_metrics.h"
#include "reference/reference.h"

namespace hrad {
namespace {

struct Agreement {
  double D = 0, noise = 0, disc = 0, margin = 0;
  double bound() const { return noise + disc + margin; }
};

Agreement compare(const Reference& mc, const std::vector<RGB>& flat_n,
                  const std::vector<RGB>& flat_2n, double scale_2n = 1.0) {
  Agreement a;
  double diff = 0, noise = 0, disc = 0, norm = 0, var = 0;
  for (size_t i = 0; i < mc.points.size(); ++i) {
    const double w = mc.points.weight[i];
    const double b2n = scale_2n * luminance(flat_2n[i]);
    const double se = mc.standard_error_luminance[i];
    diff += w * std::abs(luminance(mc.B[i]) - b2n);
    noise += w * std::sqrt(2 / kPi) * se;
    disc += w * std::abs(luminance(flat_n[i]) - b2n);
    norm += w * std::abs(b2n);
    var += w * w * se * se;
  }
  a.D = diff / norm;
  a.noise = noise / norm;
  a.disc = disc / norm;
  a.margin = 4 * std::sqrt(var) / norm;
  return a;
}

TEST(CornellAgreement, MonteCarloAndFlatWithinNoisePlusDiscretisation) {
  const Scene scene = load_scene("cornell");
  ReferenceOptions o;
  o.points.total = 1024;
  o.montecarlo.samples = 1024;
  o.seed = 1;
  const Reference mc = make_montecarlo_reference(scene, o);
  o.flat_subdiv = 4;
  const Reference flat_n = make_flat_reference(scene, o);
  o.flat_subdiv = 8;
  const Reference flat_2n = make_flat_reference(scene, o);
  // The references share the evaluation points (fixed seed, same options).
  ASSERT_EQ(mc.points.position, flat_2n.points.position);

  const Agreement a = compare(mc, flat_n.B, flat_2n.B);
  std::printf(
      "cornell luminance L1: |MC - flat8| = %.4f; MC noise %.4f + flat |4 - 8| %.4f "
      "+ margin %.4f = %.4f\n",
      a.D, a.noise, a.disc, a.margin, a.bound());
  EXPECT_LT(a.D, a.bound());
  // The test has teeth only if the bound is tight: a few percent, not tens.
  EXPECT_LT(a.bound(), 0.08);
  // And it sees a flat answer 10% off: the measured difference then exceeds the same bound.
  const Agreement off = compare(mc, flat_n.B, flat_2n.B, 1.10);
  EXPECT_GT(off.D, a.bound());
}

}  // namespace
}  // namespace hrad
