// Iterative and direct solution of (I - diag(rho) F) B = E; see Cohen and Wallace 1993,
// "Radiosity and Realistic Image Synthesis", ch. 5 (Jacobi, Gauss-Seidel, Southwell).
#include "solvers/flat_system.h"

#include <algorithm>
#include <cmath>

#include "util/check.h"

namespace hrad {

FlatSystem::FlatSystem(const RowMatrix& F, const Channels& rho, const Eigen::VectorXd& area)
    : F_(F), rho_(rho), area_(area) {
  HRAD_CHECK_EQ(F.rows(), F.cols());
  HRAD_CHECK_EQ(F.rows(), rho.rows());
  HRAD_CHECK_EQ(F.rows(), area.size());
}

static double max_abs(const Channels& X) { return X.size() ? X.cwiseAbs().maxCoeff() : 0.0; }

double FlatSystem::residual(const Channels& E, const Channels& B) const {
  const Channels r = E + rho_.cwiseProduct(F_ * B) - B;
  const double scale = std::max(max_abs(B), 1e-300);
  return max_abs(r) / scale;
}

IterationReport FlatSystem::jacobi(const Channels& E, Channels& B, double tol,
                                   long max_iterations) const {
  IterationReport rep;
  for (rep.iterations = 0; rep.iterations < max_iterations; ++rep.iterations) {
    const Channels r = E + rho_.cwiseProduct(F_ * B) - B;
    rep.residual = max_abs(r) / std::max(max_abs(B), 1e-300);
    if (rep.residual < tol) {
      rep.converged = true;
      return rep;
    }
    B += r;
  }
  rep.residual = residual(E, B);
  rep.converged = rep.residual < tol;
  return rep;
}

IterationReport FlatSystem::gauss_seidel(const Channels& E, Channels& B, double tol,
                                         long max_iterations) const {
  IterationReport rep;
  const long n = F_.rows();
  for (rep.iterations = 0; rep.iterations < max_iterations;) {
    double change = 0;
    for (long i = 0; i < n; ++i) {
      const Eigen::RowVector3d gathered = F_.row(i) * B;  // F_ii = 0 for planar elements
      const Eigen::RowVector3d next = E.row(i) + rho_.row(i).cwiseProduct(gathered);
      change = std::max(change, (next - B.row(i)).cwiseAbs().maxCoeff());
      B.row(i) = next;
    }
    ++rep.iterations;
    // The last sweep's largest change bounds the residual of the state before it; confirm on
    // the true residual so the report is of the returned B.
    if (change / std::max(max_abs(B), 1e-300) < tol) {
      rep.residual = residual(E, B);
      if (rep.residual < tol) {
        rep.converged = true;
        return rep;
      }
    }
  }
  rep.residual = residual(E, B);
  rep.converged = rep.residual < tol;
  return rep;
}

IterationReport FlatSystem::southwell(const Channels& E, Channels& B, double tol,
                                      long max_iterations) const {
  IterationReport rep;
  const long n = F_.rows();
  // Progressive refinement (Cohen, Chen, Wallace and Greenberg 1988): with the unshot
  // radiosity dB the invariant is B = E + rho F (B - dB), so the residual is rho F dB and
  // max|dB| bounds it (row sums of F are at most 1). The initial guess is not used.
  B = E;
  Channels dB = E;
  const long max_shots = max_iterations * std::max<long>(n, 1);
  for (; rep.shots < max_shots; ++rep.shots) {
    long i = 0;
    double best = -1;
    for (long k = 0; k < n; ++k) {
      const double power = dB.row(k).cwiseAbs().sum() * area_[k];
      if (power > best) best = power, i = k;
    }
    if (max_abs(dB) / std::max(max_abs(B), 1e-300) < tol) {
      rep.converged = true;
      break;
    }
    // Shooting from i reaches j with F_ji = F_ij A_i / A_j (reciprocity): a row access.
    const Eigen::RowVector3d shot = dB.row(i);
    dB.row(i).setZero();
    const double Ai = area_[i];
    for (long j = 0; j < n; ++j) {
      const double Fij = F_(i, j);
      if (Fij == 0) continue;
      const Eigen::RowVector3d d = rho_.row(j).cwiseProduct(shot) * (Fij * Ai / area_[j]);
      B.row(j) += d;
      dB.row(j) += d;
    }
  }
  rep.iterations = n > 0 ? (rep.shots + n - 1) / n : 0;
  rep.residual = residual(E, B);
  rep.converged = rep.converged && rep.residual < tol;
  return rep;
}

int FlatSystem::factorizations() const {
  int k = 0;
  for (int c = 0; c < 3; ++c) {
    bool shared = false;
    for (int d = 0; d < c; ++d) shared = shared || (lu_[c] && lu_[c] == lu_[d]);
    if (lu_[c] && !shared) ++k;
  }
  return k;
}

IterationReport FlatSystem::direct(const Channels& E, Channels& B) const {
  const long n = F_.rows();
  for (int c = 0; c < 3; ++c) {
    if (lu_[c]) continue;
    // Channels with the same reflectances share one factorization (grey scenes: one, not three).
    for (int d = 0; d < c && !lu_[c]; ++d) {
      if (rho_.col(c) == rho_.col(d)) lu_[c] = lu_[d];
    }
    if (lu_[c]) continue;
    Eigen::MatrixXd A = -(rho_.col(c).asDiagonal() * F_);
    A.diagonal().array() += 1.0;
    lu_[c] = std::make_shared<Eigen::PartialPivLU<Eigen::MatrixXd>>(A);
  }
  B.resize(n, 3);
  for (int c = 0; c < 3; ++c) B.col(c) = lu_[c]->solve(E.col(c));
  IterationReport rep;
  rep.residual = residual(E, B);
  rep.converged = std::isfinite(rep.residual);
  return rep;
}

IterationReport FlatSystem::solve(FlatSolver solver, const Channels& E, Channels& B, double tol,
                                  long max_iterations) const {
  switch (solver) {
    case FlatSolver::jacobi:
      return jacobi(E, B, tol, max_iterations);
    case FlatSolver::gauss_seidel:
      return gauss_seidel(E, B, tol, max_iterations);
    case FlatSolver::southwell:
      return southwell(E, B, tol, max_iterations);
    case FlatSolver::direct:
      break;
  }
  return direct(E, B);
}

}  // namespace hrad
