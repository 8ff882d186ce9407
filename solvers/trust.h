// Whether a solve's answer can be trusted: a solver that diverged or stopped far from its
// fixed point, a radiosity that is not a number, or an energy balance that departs from what the geometry lets escape by more than
// kUntrustedEnergyFraction of the emission (lost or created, past three standard errors of the
// check's own estimate) make an answer that is written but not served as a success: `hrad solve`
// exits with status 3, the JSON says "trusted": false with the reasons, and Python's
// hrad.solve(..., strict=True) raises.
#pragma once

#include <string>
#include <vector>

#include "solvers/solution.h"

namespace hrad {

// Past this fraction of the emission, lost or created, an answer is not trusted (the energy
// balance warns from EnergyBalanceOptions::warn_fraction, 1%, on).
constexpr double kUntrustedEnergyFraction = 0.05;
// Past this estimated relative error of B (stats.error_estimate), a solve that stopped short
// of its tolerance (at the iteration budget, stalled, out of time) is not trusted.
constexpr double kUntrustedErrorEstimate = 0.05;

// The reasons an answer cannot be trusted, one sentence each; empty when it can.
std::vector<std::string> untrusted_reasons(const Solution& solution);

}  // namespace hrad
