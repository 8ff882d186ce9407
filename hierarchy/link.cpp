#include "hierarchy/link.h"

#include <algorithm>
#include <numeric>

#include "scene/check.h"

namespace hrad {

void Links::clear() {
  receiver.clear();
  source.clear();
  F.clear();
  V.clear();
  error.clear();
  receiver_begin.clear();
}

void Links::reserve(size_t n) {
  receiver.reserve(n);
  source.reserve(n);
  F.reserve(n);
  V.reserve(n);
  error.reserve(n);
}

void Links::renumber(const std::vector<uint32_t>& old_to_new) {
  for (auto& r : receiver) r = old_to_new[r];
  for (auto& s : source) s = old_to_new[s];
  receiver_begin.clear();
}

void Links::group_by_receiver(size_t num_elements) {
  const size_t n = size();
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  // (receiver, source) is unique per link, so the order is total and thread-independent.
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return receiver[a] != receiver[b] ? receiver[a] < receiver[b] : source[a] < source[b];
  });
  auto permute = [&](auto& v) {
    auto out = v;
    for (size_t i = 0; i < n; ++i) out[i] = v[order[i]];
    v.swap(out);
  };
  permute(receiver);
  permute(source);
  permute(F);
  permute(V);
  permute(error);
  receiver_begin.assign(num_elements + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    HRAD_CHECK_LT(static_cast<size_t>(receiver[i]), num_elements);
    ++receiver_begin[receiver[i] + 1];
  }
  for (size_t e = 0; e < num_elements; ++e) receiver_begin[e + 1] += receiver_begin[e];
}

size_t Links::bytes() const {
  return receiver.capacity() * sizeof(uint32_t) + source.capacity() * sizeof(uint32_t) +
         (F.capacity() + V.capacity() + error.capacity()) * sizeof(float) +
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
