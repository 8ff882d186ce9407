// The unoccluded form factor of a link between two surface elements (Hanrahan, Salzman and
// Aupperle 1991: the receiver average of the exact point-to-polygon factor, kernels/
// form_factor.h), and the refinement pass that computes every kept link's factor
// (Hierarchy::compute_factors, link_factors.cpp), one integral for the two directions of a pair
// by reciprocity A_r F_rs = A_s F_sr.
#pragma once

#include "kernels/form_factor.h"
#include "scene/geometry.h"

namespace hrad {

// Relative tolerance of the adaptive form factor of near pairs: in a closed scene of
// reflectance rho an error dF in the row sums moves B by rho / (1 - rho) dF, so 1e-4 in B at
// rho = 0.9 needs the factors to about 1e-5.
constexpr double kNearFormFactorTolerance = 1e-5;
// Absolute floor of that tolerance: a factor below 1e-3 needs no more than 1e-8, and pairs
// with a singular line inside the receiver (a polygon standing on another's interior) would
// otherwise take the adaptive rule to its evaluation limit.
constexpr double kNearFormFactorAbsTolerance = 1e-8;

// The tolerances of a near pair's adaptive form factor (defaults: the constants above).
struct NearTolerance {
  double rel = kNearFormFactorTolerance;
  double abs = kNearFormFactorAbsTolerance;
  long max_evaluations = kMaxFFEvaluations;  // area_form_factor's limit
};

struct LinkFF {
  double F = 0;          // unoccluded form factor from r to s
  long evaluations = 0;  // point-to-polygon evaluations it took
};

// The unoccluded link form factor F_rs: the receiver average of the exact point factor
// (kernels/form_factor.h), by the fixed quadrature x quadrature rule when s is far compared
// with the two elements' sizes, else to kNearFormFactorTolerance by the double contour integral
// (contour_form_factor), whose singularity at a shared edge or small gap is one-dimensional.
LinkFF link_form_factor(const Polygon& r, const Polygon& s, int quadrature,
                        const NearTolerance& near = {});

}  // namespace hrad
