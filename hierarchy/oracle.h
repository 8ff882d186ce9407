// Refinement oracles (Hanrahan, Salzman and Aupperle 1991, section 4): for a candidate link
// r <- s, from cheap estimates only, answer keep, split the receiver or split the source.
//
// Every oracle computes one measure of the link and compares it with eps; the split rule is
// shared (docs/design.md, "Hierarchy"): split the element that subtends the larger solid
// angle from the other, i.e. the source when the estimated F_rs exceeds F_sr, and never an
// element whose children would fall below the minimum area.
//
// A new oracle is one file defining make_oracle_NAME() plus the name in HRAD_ORACLES
// (hierarchy/oracle_registry.cpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "kernels/form_factor.h"

namespace hrad {

// The power oracle's unit of area, as a fraction of the scene's (oracle_power.cpp).
constexpr double kPowerArea = 2e-4;

enum class Refinement : uint8_t { keep, split_receiver, split_source };

// What an oracle sees of a candidate link r <- s.
struct LinkEstimate {
  FFEstimate rs;  // estimate_ff(r, s): point-to-disc factor from r to s and its spread over r
  FFEstimate sr;  // estimate_ff(s, r)
  double V = 1;   // visible fraction (from rays)
  bool partial = false;  // 0 < V < 1: a shadow boundary may cross the pair
  // Every ray was blocked; V is then not 0 but the 95% upper bound on the visible fraction
  // those rays leave (hidden_visible_bound), and partial is false.
  bool hidden = false;
  // max over channels of rho_r * B_s, B_s relative to the scene's mean emitted radiosity
  // (sum E A / sum A), so that eps is dimensionless and one default fits every scene.
  double rho_B = 0;
  // The receiver's area over the scene's (a cluster's: its surfaces').
  double receiver_area = 0;
  bool receiver_splittable = false;
  bool source_splittable = false;
};

class Oracle {
 public:
  virtual ~Oracle() = default;
  virtual std::string name() const = 0;
  virtual double default_eps() const = 0;
  // Whether the measure depends on radiosity (then multigridding re-runs it after a solve).
  virtual bool uses_radiosity() const = 0;
  // The oracle's measure of the link; refine while it exceeds eps.
  virtual double measure(const LinkEstimate& link) const = 0;
  // Whether measure(l) is l.rho_B times the measure at rho_B = 1 (its geometry's part): then a
  // link's geometric part is kept between rounds and a round re-estimates only the links whose
  // radiosity grew past it.
  virtual bool scales_with_radiosity() const { return false; }
};

// The error oracle's measure (oracle_error.cpp): rho_r B_s (V dF + dV F + dV dF), the bound on
// the transport error of the receiver's radiosity, which the power oracle weighs by area.
double transport_error_bound(const LinkEstimate& link);

struct OracleAnswer {
  Refinement action = Refinement::keep;
  double measure = 0;
};

// The shared split rule around oracle.measure().
OracleAnswer ask_oracle(const Oracle& oracle, const LinkEstimate& link, double eps);

// The registry: make_oracle throws InputError naming the known oracles for an unknown name.
std::unique_ptr<Oracle> make_oracle(const std::string& name);
std::vector<std::string> oracle_names();

}  // namespace hrad
