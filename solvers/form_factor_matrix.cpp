#include "solvers/form_factor_matrix.h"

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <mutex>
#include <sstream>

#include "hierarchy/hierarchy.h"
#include "kernels/form_factor.h"
#include "kernels/random.h"
#include "kernels/visibility.h"
#include "util/check.h"
#include "util/progress.h"
#include "util/timer.h"

namespace hrad {

FFMatrix assemble_form_factors(const std::vector<FFElement>& elements, const Visibility* vis,
                               const FFMatrixOptions& options) {
  const int n = static_cast<int>(elements.size());
  // The dense matrix alone, before the solver's copies: past the machine's memory it would end
  // in an allocation failure (or the kernel's out-of-memory kill) after minutes of swapping.
  const double bytes = 8.0 * static_cast<double>(n) * static_cast<double>(n);
  const uint64_t physical = physical_memory_bytes();
  if (physical > 0 && bytes > static_cast<double>(physical)) {
    std::ostringstream m;
    m << "flat: " << n << " elements need a " << n << " x " << n << " form-factor matrix of "
      << bytes / 1e9 << " GB, more than this machine's " << static_cast<double>(physical) / 1e9
      << " GB: lower --flat-subdiv";
    throw InputError(m.str());
  }
  FFMatrix out;
  out.F = RowMatrix::Zero(n, n);
  struct Tally {
    long evaluations = 0, pairs = 0;
    std::vector<std::pair<int, int>> partial;
    std::vector<double> fraction;
  };
  tbb::combinable<Tally> tally;
  Progress progress("flat form-factor matrix, " + std::to_string(n) + " elements",
                    static_cast<long>(n) * (n - 1) / 2, options.progress);
  // Each task owns row i's upper part and column i's lower part: no two tasks write one cell.
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& range) {
    Tally& t = tally.local();
    for (int i = range.begin(); i != range.end(); ++i) {
      const FFElement& a = elements[i];
      for (int j = i + 1; j < n; ++j) {
        const FFElement& b = elements[j];
        if (!has_part_in_front(a.poly, b.poly) || !has_part_in_front(b.poly, a.poly)) continue;
        double v = 1;
        if (vis != nullptr) {
          // Only the parts of the two in front of each other: the kernel already excludes the
          // rest, so rays to it must not count as blocked.
          v = link_visibility(*vis, a.poly, b.poly, options.rays,
                              pair_key(options.seed, a.key, b.key));
          if (v == 0) continue;
          if (v < 1) {
            t.partial.emplace_back(i, j);
            t.fraction.push_back(v);
          }
        }
        double F = 0;
        if (options.quadrature > 0) {
          const LinkFF ff = link_form_factor(a.poly, b.poly, options.quadrature,
                                             NearTolerance{options.rel_tol, std::max(options.abs_tol, kNearFormFactorAbsTolerance),
                                                           options.max_evaluations});
          F = ff.F;
          t.evaluations += ff.evaluations;
        } else {
          const AreaFF ff = area_form_factor(a.poly, b.poly, options.rel_tol, options.abs_tol,
                                             options.max_evaluations);
          F = ff.F;
          t.evaluations += ff.evaluations;
        }
        ++t.pairs;
        const double Fij = F * v;
        out.F(i, j) = Fij;
        out.F(j, i) = Fij * a.poly.area / b.poly.area;
      }
      progress.advance(n - 1 - i);
    }
  });
  // Merge in a fixed order so the partial list does not depend on scheduling.
  std::vector<std::pair<std::pair<int, int>, double>> partial;
  tally.combine_each([&](const Tally& t) {
    out.evaluations += t.evaluations;
    out.pairs += t.pairs;
    for (size_t k = 0; k < t.partial.size(); ++k) partial.push_back({t.partial[k], t.fraction[k]});
  });
  std::sort(partial.begin(), partial.end());
  for (const auto& p : partial) {
    out.partial.push_back(p.first);
    out.partial_fraction.push_back(p.second);
  }
  return out;
}

}  // namespace hrad
