// The power oracle: the error oracle's bound on a link's transport error (oracle_error.cpp)
// weighed by the receiver's area, so that refinement stops where the power a link carries wrong
// is small, not where the radiosity error at a point is. rho_r B_s (V dF + dV F + dV dF) is the
// error of the receiver's radiosity; times A_r it is the error of the receiver's power, and its
// sum over the receivers bounds the solution's L1 error (the norm the error figures use). The
// criterion of Galerkin hierarchical radiosity in the power norm (Bekaert 1999, Ph.D. thesis,
// Katholieke Universiteit Leuven, section on link error estimation), here with the
// radiosity oracles' unit: A_r is taken relative to kPowerArea of the scene's area, so that an
// element of that size is judged as the error oracle judges it, a larger one more strictly and a
// smaller one less.
//
// A small bright emitter makes every receiver in its view exceed a radiosity criterion at
// any size: the brightness-weighted oracles refine all of them down to the minimum area, where
// the light's gradient needs small elements near the lamp and none across a far wall.
#include "hierarchy/oracle.h"

namespace hrad {

namespace {
class PowerOracle final : public Oracle {
 public:
  std::string name() const override { return "power"; }
  double default_eps() const override { return 0.01; }
  bool uses_radiosity() const override { return true; }
  bool scales_with_radiosity() const override { return true; }
  double measure(const LinkEstimate& l) const override {
    return transport_error_bound(l) * l.receiver_area / kPowerArea;
  }
};
}  // namespace

std::unique_ptr<Oracle> make_oracle_power() { return std::make_unique<PowerOracle>(); }

}  // namespace hrad
