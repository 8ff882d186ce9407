#include "hierarchy/link.h"

#include <algorithm>

#include "util/check.h"

namespace hrad {

void Links::clear() {
  receiver.clear();
  source.clear();
  F.clear();
  V.clear();
  G.clear();
  receiver_begin.clear();
}

void Links::reserve(size_t n) {
  receiver.reserve(n);
  source.reserve(n);
  F.reserve(n);
  V.reserve(n);
  G.reserve(n);
}

void Links::renumber(const std::vector<uint32_t>& old_to_new) {
  for (auto& r : receiver) r = old_to_new[r];
  for (auto& s : source) s = old_to_new[s];
  receiver_begin.clear();
}

void Links::group_by_receiver(size_t num_elements) {
  const size_t n = size();
  for (size_t i = 0; i < n; ++i) {
    HRAD_CHECK_LT(static_cast<size_t>(receiver[i]), num_elements);
    HRAD_CHECK_LT(static_cast<size_t>(source[i]), num_elements);
  }
  // Sorted by (receiver, source), unique per link, so the order is total and does not depend
  // on the threads: two stable counting sorts (by source, then by receiver), linear in links
  // and elements where a comparison sort took 9% of a refinement-heavy run.
  // stable_by(key, in, out) puts the links in(0..n-1) into out by key; it leaves in `start`
  // the offset of each key's first link, which for the receivers is receiver_begin.
  std::vector<uint32_t> start(num_elements + 1);
  const auto stable_by = [&](const std::vector<uint32_t>& key, const auto& in,
                             std::vector<uint32_t>& out) {
    std::fill(start.begin(), start.end(), 0u);
    for (size_t i = 0; i < n; ++i) ++start[key[in(i)] + 1];
    for (size_t e = 0; e < num_elements; ++e) start[e + 1] += start[e];
    std::vector<uint32_t> next(start.begin(), start.end() - 1);
    for (size_t i = 0; i < n; ++i) out[next[key[in(i)]]++] = in(i);
  };
  std::vector<uint32_t> by_source(n), order(n);
  stable_by(source, [](size_t i) { return static_cast<uint32_t>(i); }, by_source);
  stable_by(receiver, [&](size_t i) { return by_source[i]; }, order);
  auto permute = [&](auto& v) {
    auto out = v;
    for (size_t i = 0; i < n; ++i) out[i] = v[order[i]];
    v.swap(out);
  };
  permute(receiver);
  permute(source);
  permute(F);
  permute(V);
  permute(G);
  receiver_begin = std::move(start);
}

size_t Links::bytes() const {
  return receiver.capacity() * sizeof(uint32_t) + source.capacity() * sizeof(uint32_t) +
         (F.capacity() + V.capacity() + G.capacity()) * sizeof(float) +
         receiver_begin.capacity() * sizeof(uint32_t);
}

void LinksBySource::build(const Links& links, size_t num_elements) {
  const size_t n = links.size();
  begin.assign(num_elements + 1, 0);
  for (size_t i = 0; i < n; ++i) ++begin[links.source[i] + 1];
  for (size_t e = 0; e < num_elements; ++e) begin[e + 1] += begin[e];
  order.assign(n, 0);
  std::vector<uint32_t> fill(begin.begin(), begin.end() - 1);
  // Counting sort keeps each source's links in their receiver-grouped order.
  for (size_t i = 0; i < n; ++i) order[fill[links.source[i]]++] = static_cast<uint32_t>(i);
}

}  // namespace hrad
