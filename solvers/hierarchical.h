// Hierarchical radiosity (Hanrahan, Salzman and Aupperle 1991, "A Rapid Hierarchical
// Radiosity Algorithm"): element quadtrees over the patches, links between element pairs,
// oracle-driven refinement, gather or shoot over the links with push-pull, multigridding.
#pragma once

#include <cstdint>
#include <string>

#include "scene/scene.h"
#include "solvers/solution.h"

namespace hrad {

struct HierarchicalOptions {
  std::string oracle = "bf";          // registered oracle name: f, bf, error
  double eps = -1;                    // oracle threshold; < 0: the oracle's default
  double min_area = 2e-4;             // minimum element area, fraction of the scene's area
  double min_area_abs = -1;           // minimum element area in scene units; >= 0 overrides
  std::string solver = "gather-gs";   // gather-jacobi, gather-gs, shoot
  int quadrature = 4;                 // receiver points per side for link form factors
  int rays = 16;                      // visibility rays per link; 0: all pairs unoccluded
  uint64_t seed = 1;
  double tol = 1e-6;                  // relative change of B that stops an iteration
  int max_iterations = 1000;          // per solve
  int max_refinements = 12;           // multigridding rounds
  std::string dump_links;             // OBJ of link segments, if not empty
  // Budgets (0: none; max_memory 0: the default, half the physical memory and at most 8 GiB).
  // Reaching one stops refinement; the solve finishes on the hierarchy built so far and
  // stats.refinement_stopped_by names the budget.
  uint64_t max_links = 0;
  uint64_t max_elements = 0;
  uint64_t max_memory = 0;            // bytes, estimated (hierarchy/hierarchy.h)
  double time_limit = 0;              // seconds for the whole solve, checked in refinement
                                      // and between iterations
};

// The default memory budget: half the physical memory, at most 8 GiB.
uint64_t default_memory_budget();

Solution solve_hierarchical(const Scene& scene, const HierarchicalOptions& options);

}  // namespace hrad
