#include "solvers/hier_diagnose.h"

#include <sstream>

#include "hierarchy/numerical_guard.h"

namespace hrad {

std::string describe_growth(const Hierarchy& h, const std::vector<RGB>& B) {
  const Elements& el = h.elements();
  const Links& links = h.links();
  const PatchRanges& ranges = h.ranges();
  const Scene& scene = h.scene();
  const size_t n = el.size();
  constexpr uint32_t kNone = 0xffffffffu;
  // Factor sums and the largest link, per element, then along each root-to-leaf path.
  std::vector<double> sum(n, 0.0);
  std::vector<uint32_t> largest(n, kNone);
  for (size_t i = 0; i < links.size(); ++i) {
    const uint32_t r = links.receiver[i];
    sum[r] += links.F[i];
    if (largest[r] == kNone || links.F[i] > links.F[largest[r]]) largest[r] = static_cast<uint32_t>(i);
  }
  // Through the clusters by area (exact for isotropic clusters, the mean for oriented ones).
  for (uint32_t c = 0; c < el.num_clusters(); ++c) {
    if (el.parent[c] != kNone) sum[c] += sum[el.parent[c]];
  }
  for (uint32_t p = 0; p < ranges.patches(); ++p) {
    const uint32_t root = ranges.root(p);
    if (el.parent[root] != kNone) sum[root] += sum[el.parent[root]];
    for (uint32_t e = root + 1; e < ranges.end(p); ++e) {
      const uint32_t up = el.parent[e];
      sum[e] += sum[up];
      if (largest[e] == kNone || (largest[up] != kNone && links.F[largest[up]] > links.F[largest[e]]))
        largest[e] = largest[up];
    }
  }
  uint32_t worst = kNone, brightest = kNone;
  double worst_gain = -1, brightest_B = -1;
  for (uint32_t e = 0; e < n; ++e) {
    if (!el.is_leaf(e)) continue;
    const double gain = scene.patches[el.patch[e]].rho.maxCoeff() * sum[e];
    if (gain > worst_gain) worst_gain = gain, worst = e;
    if (B[e].maxCoeff() > brightest_B) brightest_B = B[e].maxCoeff(), brightest = e;
  }
  if (worst == kNone) return "no leaves";
  const auto line_of = [&](uint32_t e) {
    return el.is_cluster(e) ? 0 : scene.faces[scene.patches[el.patch[e]].face].line;
  };
  std::ostringstream m;
  m.precision(4);
  const uint32_t e = worst_gain > 1 ? worst : brightest;
  if (worst_gain > 1) {
    m << "the growth starts at leaf " << describe_element(el, e) << " (OBJ face at line "
      << line_of(e) << "): rho times its factor sum is " << worst_gain << " > 1 (factor sum "
      << sum[e] << ")";
  } else {
    m << "every leaf has rho times its factor sum at most " << worst_gain
      << " < 1 (a convergent system); the largest radiosity, " << brightest_B << ", is at leaf "
      << describe_element(el, e) << " (OBJ face at line " << line_of(e) << ")";
  }
  if (largest[e] != kNone) {
    const uint32_t i = largest[e];
    m << "; its largest link is from source " << describe_element(el, links.source[i])
      << " (OBJ face at line " << line_of(links.source[i]) << ") at "
      << describe_element(el, links.receiver[i]) << ", F = " << links.F[i]
      << ", visible fraction " << links.V[i];
  }
  return m.str();
}

}  // namespace hrad
