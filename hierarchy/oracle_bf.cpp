// The brightness-weighted oracle of Hanrahan, Salzman and Aupperle 1991 (section 4.2): refine
// while the radiosity the link carries to the receiver, rho_r B_s F, exceeds eps (B_s relative
// to the scene's mean emitted radiosity), so refinement follows the light.
//
// F is the larger of the two directions' estimates, as in the paper's Refine(), which tests
// both: F_rs alone stops refining a large receiver whose point factor to a small source
// varies across it by far more than its average (a corner of a closed box at eps 0.2 left
// leaves whose factors summed to anywhere in 0.8 .. 1.7); F_sr small bounds that spread.
// Each direction's estimate is the largest point factor over the receiver's vertices and
// centroid (FFEstimate::F_max), not the factor at the centroid alone: the transfer's bound
// over the receiver, as the refinement of Lischinski, Smits and Greenberg 1994 ("Bounds and
// error estimates for radiosity") bounds it. At the centroid, a wall element reaching from a
// box's foot into the open looks as far from the box as its middle is, and the link kept
// there hands every part of it the element's mean factor: the part at the box gets too little
// and the far part too much, which loses the energy its brighter part sends (scenes/hall.obj:
// 1.05% of the emission at the defaults with the centroid, 0.88% with the bound, for 40% more
// links; the Cornell Box at eps 0.03 with the bound has the error of eps 0.015 at the
// centroid, with 30% fewer links).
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
    return l.rho_B * std::max(l.rs.F_max, l.sr.F_max) * V;
  }
};
}  // namespace

std::unique_ptr<Oracle> make_oracle_bf() { return std::make_unique<BFOracle>(); }

}  // namespace hrad
