// The brightness-weighted oracle of Hanrahan, Salzman and Aupperle 1991 (section 4.2): refine
// while the radiosity the link carries to the receiver, rho_r B_s F, exceeds eps (B_s relative
// to the scene's mean emitted radiosity), so refinement follows the light.
//
// F is the larger of the estimates F_rs and F_sr, as in the paper's Refine(), which tests
// both directions: F_rs alone stops refining a large receiver whose point factor to a small
// source varies across it by far more than its average (a corner of a closed box at eps 0.2
// left leaves whose factors summed to anywhere in 0.8 .. 1.7); F_sr small bounds that spread.
// A partial visible fraction counts as 1: a shadow boundary crosses the pair, and scaling the
// measure down by V would stop refining exactly there (on the Cornell Box at eps 0.02 that
// took the per-face L1 error from 2.7% to 1.8%).
#include <algorithm>

#include "hierarchy/oracle.h"

namespace hrad {

namespace {
class BFOracle final : public Oracle {
 public:
  std::string name() const override { return "bf"; }
  double default_eps() const override { return 0.015; }
  bool uses_radiosity() const override { return true; }
  bool scales_with_radiosity() const override { return true; }
  double measure(const LinkEstimate& l) const override {
    const double V = l.partial ? 1.0 : l.V;
    return l.rho_B * std::max(l.rs.F, l.sr.F) * V;
  }
};
}  // namespace

std::unique_ptr<Oracle> make_oracle_bf() { return std::make_unique<BFOracle>(); }

}  // namespace hrad
