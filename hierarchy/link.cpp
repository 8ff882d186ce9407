#include "hierarchy/link.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <type_traits>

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

void Links::resize(size_t n) {
  receiver.resize(n);
  source.resize(n);
  F.resize(n);
  V.resize(n);
  G.resize(n);
}

void Links::renumber(const std::vector<uint32_t>& old_to_new) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, size(), size_t{1} << 12),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        receiver[i] = old_to_new[receiver[i]];
                        source[i] = old_to_new[source[i]];
                      }
                    });
  receiver_begin.clear();
}

namespace {

// Puts in(0..n-1) into out stably by key[in(i)] < num_keys, in parallel over fixed blocks of
// the input: each block counts its keys, a scan in key-then-block order gives each block its
// first slot for every key, and the blocks scatter. The order is that of a serial counting
// sort at any thread count. Leaves in start (num_keys + 1) the first slot of each key.
template <class In>
void stable_by(const BulkVector<uint32_t>& key, size_t num_keys, size_t n, const In& in,
               BulkVector<uint32_t>& out, std::vector<uint32_t>& start) {
  // Up to 16 blocks of at least 2^16 links, and no more blocks than n / num_keys, so that the
  // blocks' counts take no more memory than the output.
  const size_t num_blocks = std::min(std::clamp<size_t>(n >> 16, 1, 16),
                                     std::max<size_t>(1, n / std::max<size_t>(1, num_keys)));
  const size_t per_block = (n + num_blocks - 1) / num_blocks;
  std::vector<uint32_t> slot(num_blocks * num_keys, 0u);  // slot[b * num_keys + k]
  const auto over_blocks = [&](const auto& body) {
    tbb::parallel_for(size_t{0}, num_blocks, [&](size_t b) {
      uint32_t* block_slot = slot.data() + b * num_keys;
      for (size_t i = b * per_block; i < std::min(n, (b + 1) * per_block); ++i) body(block_slot, i);
    });
  };
  over_blocks([&](uint32_t* block_slot, size_t i) { ++block_slot[key[in(i)]]; });
  start.assign(num_keys + 1, 0u);
  uint32_t sum = 0;
  for (size_t k = 0; k < num_keys; ++k) {
    start[k] = sum;
    for (size_t b = 0; b < num_blocks; ++b) {
      const uint32_t count = slot[b * num_keys + k];
      slot[b * num_keys + k] = sum;
      sum += count;
    }
  }
  start[num_keys] = sum;
  over_blocks([&](uint32_t* block_slot, size_t i) { out[block_slot[key[in(i)]]++] = in(i); });
}

}  // namespace

void Links::group_by_receiver(size_t num_elements) {
  const size_t n = size();
  HRAD_CHECK_LE(n, static_cast<size_t>(std::numeric_limits<uint32_t>::max()));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t{1} << 12),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        HRAD_CHECK_LT(static_cast<size_t>(receiver[i]), num_elements);
                        HRAD_CHECK_LT(static_cast<size_t>(source[i]), num_elements);
                      }
                    });
  // Sorted by (receiver, source), unique per link, so the order is total and does not depend
  // on the threads: two stable counting sorts (by source, then by receiver), linear in links
  // and elements where a comparison sort took 9% of a refinement-heavy run.
  std::vector<uint32_t> start;
  BulkVector<uint32_t> by_source(n), order(n);
  stable_by(
      source, num_elements, n, [](size_t i) { return static_cast<uint32_t>(i); }, by_source, start);
  stable_by(
      receiver, num_elements, n, [&](size_t i) { return by_source[i]; }, order, start);
  by_source = BulkVector<uint32_t>();
  auto permute = [&](auto& v) {
    std::decay_t<decltype(v)> out(n);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t{1} << 12),
                      [&](const tbb::blocked_range<size_t>& range) {
                        for (size_t i = range.begin(); i != range.end(); ++i) out[i] = v[order[i]];
                      });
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
