// What users see at the final gather's accuracy (--view-gather): the smooth reconstruction's
// vertex values, and with "pixels" every camera sample's value, by the final gather of a solved
// hierarchy (solvers/final_gather.h) instead of from the constant leaves.
//
// Nodal averaging (render/reconstruction.h) gives a vertex the area average of the leaves
// around it: where B varies across a leaf (a shadow's edge, the darkening into a corner) the
// vertex takes the leaves' means, and the interpolation between vertices smears them. The
// final gather evaluates B at the vertex itself, one more bounce over the links of its leaf
// and the leaf's ancestors, with the point's own factors and visibility, so the interpolation
// runs between point values of B.
//
// - A vertex is one point of its surface (the coplanar patches of one material), gathered on
//   the patch of the largest leaf that has it as a corner (Reconstruction::vertex_leaf); a
//   vertex on a patch's edge is moved kGatherInset of the patch's size inside first, where B is
//   the limit from inside. T-vertices are gathered too: the larger leaf's edge then runs
//   piecewise linear through them (Reconstruction::set_vertex_B), so no crack opens.
// - Per face, face_B_gathered is the area integral of that reconstruction over the face's
//   leaves divided by their area: what the image shows, averaged, at no further ray (a 3 x 3
//   Gauss rule a leaf, exact for the bilinear interpolation of a parallelogram leaf).
//   face_B, the leaves' own average, stays beside it.
// - "pixels" gathers at the hit point of every camera sample instead of interpolating: no
//   interpolation error at all, at the cost of a gather a sample.
//
// Seeds: vertex v is PointGather's key v, camera sample k of pixel (x, y) the key
// kPixelKeyBit | ((y W + x) spp + k), so the answer does not depend on the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/reconstruction.h"
#include "solvers/final_gather.h"
#include "solvers/hierarchical.h"
#include "solvers/solution.h"
#include "util/names.h"

namespace hrad {

enum class ViewGather : uint8_t { none, vertices, pixels };

template <>
struct Names<ViewGather> {
  static constexpr NameTable<ViewGather, 3> table = {{{ViewGather::none, "none"},
                                                      {ViewGather::vertices, "vertices"},
                                                      {ViewGather::pixels, "pixels"}}};
};

// --view-gather's default in `hrad render` where the solve has a final gather (hierarchical,
// --gather-rays > 0): the image at the gather's accuracy for a fraction of the solve's cost
// (experiments/results/view_gather.md). `hrad solve` takes none unless asked, so its JSON and
// its cost stay what they were.
constexpr ViewGather kRenderViewGather = ViewGather::vertices;

// Camera samples' keys have this bit set, vertices' do not.
constexpr uint64_t kPixelKeyBit = uint64_t(1) << 63;

// The points the vertices are gathered at: vertex v on the patch of its vertex_leaf.
SurfacePoints vertex_points(const Reconstruction& reconstruction);

// B at every vertex of the reconstruction by the final gather, set as its vertex values
// (Reconstruction::set_vertex_B). Parallel over vertices.
FinalGatherStats gather_vertices(const PointGather& gather, Reconstruction& reconstruction);

// Per input face, the area average of the smooth reconstruction over its leaves (0 for a face
// without leaves).
std::vector<RGB> reconstructed_face_averages(const Reconstruction& reconstruction);

// The vertex gather into a solution: gather_vertices, face_B_gathered, and the cost into its
// stats (view_gather with `mode`, rays, seconds["view_gather"] and "total"). mode is vertices
// or pixels (whose pixels add_pixel_gather records).
void view_gather_vertices(const PointGather& gather, ViewGather mode,
                          Reconstruction& reconstruction, Solution& solution);

// The camera samples' gather (renderer.h, RenderOptions::gather) into the solution's stats.
void add_pixel_gather(const FinalGatherStats& pixels, Solution& solution);

// What a view is for: `hrad solve`'s JSON and PLY, or an image (`hrad render`, hrad.render).
// The default view gather differs (kRenderViewGather), and only an image has "pixels".
enum class ViewUse : uint8_t { solve, render };

// The view gather asked for (unset: the default) checked against the solve, by its method and
// final gather's rays (HierarchicalOptions::gather_rays): the default is none for ViewUse::solve,
// kRenderViewGather for ViewUse::render where the solve has a final gather (hierarchical,
// gather_rays > 0), else none. An explicit choice the solve cannot give (pixels outside an
// image, the flat method, gather_rays 0) is an InputError naming `option`. Cheap: callers check
// before the solve, which may be long.
ViewGather choose_view_gather(Method method, int gather_rays, ViewUse use,
                              std::optional<ViewGather> requested,
                              const std::string& option = "--view-gather");

// What users see of a solution: the smooth reconstruction, its vertex values by the final
// gather with a view gather.
struct SolutionView {
  ViewGather mode = ViewGather::none;
  std::unique_ptr<PointGather> gather;  // with a view gather: the pixels' (RenderOptions::gather)
  // With a view gather or where asked for; it refers to the solution's leaves.
  std::unique_ptr<Reconstruction> reconstruction;
  double reconstruction_seconds = 0;  // building it (not the vertex gather)
};

// The view of a solved scene: choose_view_gather against the solution's method and the kept
// solver's options (null for the flat method: solve's `keep`), the reconstruction where a view
// gather or `reconstruct` asks for it, and with a view gather its vertices gathered into the
// solution (view_gather_vertices: face_B_gathered and stats). The solver and the solution
// must outlive the view.
SolutionView view_solution(const Scene& scene, Solution& solution,
                           const HierarchicalSolver* solver, ViewUse use,
                           std::optional<ViewGather> requested, bool reconstruct,
                           const std::string& option = "--view-gather");

}  // namespace hrad
