// A system that is not a contraction must be reported where it grows, not returned. With
// visibility off, a floor and a ceiling 1 cm apart, each doubled by a copy 1 mm behind it, see
// both copies of the other whole: each bounce multiplies the light by rho times a factor sum
// near 2, and at rho 0.95 every solver runs away (this is what faces too close for the rays to
// resolve did, when such segments counted as visible). Each solver must stop with "diverged",
// name a leaf where the growth starts (rho times its factor sum above 1) and its largest
// link, and never return an infinity.
#include <gtest/gtest.h>

#include <string>

#include "scene/obj_import.h"
#include "solvers/hierarchical.h"

namespace hrad {
namespace {

Scene doubled_plates() {
  const std::string obj =
      "mtllib m.mtl\n"
      "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\n"                  // floor, facing +y
      "v 0 0.001 0\nv 1 0.001 0\nv 1 0.001 1\nv 0 0.001 1\n"  // its copy above it
      "v 0 0.011 0\nv 1 0.011 0\nv 1 0.011 1\nv 0 0.011 1\n"  // ceiling, facing -y
      "v 0 0.012 0\nv 1 0.012 0\nv 1 0.012 1\nv 0 0.012 1\n"  // its copy above it
      "usemtl lamp\nf 1 4 3 2\nusemtl white\nf 5 8 7 6\nf 9 10 11 12\nf 13 14 15 16\n";
  const std::string mtl =
      "newmtl lamp\nKd 0.95 0.95 0.95\nKe 1 1 1\nnewmtl white\nKd 0.95 0.95 0.95\n";
  return import_obj(NamedText{"doubled.obj", obj}, [&](const std::string&, std::string*) {
    return std::optional<NamedText>(NamedText{"m.mtl", mtl});
  });
}

TEST(Divergence, EverySolverNamesTheLeafAndLinkWhereTheGrowthStarts) {
  const Scene scene = doubled_plates();
  for (const std::string solver : {"gather-gs", "gather-jacobi", "shoot"}) {
    SCOPED_TRACE(solver);
    HierarchicalOptions o;
    o.solver = parse_name<HierSolver>(solver, "solver");
    o.visibility = false;  // the copies behind are not hidden
    const Solution sol = solve_hierarchical(scene, o);
    const HierarchicalStats& st = sol.hierarchical_stats();
    EXPECT_FALSE(st.converged);
    EXPECT_EQ(st.stopped_by, "diverged");
    ASSERT_FALSE(st.warnings.empty());
    const std::string w = st.warnings.back();
    EXPECT_NE(w.find("the growth starts at leaf"), std::string::npos) << w;
    EXPECT_NE(w.find("rho times its factor sum is"), std::string::npos) << w;
    EXPECT_NE(w.find("its largest link is from source"), std::string::npos) << w;
    for (const RGB& b : sol.face_B) EXPECT_TRUE(b.isFinite().all());
  }
}

}  // namespace
}  // namespace hrad
