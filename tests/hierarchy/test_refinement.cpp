#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <map>
#include <utility>

#include "hierarchy/hierarchy.h"
#include "kernels/closed_forms.h"
#include "kernels/form_factor.h"
#include "scene/scene.h"
#include "tests/hierarchy/cluster_scenes.h"

namespace hrad {
namespace {

Hierarchy refined(const Scene& scene, const Oracle& oracle, double eps, double min_area_frac,
                  double B_after) {
  RefineParams p;
  p.oracle = &oracle;
  p.eps = eps;
  p.min_area = min_area_frac * scene.total_area();
  Hierarchy h(scene, p);
  h.build();
  for (RGB& b : h.B) b = RGB::Constant(B_after);
  h.refine_again();
  return h;
}

// The separation's splits: with an oracle that keeps every link it judges (eps beyond any
// measure), whatever is split is split by --cluster-separation alone. NearSplit::larger refines
// the Cornell Box's walls beside the blocks' clusters; NearSplit::cluster opens the clusters
// instead, so every leaf is a patch, and every pair of patches is still reached by one link
// (the rows tile: each patch's factors from the links above it sum as they did).
TEST(Refinement, NearSplitClusterRefinesNoSurfaceForTheSeparation) {
  const Scene scene = load_scene("cornell");
  const auto oracle = make_oracle("bf");
  std::map<NearSplit, size_t> leaves;
  for (const NearSplit mode : {NearSplit::larger, NearSplit::cluster}) {
    RefineParams p;
    p.oracle = oracle.get();
    p.eps = 1e30;
    p.min_area = 1e-4 * scene.total_area();
    p.clustering = Clustering::oriented;
    p.near_split = mode;
    Hierarchy h(scene, p);
    h.build();
    const Elements& el = h.elements();
    size_t n = 0;
    for (uint32_t e = el.num_clusters(); e < el.size(); ++e) n += el.is_leaf(e) ? 1 : 0;
    leaves[mode] = n;
    // Every link joins ends apart by the separation, or two surfaces.
    for (size_t i = 0; i < h.links().size(); ++i) {
      const uint32_t r = h.links().receiver[i], s = h.links().source[i];
      if (el.is_cluster(r) || el.is_cluster(s)) {
        EXPECT_FALSE(cluster_link_must_split(el, r, s, p.cluster_separation));
      }
    }
  }
  EXPECT_EQ(leaves[NearSplit::cluster], scene.patches.size());
  EXPECT_GT(leaves[NearSplit::larger], scene.patches.size());
}

// Every link is one receiver-source block of patch pairs; together, the blocks over a leaf
// and its ancestors must tile every other patch, and the links must carry each patch's
// exact row of form factors (reciprocity of the area-weighted average).
TEST(Refinement, LinksTileEveryPairAndConserveEachRow) {
  const Scene scene = load_scene("furnace:0.9");
  for (const std::string name : {"f", "bf", "error", "power"}) {
    const auto oracle = make_oracle(name);
    const Hierarchy h = refined(scene, *oracle, oracle->default_eps() * 10, 1e-4, 10);
    const Elements& el = h.elements();
    const Links& links = h.links();
    ASSERT_GT(el.size(), 100u) << name;  // it refined
    std::vector<double> row(scene.patches.size(), 0);
    for (size_t i = 0; i < links.size(); ++i) {
      row[el.patch[links.receiver[i]]] += el.area(links.receiver[i]) * links.F[i];
    }
    for (size_t p = 0; p < row.size(); ++p) {
      // Closed cube: each face's factors sum to 1. The near-pair factors come to 1e-5
      // relative, the far ones from a 4 x 4 Gauss rule of a smooth integrand (about 1e-6).
      EXPECT_NEAR(row[p] / scene.patches[p].poly.area, 1.0, 2e-5) << name << " patch " << p;
    }
    for (uint32_t e = 0; e < el.size(); e += 7) {
      if (!el.is_leaf(e)) continue;
      std::vector<double> cover(scene.patches.size(), 0);
      for (uint32_t a = e; a != kNoElement; a = el.parent[a]) {
        for (uint32_t i = links.receiver_begin[a]; i < links.receiver_begin[a + 1]; ++i) {
          cover[el.patch[links.source[i]]] += el.area(links.source[i]);
        }
      }
      for (size_t p = 0; p < cover.size(); ++p) {
        const double expected = p == el.patch[e] ? 0 : 1;  // unit faces, all seen
        EXPECT_NEAR(cover[p], expected, 1e-12) << name << " leaf " << e << " patch " << p;
      }
    }
  }
}

std::vector<uint8_t> bytes_of(const Hierarchy& h) {
  std::vector<uint8_t> out;
  auto put = [&](const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out.insert(out.end(), b, b + n);
  };
  const Elements& el = h.elements();
  for (uint32_t e = 0; e < el.size(); ++e) put(el.poly[e].centroid.data(), 3 * sizeof(double));
  put(el.parent.data(), el.parent.size() * 4);
  put(el.path.data(), el.path.size() * 8);
  const Links& l = h.links();
  put(l.receiver.data(), l.size() * 4);
  put(l.source.data(), l.size() * 4);
  put(l.F.data(), l.size() * 4);
  put(l.V.data(), l.size() * 4);
  return out;
}

TEST(Refinement, SameHierarchyWithOneAndTwoThreads) {
  const Scene scene = load_scene("cornell");
  const auto oracle = make_oracle("error");
  std::vector<uint8_t> one, two;
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    one = bytes_of(refined(scene, *oracle, 0.05, 4e-4, 0.5));
  }
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    two = bytes_of(refined(scene, *oracle, 0.05, 4e-4, 0.5));
  }
  ASSERT_GT(one.size(), 10000u);
  EXPECT_TRUE(one == two);
}

// An oracle as another but without Oracle::scales_with_radiosity: every round estimates every
// link in full.
class Uncached final : public Oracle {
 public:
  explicit Uncached(const Oracle& o) : o_(o) {}
  std::string name() const override { return o_.name(); }
  double default_eps() const override { return o_.default_eps(); }
  bool uses_radiosity() const override { return o_.uses_radiosity(); }
  double measure(const LinkEstimate& l) const override { return o_.measure(l); }

 private:
  const Oracle& o_;
};

// A later round keeps a link on its geometric part from an earlier one (Links::G) only where
// the full estimate would keep it too: rounds with the radiosity rising (so each refines
// further), with clusters and without, end in the same links, factor for factor, as rounds
// that estimate every link again; a round that refines nothing leaves them as they were.
TEST(Refinement, KeptLinksGeometryRefinesAsTheFullEstimate) {
  const Scene scene = load_scene("cornell");
  for (const std::string name : {"bf", "error", "power"}) {
    for (const Clustering mode : {Clustering::none, Clustering::oriented}) {
      const auto oracle = make_oracle(name);
      ASSERT_TRUE(oracle->scales_with_radiosity());
      const Uncached uncached(*oracle);
      std::vector<Hierarchy> h;
      for (const Oracle* o : {static_cast<const Oracle*>(oracle.get()),
                              static_cast<const Oracle*>(&uncached)}) {
        RefineParams p;
        p.oracle = o;
        p.eps = oracle->default_eps();
        p.min_area = 1e-3 * scene.total_area();
        p.clustering = mode;
        h.emplace_back(scene, p);
        h.back().build();
      }
      size_t links_before = 0;
      for (const double B : {0.1, 0.1, 0.3, 0.6}) {
        uint64_t refined[2];
        for (int k = 0; k < 2; ++k) {
          for (RGB& b : h[k].B) b = RGB::Constant(B);
          refined[k] = h[k].refine_again();
        }
        EXPECT_EQ(refined[0], refined[1]) << name << " B " << B;
        const Links &a = h[0].links(), &b = h[1].links();
        ASSERT_EQ(a.size(), b.size()) << name << " B " << B;
        EXPECT_TRUE(a.receiver == b.receiver && a.source == b.source && a.F == b.F)
            << name << " B " << B;
        EXPECT_EQ(a.receiver_begin, b.receiver_begin) << name << " B " << B;
        if (refined[0] == 0) {
          EXPECT_EQ(a.size(), links_before) << name << " B " << B;
        }
        links_before = a.size();
      }
      EXPECT_GT(links_before, 2000u) << name;  // the rounds refined
    }
  }
}

TEST(Refinement, LinkVisibilityIsExactInsideAConvexEnclosure) {
  const Scene scene = load_scene("furnace");
  Visibility vis(scene);
  // Two perpendicular faces sharing an edge, and two opposite faces: no blocker can exist.
  for (size_t a = 0; a < scene.patches.size(); ++a) {
    for (size_t b = 0; b < scene.patches.size(); ++b) {
      if (a == b) continue;
      EXPECT_EQ(link_visibility(vis, scene.patches[a].poly, scene.patches[b].poly, 16, 7 + a),
                1.0);
    }
  }
}

// A pair's two links (r <- s and s <- r) carry one visible fraction, traced once for both,
// so their occluded factors keep reciprocity as the unoccluded ones do: A_r F_rs = A_s F_sr
// to the float rounding of the stored factors (where two surfaces' integrals were computed
// apart, in different passes, to the 4 x 4 rule's 1e-6); a cluster link's factor and
// visibility come from one draw of point pairs for both directions. On the Cornell Box, whose
// blocks hide parts of most pairs, clustered and not, and on a closed room with floating boxes
// (the Cornell Box is too small to keep a cluster link: its nodes are all near).
TEST(Refinement, BothDirectionsOfAPairCarryOneVisibleFraction) {
  const Scene cornell = load_scene("cornell"), room = test::closed_room(12);
  struct Case {
    const Scene& scene;
    Clustering mode;
    size_t min_partial, min_cluster_pairs;  // what the case must have to compare
  };
  for (const Case& t :
       {Case{cornell, Clustering::none, 15, 0}, Case{cornell, Clustering::oriented, 15, 0},
        Case{room, Clustering::oriented, 0, 50}}) {
    const auto oracle = make_oracle("bf");
    RefineParams p;
    p.oracle = oracle.get();
    p.eps = oracle->default_eps();
    p.min_area = 2e-4 * t.scene.total_area();
    p.clustering = t.mode;
    Hierarchy h(t.scene, p);
    h.build();
    const Elements& el = h.elements();
    const Links& links = h.links();
    std::map<std::pair<uint32_t, uint32_t>, size_t> index;
    for (size_t i = 0; i < links.size(); ++i) index[{links.receiver[i], links.source[i]}] = i;
    size_t pairs = 0, partial = 0, cluster_pairs = 0;
    for (const auto& [rs, i] : index) {
      const auto it = index.find({rs.second, rs.first});
      if (it == index.end() || rs.first > rs.second) continue;
      const size_t j = it->second;
      ++pairs;
      if (links.V[i] > 0 && links.V[i] < 1) ++partial;
      if (el.is_cluster(rs.first) || el.is_cluster(rs.second)) ++cluster_pairs;
      EXPECT_EQ(links.V[i], links.V[j]) << rs.first << " " << rs.second;
      const double a = el.area(rs.first) * links.F[i], b = el.area(rs.second) * links.F[j];
      EXPECT_NEAR(a, b, 1e-5 * std::max(a, b)) << rs.first << " " << rs.second;
    }
    EXPECT_GT(pairs, 50u);
    EXPECT_GE(partial, t.min_partial);  // the blocks' shadows
    EXPECT_GE(cluster_pairs, t.min_cluster_pairs);
  }
}

// A block face standing on the floor sees only the floor in front of it: the floor behind its
// plane must not count as hidden pairs.
TEST(Refinement, LinkVisibilityCountsOnlyPairsInFrontOfEachOther) {
  Scene scene;
  scene.name = "wall on floor";
  scene.materials.push_back(Material{"white", RGB::Constant(0.5), RGB::Zero()});
  auto add = [&](const Polygon& poly) {
    Patch p;
    p.poly = poly;
    p.face = static_cast<int>(scene.faces.size());
    p.material = 0;
    p.rho = RGB::Constant(0.5);
    scene.faces.push_back(Face{static_cast<int>(scene.patches.size()), 1, 0, 0, poly.area});
    scene.patches.push_back(p);
  };
  // Floor y = 0 over x in [-1, 1]; a one-sided wall x = 0 facing +x; the wall's back
  // (x < 0) is closed by a second wall facing -x, so the floor's x < 0 half is hidden.
  add(make_quad(Vec3(-1, 0, 0), Vec3(-1, 0, 1), Vec3(1, 0, 1), Vec3(1, 0, 0)));
  add(make_quad(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 1), Vec3(0, 0, 1)));
  add(make_quad(Vec3(-0.01, 0, 1), Vec3(-0.01, 1, 1), Vec3(-0.01, 1, 0), Vec3(-0.01, 0, 0)));
  Visibility vis(scene);
  EXPECT_EQ(link_visibility(vis, scene.patches[1].poly, scene.patches[0].poly, 64, 1), 1.0);
  EXPECT_EQ(link_visibility(vis, scene.patches[0].poly, scene.patches[1].poly, 64, 2), 1.0);
}

// A floor and a wall hinged along the y axis (unit squares) and a screen standing on the floor
// at x = 1/2 that hides the floor's far half from the wall: by C-14 the kernel-weighted
// visible fraction is (1/2) F(1/2, 1, 1) / F(1, 1, 1) = 0.7308, while the disc-weighted rays
// (Visibility::weighted_fraction) give 0.64 (tests/kernels/test_visibility.cpp). A link is a
// near pair here, so its visibility must be the kernel's, in both directions.
TEST(Refinement, LinkVisibilityOfAHingedPairFollowsTheKernel) {
  Scene scene;
  scene.name = "hinged pair with a screen";
  const Polygon floor = make_quad(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0));
  const Polygon wall = make_quad(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 1), Vec3(0, 0, 1));
  const Polygon screen =
      make_quad(Vec3(0.5, -1, 0), Vec3(0.5, -1, 1), Vec3(0.5, 2, 1), Vec3(0.5, 2, 0));
  for (const Polygon& poly : {floor, wall, screen}) {
    Patch p;
    p.poly = poly;
    p.face = static_cast<int>(scene.patches.size());
    scene.patches.push_back(p);
  }
  const Visibility vis(scene);
  const double V = 0.5 * c14_perpendicular(0.5, 1, 1) / c14_perpendicular(1, 1, 1);
  const int K = 512;
  for (int direction = 0; direction < 2; ++direction) {
    double sum = 0, sum2 = 0;
    for (int k = 0; k < K; ++k) {
      const double v = direction == 0 ? link_visibility(vis, wall, floor, 16, 1000 + k)
                                      : link_visibility(vis, floor, wall, 16, 5000 + k);
      sum += v;
      sum2 += v * v;
    }
    const double mean = sum / K, sd = std::sqrt((sum2 - K * mean * mean) / (K - 1));
    // Normal to 5 standard errors (two-sided 6e-7), plus the ratio estimator's O(1/N) bias
    // (Visibility.KernelSampledShareWeighsTheHingeAsTheKernelDoes bounds it by 1e-2).
    EXPECT_NEAR(mean, V, 5 * sd / std::sqrt(K) + 1e-2) << "direction " << direction;
  }
}

}  // namespace
}  // namespace hrad
