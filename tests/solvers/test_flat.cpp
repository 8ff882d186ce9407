// The flat constant-element reference: furnace (analytic), solver agreement, per-emitter
// superposition, power balance, iteration limits.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "kernels/conditioning.h"
#include "kernels/visibility.h"
#include "solvers/flat.h"
#include "solvers/flat_system.h"
#include "solvers/form_factor_matrix.h"

namespace hrad {
namespace {

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

// Furnace: sum_j F_ij = 1 in a closed box, so B = E/(1-rho) on every element of every mesh.
// If the row sums are 1 - delta, B = E/(1 - rho(1 - delta)): a relative error of about
// rho delta/(1-rho), 9 delta at rho = 0.9. A form-factor tolerance of 1e-9 keeps delta well below
// 1e-7, and every solver's stopping residual (1e-12) is far below 1e-6.
class FlatFurnace : public ::testing::TestWithParam<std::tuple<double, std::string>> {};

TEST_P(FlatFurnace, BEqualsEOverOneMinusRho) {
  const auto [rho, solver] = GetParam();
  char name[32];
  std::snprintf(name, sizeof name, "furnace:%g", rho);
  const Scene scene = load_scene(name);
  FlatOptions o;
  o.subdiv = 2;
  o.solver = parse_name<FlatSolver>(solver, "solver");
  o.ff_tol = 1e-9;
  const Solution s = solve_flat(scene, o);
  ASSERT_TRUE(s.core_stats().converged);
  const double expected = 1.0 / (1.0 - rho);
  ASSERT_EQ(s.leaves.size(), 6u * 4u);
  for (size_t k = 0; k < s.leaves.size(); ++k) {
    for (int c = 0; c < 3; ++c) EXPECT_LT(rel(s.leaves.B[k][c], expected), 1e-6) << "leaf " << k;
  }
  for (const RGB& b : s.face_B) EXPECT_LT(rel(b[0], expected), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(AllSolvers, FlatFurnace,
                         ::testing::Combine(::testing::Values(0.5, 0.9),
                                            ::testing::Values("jacobi", "gauss-seidel",
                                                              "southwell", "direct")));

// One assembly of the Cornell Box at 8 x 8 elements a patch, four solvers on it.
class CornellFlat : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(load_scene("cornell"));
    elements_ = new std::vector<FFElement>(flat_elements(*scene_, 8));
    Visibility vis(*scene_);
    FFMatrixOptions fo;
    matrix_ = new FFMatrix(assemble_form_factors(*elements_, &vis, fo));
    const long n = long(elements_->size());
    rho_ = new Channels(n, 3);
    E_ = new Channels(n, 3);
    area_ = new Eigen::VectorXd(n);
    for (long i = 0; i < n; ++i) {
      const Patch& p = scene_->patches[(*elements_)[i].patch];
      rho_->row(i) = p.rho.matrix().transpose();
      E_->row(i) = p.E.matrix().transpose();
      (*area_)[i] = (*elements_)[i].poly.area;
    }
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete elements_;
    delete matrix_;
    delete rho_;
    delete E_;
    delete area_;
  }
  static Scene* scene_;
  static std::vector<FFElement>* elements_;
  static FFMatrix* matrix_;
  static Channels *rho_, *E_;
  static Eigen::VectorXd* area_;
};
Scene* CornellFlat::scene_;
std::vector<FFElement>* CornellFlat::elements_;
FFMatrix* CornellFlat::matrix_;
Channels* CornellFlat::rho_;
Channels* CornellFlat::E_;
Eigen::VectorXd* CornellFlat::area_;

// Each iterative solver stops at a residual of 1e-12; with a spectral radius of rho F below
// 0.8 the error is within a few times that, so 1e-8 relative agreement has a wide margin.
TEST_F(CornellFlat, FourSolversAgree) {
  const FlatSystem system(matrix_->F, *rho_, *area_);
  Channels ref;
  ASSERT_TRUE(system.direct(*E_, ref).converged);
  const double scale = ref.cwiseAbs().maxCoeff();
  for (const std::string solver : {"jacobi", "gauss-seidel", "southwell"}) {
    Channels B = *E_;
    const IterationReport r =
        system.solve(parse_name<FlatSolver>(solver, "solver"), *E_, B, 1e-12, 100000);
    EXPECT_TRUE(r.converged) << solver;
    EXPECT_LT(r.residual, 1e-12) << solver;
    for (long i = 0; i < B.rows(); ++i) {
      for (int c = 0; c < 3; ++c) {
        // Relative per element, with the largest B as the floor for elements near zero.
        EXPECT_LT(std::abs(B(i, c) - ref(i, c)) / std::max(std::abs(ref(i, c)), 1e-3 * scale),
                  1e-8)
            << solver << " element " << i << " channel " << c;
      }
    }
  }
}

TEST_F(CornellFlat, ReciprocityAndRowSums) {
  const RowMatrix& F = matrix_->F;
  const long n = F.rows();
  std::vector<bool> shadowed(static_cast<size_t>(n), false);
  for (const auto& [i, j] : matrix_->partial) shadowed[static_cast<size_t>(i)] = shadowed[static_cast<size_t>(j)] = true;
  long unshadowed = 0;
  for (long i = 0; i < n; ++i) unshadowed += shadowed[static_cast<size_t>(i)] ? 0 : 1;
  EXPECT_GT(unshadowed, 0) << "the tight bound must test some rows";
  for (long i = 0; i < n; ++i) {
    EXPECT_EQ(F(i, i), 0.0);
    // The box is open at the front, so light escapes: row sums are at most 1, to the factors'
    // tolerance where no pair of the row is partly hidden. A partly hidden pair's visible
    // fraction is a 16-ray estimate (Visibility::weighted_fraction, a ratio estimator whose
    // error can be either sign): those rows may exceed 1 by what their shadowed pairs' noise
    // adds up to, a few thousandths.
    EXPECT_LE(F.row(i).sum(), (shadowed[i] ? 1 + 5e-3 : 1 + 1e-4)) << i;
    for (long j = i + 1; j < n; ++j) {
      EXPECT_NEAR((*area_)[i] * F(i, j), (*area_)[j] * F(j, i),
                  1e-12 * (*area_)[i] * std::abs(F(i, j)) + 1e-300);
    }
  }
  EXPECT_GT(matrix_->partial.size(), 0u) << "the blocks must shadow something";
}

TEST_F(CornellFlat, IterationLimitIsReported) {
  const FlatSystem system(matrix_->F, *rho_, *area_);
  for (const std::string solver : {"jacobi", "gauss-seidel", "southwell"}) {
    Channels B = *E_;
    const IterationReport r =
        system.solve(parse_name<FlatSolver>(solver, "solver"), *E_, B, 1e-12, 2);
    EXPECT_FALSE(r.converged) << solver;
    EXPECT_GT(r.residual, 1e-12) << solver;
  }
}

// Power balance holds to rounding when B solves the system and F is reciprocal.
// The pieces conditioning cuts out of a patch share its n x n mesh: the Cornell Box's floor,
// cut along the two blocks into 20 pieces, gets elements of the floor's n x n size, not n x n
// each. Each element side is its piece's midline over a rounded count, so at most 1.5 times
// the floor's element side (area at most 2.25 times); they cover the pieces exactly.
TEST(Flat, PiecesCutByConditioningShareTheirPatchsMesh) {
  const Scene uncut = load_scene("cornell");
  Scene cut = uncut;
  conform_scene(cut);
  const int floor_face = uncut.patches[1].face;  // the floor (patch 1, as the shadow test)
  const double floor_area = uncut.patches[1].poly.area;
  const Face& face = cut.faces[static_cast<size_t>(floor_face)];
  ASSERT_GT(face.num_patches, 10) << "the floor must be cut";
  const int n = 8;
  const std::vector<FFElement> elements = flat_elements(cut, n);
  int count = 0;
  double area = 0, kept = 0;
  for (const FFElement& e : elements) {
    if (cut.patches[static_cast<size_t>(e.patch)].face != floor_face) continue;
    ++count;
    area += e.poly.area;
    EXPECT_LE(e.poly.area, 2.25 * floor_area / (n * n) * (1 + 1e-12));
  }
  for (int p = face.first_patch; p < face.first_patch + face.num_patches; ++p) {
    kept += cut.patches[static_cast<size_t>(p)].poly.area;
  }
  EXPECT_NEAR(area, kept, 1e-12 * floor_area);
  EXPECT_LT(count, 2 * n * n) << "n x n every piece would be " << face.num_patches * n * n;
  EXPECT_GT(count, n * n / 2);
  // The patches as given keep n x n each.
  EXPECT_EQ(flat_elements(uncut, n).size(), uncut.patches.size() * n * n);
}

TEST(Flat, PowerBalanceCornell) {
  const Scene scene = load_scene("cornell");
  FlatOptions o;
  o.subdiv = 3;
  const Solution s = solve_flat(scene, o);
  for (int c = 0; c < 3; ++c) {
    const double emitted = s.power.emitted[c];
    EXPECT_GT(emitted, 0);
    EXPECT_NEAR(s.power.absorbed[c] + s.power.escaped[c], emitted, 1e-6 * emitted);
    EXPECT_GT(s.power.escaped[c], 0) << "the Cornell Box is open at the front";
  }
}

// The link rule (--flat-quadrature): far pairs by a fixed 2 x 2 Gauss rule over the receiver,
// near ones by the contour integral. At a distance of at least the sum of the two sizes the
// point factor varies smoothly over the receiver and the degree-3 rule is off by a few 1e-3
// relative at worst (measured: 0.22% on the worst face of Cornell 6 x 6). It took a ninth of
// the adaptive kernel's point factors when its near pairs were integrated by the area rule
// too; kernel_evaluations now counts their closed-form line integrals, each about a quarter of
// a point factor's cost (bench_kernels: 31 ns against 121 ns), and the rule half as many
// evaluations as the adaptive kernel (4.2 M against 8.1 M).
TEST(Flat, LinkRuleAgreesWithTheAdaptiveKernelAtAFractionOfItsCost) {
  const Scene scene = load_scene("cornell");
  FlatOptions o;
  o.subdiv = 6;
  o.visibility = false;
  const Solution adaptive = solve_flat(scene, o);
  o.quadrature = 2;
  const Solution rule = solve_flat(scene, o);
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(rule.face_B[f][c] / adaptive.face_B[f][c], 1, 5e-3) << "face " << f;
    }
  }
  EXPECT_LT(3 * rule.core_stats().kernel_evaluations, 2 * adaptive.core_stats().kernel_evaluations);
}

// Two lights: the per-emitter solutions, each one back-substitution on the kept LU, add up to
// the full solution (linearity; rounding only).
TEST(Flat, PerEmitterSolutionsAddUp) {
  const std::string dir = ::testing::TempDir();
  const std::string obj = dir + "/two_lights.obj", mtl = dir + "/two_lights.mtl";
  std::ofstream(mtl) << "newmtl wall\nKd 0.5 0.6 0.7\nnewmtl lamp\nKd 0.3 0.3 0.3\nKe 1 2 3\n"
                        "newmtl lamp2\nKd 0.2 0.2 0.2\nKe 3 1 0.5\n";
  // A closed unit box, faces inward; floor and ceiling emit.
  std::ofstream(obj) << "mtllib two_lights.mtl\n"
                        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                        "usemtl lamp\nf 1 5 6 2\nusemtl lamp2\nf 4 3 7 8\n"
                        "usemtl wall\nf 1 4 8 5\nf 2 6 7 3\nf 1 2 3 4\nf 5 8 7 6\n";
  const Scene scene = load_scene(obj);
  FlatOptions o;
  o.subdiv = 2;
  o.per_emitter = true;
  const Solution s = solve_flat(scene, o);
  const auto& lights = s.extra["per_emitter"];
  ASSERT_EQ(lights.size(), 2u);
  EXPECT_EQ(s.flat_stats().factorizations, 3);
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    for (int c = 0; c < 3; ++c) {
      double sum = 0;
      for (const auto& l : lights) sum += l["radiosity"][f][c].get<double>();
      EXPECT_NEAR(sum, s.face_B[f][c], 1e-10 * s.face_B[f][c]) << "face " << f;
    }
  }
}

}  // namespace
}  // namespace hrad
