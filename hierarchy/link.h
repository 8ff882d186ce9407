// Links between element pairs (Hanrahan, Salzman and Aupperle 1991): a link r <- s carries
// F_rs, the form factor from receiver r to source s times their visible fraction, so that
// gathering over it adds rho_r F_rs B_s to r (docs/design.md, "Form factors").
//
// Structure of arrays, float storage for per-link data, grouped by receiver: after
// group_by_receiver() the links of receiver r are [receiver_begin[r], receiver_begin[r+1]),
// so a gather sweep streams through source and F.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "util/bulk_array.h"

namespace hrad {

struct Links {
  // Bulk arrays (util/bulk_array.h): resize leaves new links for set() to write.
  BulkVector<uint32_t> receiver;
  BulkVector<uint32_t> source;
  BulkVector<float> F;  // form factor from receiver to source, visibility included
  BulkVector<float> V;  // visible fraction of the pair
  // The oracle's measure of the link per unit of rho_r B_s, rounded up (an oracle whose
  // measure scales with the radiosity, Oracle::scales_with_radiosity), so a later round keeps
  // the link without re-estimating its geometry; 0 when neither end can split; < 0 unknown.
  BulkVector<float> G;
  // Per element (size elements + 1), valid after group_by_receiver.
  std::vector<uint32_t> receiver_begin;

  // Bytes of per-link storage (the five arrays above); receiver_begin is per element.
  static constexpr size_t kBytesPerLink = 2 * sizeof(uint32_t) + 3 * sizeof(float);

  size_t size() const { return receiver.size(); }
  void clear();
  void reserve(size_t n);
  // Sized to n links (new ones unwritten), for set() to fill in parallel.
  void resize(size_t n);
  void set(size_t i, uint32_t r, uint32_t s, float f, float v, float g) {
    receiver[i] = r;
    source[i] = s;
    F[i] = f;
    V[i] = v;
    G[i] = g;
  }
  void add(uint32_t r, uint32_t s, float f, float v, float g = -1.f) {
    receiver.push_back(r);
    source.push_back(s);
    F.push_back(f);
    V.push_back(v);
    G.push_back(g);
  }

  // Maps element indices through old_to_new (see renumber_by_patch).
  void renumber(const std::vector<uint32_t>& old_to_new);

  // Sorts by (receiver, source) and fills receiver_begin for num_elements elements.
  void group_by_receiver(size_t num_elements);

  // Total bytes held, including the per-element receiver index.
  size_t bytes() const;
};

static_assert(Links::kBytesPerLink <= 32, "a link must fit in 32 bytes");

// Link indices grouped by source: links of source s are order[begin[s] .. begin[s+1]).
struct LinksBySource {
  std::vector<uint32_t> begin;
  std::vector<uint32_t> order;
  void build(const Links& links, size_t num_elements);
};

}  // namespace hrad
