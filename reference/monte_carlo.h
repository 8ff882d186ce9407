// An independent estimate of B at the evaluation points by Monte Carlo path tracing over
// Embree (docs/design.md, "Experiments and references"), sharing no mesh with any radiosity
// method.
//
// B(x) = E(x) + rho(x) H(x), where H(x) = integral of L_in cos(theta) d(omega) is estimated by
// next-event estimation to the emitters (area sampling, power-proportional choice of the
// emitting patch, shadow ray) and by cosine-weighted bounces; a diffuse point sends radiance
// L = B / pi, so a bounce that hits z carries rho(z) H(z), estimated recursively, plus E(z).
// Emission reached by both strategies is combined by multiple importance sampling with the
// balance heuristic (Veach and Guibas 1995): it is counted once, as plain NEE would, but
// where an emitter meets the receiver at an edge (a furnace, a lamp on a wall) area sampling
// alone has a 1/r^2 integrand whose variance grows without bound towards the edge, and the
// balance heuristic bounds every sample by the bounce's pi L_e. Russian roulette after a few
// bounces. Surfaces are one-sided: the back of a patch neither emits nor reflects.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/random.h"
#include "kernels/visibility.h"
#include "reference/evaluation_points.h"
#include "scene/scene.h"

namespace hrad {

// Paths per evaluation point by default (`hrad reference --samples`).
constexpr int kMonteCarloSamples = 256;

struct MonteCarloOptions {
  int samples = kMonteCarloSamples;  // paths per evaluation point
  int roulette_depth = 3;  // bounces before Russian roulette starts
  int max_depth = 10000;   // a backstop; roulette ends paths long before (0.95^10000 ~ 0)
  uint64_t seed = kDefaultSeed;
};

struct MonteCarloResult {
  std::vector<RGB> B;                            // mean per point
  std::vector<RGB> standard_error;               // of the mean, per channel
  std::vector<double> standard_error_luminance;  // of the mean of the Rec. 709 luminance
  uint64_t rays = 0;
  uint64_t samples = 0;
  uint64_t escaped = 0;  // bounce rays that hit nothing (an open scene, or a leak)
  double seconds = 0;
};

// Rec. 709 luminance weights (linear RGB).
inline double luminance(const RGB& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

// Parallel over points (TBB); every random number comes from a stream keyed by the seed, the
// point's patch and index on that patch, and the sample index, so the result does not depend
// on the number of threads. The scene must have an emitter (check_solvable, which
// make_reference calls first).
MonteCarloResult monte_carlo_radiosity(const Scene& scene, const Visibility& visibility,
                                       const EvaluationPoints& points,
                                       const MonteCarloOptions& options);

}  // namespace hrad
