// Seeded random numbers keyed by geometric identity (docs/design.md): a stream is named by the
// seed and what it samples (patch ids, quadtree paths), never by array positions or threads,
// so the same input gives the same answer with any number of threads.
#pragma once

#include <cstdint>

#include "util/hash.h"

namespace hrad {

// The seed every random number derives from unless told otherwise (--seed).
constexpr uint64_t kDefaultSeed = 1;

// Identity of an element of the hierarchy: its patch and its quadtree path (2 bits a level).
inline uint64_t element_key(uint32_t patch, uint64_t path, uint32_t level) {
  return hash_combine(hash_combine(0x68726164ull, patch), (path << 6) | level);
}

// Identity of an ordered pair of elements (receiver, source).
inline uint64_t pair_key(uint64_t seed, uint64_t receiver_key, uint64_t source_key) {
  return hash_combine(hash_combine(mix64(seed), receiver_key), source_key);
}

// PCG32 (O'Neill 2014, pcg32_random_r): small state, good statistics, cheap to seed.
class Rng {
 public:
  explicit Rng(uint64_t key) : state_(0), inc_((mix64(key ^ 0xda3e39cb94b95bdbull) << 1) | 1u) {
    next();
    state_ += mix64(key);
    next();
  }
  uint32_t next() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
  }
  // Uniform in [0, 1).
  double uniform() {
    const uint64_t a = next() >> 5, b = next() >> 6;  // 27 + 26 = 53 bits
    return static_cast<double>((a << 26) | b) * 0x1.0p-53;
  }

 private:
  uint64_t state_, inc_;
};

}  // namespace hrad
