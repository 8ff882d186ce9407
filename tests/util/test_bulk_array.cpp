#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <numeric>

#include "util/bulk_array.h"

namespace hrad {
namespace {

// What BulkVector is for: a trivial element constructed without a value is not written (a
// std::allocator would zero it). Seen on the allocator's construct, the one a vector's resize
// and size constructor call, over storage of known bytes.
TEST(BulkArray, ConstructionWithoutAValueWritesNothing) {
  BulkAllocator<uint32_t> a;
  constexpr size_t n = 4;
  uint32_t* p = a.allocate(n);
  std::memset(p, 0x5a, n * sizeof(uint32_t));
  for (size_t i = 0; i < n; ++i)
    std::allocator_traits<BulkAllocator<uint32_t>>::construct(a, p + i);
  unsigned char bytes[n * sizeof(uint32_t)];
  std::memcpy(bytes, p, sizeof bytes);
  for (unsigned char b : bytes) EXPECT_EQ(b, 0x5a);
  a.deallocate(p, n);
}

TEST(BulkArray, GrowthKeepsTheValues) {
  BulkVector<uint32_t> v;
  for (uint32_t i = 0; i < 1000000; ++i) v.push_back(i);
  for (uint32_t i = 0; i < 1000000; ++i) ASSERT_EQ(v[i], i);
  v.resize(3000000);  // new elements unwritten; the old ones move with the storage
  for (uint32_t i = 0; i < 1000000; ++i) ASSERT_EQ(v[i], i);
  v.resize(100);
  v.shrink_to_fit();
  for (uint32_t i = 0; i < 100; ++i) ASSERT_EQ(v[i], i);
}

TEST(BulkArray, FillsWhereAValueIsGiven) {
  BulkVector<float> v(1 << 20, 2.5f);
  EXPECT_EQ(std::accumulate(v.begin(), v.end(), 0.0), 2.5 * (1 << 20));
  v.assign(10, -1.f);
  ASSERT_EQ(v.size(), 10u);
  for (float x : v) EXPECT_EQ(x, -1.f);
  v.resize(20, 3.f);
  for (size_t i = 10; i < 20; ++i) EXPECT_EQ(v[i], 3.f);
}

TEST(BulkArray, DefaultInitializationRunsAConstructor) {
  struct WithInit {
    int x = 7;
  };
  BulkVector<WithInit> v(1000);
  for (const WithInit& w : v) EXPECT_EQ(w.x, 7);
  v.resize(5000);
  for (const WithInit& w : v) EXPECT_EQ(w.x, 7);
}

TEST(BulkArray, ConstructsFromArguments) {
  BulkVector<std::pair<int, double>> v;
  v.emplace_back(3, 0.5);
  v.push_back({4, 1.5});
  EXPECT_EQ(v[0], std::make_pair(3, 0.5));
  EXPECT_EQ(v[1], std::make_pair(4, 1.5));
}

}  // namespace
}  // namespace hrad
