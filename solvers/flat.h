// The flat constant-element reference: uniform subdivision of every patch, the dense
// form-factor matrix (with reciprocity and visibility), and the system
// (I - diag(rho) F) B = E solved per channel by Jacobi, Gauss-Seidel, Southwell shooting or a
// direct LU factorization (Eigen) that is kept for new emission vectors.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/form_factor.h"
#include "scene/scene.h"
#include "solvers/solution.h"
#include "util/progress.h"

namespace hrad {

struct FlatOptions {
  int subdiv = 4;                   // n x n elements per patch
  std::string solver = "direct";    // jacobi, gauss-seidel, southwell, direct
  int rays = 16;                    // visibility rays per element pair
  bool visibility = true;
  uint64_t seed = 1;
  double ff_tol = 1e-4;             // relative tolerance of each element-pair form factor
  long ff_max_evaluations = kMaxFFEvaluations;  // each factor's limit (library only: the fuzzer)
  double ff_abs = 1e-14;            // absolute tolerance of each (library only: a floor for
                                    // studies and the fuzzer, where near pairs must stay cheap)
  int quadrature = 0;               // > 0: far pairs by the fixed rule (FFMatrixOptions)
  double tol = 1e-12;               // relative residual that stops an iteration
  int max_iterations = 100000;
  bool per_emitter = false;         // one back-substitution per emitting patch
  ProgressCallback progress;        // the assembly's percentage, if set
};

// Throws InputError naming the option for a value outside its range.
void check_flat_options(const FlatOptions& options);
Solution solve_flat(const Scene& scene, const FlatOptions& options);

struct FFElement;
// The uniform mesh solve_flat uses: every patch split into subdiv x subdiv elements (quads at
// their parametric grid, triangles on their barycentric grid), in patch order.
std::vector<FFElement> flat_elements(const Scene& scene, int subdiv);

}  // namespace hrad
