// Hierarchical radiosity on the Cornell Box: refinement (links created per second, the leaves'
// shares included), the leaves' shares alone (links per second), and one gather sweep with
// push-pull (links per second), for the Jacobi and Gauss-Seidel sweeps.
#include <benchmark/benchmark.h>

#include "hierarchy/hierarchy.h"
#include "hierarchy/leaf_shares.h"
#include "scene/scene.h"
#include "solvers/hier_iterate.h"

namespace {

const hrad::Scene& cornell() {
  static const hrad::Scene scene = hrad::load_scene("cornell");
  return scene;
}

// The bf oracle at its default eps, refined with B = E and then once more with the radiosity
// of one solve, as the first multigridding round does.
hrad::RefineParams params(const hrad::Oracle& oracle, double min_area_fraction) {
  hrad::RefineParams p;
  p.oracle = &oracle;
  p.eps = oracle.default_eps();
  p.min_area = min_area_fraction * cornell().total_area();
  return p;
}

void BM_Refinement(benchmark::State& state) {
  const auto oracle = hrad::make_oracle("bf");
  const double min_area = state.range(0) * 1e-5;
  uint64_t links = 0;
  for (auto _ : state) {
    hrad::Hierarchy h(cornell(), params(*oracle, min_area));
    h.build();
    for (hrad::RGB& b : h.B) b = hrad::RGB::Constant(0.5);
    h.refine_again();
    links += h.counters().links_created;
    benchmark::DoNotOptimize(h.links().size());
  }
  state.counters["links_created/s"] =
      benchmark::Counter(static_cast<double>(links), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Refinement)->Arg(20)->Arg(5)->Unit(benchmark::kMillisecond)->UseRealTime();

// The leaves' shares of a refined hierarchy's links (hierarchy/leaf_shares.h), as every
// refinement round ends with them.
void BM_LeafShares(benchmark::State& state) {
  const auto oracle = hrad::make_oracle("bf");
  hrad::RefineParams p = params(*oracle, state.range(0) * 1e-5);
  p.leaf_shares = false;
  hrad::Hierarchy h(cornell(), p);
  h.build();
  for (hrad::RGB& b : h.B) b = hrad::RGB::Constant(0.5);
  h.refine_again();
  size_t entries = 0;
  long evaluations = 0;
  for (auto _ : state) {
    const hrad::LeafShares s = hrad::leaf_shares(h.elements(), h.links(), h.ranges());
    entries = s.receive.size() + s.send.size();
    evaluations = s.point_evaluations;
    benchmark::DoNotOptimize(entries);
  }
  state.counters["links"] = static_cast<double>(h.links().size());
  state.counters["entries"] = static_cast<double>(entries);
  state.counters["point_evaluations"] = static_cast<double>(evaluations);
  state.counters["links/s"] = benchmark::Counter(
      static_cast<double>(h.links().size()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LeafShares)->Arg(20)->Arg(5)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GatherSweep(benchmark::State& state) {
  const auto oracle = hrad::make_oracle("bf");
  hrad::Hierarchy h(cornell(), params(*oracle, state.range(0) * 1e-5));
  h.build();
  for (hrad::RGB& b : h.B) b = hrad::RGB::Constant(0.5);
  h.refine_again();
  hrad::IterationParams one;
  one.max_iterations = 1;
  one.tol = 1e-300;
  hrad::GatherState gs;
  const bool gauss_seidel = state.range(1) != 0;
  for (auto _ : state) {
    const hrad::IterationResult r = hrad::gather(h, gauss_seidel, one, gs);
    benchmark::DoNotOptimize(r.residual);
  }
  state.counters["links"] = static_cast<double>(h.links().size());
  state.counters["links/s"] = benchmark::Counter(
      static_cast<double>(h.links().size()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GatherSweep)
    ->Args({20, 0})
    ->Args({20, 1})
    ->Args({5, 0})
    ->Args({5, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
