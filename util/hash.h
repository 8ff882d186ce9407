// Bijective 64-bit mixing, for keys of random streams (kernels/random.h) and for orders that
// must look random yet follow from the input alone (scene conditioning's cut order).
#pragma once

#include <cstdint>

namespace hrad {

// SplitMix64 finaliser (Steele, Lea and Flood 2014): a bijective 64-bit mix.
inline uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline uint64_t hash_combine(uint64_t h, uint64_t v) { return mix64(h ^ mix64(v)); }

}  // namespace hrad
