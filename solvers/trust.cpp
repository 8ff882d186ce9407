#include "solvers/trust.h"

#include <cmath>
#include <cstdio>

namespace hrad {

namespace {

bool finite(const RGB& c) { return c.allFinite(); }

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g%%", 100 * fraction);
  return text;
}

}  // namespace

std::vector<std::string> untrusted_reasons(const Solution& s) {
  std::vector<std::string> reasons;
  const CoreStats& st = s.core_stats();
  bool all_finite = std::isfinite(st.residual);
  for (const RGB& b : s.face_B) all_finite = all_finite && finite(b);
  for (const RGB& b : s.leaves.B) all_finite = all_finite && finite(b);
  if (!all_finite) reasons.push_back("the radiosity is not finite");
  if (const auto* h = std::get_if<HierarchicalStats>(&s.stats)) {
    if (h->refinement_stopped_by == "solver_diverged" || h->stopped_by == "diverged") {
      reasons.push_back("the solver diverged (stats.warnings says where)");
    } else if (!h->converged && !(h->error_estimate <= kUntrustedErrorEstimate)) {
      reasons.push_back("the solver stopped (" + h->stopped_by + ") with B still off by " +
                        (std::isfinite(h->error_estimate) ? "an estimated " +
                                                                percent(h->error_estimate)
                                                          : std::string("an unbounded amount")) +
                        " (stats.error_estimate; more than " + percent(kUntrustedErrorEstimate) +
                        ")");
    }
  }
  if (st.energy_balance) {
    const EnergyBalanceStats& b = *st.energy_balance;
    const double beyond = std::abs(b.departure) - 3 * b.departure_standard_error;
    if (!std::isfinite(b.departure) || beyond > kUntrustedEnergyFraction) {
      reasons.push_back(std::string("the answer ") + (b.departure > 0 ? "loses " : "creates ") +
                        percent(std::abs(b.departure)) +
                        " of the emission against what the geometry lets escape (more than " +
                        percent(kUntrustedEnergyFraction) + ")");
    }
  }
  return reasons;
}

}  // namespace hrad
