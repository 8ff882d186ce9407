// What every method returns: per-face radiosity, the power balance, the leaves it ended on
// (for rendering and error metrics) and what it cost.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "solvers/stats.h"
#include "util/names.h"

namespace hrad {

// The two methods (--method): the flat constant-element reference (solvers/flat.h) and the
// hierarchical method (solvers/hierarchical.h).
enum class Method : uint8_t { flat, hierarchical };

template <>
struct Names<Method> {
  static constexpr NameTable<Method, 2> table = {
      {{Method::flat, "flat"}, {Method::hierarchical, "hierarchical"}}};
};

// The leaves of a solution: constant-radiosity polygons tiling every patch.
struct LeafMesh {
  std::vector<Polygon> poly;
  std::vector<RGB> B;           // radiosity of the leaf
  std::vector<int32_t> patch;   // patch the leaf lies on
  std::vector<int32_t> level;   // quadtree level (0 = the patch; flat: 0)
  std::vector<int64_t> id;      // element id within the method (index in its element array)
  size_t size() const { return poly.size(); }
  void add(const Polygon& p, const RGB& b, int32_t patch_id, int32_t lvl, int64_t elem_id) {
    poly.push_back(p);
    B.push_back(b);
    patch.push_back(patch_id);
    level.push_back(lvl);
    id.push_back(elem_id);
  }
};

struct Power {
  RGB emitted = RGB::Zero();   // sum of E A
  RGB absorbed = RGB::Zero();  // sum of (1 - rho) H A, H the irradiance
  RGB escaped = RGB::Zero();   // power leaving surfaces that reaches no surface
};

// Points on the patches: point k lies on Scene::patches[patch[k]] at position[k].
struct SurfacePoints {
  std::vector<int32_t> patch;
  std::vector<Vec3> position;
  size_t size() const { return patch.size(); }
  bool operator==(const SurfacePoints& o) const {
    return patch == o.patch && position == o.position;
  }
};

struct Solution {
  Method method = Method::hierarchical;
  std::vector<RGB> face_B;  // area average of B per OBJ face
  // With --view-gather (render/view_gather.h): per OBJ face, the area average of the smooth
  // reconstruction whose vertex values the final gather gave; empty otherwise. face_B stays
  // the leaves' average.
  std::vector<RGB> face_B_gathered;
  Power power;
  // Per OBJ face, its part of power.escaped: the power leaving it that no link or matrix row
  // carries (empty where a method does not give it).
  std::vector<RGB> face_escaped;
  LeafMesh leaves;
  // B at the points a solve was given (solve's points, e.g. a reference's), by the method's
  // own evaluation there (hierarchical: the final gather, solvers/final_gather.h); empty when
  // none were given or the method has none, and then a point takes its leaf's constant.
  std::vector<RGB> point_B;
  SurfacePoints point_at;  // the points of point_B
  MethodStats stats;  // FlatStats or HierarchicalStats, as method says
  nlohmann::json extra = nlohmann::json::object();  // method-specific results (per_emitter, ...)
  // Why the answer cannot be trusted (solvers/trust.h), one sentence each; empty: trusted.
  std::vector<std::string> untrusted_reasons;

  bool trusted() const { return untrusted_reasons.empty(); }

  const CoreStats& core_stats() const { return hrad::core_stats(stats); }
  // The method's own stats; a CHECK failure for the other method.
  const FlatStats& flat_stats() const;
  const HierarchicalStats& hierarchical_stats() const;
};

// Area-weighted per-face averages of the leaves' radiosity.
std::vector<RGB> face_averages(const Scene& scene, const LeafMesh& leaves);

// The JSON of `hrad solve`: patches (one per OBJ face), power, stats, and the extra keys.
nlohmann::json solution_json(const Scene& scene, const Solution& solution);

// Its "stats" object (to_json of the method's stats).
nlohmann::json stats_json(const Solution& solution);

nlohmann::json to_json(const RGB& c);

}  // namespace hrad
