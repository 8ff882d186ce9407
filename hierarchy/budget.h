// The limits on what refinement may build (links, elements, memory, time), the memory estimate
// they are checked by, and the refinement pass that applies them: the oracle's splits, made in
// candidate order while every budget holds (Hierarchy::split_within_budget, budget.cpp).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

namespace hrad {

// Limits on what refinement may build (0: none). When one is reached every candidate still
// asking for a split is kept as it is, so the links still tile every pair and the solve runs
// on the hierarchy built so far.
struct RefineBudget {
  uint64_t max_links = 0;
  uint64_t max_elements = 0;
  uint64_t max_memory = 0;  // bytes, estimated by refinement_memory_bytes
  double time_limit = 0;    // seconds since time_start
  std::chrono::steady_clock::time_point time_start = std::chrono::steady_clock::now();
  bool out_of_time() const {
    return time_limit > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - time_start).count() >
               time_limit;
  }
};

// The memory a hierarchy of this many elements and links needs at the peak of a refinement
// round: per element its polygon, tree indices, radiosity and the solvers' two irradiances,
// and the renumbering's copies; per link the old and the new link arrays and the candidate
// pass's scratch (candidate, answer, child pairs, next candidate).
size_t refinement_memory_bytes(size_t elements, size_t links);
extern const size_t kRefineBytesPerElement;
extern const size_t kRefineBytesPerLink;

}  // namespace hrad
