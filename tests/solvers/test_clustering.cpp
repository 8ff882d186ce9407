// Clustering through the whole method: closed scenes keep their energy, the clustered answer
// stays with the unclustered one, every solver agrees on a clustered hierarchy, and the answer
// does not depend on the thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "scene/obj_import.h"
#include "solvers/hierarchical.h"
#include "tests/hierarchy/cluster_scenes.h"
#include "util/check.h"

namespace hrad {
namespace {

// Area-weighted L1 over the faces of B summed over channels, relative to b.
double l1(const Solution& a, const Solution& b, const Scene& scene) {
  double num = 0, den = 0;
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    const double A = scene.faces[f].area;
    num += A * (a.face_B[f] - b.face_B[f]).abs().sum();
    den += A * b.face_B[f].abs().sum();
  }
  return num / den;
}

double escaped_fraction(const Solution& s) {
  return s.power.escaped.sum() / s.power.emitted.sum();
}

HierarchicalOptions options(const std::string& clustering, const std::string& solver = "gather-gs") {
  HierarchicalOptions o;
  o.clustering = parse_clustering(clustering);
  o.solver = parse_name<HierSolver>(solver, "solver");
  o.tol = 1e-8;
  return o;
}

// The closed room: 96 wall tiles and 18 floating boxes. Escaped power is what the method loses
// (positive) or creates (negative); the bound on creation is 0.5% of the emission.
// Unclustered it is within 1% (the far pairs' fixed-rule factors and 16 rays a pair). Oriented
// clusters stay within 2% of it in energy and in the answer (L1 over faces); isotropic ones
// lose more (4.3% of the emission, L1 2.5% when this was written): a box's faces are treated
// as if facing every way, so what the box receives from above reaches its sides and what its
// top would reflect up is spread over all directions, into the floor. The bounds keep that
// loss measured, and below 6%.
TEST(Clustering, ClosedRoomKeepsItsEnergyAndTheUnclusteredAnswer) {
  const Scene scene = test::closed_room(18);
  const Solution none = solve_hierarchical(scene, options("none"));
  EXPECT_LT(std::abs(escaped_fraction(none)), 0.01);
  for (const char* mode : {"isotropic", "oriented"}) {
    const bool oriented = std::string(mode) == "oriented";
    const Solution s = solve_hierarchical(scene, options(mode));
    EXPECT_GT(s.hierarchical_stats().clusters, 0u) << mode;
    EXPECT_GT(s.hierarchical_stats().cluster_links, 0u) << mode;
    EXPECT_GE(escaped_fraction(s), -0.005) << mode << ": energy created";
    EXPECT_LT(escaped_fraction(s), oriented ? 0.02 : 0.06) << mode << ": energy lost";
    EXPECT_LT(l1(s, none, scene), oriented ? 0.02 : 0.04) << mode;
    EXPECT_TRUE(s.core_stats().converged) << mode;
    EXPECT_LT(s.hierarchical_stats().power_imbalance, 1e-5) << mode;
  }
}

// Gather (Jacobi and Gauss-Seidel) and shoot solve one linear system on one hierarchy; to
// their tolerance they must give the same B (max-refinements 0 keeps the hierarchy fixed).
TEST(Clustering, EverySolverGivesTheSameAnswerOnAClusteredHierarchy) {
  const Scene scene = test::closed_room(9);
  for (const char* mode : {"isotropic", "oriented"}) {
    HierarchicalOptions o = options(mode);
    o.max_refinements = 0;
    const Solution gs = solve_hierarchical(scene, o);
    o.solver = HierSolver::gather_jacobi;
    const Solution jacobi = solve_hierarchical(scene, o);
    o.solver = HierSolver::shoot;
    const Solution shot = solve_hierarchical(scene, o);
    EXPECT_LT(l1(jacobi, gs, scene), 1e-5) << mode;
    EXPECT_LT(l1(shot, gs, scene), 1e-5) << mode;
    EXPECT_EQ(jacobi.hierarchical_stats().links, gs.hierarchical_stats().links);
  }
}

TEST(Clustering, SameAnswerWithOneAndTwoThreads) {
  const Scene scene = test::closed_room(12);
  for (const char* mode : {"isotropic", "oriented"}) {
    Solution one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = solve_hierarchical(scene, options(mode));
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = solve_hierarchical(scene, options(mode));
    }
    ASSERT_EQ(one.leaves.size(), two.leaves.size()) << mode;
    for (size_t i = 0; i < one.leaves.size(); ++i) {
      ASSERT_EQ((one.leaves.B[i] - two.leaves.B[i]).abs().maxCoeff(), 0.0) << mode << " leaf " << i;
    }
    EXPECT_EQ(one.hierarchical_stats().links, two.hierarchical_stats().links);
  }
}

// The budget holds from the first link on: with clusters there is no all-pairs phase before it.
TEST(Clustering, LinkBudgetHoldsFromTheRootLink) {
  const Scene scene = test::closed_room(18);
  HierarchicalOptions o = options("isotropic");
  o.max_links = 500;
  const Solution s = solve_hierarchical(scene, o);
  EXPECT_LE(s.hierarchical_stats().links, 500u);
  EXPECT_EQ(s.hierarchical_stats().refinement_stopped_by, "max_links");
}

// --cluster-rays: the rays of the links with a cluster at an end, at most --rays. The closed room
// at 8 (the default) and 16: about as many rays (few of its links have a cluster end: 7.18 M
// against 7.23 M before the factor-sum check, whose refinement follows the visible fractions
// and now moves the count by more than that, 8.52 M against 8.51 M; the bound is 1%), the same
// answer within the noise of the visible fractions (L1 0.024% between the two when written; the
// bound, 0.25%, is an eighth of the 2% the closed-room test above allows from the unclustered
// answer), energy kept.
TEST(Clustering, ClusterRaysTraceFewerRaysForTheSameAnswer) {
  const Scene scene = test::closed_room(18);
  HierarchicalOptions o = options("oriented");
  const Solution eight = solve_hierarchical(scene, o);
  o.cluster_rays = 16;
  const Solution sixteen = solve_hierarchical(scene, o);
  o.rays = 8;  // the cap: --rays 8 traces 8 a cluster link whatever cluster_rays says
  const Solution capped = solve_hierarchical(scene, o);
  o.cluster_rays = 8;
  const Solution eight_both = solve_hierarchical(scene, o);
  EXPECT_LT(static_cast<double>(eight.core_stats().rays),
            1.01 * static_cast<double>(sixteen.core_stats().rays));
  EXPECT_LT(l1(eight, sixteen, scene), 0.0025);
  EXPECT_GE(escaped_fraction(eight), -0.005);
  EXPECT_LT(escaped_fraction(eight), 0.02);
  EXPECT_EQ(capped.core_stats().rays, eight_both.core_stats().rays);
  EXPECT_EQ(l1(capped, eight_both, scene), 0.0);
  for (const int bad : {0, 65}) {
    o.cluster_rays = bad;
    EXPECT_THROW(solve_hierarchical(scene, o), InputError) << bad;
  }
}

// Cornell Box: clustered within 1% of unclustered at the defaults (the criterion).
TEST(Clustering, CornellClusteredWithinOnePercentOfUnclustered) {
  const Scene scene = load_scene("cornell");
  HierarchicalOptions o;
  o.clustering = Clustering::none;
  const Solution none = solve_hierarchical(scene, o);
  for (const char* mode : {"isotropic", "oriented"}) {
    o.clustering = parse_clustering(mode);
    const Solution s = solve_hierarchical(scene, o);
    EXPECT_LT(l1(s, none, scene), 0.01) << mode;
  }
}

// A room (a closed cube of side 10, faces turned in, its ceiling emitting) around a closed
// cube of side 2 floating in it, every face two-sided: the room's backs face out into nothing
// and the small cube's backs in, where no light gets. Those are dark, but for the ceiling's
// back, which emits too (out of the room: half the emission escapes): 11 faces, 524 of the
// 1,248 m².
Scene two_sided_box_in_room() {
  std::string obj = "mtllib m.mtl\n";
  int vertices = 0;
  const auto cube = [&](double lo, double hi, bool inward, bool lamp_on_top) {
    std::vector<Vec3> c;
    for (int i = 0; i < 8; ++i) {
      c.push_back(Vec3((i & 1) ? hi : lo, (i & 2) ? hi : lo, (i & 4) ? hi : lo));
      obj += "v " + std::to_string(c.back().x()) + " " + std::to_string(c.back().y()) + " " +
             std::to_string(c.back().z()) + "\n";
    }
    const int quads[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
    for (int f = 0; f < 6; ++f) {
      std::vector<int> q(quads[f], quads[f] + 4);
      const Polygon p = make_quad(c[q[0]], c[q[1]], c[q[2]], c[q[3]]);
      const bool faces_out = p.normal.dot(p.centroid) > 0;  // both cubes are about the origin
      if (faces_out == inward) std::reverse(q.begin(), q.end());
      obj += std::string("usemtl ") + (lamp_on_top && f == 1 ? "lamp" : "white") + "\nf";
      for (int i : q) obj += " " + std::to_string(vertices + i + 1);
      obj += "\n";
    }
    vertices += 8;
  };
  cube(-5, 5, /*inward=*/true, /*lamp_on_top=*/true);  // quad 1 is z = 5, the ceiling
  cube(-1, 1, /*inward=*/false, false);
  const std::string mtl = "newmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\nnewmtl white\nKd 0.7 0.7 0.7\n";
  ImportOptions io;
  io.two_sided = true;
  return import_obj(
      NamedText{"box_in_room.obj", obj},
      [&](const std::string&, std::string*) {
        return std::optional<NamedText>(NamedText{"m.mtl", mtl});
      },
      io);
}

TEST(Clustering, DarkPatchesStayOutOfTheLinksWithBZero) {
  const Scene scene = two_sided_box_in_room();
  ASSERT_EQ(scene.faces.size(), 24u);
  ASSERT_EQ(scene.patches.size(), 24u);
  for (const char* mode : {"none", "oriented"}) {
    const Solution s = solve_hierarchical(scene, options(mode));
    const HierarchicalStats& st = s.hierarchical_stats();
    EXPECT_EQ(st.dark_patches, 11u) << mode;
    EXPECT_NEAR(st.dark_area_fraction, 524.0 / 1248.0, 1e-12) << mode;
    for (size_t f = 0; f < scene.faces.size(); ++f) {
      const bool emits =
          scene.patches[static_cast<size_t>(scene.faces[f].first_patch)].E.maxCoeff() > 0;
      if (scene.faces[f].side == 1 && !emits) {
        EXPECT_EQ(s.face_B[f].maxCoeff(), 0.0) << mode << " face " << f;
      } else {
        EXPECT_GT(s.face_B[f].minCoeff(), 0.0) << mode << " face " << f;
      }
    }
    // The ceiling's back sends half the emission out; the rest stays, but for the method's
    // error.
    EXPECT_LT(std::abs(escaped_fraction(s) - 0.5), 0.01) << mode;
  }
  HierarchicalOptions keep = options("oriented");
  keep.dark_rays = 0;
  EXPECT_EQ(solve_hierarchical(scene, keep).hierarchical_stats().dark_patches, 0u);
}

}  // namespace
}  // namespace hrad
