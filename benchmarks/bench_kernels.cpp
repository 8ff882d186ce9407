// Cost of the form-factor kernels: the point factor (one call per quadrature node), the
// adaptive area factor (one call per element pair of a flat solution), the fixed-rule
// average and the oracle's estimate.
#include <benchmark/benchmark.h>

#include "kernels/form_factor.h"
#include "scene/geometry.h"

namespace {

using hrad::Polygon;
using hrad::Vec3;

const Polygon kReceiver = hrad::make_quad(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0));
const Polygon kOpposite = hrad::make_quad(Vec3(0, 0, 2), Vec3(0, 1, 2), Vec3(1, 1, 2), Vec3(1, 0, 2));
const Polygon kOppositeTriangle = hrad::make_triangle(Vec3(0, 0, 2), Vec3(0, 1, 2), Vec3(1, 1, 2));
// Shares r's edge x = 0 and stands on it, facing +x.
const Polygon kHinged = hrad::make_quad(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 1), Vec3(0, 0, 1));
// In the plane x = 1 facing -x, crossing z = 0: a point on z = 0 looking up sees it clipped.
const Polygon kCrossing = hrad::make_quad(Vec3(1, -0.5, -0.5), Vec3(1, -0.5, 1.5), Vec3(1, 1.5, 1.5), Vec3(1, 1.5, -0.5));

void BM_PointPolygonTriangle(benchmark::State& state) {
  const Vec3 x(0.3, 0.4, 0), n(0, 0, 1);
  for (auto _ : state) benchmark::DoNotOptimize(hrad::point_polygon_ff(x, n, kOppositeTriangle));
}
BENCHMARK(BM_PointPolygonTriangle);

void BM_PointPolygonQuad(benchmark::State& state) {
  const Vec3 x(0.3, 0.4, 0), n(0, 0, 1);
  for (auto _ : state) benchmark::DoNotOptimize(hrad::point_polygon_ff(x, n, kOpposite));
}
BENCHMARK(BM_PointPolygonQuad);

void BM_PointPolygonClipped(benchmark::State& state) {
  const Vec3 x(0.3, 0.4, 0), n(0, 0, 1);
  for (auto _ : state) benchmark::DoNotOptimize(hrad::point_polygon_ff(x, n, kCrossing));
}
BENCHMARK(BM_PointPolygonClipped);

// Both area-to-area kernels on a separated and a hinged pair (evals: point factors for the
// area rule, closed-form line integrals for the contour integral).
using AreaKernel = hrad::AreaFF (*)(const hrad::Polygon&, const hrad::Polygon&, double, double,
                                    long);
void area_kernel(benchmark::State& state, AreaKernel kernel, const hrad::Polygon& s, double tol) {
  long evaluations = 0;
  for (auto _ : state) {
    const hrad::AreaFF f = kernel(kReceiver, s, tol, 1e-14, hrad::kMaxFFEvaluations);
    evaluations = f.evaluations;
    benchmark::DoNotOptimize(f.F);
  }
  state.counters["evals"] = static_cast<double>(evaluations);
}
double tolerance(const benchmark::State& state) { return state.range(0) == 6 ? 1e-6 : 1e-4; }

void BM_AreaSeparated(benchmark::State& state) {
  area_kernel(state, &hrad::area_form_factor, kOpposite, 1e-6);
}
BENCHMARK(BM_AreaSeparated);
void BM_AreaSharedEdge(benchmark::State& state) {
  area_kernel(state, &hrad::area_form_factor, kHinged, tolerance(state));
}
BENCHMARK(BM_AreaSharedEdge)->Arg(4)->Arg(6)->ArgName("tol_exp");
void BM_ContourSeparated(benchmark::State& state) {
  area_kernel(state, &hrad::contour_form_factor, kOpposite, 1e-6);
}
BENCHMARK(BM_ContourSeparated);
void BM_ContourSharedEdge(benchmark::State& state) {
  area_kernel(state, &hrad::contour_form_factor, kHinged, tolerance(state));
}
BENCHMARK(BM_ContourSharedEdge)->Arg(4)->Arg(6)->ArgName("tol_exp");

void BM_AveragePoint(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(hrad::average_point_ff(kReceiver, kOpposite, n));
}
BENCHMARK(BM_AveragePoint)->Arg(2)->Arg(4);

void BM_EstimateFF(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(hrad::estimate_ff(kReceiver, kOpposite));
}
BENCHMARK(BM_EstimateFF);

void BM_PointFFUpperBound(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(hrad::point_ff_upper_bound(kReceiver, kOpposite));
}
BENCHMARK(BM_PointFFUpperBound);

}  // namespace

BENCHMARK_MAIN();
