// The flat constant-element reference: uniform subdivision of every patch, the dense
// form-factor matrix (with reciprocity and visibility), and the system
// (I - diag(rho) F) B = E solved per channel by Jacobi, Gauss-Seidel, Southwell shooting or a
// direct LU factorization (Eigen) that is kept for new emission vectors.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/form_factor.h"
#include "kernels/random.h"
#include "kernels/visibility.h"
#include "scene/scene.h"
#include "solvers/flat_system.h"
#include "solvers/form_factor_matrix.h"
#include "solvers/solution.h"
#include "util/progress.h"

namespace hrad {

// The flat method's defaults (the options table, solvers/options.h, takes them from here).
constexpr int kFlatSubdiv = 4;              // --flat-subdiv
constexpr int kMaxFlatSubdiv = 256;         // and the flat reference's (reference/reference.h)
constexpr double kFlatTol = 1e-12;          // --tol
constexpr int kFlatMaxIterations = 100000;  // --max-iterations
constexpr FlatSolver kFlatSolver = FlatSolver::direct;

struct FlatOptions {
  int subdiv = kFlatSubdiv;  // n x n elements per patch
  FlatSolver solver = kFlatSolver;
  int rays = kVisibilityRays;  // visibility rays per element pair
  bool visibility = true;
  uint64_t seed = kDefaultSeed;
  double ff_tol = kFormFactorTolerance;  // relative tolerance of each element-pair form factor
  long ff_max_evaluations = kMaxFFEvaluations;  // each factor's limit (library only: the fuzzer)
  double ff_abs = 1e-14;            // absolute tolerance of each (library only: a floor for
                                    // studies and the fuzzer, where near pairs must stay cheap)
  int quadrature = 0;               // > 0: far pairs by the fixed rule (FFMatrixOptions)
  double tol = kFlatTol;            // relative residual that stops an iteration
  int max_iterations = kFlatMaxIterations;
  bool per_emitter = false;         // one back-substitution per emitting patch
  ProgressCallback progress;        // the assembly's percentage, if set
};

// Throws InputError naming the option for a value outside the options table's range
// (solvers/options.h, check_method_options).
void check_flat_options(const FlatOptions& options);
Solution solve_flat(const Scene& scene, const FlatOptions& options);

struct FFElement;
// The uniform mesh solve_flat uses: every patch split into subdiv x subdiv elements (quads at
// their parametric grid, triangles on their barycentric grid), in patch order.
std::vector<FFElement> flat_elements(const Scene& scene, int subdiv);

}  // namespace hrad
