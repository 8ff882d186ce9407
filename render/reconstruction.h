// Reconstruction of a continuous radiosity function from the constant leaves of a solution.
//
// Vertex radiosity is the area-weighted average of the leaves that have the vertex as a
// corner, over the leaves of its *surface*: the coplanar patches of one material (Cohen and
// Wallace 1993, "Radiosity and Realistic Image Synthesis", section 9.2.2, nodal averaging).
// Surfaces are kept apart where the material changes (a light set into a ceiling keeps its
// sharp edge) and where the plane changes (a wall meeting the floor).
//
// A T-vertex is a corner of one leaf that lies inside an edge of a larger leaf. It takes the
// larger leaf's interpolated value there (linear along that edge), so the small leaves and
// the large one interpolate the same linear function along the shared edge: no crack, no
// jump. Inside a leaf the interpolation is linear (triangles) or bilinear (quads).
//
// Neighbouring patches subdivided independently can meet along edges that overlap without
// nesting (a corner of each lies inside an edge of the other), where no choice of vertex
// values makes both sides linear. There a leaf's boundary is piecewise linear through every
// vertex on it, and the interior blends the offsets from the edges' linear interpolation in
// (Coons 1967, transfinite interpolation; the barycentric analogue in triangles): both sides
// then see the same breakpoints and values, so the surface stays continuous. Where edges nest
// (a quadtree, uniform splits) the offsets are zero and this is plain (bi)linear.
//
// The same structure answers "which leaf of patch p holds the point x" for the renderer: a
// uniform grid over each surface's plane, holding the leaves whose bounding boxes meet a cell.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "solvers/solution.h"

namespace hrad {

enum class Shading { flat, smooth };

// "flat" or "smooth"; anything else is an InputError naming the option.
Shading parse_shading(const std::string& name);

class Reconstruction {
 public:
  // Keeps references to scene and leaves: both must outlive the reconstruction.
  Reconstruction(const Scene& scene, const LeafMesh& leaves);

  // The leaf of `patch` that holds x (a point on or very near the patch's plane), or -1 if
  // the patch has no leaves. A point just outside every leaf (ray precision) gets the
  // nearest one.
  int find_leaf(int patch, const Vec3& x) const;

  // B at x in `leaf`: the leaf's own value (flat) or the interpolation of its vertex values
  // (smooth). x is projected onto the leaf's plane and clamped into the leaf.
  RGB radiosity(int leaf, const Vec3& x, Shading shading) const;

  // The shared vertices: position, reconstructed B, and the surface (index) they belong to.
  size_t num_vertices() const { return vertex_position_.size(); }
  const Vec3& vertex_position(int v) const { return vertex_position_[v]; }
  const RGB& vertex_B(int v) const { return vertex_B_[v]; }
  int vertex_surface(int v) const { return vertex_surface_[v]; }
  // Vertex index of corner k (k < leaf polygon's n) of a leaf.
  int corner(int leaf, int k) const { return leaf_corner_[leaf][k]; }
  // The largest leaf that has vertex v as a corner (the first such in leaf order among equals):
  // the patch a point value at v is taken on (render/view_gather.h).
  int vertex_leaf(int v) const { return vertex_leaf_[v]; }
  // Replaces every vertex's value (one per vertex, e.g. gathered at the vertex positions), T-
  // vertices included: a leaf's boundary then runs piecewise linear through every vertex on
  // it (the edge offsets are computed again), so the surface stays continuous.
  void set_vertex_B(std::vector<RGB> B);

  size_t num_surfaces() const { return surfaces_.size(); }
  int surface_of_patch(int patch) const { return patch_surface_[patch]; }
  const Vec3& surface_normal(int surface) const { return surfaces_[surface].normal; }
  // The leaf's boundary vertices, counter-clockwise: its corners and the vertices of other
  // leaves that lie inside its edges.
  std::vector<int> boundary(int leaf) const;
  // Vertices that lie inside an edge of a larger leaf (counted for reports and tests).
  size_t num_t_vertices() const { return num_t_vertices_; }

  const LeafMesh& leaves() const { return leaves_; }
  const Scene& scene() const { return scene_; }

 private:
  struct Surface {
    Vec3 normal, origin, u, w;  // plane frame: 2D coordinates are (x-origin).(u, w)
    double min_u = 0, min_v = 0, cell = 1;
    int nu = 1, nv = 1;
    std::vector<uint32_t> cell_start;  // CSR: leaves of cell c are cell_leaf[cell_start[c]..]
    std::vector<int32_t> cell_leaf;
    std::vector<int32_t> leaves;
  };
  Eigen::Vector2d to2d(const Surface& s, const Vec3& x) const;
  int cell_of(const Surface& s, const Eigen::Vector2d& p) const;
  // Signed distance outside the leaf (<= 0 inside), in the surface's 2D frame.
  double outside_distance(int leaf, const Eigen::Vector2d& p) const;
  // Smooth B of the leaf at p (clamped into the leaf).
  RGB interpolate(int leaf, const Eigen::Vector2d& p) const;
  // Offset of the boundary data from the edge's linear interpolation, at fraction u along
  // edge k (from corner k to k+1) of the leaf.
  RGB edge_offset(int leaf, int edge, double u) const;
  void build_surfaces();
  void build_grid(Surface& s);
  void build_vertices();
  void compute_edge_offsets();

  const Scene& scene_;
  const LeafMesh& leaves_;
  double length_tol_ = 0;  // geometric tolerance: a fraction of the scene's size
  std::vector<Surface> surfaces_;
  std::vector<int32_t> patch_surface_;
  std::vector<std::vector<int32_t>> patch_leaves_;
  std::vector<std::array<Eigen::Vector2d, 4>> leaf_2d_;
  std::vector<std::array<int32_t, 4>> leaf_corner_;
  std::vector<Vec3> vertex_position_;
  std::vector<RGB> vertex_B_;
  std::vector<int32_t> vertex_surface_;
  std::vector<int32_t> vertex_leaf_;
  struct EdgePoint {
    double u;  // fraction along the edge
    int32_t vertex;
    RGB offset;  // vertex B minus the edge's linear interpolation there
  };
  std::vector<uint32_t> edge_start_;  // CSR over (leaf, edge): edge_point_[start[4l+k]..]
  std::vector<EdgePoint> edge_point_;
  size_t num_t_vertices_ = 0;
};

}  // namespace hrad
