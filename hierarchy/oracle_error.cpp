// The error-estimate oracle: the link's transport error rho_r B_s F_rs bounded as in the
// SPLASH-2 radiosity program (Singh et al. 1994, after Hanrahan et al. 1991),
//   error = rho_r B_s (V dF + dV F + dV dF),
// with dF the spread of the point factor over the receiver's vertices and centroid (what a
// constant element cannot represent) and dV the uncertainty of a partial visible fraction:
// 2 min(V, 1 - V), which is 1 at V = 1/2 and 0 for a pair fully visible; for a pair whose
// rays were all blocked, V = 0 with the bound on what they missed as dV.
#include <algorithm>

#include "hierarchy/oracle.h"

namespace hrad {

double transport_error_bound(const LinkEstimate& l) {
  const double dF = std::max(l.rs.F_max - l.rs.F_min, 0.0);
  const double dV = l.hidden ? l.V : l.partial ? 2 * std::min(l.V, 1 - l.V) : 0.0;
  const double V = l.hidden ? 0.0 : l.V;
  const double F = l.rs.F;
  return l.rho_B * (V * dF + dV * F + dV * dF);
}

namespace {
class ErrorOracle final : public Oracle {
 public:
  std::string name() const override { return "error"; }
  double default_eps() const override { return 0.01; }
  bool uses_radiosity() const override { return true; }
  bool scales_with_radiosity() const override { return true; }
  double measure(const LinkEstimate& l) const override { return transport_error_bound(l); }
};
}  // namespace

std::unique_ptr<Oracle> make_oracle_error() { return std::make_unique<ErrorOracle>(); }

}  // namespace hrad
