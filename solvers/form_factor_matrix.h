// The dense form-factor matrix between a set of elements: F(i, j) from element i to j, by the
// adaptive area-to-area kernel (or the hierarchy's link rule) times the visible fraction, assembled in parallel, one kernel
// call per unordered pair and the other direction by reciprocity (A_i F_ij = A_j F_ji).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "kernels/form_factor.h"
#include "kernels/random.h"
#include "kernels/visibility.h"
#include "scene/scene.h"
#include "util/progress.h"

namespace hrad {

class Visibility;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct FFElement {
  Polygon poly;
  int patch = -1;
  uint64_t key = 0;  // geometric identity, seeds its visibility rays
};

// The relative tolerance of each element-pair factor of the flat method and the flat reference
// by default (--ff-tol), and the tightest an option may ask for.
constexpr double kFormFactorTolerance = 1e-4;
constexpr double kMinFormFactorTolerance = 1e-14;

struct FFMatrixOptions {
  double rel_tol = kFormFactorTolerance;
  double abs_tol = 1e-14;      // absolute tolerance of each F (whichever of the two is looser)
  long max_evaluations = kMaxFFEvaluations;  // of each F (area_form_factor)
  // 0: every pair by the adaptive kernel to rel_tol. N > 0: the hierarchy's link rule
  // (link_form_factor): pairs far apart compared with their sizes by the fixed N x N receiver
  // rule, near ones adaptively to rel_tol, so the flat and the hierarchical method can be
  // compared at the same kernel cost.
  int quadrature = 0;
  int rays = kVisibilityRays;  // visibility rays per pair; ignored without a Visibility
  uint64_t seed = kDefaultSeed;
  ProgressCallback progress;   // the assembly's percentage, if set
};

struct FFMatrix {
  RowMatrix F;
  long evaluations = 0;        // point-to-polygon kernel calls
  long pairs = 0;              // unordered pairs that face each other (kernel calls)
  // Unordered pairs (i < j) whose visible fraction was strictly between 0 and 1.
  std::vector<std::pair<int, int>> partial;
  std::vector<double> partial_fraction;
};

// vis may be null: every pair unoccluded.
FFMatrix assemble_form_factors(const std::vector<FFElement>& elements, const Visibility* vis,
                               const FFMatrixOptions& options);

}  // namespace hrad
