#include "render/reconstruction.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "util/check.h"

namespace hrad {

Shading parse_shading(const std::string& name) {
  if (name == "flat") return Shading::flat;
  if (name == "smooth") return Shading::smooth;
  throw input_error("--shading", 0, "unknown shading '" + name + "': use flat or smooth");
}

namespace {

using Vec2 = Eigen::Vector2d;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Scene size for relative tolerances: the diagonal of the patches' bounding box.
double scene_diagonal(const Scene& scene) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const Patch& p : scene.patches) {
    for (int k = 0; k < p.poly.n; ++k) {
      lo = lo.cwiseMin(p.poly.v[k]);
      hi = hi.cwiseMax(p.poly.v[k]);
    }
  }
  return scene.patches.empty() ? 1.0 : std::max((hi - lo).norm(), 1e-300);
}

}  // namespace

Reconstruction::Reconstruction(const Scene& scene, const LeafMesh& leaves)
    : scene_(scene), leaves_(leaves) {
  // Vertices are computed in double by midpoint splits of the same endpoints, so coincident
  // corners agree to a few ulps; 1e-7 of the scene is far above that and far below any leaf.
  length_tol_ = 1e-7 * scene_diagonal(scene);
  patch_leaves_.resize(scene.patches.size());
  for (size_t l = 0; l < leaves.size(); ++l) {
    const int p = leaves.patch[l];
    HRAD_CHECK(p >= 0 && static_cast<size_t>(p) < scene.patches.size());
    HRAD_CHECK(leaves.poly[l].n == 3 || leaves.poly[l].n == 4);
    patch_leaves_[p].push_back(static_cast<int32_t>(l));
  }
  build_surfaces();
  build_vertices();
}

void Reconstruction::build_surfaces() {
  // Patches on one plane (same orientation) with one material form a surface. The plane
  // tolerance is relative to the scene's size, as the importer's planarity check is.
  const double plane_tol = 10 * length_tol_;
  struct Key {
    Vec3 normal;
    double d;
    RGB rho, E;
  };
  std::vector<Key> keys;
  patch_surface_.assign(scene_.patches.size(), -1);
  for (size_t i = 0; i < scene_.patches.size(); ++i) {
    const Patch& p = scene_.patches[i];
    const Vec3& n = p.poly.normal;
    const double d = n.dot(p.poly.centroid);
    int found = -1;
    for (size_t s = 0; s < keys.size() && found < 0; ++s) {
      const Key& k = keys[s];
      if (k.normal.dot(n) > 1 - 1e-9 && std::abs(k.d - d) < plane_tol && (k.rho == p.rho).all() &&
          (k.E == p.E).all()) {
        found = static_cast<int>(s);
      }
    }
    if (found < 0) {
      found = static_cast<int>(keys.size());
      keys.push_back({n, d, p.rho, p.E});
      Surface s;
      s.normal = n;
      s.origin = p.poly.centroid;
      // Any unit vector in the plane: the axis least aligned with n, made orthogonal.
      Vec3 a = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY();
      s.u = (a - n * n.dot(a)).normalized();
      s.w = n.cross(s.u);
      surfaces_.push_back(std::move(s));
    }
    patch_surface_[i] = found;
    for (int32_t l : patch_leaves_[i]) surfaces_[found].leaves.push_back(l);
  }
  leaf_2d_.resize(leaves_.size());
  for (Surface& s : surfaces_) {
    for (int32_t l : s.leaves) {
      const Polygon& poly = leaves_.poly[l];
      for (int k = 0; k < 4; ++k) leaf_2d_[l][k] = to2d(s, poly.v[k]);
    }
    build_grid(s);
  }
}

Vec2 Reconstruction::to2d(const Surface& s, const Vec3& x) const {
  const Vec3 d = x - s.origin;
  return Vec2(d.dot(s.u), d.dot(s.w));
}

int Reconstruction::cell_of(const Surface& s, const Vec2& p) const {
  const int i = std::clamp(static_cast<int>(std::floor((p.x() - s.min_u) / s.cell)), 0, s.nu - 1);
  const int j = std::clamp(static_cast<int>(std::floor((p.y() - s.min_v) / s.cell)), 0, s.nv - 1);
  return j * s.nu + i;
}

void Reconstruction::build_grid(Surface& s) {
  const double pad = 10 * length_tol_;
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (int32_t l : s.leaves) {
    for (int k = 0; k < leaves_.poly[l].n; ++k) {
      lo = lo.cwiseMin(leaf_2d_[l][k]);
      hi = hi.cwiseMax(leaf_2d_[l][k]);
    }
  }
  if (s.leaves.empty()) lo = hi = Vec2::Zero();
  lo -= Vec2::Constant(pad);
  hi += Vec2::Constant(pad);
  // About one cell per leaf: a quadtree's leaves then meet a few cells each on average.
  const Vec2 ext = hi - lo;
  const double n = std::max<double>(1, static_cast<double>(s.leaves.size()));
  s.cell = std::max(std::sqrt(ext.x() * ext.y() / n), std::max(ext.x(), ext.y()) / 4096);
  s.min_u = lo.x();
  s.min_v = lo.y();
  s.nu = std::max(1, static_cast<int>(std::ceil(ext.x() / s.cell)));
  s.nv = std::max(1, static_cast<int>(std::ceil(ext.y() / s.cell)));
  const size_t cells = static_cast<size_t>(s.nu) * s.nv;
  std::vector<uint32_t> count(cells + 1, 0);
  auto for_cells = [&](int32_t l, const std::function<void(size_t)>& f) {
    Vec2 a = Vec2::Constant(std::numeric_limits<double>::max()), b = -a;
    for (int k = 0; k < leaves_.poly[l].n; ++k) {
      a = a.cwiseMin(leaf_2d_[l][k]);
      b = b.cwiseMax(leaf_2d_[l][k]);
    }
    const int c0 = cell_of(s, a - Vec2::Constant(pad)), c1 = cell_of(s, b + Vec2::Constant(pad));
    for (int j = c0 / s.nu; j <= c1 / s.nu; ++j) {
      for (int i = c0 % s.nu; i <= c1 % s.nu; ++i) f(static_cast<size_t>(j) * s.nu + i);
    }
  };
  for (int32_t l : s.leaves) for_cells(l, [&](size_t c) { ++count[c + 1]; });
  for (size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  s.cell_start = count;
  s.cell_leaf.resize(count[cells]);
  for (int32_t l : s.leaves) for_cells(l, [&](size_t c) { s.cell_leaf[count[c]++] = l; });
}

double Reconstruction::outside_distance(int leaf, const Vec2& p) const {
  const int n = leaves_.poly[leaf].n;
  const auto& v = leaf_2d_[leaf];
  double out = -std::numeric_limits<double>::max();
  for (int k = 0; k < n; ++k) {
    const Vec2 e = v[(k + 1) % n] - v[k];
    // Counter-clockwise in the surface frame: the inside is to the left of every edge.
    out = std::max(out, -cross2(e, p - v[k]) / e.norm());
  }
  return out;
}

RGB Reconstruction::interpolate(int leaf, const Vec2& p) const {
  const auto& v = leaf_2d_[leaf];
  const auto& c = leaf_corner_[leaf];
  const bool has_inner = edge_start_[4 * leaf] != edge_start_[4 * leaf + 4];
  if (leaves_.poly[leaf].n == 3) {
    const double area = cross2(v[1] - v[0], v[2] - v[0]);
    double b[3] = {cross2(v[1] - p, v[2] - p) / area, cross2(v[2] - p, v[0] - p) / area,
                   cross2(v[0] - p, v[1] - p) / area};
    // Outside the triangle (ray precision) the nearest point of it is meant.
    double sum = 0;
    for (double& x : b) sum += (x = std::max(0.0, x));
    for (double& x : b) x /= sum;
    RGB B = b[0] * vertex_B_[c[0]] + b[1] * vertex_B_[c[1]] + b[2] * vertex_B_[c[2]];
    if (has_inner) {
      // Edge k runs from corner k to k+1; its offset fades out towards the opposite corner
      // by the weight (b_k + b_k+1), which vanishes there and is 1 on the edge.
      for (int k = 0; k < 3; ++k) {
        const double w = b[k] + b[(k + 1) % 3];
        if (w > 0) B += w * edge_offset(leaf, k, b[(k + 1) % 3] / w);
      }
    }
    return B;
  }
  // Invert the bilinear map p = (1-s)(1-t) v0 + s(1-t) v1 + s t v2 + (1-s) t v3 by Newton's
  // method; for a convex quad the map is one-to-one and Newton converges from the centre.
  double s = 0.5, t = 0.5;
  for (int it = 0; it < 20; ++it) {
    const Vec2 f =
        (1 - s) * (1 - t) * v[0] + s * (1 - t) * v[1] + s * t * v[2] + (1 - s) * t * v[3] - p;
    const Vec2 ds = (1 - t) * (v[1] - v[0]) + t * (v[2] - v[3]);
    const Vec2 dt = (1 - s) * (v[3] - v[0]) + s * (v[2] - v[1]);
    const double det = cross2(ds, dt);
    if (det == 0) break;
    const double step_s = cross2(f, dt) / det, step_t = cross2(ds, f) / det;
    s -= step_s;
    t -= step_t;
    if (std::abs(step_s) + std::abs(step_t) < 1e-15) break;
  }
  s = std::clamp(s, 0.0, 1.0);
  t = std::clamp(t, 0.0, 1.0);
  RGB B = (1 - s) * (1 - t) * vertex_B_[c[0]] + s * (1 - t) * vertex_B_[c[1]] +
          s * t * vertex_B_[c[2]] + (1 - s) * t * vertex_B_[c[3]];
  if (has_inner) {
    // Coons (1967) transfinite blend: each edge's offset, zero at its ends, faded linearly
    // across the quad, so that the boundary is exactly piecewise linear and the other edges
    // are untouched.
    B += (1 - t) * edge_offset(leaf, 0, s) + s * edge_offset(leaf, 1, t) +
         t * edge_offset(leaf, 2, 1 - s) + (1 - s) * edge_offset(leaf, 3, 1 - t);
  }
  return B;
}

void Reconstruction::build_vertices() {
  leaf_corner_.assign(leaves_.size(), {-1, -1, -1, -1});
  std::vector<RGB> sum_AB;
  std::vector<double> sum_A;
  std::vector<Vec2> vertex_2d;
  const double cell = 4 * length_tol_;
  struct Found {
    int32_t leaf;
    int edge;
    double u;
    int32_t vertex;
  };
  std::vector<Found> edge_points;
  for (size_t si = 0; si < surfaces_.size(); ++si) {
    const Surface& s = surfaces_[si];
    const size_t first = vertex_position_.size();
    // Coincident corners are one vertex: a hash of tolerance-sized cells, searched 3 x 3.
    std::unordered_map<uint64_t, std::vector<int32_t>> cells;
    auto key = [](int64_t i, int64_t j) {
      return (static_cast<uint64_t>(i) << 32) ^ static_cast<uint64_t>(j & 0xffffffff);
    };
    for (int32_t l : s.leaves) {
      const Polygon& poly = leaves_.poly[l];
      for (int k = 0; k < poly.n; ++k) {
        const Vec2& q = leaf_2d_[l][k];
        const int64_t i = static_cast<int64_t>(std::floor(q.x() / cell));
        const int64_t j = static_cast<int64_t>(std::floor(q.y() / cell));
        int32_t found = -1;
        for (int64_t di = -1; di <= 1 && found < 0; ++di) {
          for (int64_t dj = -1; dj <= 1 && found < 0; ++dj) {
            auto it = cells.find(key(i + di, j + dj));
            if (it == cells.end()) continue;
            for (int32_t v : it->second) {
              if ((vertex_2d[v] - q).norm() <= length_tol_) {
                found = v;
                break;
              }
            }
          }
        }
        if (found < 0) {
          found = static_cast<int32_t>(vertex_position_.size());
          vertex_position_.push_back(poly.v[k]);
          vertex_2d.push_back(q);
          vertex_surface_.push_back(static_cast<int32_t>(si));
          vertex_leaf_.push_back(l);
          sum_AB.push_back(RGB::Zero());
          sum_A.push_back(0);
          cells[key(i, j)].push_back(found);
        }
        leaf_corner_[l][k] = found;
        if (poly.area > leaves_.poly[vertex_leaf_[found]].area) vertex_leaf_[found] = l;
        sum_AB[found] += poly.area * leaves_.B[l];
        sum_A[found] += poly.area;
      }
    }
    // T-vertices: a vertex inside an edge of a leaf it is not a corner of. The longest such
    // edge wins: its value is fixed by coarser geometry, the others interpolate it too.
    struct TEdge {
      int32_t a = -1, b = -1;
      double t = 0, length = 0;
    };
    const size_t count = vertex_position_.size() - first;
    std::vector<TEdge> t_edge(count);
    for (size_t vi = 0; vi < count; ++vi) {
      const int32_t v = static_cast<int32_t>(first + vi);
      const Vec2& p = vertex_2d[v];
      const int c = cell_of(s, p);
      for (uint32_t ci = s.cell_start[c]; ci < s.cell_start[c + 1]; ++ci) {
        const int32_t l = s.cell_leaf[ci];
        const int n = leaves_.poly[l].n;
        const auto& corners = leaf_corner_[l];
        if (std::find(corners.begin(), corners.begin() + n, v) != corners.begin() + n) continue;
        for (int k = 0; k < n; ++k) {
          const int32_t a = corners[k], b = corners[(k + 1) % n];
          const Vec2 e = vertex_2d[b] - vertex_2d[a];
          const double len = e.norm();
          const double along = (p - vertex_2d[a]).dot(e) / len;
          const double off = std::abs(cross2(e, p - vertex_2d[a])) / len;
          if (off <= length_tol_ && along > length_tol_ && along < len - length_tol_) {
            edge_points.push_back({l, k, along / len, v});
            if (len > t_edge[vi].length) t_edge[vi] = {a, b, along / len, len};
          }
        }
      }
    }
    // Resolve from coarse to fine: a T-vertex's edge ends may themselves be T-vertices of a
    // still longer edge. state: 0 = open, 1 = resolving (a cycle falls back to the average).
    std::vector<char> state(count, 0);
    vertex_B_.resize(vertex_position_.size());
    std::function<RGB(int32_t)> value = [&](int32_t v) -> RGB {
      const size_t vi = v - first;
      if (state[vi] == 2) return vertex_B_[v];
      const RGB average = sum_AB[v] / sum_A[v];
      if (state[vi] == 1 || t_edge[vi].a < 0) {
        vertex_B_[v] = average;
      } else {
        state[vi] = 1;
        const TEdge& te = t_edge[vi];
        vertex_B_[v] = (1 - te.t) * value(te.a) + te.t * value(te.b);
      }
      state[vi] = 2;
      return vertex_B_[v];
    };
    for (size_t vi = 0; vi < count; ++vi) {
      value(static_cast<int32_t>(first + vi));
      if (t_edge[vi].a >= 0) ++num_t_vertices_;
    }
  }
  // Every leaf edge's inner vertices, in order along it, with their offsets from the edge's
  // linear interpolation (zero for a T-vertex resolved on this edge).
  std::sort(edge_points.begin(), edge_points.end(), [](const Found& x, const Found& y) {
    return std::tie(x.leaf, x.edge, x.u) < std::tie(y.leaf, y.edge, y.u);
  });
  edge_start_.assign(4 * leaves_.size() + 1, 0);
  for (const Found& f : edge_points) ++edge_start_[4 * f.leaf + f.edge + 1];
  for (size_t i = 0; i + 1 < edge_start_.size(); ++i) edge_start_[i + 1] += edge_start_[i];
  edge_point_.reserve(edge_points.size());
  for (const Found& f : edge_points) edge_point_.push_back({f.u, f.vertex, RGB::Zero()});
  compute_edge_offsets();
}

void Reconstruction::compute_edge_offsets() {
  for (size_t l = 0; l < leaves_.size(); ++l) {
    const int n = leaves_.poly[l].n;
    for (int k = 0; k < n; ++k) {
      const RGB& a = vertex_B_[leaf_corner_[l][k]];
      const RGB& b = vertex_B_[leaf_corner_[l][(k + 1) % n]];
      for (uint32_t i = edge_start_[4 * l + k]; i < edge_start_[4 * l + k + 1]; ++i) {
        EdgePoint& e = edge_point_[i];
        e.offset = vertex_B_[e.vertex] - ((1 - e.u) * a + e.u * b);
      }
    }
  }
}

void Reconstruction::set_vertex_B(std::vector<RGB> B) {
  HRAD_CHECK_EQ(B.size(), vertex_B_.size());
  vertex_B_ = std::move(B);
  compute_edge_offsets();
}

RGB Reconstruction::edge_offset(int leaf, int edge, double u) const {
  const uint32_t lo = edge_start_[4 * leaf + edge], hi = edge_start_[4 * leaf + edge + 1];
  if (lo == hi) return RGB::Zero();
  // Piecewise linear through (0, 0), the inner vertices, (1, 0).
  double u0 = 0;
  RGB r0 = RGB::Zero();
  for (uint32_t i = lo; i < hi; ++i) {
    const EdgePoint& e = edge_point_[i];
    if (u <= e.u) return r0 + (e.offset - r0) * ((u - u0) / (e.u - u0));
    u0 = e.u;
    r0 = e.offset;
  }
  return r0 * ((1 - u) / (1 - u0));
}

std::vector<int> Reconstruction::boundary(int leaf) const {
  std::vector<int> out;
  for (int k = 0; k < leaves_.poly[leaf].n; ++k) {
    out.push_back(leaf_corner_[leaf][k]);
    for (uint32_t i = edge_start_[4 * leaf + k]; i < edge_start_[4 * leaf + k + 1]; ++i) {
      out.push_back(edge_point_[i].vertex);
    }
  }
  return out;
}

int Reconstruction::find_leaf(int patch, const Vec3& x) const {
  HRAD_CHECK(patch >= 0 && static_cast<size_t>(patch) < scene_.patches.size());
  if (patch_leaves_[patch].empty()) return -1;
  const Surface& s = surfaces_[patch_surface_[patch]];
  const Vec2 p = to2d(s, x);
  const int c = cell_of(s, p);
  int best = -1;
  double best_out = std::numeric_limits<double>::max();
  for (uint32_t ci = s.cell_start[c]; ci < s.cell_start[c + 1]; ++ci) {
    const int32_t l = s.cell_leaf[ci];
    if (leaves_.patch[l] != patch) continue;
    const double out = outside_distance(l, p);
    if (out < best_out) {
      best_out = out;
      best = l;
    }
  }
  // Hits from single-precision rays may land a little outside the patch, past the grid's
  // cells of it: then the nearest leaf of the patch is meant.
  if (best < 0 || best_out > 10 * length_tol_) {
    for (int32_t l : patch_leaves_[patch]) {
      const double out = outside_distance(l, p);
      if (out < best_out) {
        best_out = out;
        best = l;
      }
    }
  }
  return best;
}

RGB Reconstruction::radiosity(int leaf, const Vec3& x, Shading shading) const {
  if (shading == Shading::flat) return leaves_.B[leaf];
  const Surface& s = surfaces_[patch_surface_[leaves_.patch[leaf]]];
  return interpolate(leaf, to2d(s, x));
}

}  // namespace hrad
