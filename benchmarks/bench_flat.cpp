// Flat reference: form-factor matrix assembly (element pairs per second, i.e. elements^2 per
// second counting both directions) and the four solvers on the assembled Cornell Box.
#include <benchmark/benchmark.h>

#include "kernels/visibility.h"
#include "solvers/flat.h"
#include "solvers/flat_system.h"
#include "solvers/form_factor_matrix.h"

namespace hrad {
namespace {

const Scene& cornell() {
  static const Scene scene = load_scene("cornell");
  return scene;
}

void BM_FlatAssembly(benchmark::State& state) {
  const int subdiv = int(state.range(0));
  const bool visibility = state.range(1) != 0;
  const auto elements = flat_elements(cornell(), subdiv);
  Visibility vis(cornell());
  FFMatrixOptions o;
  long pairs = 0;
  for (auto _ : state) {
    const FFMatrix M = assemble_form_factors(elements, visibility ? &vis : nullptr, o);
    pairs = M.pairs;
    benchmark::DoNotOptimize(M.F.data());
  }
  const double n = double(elements.size());
  state.counters["elements"] = n;
  state.counters["facing_pairs"] = double(pairs);
  state.counters["elements2_per_s"] =
      benchmark::Counter(n * n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_FlatAssembly)
    ->Args({4, 0})
    ->Args({4, 1})
    ->Args({8, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_FlatSolve(benchmark::State& state, hrad::FlatSolver solver) {
  const auto elements = flat_elements(cornell(), 8);
  Visibility vis(cornell());
  const FFMatrix M = assemble_form_factors(elements, &vis, FFMatrixOptions{});
  const long n = long(elements.size());
  Channels rho(n, 3), E(n, 3);
  Eigen::VectorXd area(n);
  for (long i = 0; i < n; ++i) {
    const Patch& p = cornell().patches[elements[i].patch];
    rho.row(i) = p.rho.matrix().transpose();
    E.row(i) = p.E.matrix().transpose();
    area[i] = elements[i].poly.area;
  }
  for (auto _ : state) {
    const FlatSystem system(M.F, rho, area);  // a fresh one: the LU is not reused across runs
    Channels B = E;
    const IterationReport r = system.solve(solver, E, B, 1e-10, 100000);
    state.counters["iterations"] = double(r.iterations);
    benchmark::DoNotOptimize(B.data());
  }
  state.counters["elements"] = double(n);
}
BENCHMARK_CAPTURE(BM_FlatSolve, jacobi, hrad::FlatSolver::jacobi)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FlatSolve, gauss_seidel, hrad::FlatSolver::gauss_seidel)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FlatSolve, southwell, hrad::FlatSolver::southwell)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FlatSolve, direct, hrad::FlatSolver::direct)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hrad

BENCHMARK_MAIN();
