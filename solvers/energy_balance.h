// Energy balance as a check of the answer: how much power the geometry itself lets escape,
// set against how much a solution's form factors let escape.
//
// A closed scene lets nothing escape; an open one (the Cornell Box's front) lets out, from
// each point x, the cosine-weighted fraction e(x) of its hemisphere that reaches no surface.
// With the solution's radiosity B, the geometry lets escape sum over leaves of B A e (Monte
// Carlo: cosine-distributed rays from stratified points on each leaf's front, as many as the
// leaf's share of the power sent). A solution
// whose own escaped power (the power its links or matrix rows do not carry) departs from that
// by more than a fraction of the emission creates or loses energy: factor sums off 1 at coarse
// links, or light through cracks between faces that touch.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/random.h"
#include "scene/scene.h"
#include "solvers/solution.h"

namespace hrad {

// The check's rays by default (--balance-rays), and the departure from the geometry's balance,
// as a fraction of the emission, past which it warns.
constexpr long kBalanceRays = 1 << 16;
constexpr double kBalanceWarnFraction = 0.01;

struct EnergyBalanceOptions {
  long rays = kBalanceRays;  // in all, over the leaves by the power they send (at least min_rays
                             // a leaf)
  int min_rays = 1;
  uint64_t seed = kDefaultSeed;
  double warn_fraction = kBalanceWarnFraction;  // of the emission
};

struct EnergyBalance {
  RGB geometric = RGB::Zero();        // escaped power the geometry lets out, at the solution's B
  // Power the geometry sends onto the backs of one-sided faces (a face that is the only side of
  // its input face), which absorb it: the model loses it, whatever the method (RenderPark's
  // office3 at one side: 10.3% of the emission).
  RGB back = RGB::Zero();
  RGB standard_error = RGB::Zero();   // of `geometric` + `back`
  RGB solution = RGB::Zero();         // the solution's power.escaped
  RGB emitted = RGB::Zero();
  std::vector<RGB> face_geometric;    // per OBJ face: what it sends out or onto backs
  std::vector<RGB> face_back;         // per OBJ face: what reaches its back (one-sided faces)
  std::vector<RGB> face_solution;     // per OBJ face (empty if the method does not give it)
  long rays = 0;
  // (solution - geometric - back) / emitted, summed over the channels: positive means the
  // solution loses power the geometry keeps, negative that it creates some.
  double departure = 0;
};

// Throws nothing for a valid solution; the leaves must lie on the scene's patches.
EnergyBalance energy_balance(const Scene& scene, const Solution& solution,
                             const EnergyBalanceOptions& options = {});

// The balance as stats.energy_balance reports it (fractions of the emission).
EnergyBalanceStats energy_balance_stats(const EnergyBalance& b);

// When the departure exceeds the warning fraction by more than three standard errors, a
// warning naming the faces that gain or lose the most; else empty.
std::string energy_balance_warning(const Scene& scene, const EnergyBalance& b,
                                   const EnergyBalanceOptions& options = {});
// When more than the warning fraction of the emission reaches the backs of one-sided faces, a
// warning naming the faces that absorb the most there; else empty.
std::string back_face_warning(const Scene& scene, const EnergyBalance& b,
                              const EnergyBalanceOptions& options = {});

// Measures the balance of a solution, puts it in its stats (energy_balance, with the seconds
// it took) and adds the warning if there is one. rays 0: nothing.
void check_energy_balance(const Scene& scene, Solution& solution,
                          const EnergyBalanceOptions& options);

}  // namespace hrad
