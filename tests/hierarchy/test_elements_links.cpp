#include <gtest/gtest.h>

#include <set>

#include "hierarchy/element.h"
#include "hierarchy/link.h"
#include "hierarchy/push_pull.h"

namespace hrad {
namespace {

Polygon unit_quad() {
  return make_quad(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0));
}

// Two patches: a quad split twice along one branch, a triangle split once.
Elements small_forest() {
  Elements el;
  el.add_root(0, unit_quad());
  el.add_root(1, make_triangle(Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)));
  const uint32_t c = el.split(0);
  el.split(1);
  el.split(c + 2);
  return el;
}

TEST(Elements, SplitKeepsAreaPathsAndParents) {
  Elements el = small_forest();
  ASSERT_EQ(el.size(), 2u + 4 + 4 + 4);
  for (uint32_t e = 0; e < el.size(); ++e) {
    if (el.is_leaf(e)) continue;
    double area = 0;
    for (uint32_t k = 0; k < 4; ++k) {
      const uint32_t c = el.first_child[e] + k;
      EXPECT_EQ(el.parent[c], e);
      EXPECT_EQ(el.level[c], el.level[e] + 1);
      EXPECT_EQ(el.patch[c], el.patch[e]);
      EXPECT_EQ((el.path[c] >> (2 * el.level[e])) & 3u, k);
      area += el.area(c);
    }
    // The children tile the parent: equal up to rounding of a few area evaluations.
    EXPECT_NEAR(area, el.area(e), 1e-14);
  }
  // Splitting again returns the same children and adds nothing.
  const size_t n = el.size();
  EXPECT_EQ(el.split(0), el.first_child[0]);
  EXPECT_EQ(el.size(), n);
  // Keys name geometric identity: all distinct.
  std::set<uint64_t> keys;
  for (uint32_t e = 0; e < el.size(); ++e) keys.insert(el.key(e));
  EXPECT_EQ(keys.size(), el.size());
}

TEST(Elements, RenumberIsBreadthFirstPerPatch) {
  Elements el = small_forest();
  std::vector<uint64_t> keys_before;
  for (uint32_t e = 0; e < el.size(); ++e) keys_before.push_back(el.key(e));
  PatchRanges ranges;
  const std::vector<uint32_t> old_to_new = renumber_by_patch(el, 2, ranges);
  ASSERT_EQ(ranges.patches(), 2u);
  EXPECT_EQ(ranges.root(0), 0u);
  EXPECT_EQ(ranges.end(0), 9u);  // root, 4 children, 4 grandchildren
  EXPECT_EQ(ranges.end(1), el.size());
  for (uint32_t old = 0; old < keys_before.size(); ++old) {
    EXPECT_EQ(el.key(old_to_new[old]), keys_before[old]);
  }
  for (uint32_t p = 0; p < 2; ++p) {
    for (uint32_t e = ranges.root(p); e < ranges.end(p); ++e) {
      EXPECT_EQ(el.patch[e], p);
      if (e != ranges.root(p)) {
        EXPECT_LT(el.parent[e], e);  // parents first
      }
    }
  }
}

TEST(Links, FitIn32BytesAndGroupByReceiver) {
  static_assert(Links::kBytesPerLink <= 32, "");
  EXPECT_EQ(Links::kBytesPerLink, 20u);
  Links links;
  links.add(3, 1, 0.5f, 1.f);
  links.add(0, 2, 0.25f, 1.f);
  links.add(3, 0, 0.125f, 0.5f);
  links.add(1, 3, 0.0625f, 1.f);
  links.group_by_receiver(4);
  ASSERT_EQ(links.receiver_begin.size(), 5u);
  const std::vector<uint32_t> begin = {0, 1, 2, 2, 4};
  EXPECT_EQ(links.receiver_begin, begin);
  EXPECT_EQ(links.source[2], 0u);  // receiver 3: sources in order
  EXPECT_EQ(links.F[2], 0.125f);
  EXPECT_EQ(links.V[2], 0.5f);
  EXPECT_EQ(links.source[3], 1u);
  LinksBySource by_source;
  by_source.build(links, 4);
  for (uint32_t s = 0; s < 4; ++s) {
    for (uint32_t j = by_source.begin[s]; j < by_source.begin[s + 1]; ++j) {
      EXPECT_EQ(links.source[by_source.order[j]], s);
    }
  }
  EXPECT_EQ(by_source.begin[4], 4u);
}

TEST(PushPull, LeavesTakeEmissionPlusGatheredAndParentsAverageChildren) {
  Elements el;
  el.add_root(0, make_quad(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(2.5, 1, 0), Vec3(0, 1.5, 0)));
  el.split(0);
  el.split(el.first_child[0] + 1);
  PatchRanges ranges;
  renumber_by_patch(el, 1, ranges);
  const size_t n = el.size();
  std::vector<RGB> H(n), H_total(n), B(n, RGB::Zero());
  for (uint32_t e = 0; e < n; ++e) H[e] = RGB(0.1 * e, 0.2, 0.05 * e * e);
  const RGB E(1, 2, 3), rho(0.5, 0.25, 0.75);
  push_pull(el, ranges, 0, E, rho, H, H_total, B);
  for (uint32_t e = 0; e < n; ++e) {
    RGB gathered = RGB::Zero();
    for (uint32_t a = e; a != kNoElement; a = el.parent[a]) gathered += H[a];
    if (el.is_leaf(e)) {
      EXPECT_NEAR((B[e] - (E + rho * gathered)).abs().maxCoeff(), 0, 1e-14);
    } else {
      RGB avg = RGB::Zero();
      double area = 0;
      for (uint32_t k = 0; k < 4; ++k) {
        avg += el.area(el.first_child[e] + k) * B[el.first_child[e] + k];
        area += el.area(el.first_child[e] + k);
      }
      EXPECT_NEAR((B[e] - avg / area).abs().maxCoeff(), 0, 1e-14);
    }
  }
}

}  // namespace
}  // namespace hrad
