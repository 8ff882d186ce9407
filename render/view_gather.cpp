#include "render/view_gather.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <string>

#include "kernels/form_factor.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {

SurfacePoints vertex_points(const Reconstruction& rec) {
  SurfacePoints points;
  points.patch.reserve(rec.num_vertices());
  points.position.reserve(rec.num_vertices());
  for (size_t v = 0; v < rec.num_vertices(); ++v) {
    points.patch.push_back(rec.leaves().patch[rec.vertex_leaf(static_cast<int>(v))]);
    points.position.push_back(rec.vertex_position(static_cast<int>(v)));
  }
  return points;
}

FinalGatherStats gather_vertices(const PointGather& gather, Reconstruction& rec) {
  const Stopwatch time;
  const SurfacePoints points = vertex_points(rec);
  const uint64_t rays_before = gather.hierarchy().visibility().rays();
  std::vector<RGB> B(points.size(), RGB::Zero());
  std::vector<GatherCounts> count(points.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 16),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t v = range.begin(); v != range.end(); ++v) {
                        B[v] = gather.at(v, static_cast<uint32_t>(points.patch[v]),
                                         points.position[v], count[v]);
                      }
                    });
  rec.set_vertex_B(std::move(B));
  FinalGatherStats stats;
  stats.points = points.size();
  for (const GatherCounts& c : count) {
    stats.surface_links += c.surface;
    stats.cluster_links += c.cluster;
    stats.sources_opened += c.opened;
  }
  stats.rays = gather.hierarchy().visibility().rays() - rays_before;
  stats.seconds = time.seconds();
  return stats;
}

std::vector<RGB> reconstructed_face_averages(const Reconstruction& rec) {
  const Scene& scene = rec.scene();
  const LeafMesh& leaves = rec.leaves();
  const GaussRule& g = gauss_legendre(3);
  const std::vector<double>& node = g.node;
  const std::vector<double>& weight = g.weight;
  std::vector<RGB> leaf_integral(leaves.size(), RGB::Zero());
  std::vector<double> leaf_area(leaves.size(), 0.0);
  tbb::parallel_for(size_t(0), leaves.size(), [&](size_t l) {
    const Polygon& p = leaves.poly[l];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const double s = node[i], t = node[j];
        Vec3 x;
        double J;
        if (p.n == 4) {
          x = p.point(s, t);
          const Vec3 ds = (1 - t) * (p.v[1] - p.v[0]) + t * (p.v[2] - p.v[3]);
          const Vec3 dt = (1 - s) * (p.v[3] - p.v[0]) + s * (p.v[2] - p.v[1]);
          J = ds.cross(dt).norm();
        } else {
          // The square collapsed onto the triangle at v0 (Duffy): dA = 2 A s ds dt.
          x = p.v[0] + s * (p.v[1] - p.v[0]) + s * t * (p.v[2] - p.v[1]);
          J = 2 * p.area * s;
        }
        const double w = weight[i] * weight[j] * J;
        leaf_integral[l] += w * rec.radiosity(static_cast<int>(l), x, Shading::smooth);
        leaf_area[l] += w;
      }
    }
  });
  std::vector<RGB> sum(scene.faces.size(), RGB::Zero());
  std::vector<double> area(scene.faces.size(), 0.0);
  for (size_t l = 0; l < leaves.size(); ++l) {
    const int f = scene.patches[leaves.patch[l]].face;
    sum[f] += leaf_integral[l];
    area[f] += leaf_area[l];
  }
  for (size_t f = 0; f < sum.size(); ++f) {
    if (area[f] > 0) sum[f] /= area[f];
  }
  return sum;
}

namespace {

void add_cost(const FinalGatherStats& g, HierarchicalStats& st) {
  st.rays += g.rays;
  st.seconds["view_gather"] += g.seconds;
  st.seconds["total"] += g.seconds;
}

}  // namespace

void view_gather_vertices(const PointGather& gather, ViewGather mode, Reconstruction& rec,
                          Solution& solution) {
  HRAD_CHECK(mode != ViewGather::none);
  HRAD_CHECK(&rec.leaves() == &solution.leaves);
  HierarchicalStats& st = std::get<HierarchicalStats>(solution.stats);
  ViewGatherStats view;
  view.mode = name_of(mode);
  view.vertices = gather_vertices(gather, rec);
  const Stopwatch time;
  solution.face_B_gathered = reconstructed_face_averages(rec);
  // The faces' integration is part of what the vertex gather costs.
  view.vertices.seconds += time.seconds();
  add_cost(view.vertices, st);
  st.view_gather = view;
}

void add_pixel_gather(const FinalGatherStats& pixels, Solution& solution) {
  HierarchicalStats& st = std::get<HierarchicalStats>(solution.stats);
  HRAD_CHECK(st.view_gather.has_value());
  st.view_gather->pixels = pixels;
  add_cost(pixels, st);
}

ViewGather choose_view_gather(Method method, int gather_rays, ViewUse use,
                              std::optional<ViewGather> requested, const std::string& option) {
  const bool has_gather = method == Method::hierarchical && gather_rays > 0;
  if (!requested) {
    return use == ViewUse::render && has_gather ? kRenderViewGather : ViewGather::none;
  }
  const ViewGather v = *requested;
  const std::string name = name_of(v);
  if (v == ViewGather::none) return v;
  if (v == ViewGather::pixels && use != ViewUse::render) {
    throw input_error(option, 0,
                      "pixels gathers at the camera's samples, which only hrad render has: use "
                      "vertices or none");
  }
  if (method != Method::hierarchical) {
    throw input_error(option, 0,
                      std::string("the ") + name_of(method) +
                          " method has no final gather to take '" + name +
                          "' from: use --method hierarchical, or --view-gather none");
  }
  if (gather_rays == 0) {
    throw input_error(option, 0,
                      "'" + name +
                          "' needs the final gather, which --gather-rays 0 turns off: give "
                          "--gather-rays N > 0, or --view-gather none");
  }
  return v;
}

SolutionView view_solution(const Scene& scene, Solution& solution,
                           const HierarchicalSolver* solver, ViewUse use,
                           std::optional<ViewGather> requested, bool reconstruct,
                           const std::string& option) {
  HRAD_CHECK(solution.method != Method::hierarchical || solver != nullptr);
  SolutionView view;
  view.mode = choose_view_gather(solution.method, solver ? solver->options().gather_rays : 0,
                                 use, requested, option);
  if (view.mode != ViewGather::none || reconstruct) {
    const Stopwatch watch;
    view.reconstruction = std::make_unique<Reconstruction>(scene, solution.leaves);
    view.reconstruction_seconds = watch.seconds();
  }
  if (view.mode != ViewGather::none) {
    view.gather = solver->point_gather();
    HRAD_CHECK(view.gather != nullptr);  // choose_view_gather: gather_rays > 0
    view_gather_vertices(*view.gather, view.mode, *view.reconstruction, solution);
  }
  return view;
}

}  // namespace hrad
