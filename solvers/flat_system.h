// The flat radiosity system B = E + diag(rho) F B, one column per colour channel, and its four
// solvers. F(i, j) is the form factor from element i to element j (row i gathers at i).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <memory>
#include <optional>
#include <string>

#include "solvers/form_factor_matrix.h"
#include "util/names.h"

namespace hrad {

// The flat solvers (--solver with --method flat).
enum class FlatSolver : uint8_t { jacobi, gauss_seidel, southwell, direct };

template <>
struct Names<FlatSolver> {
  static constexpr NameTable<FlatSolver, 4> table = {{{FlatSolver::jacobi, "jacobi"},
                                                      {FlatSolver::gauss_seidel, "gauss-seidel"},
                                                      {FlatSolver::southwell, "southwell"},
                                                      {FlatSolver::direct, "direct"}}};
};

using Channels = Eigen::Matrix<double, Eigen::Dynamic, 3>;  // one row an element, RGB

struct IterationReport {
  long iterations = 0;   // sweeps (Southwell: shots / elements, rounded up)
  long shots = 0;        // Southwell only
  double residual = 0;   // max |E + rho F B - B| / max |B|, of the returned B
  bool converged = false;
};

class FlatSystem {
 public:
  FlatSystem(const RowMatrix& F, const Channels& rho, const Eigen::VectorXd& area);

  // Each solves for B (B is the initial guess for the iterative ones; E is a good one).
  IterationReport jacobi(const Channels& E, Channels& B, double tol, long max_iterations) const;
  IterationReport gauss_seidel(const Channels& E, Channels& B, double tol,
                               long max_iterations) const;
  // Southwell: shoots the element with the largest unshot power each step, from B = E (the
  // guess is not used); max_iterations counts sweeps of `elements` shots.
  IterationReport southwell(const Channels& E, Channels& B, double tol, long max_iterations) const;
  // Direct LU per channel, factorized on first use and kept: a new E costs a back-substitution.
  IterationReport direct(const Channels& E, Channels& B) const;

  IterationReport solve(FlatSolver solver, const Channels& E, Channels& B, double tol,
                        long max_iterations) const;

  double residual(const Channels& E, const Channels& B) const;
  // Irradiance H = F B: what each element gathers.
  Channels irradiance(const Channels& B) const { return F_ * B; }
  int factorizations() const;

 private:
  const RowMatrix& F_;
  Channels rho_;
  Eigen::VectorXd area_;
  mutable std::array<std::shared_ptr<Eigen::PartialPivLU<Eigen::MatrixXd>>, 3> lu_;
};

}  // namespace hrad
