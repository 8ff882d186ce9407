// The cluster tree (hierarchy/cluster.h): its structure, the far-field factors against the
// exact kernel, the lobes' consistency, and conservation in a closed scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "hierarchy/cluster.h"
#include "hierarchy/hierarchy.h"
#include "kernels/closed_forms.h"
#include "kernels/form_factor.h"
#include "kernels/visibility.h"
#include "scene/scene.h"
#include "tests/hierarchy/cluster_scenes.h"
#include "util/check.h"

namespace hrad {
namespace {

using test::add_box;
using test::closed_room;
using test::patch_of;
using test::scene_of;
using test::square;

TEST(Clusters, TreeHoldsEveryPatchOnceWithSumsAndBoundsRight) {
  const Scene scene = closed_room(12);
  for (Clustering mode : {Clustering::isotropic, Clustering::oriented}) {
    Elements el;
    build_nodes(scene, mode, el);
    const uint32_t C = static_cast<uint32_t>(el.num_clusters());
    ASSERT_EQ(C, scene.patches.size() - 1);  // a binary tree over the patches
    ASSERT_EQ(el.size(), C + scene.patches.size());
    EXPECT_EQ(el.parent[0], kNoElement);
    std::multiset<uint32_t> seen(el.cluster_patches.begin(), el.cluster_patches.end());
    for (uint32_t p = 0; p < scene.patches.size(); ++p) EXPECT_EQ(seen.count(p), 1u);
    for (uint32_t c = 0; c < C; ++c) {
      const ClusterNode& n = el.cluster[c];
      double area = 0, axis = 0;
      for (uint32_t child : n.child) {
        EXPECT_GT(child, c);  // parents before children
        EXPECT_EQ(el.parent[child], c);
        area += el.area(child);
      }
      for (double a : n.axis_area) axis += a;
      EXPECT_NEAR(el.area(c), area, 1e-12 * area);
      EXPECT_NEAR(axis, area, 1e-9 * area);
      // Every vertex of every patch inside lies within the radius and the box.
      double cdf_area = el.cluster_patch_cdf[n.end] - el.cluster_patch_cdf[n.first];
      EXPECT_NEAR(cdf_area, area, 1e-9 * area);
      for (uint32_t i = n.first; i < n.end; ++i) {
        const Polygon& poly = scene.patches[el.cluster_patches[i]].poly;
        for (int k = 0; k < poly.n; ++k) {
          EXPECT_LE((poly.v[k] - el.centroid(c)).norm(), n.radius * (1 + 1e-12));
          EXPECT_TRUE((poly.v[k].array() >= n.lo.array() - 1e-12).all());
          EXPECT_TRUE((poly.v[k].array() <= n.hi.array() + 1e-12).all());
        }
      }
    }
    // The same scene gives the same tree.
    Elements again;
    build_nodes(scene, mode, again);
    EXPECT_EQ(again.cluster_patches, el.cluster_patches);
  }
}

TEST(Clusters, ObjectGroupsAreSubtrees) {
  // Two groups of squares interleaved in space: a plain median split would mix them.
  std::vector<Patch> p;
  std::vector<int> group;
  for (int i = 0; i < 12; ++i) {
    p.push_back(patch_of(square(i, 0, 0, 0.5, true), 0.5));
    group.push_back(i % 2);
  }
  const Scene scene = scene_of(std::move(p), group);
  Elements el;
  build_nodes(scene, Clustering::isotropic, el);
  for (int g = 0; g < 2; ++g) {
    bool found = false;
    for (uint32_t c = 0; c < el.num_clusters(); ++c) {
      const ClusterNode& n = el.cluster[c];
      if (n.end - n.first != 6) continue;
      bool all = true;
      for (uint32_t i = n.first; i < n.end; ++i) all &= (el.cluster_patches[i] % 2) == uint32_t(g);
      found |= all;
    }
    EXPECT_TRUE(found) << "group " << g << " is not one cluster";
  }
}

TEST(Clusters, NoneAndSinglePatchBuildNoClusters) {
  const Scene room = closed_room(0);
  Elements el;
  build_nodes(room, Clustering::none, el);
  EXPECT_EQ(el.num_clusters(), 0u);
  EXPECT_EQ(el.size(), room.patches.size());
  const Scene one = scene_of({patch_of(square(0, 0, 0, 1, true), 0.5, 1)});
  Elements el1;
  build_nodes(one, Clustering::oriented, el1);
  EXPECT_EQ(el1.num_clusters(), 0u);
  EXPECT_THROW(parse_clustering("sphere"), InputError);
}

// The unoccluded factor from cluster a to cluster b: the area-weighted sum over their patches'
// pairs of each pair's link factor.
double exact_cluster_factor(const Scene& scene, const Elements& el, uint32_t a, uint32_t b) {
  double exact = 0;
  for (uint32_t i = el.cluster[a].first; i < el.cluster[a].end; ++i) {
    for (uint32_t j = el.cluster[b].first; j < el.cluster[b].end; ++j) {
      const Polygon& r = scene.patches[el.cluster_patches[i]].poly;
      const Polygon& s = scene.patches[el.cluster_patches[j]].poly;
      exact += r.area * link_form_factor(r, s, 4).F;
    }
  }
  return exact / el.area(a);
}

// Two clusters of four coplanar squares each (a 2 x 2 panel of side 1), facing each other at
// distance D: the far-field factor against the exact one, summed over the squares.
TEST(Clusters, FarFieldFactorMatchesTheExactKernelFarAway) {
  for (double D : {10.0, 30.0}) {
    std::vector<Patch> p;
    for (int i = 0; i < 4; ++i)
      p.push_back(patch_of(square(0.5 * (i % 2), 0.5 * (i / 2), 0, 0.5, true), 0.5));
    for (int i = 0; i < 4; ++i)
      p.push_back(patch_of(square(0.5 * (i % 2), 0.5 * (i / 2), D, 0.5, false), 0.5));
    const Scene scene = scene_of(std::move(p));
    Elements el;
    build_nodes(scene, Clustering::oriented, el);
    // The two panels are the root's children (the split is along z, the widest spread).
    const uint32_t a = el.cluster[0].child[0], b = el.cluster[0].child[1];
    ASSERT_TRUE(el.is_cluster(a) && el.is_cluster(b));
    const double exact = exact_cluster_factor(scene, el, a, b);
    // Oriented lobes are exact for axis-aligned faces: the far-field error is of order
    // (size / D)^2 (0.5% at D = 10 for a panel of diagonal 1.4).
    const double oriented = cluster_link_factor(el, Clustering::oriented, a, b);
    EXPECT_NEAR(oriented, exact, 0.01 * exact) << "D = " << D;
    // Isotropic: P = A / 4 at both ends, a sixteenth of the facing panels' exchange.
    const double isotropic = cluster_link_factor(el, Clustering::isotropic, a, b);
    EXPECT_NEAR(isotropic, exact / 16, 0.01 * exact / 16) << "D = " << D;
    // And the estimate bounds both.
    const ClusterEstimate e = cluster_estimate(el, Clustering::oriented, a, b);
    EXPECT_FALSE(e.must_split);
    EXPECT_GE(e.rs.F, oriented);
  }
}

// A horizontal panel (2 x 2 squares, facing up) and a vertical one (facing it, reaching from
// 0.5 below the first panel's plane to 0.5 above) 3 apart: the line between their centroids
// grazes the horizontal panel, whose projected area along it is 0, so the factor along that
// line (cluster_link_factor) is 0, where half the vertical panel is in full view. The factor
// with each sample pair's own direction (cluster_link_samples) converges to the exact one:
// for axis-aligned faces the lobes are exact, and each pair is then a Monte Carlo sample of
// the kernel. At 2^16 pairs the estimate's relative standard deviation is 0.54% and its mean
// within 0.05% of the exact factor (measured over 200 keys); 2.5% is 4.6 of those deviations,
// a false failure below 1e-5. (With the 16 pairs a link draws, the deviation is 34%.)
TEST(Clusters, SampledDirectionsFactorHoldsWhereTheCentroidsLineGrazes) {
  std::vector<Patch> p;
  for (int i = 0; i < 4; ++i)
    p.push_back(patch_of(square(0.25 + 0.5 * (i % 2), 0.25 + 0.5 * (i / 2), 0, 0.5, true), 0.5));
  const double D = 3;
  for (int i = 0; i < 4; ++i) {
    const double y0 = 0.5 * (i % 2), z0 = -0.5 + 0.5 * (i / 2);
    p.push_back(patch_of(make_quad(Vec3(D, y0, z0), Vec3(D, y0, z0 + 0.5),
                                   Vec3(D, y0 + 0.5, z0 + 0.5), Vec3(D, y0 + 0.5, z0)),
                         0.5));
  }
  const Scene scene = scene_of(std::move(p), {0, 0, 0, 0, 1, 1, 1, 1});
  Elements el;
  build_nodes(scene, Clustering::oriented, el);
  const uint32_t a = el.cluster[0].child[0], b = el.cluster[0].child[1];
  ASSERT_TRUE(el.is_cluster(a) && el.is_cluster(b));
  const uint32_t flat = el.cluster[a].axis_area[4] > 0 ? a : b;  // the panel facing +z
  const uint32_t wall = flat == a ? b : a;
  const double exact = exact_cluster_factor(scene, el, flat, wall);
  ASSERT_GT(exact, 0.002);
  EXPECT_EQ(cluster_link_factor(el, Clustering::oriented, flat, wall), 0.0);
  const ClusterLinkSamples samples =
      cluster_link_samples(el, Clustering::oriented, flat, wall, 1 << 16, nullptr, 0, 7);
  EXPECT_NEAR(samples.F, exact, 0.025 * exact);
  EXPECT_EQ(samples.V, 1.0);
}

TEST(Clusters, LobesAndSharesAddUp) {
  // Lobe weights of a direction and a normal's shares.
  const Vec3 w = Vec3(0.3, -0.5, 0.8).normalized();
  const std::array<double, 6> lw = lobe_weights(w);
  EXPECT_DOUBLE_EQ(lw[0] - lw[1], w.x());
  EXPECT_DOUBLE_EQ(lw[2] - lw[3], w.y());
  EXPECT_DOUBLE_EQ(lw[4] - lw[5], w.z());
  double total = 0;
  for (double s : normal_shares(w)) total += s;
  EXPECT_NEAR(total, 1, 1e-15);
  // An axis-aligned surface's lobe is its exact cosine.
  const std::array<double, 6> up = normal_shares(Vec3(0, 0, 1));
  double P = 0;
  for (int k = 0; k < 6; ++k) P += up[k] * lw[k];
  EXPECT_DOUBLE_EQ(P, std::max(0.0, w.z()));

  // Refined with clusters: every cluster source's shares over its patches add up to 1 (what a
  // shot sends is what the gather takes), and an oriented cluster's lobes average to at().
  const Scene scene = closed_room(9);
  std::unique_ptr<Oracle> oracle = make_oracle("bf");
  for (Clustering mode : {Clustering::isotropic, Clustering::oriented}) {
    RefineParams params;
    params.oracle = oracle.get();
    params.eps = 0.05;
    params.min_area = 1e-3 * scene.total_area();
    params.clustering = mode;
    Hierarchy h(scene, params);
    h.build();
    const Elements& el = h.elements();
    const Links& links = h.links();
    const Gatherer g(el, links, mode);
    size_t checked = 0;
    for (size_t i = 0; i < links.size() && checked < 200; ++i) {
      const uint32_t s = links.source[i];
      if (!el.is_cluster(s)) continue;
      double sum = 0;
      for (uint32_t k = el.cluster[s].first; k < el.cluster[s].end; ++k) {
        sum += g.share(i, h.ranges().root(el.cluster_patches[k]));
      }
      EXPECT_NEAR(sum, 1, 1e-9) << clustering_name(mode) << " link " << i << " source " << s
                                << " receiver " << links.receiver[i];
      ++checked;
    }
    EXPECT_GT(checked, 0u);
    if (mode != Clustering::oriented) continue;
    std::vector<RGB> B(el.size());
    for (uint32_t e = 0; e < el.size(); ++e) B[e] = RGB(1 + e % 7, 2, 3 + e % 3);
    std::vector<LobeRGB> B_lobe;
    pull_clusters(el, mode, B, B_lobe);
    const NodeRadiosity R{B, B_lobe};
    for (uint32_t c = 0; c < el.num_clusters(); ++c) {
      LobeRGB H;
      g.lobes_at(c, R, H);
      RGB sum = RGB::Zero();
      for (int k = 0; k < 6; ++k) sum += el.cluster[c].axis_area[k] * H[k];
      const RGB at = g.at(c, R);
      EXPECT_NEAR((sum / el.area(c) - at).abs().maxCoeff(), 0, 1e-12 * (1 + at.abs().maxCoeff()));
    }
  }
}

// Exposure (compute_cluster_exposure): a unit square facing up under another at height h, the
// two in one cluster. A ray from the lower square is blocked inside the cluster's box exactly
// when it meets the upper square, so its exposure estimates 1 - F (C-11, parallel squares),
// the upper's is 1; the estimate (k + 1/2) / (n + 1) of k escaping rays of n.
TEST(Clusters, ExposureOfASquareUnderAnotherIsOneMinusTheirFactor) {
  for (double h : {0.1, 0.5, 2.0}) {
    std::vector<Patch> p;
    p.push_back(test::patch_of(square(0.5, 0.5, 0, 1, true), 0.5, 1));
    p.push_back(test::patch_of(square(0.5, 0.5, h, 1, true), 0.5, 0));
    const Scene scene = scene_of(std::move(p));
    Elements el;
    build_nodes(scene, Clustering::oriented, el);
    ASSERT_EQ(el.num_clusters(), 1u);
    const Visibility vis(scene);
    const int n = 4096;
    compute_cluster_exposure(scene, vis, el, n, 7);
    const uint32_t lower = el.cluster_roots[el.cluster_position[0]];
    const uint32_t upper = el.cluster_roots[el.cluster_position[1]];
    const double F = c11_parallel(1, 1, h);
    const double expected = (n * (1 - F) + 0.5) / (n + 1);
    // The cosine directions are drawn at random (the points stratified): the escaping count is
    // at most binomial, sigma <= sqrt(F (1 - F) / n); 4 sigma, a false failure below 1e-4.
    const double sigma = std::sqrt(F * (1 - F) / n);
    EXPECT_NEAR(exposure_in(el, 0, lower), expected, 4 * sigma) << "h " << h << " F " << F;
    EXPECT_NEAR(exposure_in(el, 0, upper), (n + 0.5) / (n + 1), 1e-6);
    // The exposed lobe area: the upper square's and the lower's exposure times its area.
    EXPECT_NEAR(el.cluster[0].exposed_area[4],
                exposure_in(el, 0, lower) + exposure_in(el, 0, upper), 1e-6);
    EXPECT_EQ(el.cluster[0].exposed_area[5], 0);
  }
}

// With exposure every oriented cluster link still carries what its source's patches send
// (shares add up to 1 and weigh the patches' radiosities into source_B), and what a cluster
// receives reaches its surfaces whole (the hand-down keeps each lobe's power), while the
// surfaces its own boxes hide get less than the exposed ones.
TEST(Clusters, ExposureKeepsEveryClusterLinksPower) {
  const Scene scene = closed_room(9);
  std::unique_ptr<Oracle> oracle = make_oracle("bf");
  RefineParams params;
  params.oracle = oracle.get();
  params.eps = 0.05;
  params.min_area = 1e-3 * scene.total_area();
  params.clustering = Clustering::oriented;
  Hierarchy h(scene, params);
  h.build();
  const Elements& el = h.elements();
  ASSERT_FALSE(el.cluster_exposure.empty());
  const Links& links = h.links();
  const Gatherer g(el, links, Clustering::oriented);
  std::vector<RGB> B(el.size());
  for (uint32_t e = 0; e < el.size(); ++e) B[e] = RGB(1 + e % 7, 2, 3 + e % 3);
  std::vector<LobeRGB> B_lobe;
  pull_clusters(el, Clustering::oriented, B, B_lobe);
  const NodeRadiosity R{B, B_lobe};
  size_t checked = 0;
  for (size_t i = 0; i < links.size(); ++i) {
    const uint32_t s = links.source[i];
    if (!el.is_cluster(s)) continue;
    RGB sum = RGB::Zero();
    for (uint32_t k = el.cluster[s].first; k < el.cluster[s].end; ++k) {
      const uint32_t root = h.ranges().root(el.cluster_patches[k]);
      sum += g.share(i, root) * B[root];
    }
    const RGB sent = g.source_B(i, R);
    EXPECT_NEAR((sum - sent).abs().maxCoeff(), 0, 1e-9 * sent.abs().maxCoeff()) << "link " << i;
    ++checked;
  }
  EXPECT_GT(checked, 0u);
  // Hand-down: one cluster at a time holds lobe irradiance 1 + k; its patches get it all.
  const uint32_t C = static_cast<uint32_t>(el.num_clusters());
  double ratio = 1;  // the largest, over the clusters, of hi / lo over their up-facing patches
  for (uint32_t c = 0; c < C; ++c) {
    double lo = 1e300, hi = 0;
    std::vector<LobeRGB> X_lobe(C), X_lobe_total;
    for (LobeRGB& l : X_lobe) l.fill(RGB::Zero());
    for (int k = 0; k < 6; ++k) X_lobe[c][k] = RGB::Constant(1 + k);
    std::vector<RGB> X(el.size(), RGB::Zero()), X_total(el.size(), RGB::Zero());
    push_clusters(el, Clustering::oriented, X, X_total, X_lobe, X_lobe_total);
    double power = 0, expected = 0;
    for (int k = 0; k < 6; ++k) expected += el.cluster[c].axis_area[k] * (1 + k);
    for (uint32_t j = el.cluster[c].first; j < el.cluster[c].end; ++j) {
      const uint32_t root = h.ranges().root(el.cluster_patches[j]);
      const RGB in = handed_down(el, Clustering::oriented, root, X_total, X_lobe, X_lobe_total);
      power += el.area(root) * in[0];
      if (el.poly[root].normal.z() > 0.5) {  // facing up, the lobe of irradiance 5
        lo = std::min(lo, in[0]);
        hi = std::max(hi, in[0]);
      }
    }
    EXPECT_NEAR(power, expected, 1e-9 * expected) << "cluster " << c;
    if (hi > 0) ratio = std::max(ratio, hi / lo);
  }
  // Floor tiles under the floating boxes and the boxes' tops, in one cluster, are not alike.
  EXPECT_GT(ratio, 1.5);
}

}  // namespace
}  // namespace hrad
