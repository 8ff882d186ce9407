// The options table (solvers/options.h) as the one source of every default and range: the
// method structs' defaults are the table's typed defaults, the methods check their structs
// against the table's ranges, the enumerations' names are the table's choices, and solve() is
// the entry point that checks the scene and hands back what callers look inside.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hierarchy/cluster.h"
#include "solvers/options.h"
#include "util/check.h"

namespace hrad {
namespace {

// The message of the InputError f throws ("" if none).
template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const OptionSpec<SolveOptions>& row(const std::string& name) {
  const OptionSpec<SolveOptions>* r = find_option(name);
  EXPECT_NE(r, nullptr) << name;
  return *r;
}

SolveOptions for_method(Method m) {
  SolveOptions o;
  o.method = m;
  return o;
}

TEST(Options, StructDefaultsAreTheTableDefaults) {
  int typed = 0;
  for (const auto& r : solve_option_table().rows()) {
    if (r.name == "method") {
      EXPECT_EQ(r.get(SolveOptions{}), r.default_value);
      continue;
    }
    for (const Method m : {Method::flat, Method::hierarchical}) {
      if (!(r.methods & (m == Method::flat ? kFlat : kHierarchical))) continue;
      const std::optional<OptionValue> held = r.get(for_method(m));
      if (r.default_value) {
        ASSERT_TRUE(held.has_value()) << r.name;
        EXPECT_EQ(*held, *r.default_value) << r.name << " for " << name_of(m);
        ++typed;
      }
    }
  }
  EXPECT_GE(typed, 30);  // 25 rows, the shared ones checked for both methods
  // The defaults that depend on the method: each method's struct holds its own, and the text
  // names both.
  EXPECT_EQ(row("tol").get(for_method(Method::flat)), OptionValue(kFlatTol));
  EXPECT_EQ(row("tol").get(for_method(Method::hierarchical)), OptionValue(kHierTol));
  EXPECT_EQ(row("max-iterations").get(for_method(Method::flat)),
            OptionValue(int64_t{kFlatMaxIterations}));
  EXPECT_EQ(row("max-iterations").get(for_method(Method::hierarchical)),
            OptionValue(int64_t{kHierMaxIterations}));
  EXPECT_EQ(row("solver").get(for_method(Method::flat)), OptionValue(std::string("direct")));
  EXPECT_EQ(row("solver").get(for_method(Method::hierarchical)),
            OptionValue(std::string("gather-gs")));
  EXPECT_EQ(row("tol").default_text, "1e-6 (hierarchical), 1e-12 (flat)");
  EXPECT_EQ(row("solver").default_text, "direct (flat), gather-gs (hierarchical)");
  // Unset where the struct says so: the oracle's eps, no absolute area, the default budget.
  EXPECT_FALSE(row("eps").get(SolveOptions{}).has_value());
  EXPECT_FALSE(row("min-area-abs").get(SolveOptions{}).has_value());
  EXPECT_FALSE(row("max-memory").get(SolveOptions{}).has_value());
}

TEST(Options, DefaultTextIsMadeFromTheTypedDefault) {
  for (const auto& r : solve_option_table().rows()) {
    if (!r.default_value || r.default_text.find('(') != std::string::npos) continue;
    EXPECT_EQ(r.default_text, default_value_text(*r.default_value)) << r.name;
  }
  EXPECT_EQ(row("min-area").default_text, "2e-4");
  EXPECT_EQ(row("balance-rays").default_text, "65536");
  EXPECT_EQ(row("cluster-separation").default_text, "3");
  EXPECT_EQ(default_number_text(1e-6), "1e-6");
  EXPECT_EQ(default_number_text(1e-4), "1e-4");
  EXPECT_EQ(default_number_text(0.5), "0.5");
  EXPECT_EQ(default_number_text(1.05), "1.05");
  EXPECT_EQ(default_number_text(1e-12), "1e-12");
  EXPECT_EQ(default_number_text(1e20), "1e20");
}

// --quadrature said 1..16 in the table and 1..64 in the hierarchical solver's own check; the
// flat method's link rule 0..16. One limit now, kMaxQuadrature (kernels/form_factor.h), and the
// solvers check their structs by the table's rows.
TEST(Options, QuadratureHasOneLimitForTheTableAndBothMethods) {
  EXPECT_EQ(row("quadrature").max, kMaxQuadrature);
  EXPECT_EQ(row("flat-quadrature").max, kMaxQuadrature);
  HierarchicalOptions h;
  h.quadrature = kMaxQuadrature;
  EXPECT_EQ(input_error_of([&] { check_method_options(h); }), "");
  h.quadrature = kMaxQuadrature + 1;
  EXPECT_EQ(input_error_of([&] { check_method_options(h); }),
            "--quadrature: 17 is out of range [1, 16]");
  FlatOptions f;
  f.quadrature = kMaxQuadrature + 1;
  EXPECT_EQ(input_error_of([&] { check_method_options(f); }),
            "--flat-quadrature: 17 is out of range [0, 16]");
  // The methods' own entry points refuse it too, before any work.
  const Scene scene = load_scene("furnace");
  EXPECT_NE(input_error_of([&] { solve_hierarchical(scene, h); }), "");
  EXPECT_NE(input_error_of([&] { solve_flat(scene, f); }), "");
}

TEST(Options, MethodStructsFilledByHandAreCheckedByTheTable) {
  HierarchicalOptions h;
  h.rays = 0;
  EXPECT_EQ(input_error_of([&] { check_method_options(h); }),
            "--rays: 0 is out of range [1, 1048576]");
  h = HierarchicalOptions{};
  h.oracle = "nope";
  EXPECT_EQ(input_error_of([&] { check_method_options(h); }),
            "--oracle: 'nope' is not one of f, bf, error, power");
  h = HierarchicalOptions{};
  h.cluster_separation = 0.5;
  EXPECT_EQ(input_error_of([&] { check_method_options(h); }),
            "--cluster-separation: 0.5 is out of range [1, 1000]");
  // A SolveOptions filled by hand is checked as one filled through set_option.
  SolveOptions s;
  s.method = Method::flat;
  s.flat.subdiv = 0;
  EXPECT_EQ(input_error_of([&] { check_solve_options(s); }),
            "--flat-subdiv: 0 is out of range [1, 256]");
}

TEST(Options, SharedOptionsSetBothMethodsWhateverTheOrder) {
  SolveOptions o;
  set_option(o, "--no-visibility", true);
  set_option(o, "--rays", int64_t{8});
  set_option(o, "--seed", int64_t{7});
  set_option(o, "--tol", 1e-9);
  EXPECT_FALSE(o.flat.visibility);
  EXPECT_FALSE(o.hier.visibility);
  EXPECT_EQ(o.flat.rays, 8);
  EXPECT_EQ(o.hier.rays, 8);
  EXPECT_EQ(o.flat.seed, 7u);
  EXPECT_EQ(o.hier.seed, 7u);
  EXPECT_EQ(o.balance.seed, 7u);
  EXPECT_EQ(o.seed(), 7u);
  EXPECT_EQ(o.flat.tol, 1e-9);
  EXPECT_EQ(o.hier.tol, 1e-9);
}

TEST(Options, SolverNamesAreTheMethodsNameTables) {
  std::vector<std::string> names = names_of<FlatSolver>();
  for (const std::string& n : names_of<HierSolver>()) names.push_back(n);
  EXPECT_EQ(row("solver").choices, names);
  EXPECT_EQ(row("method").choices, names_of<Method>());
  EXPECT_EQ(row("clustering").choices, names_of<Clustering>());
  for (const FlatSolver s :
       {FlatSolver::jacobi, FlatSolver::gauss_seidel, FlatSolver::southwell, FlatSolver::direct}) {
    EXPECT_EQ(from_name<FlatSolver>(name_of(s)), s);
  }
  for (const HierSolver s : {HierSolver::gather_jacobi, HierSolver::gather_gs, HierSolver::shoot}) {
    EXPECT_EQ(from_name<HierSolver>(name_of(s)), s);
  }
  EXPECT_EQ(parse_clustering("isotropic"), Clustering::isotropic);
  EXPECT_STREQ(clustering_name(Clustering::oriented), "oriented");
  // A solver of the other method, whichever order the two options came in.
  for (const bool method_first : {true, false}) {
    SolveOptions o;
    if (method_first) set_option(o, "--method", std::string("flat"));
    set_option(o, "--solver", std::string("gather-gs"));
    if (!method_first) set_option(o, "--method", std::string("flat"));
    EXPECT_EQ(input_error_of([&] { check_solve_options(o); }),
              "--solver: 'gather-gs' is not a flat solver: use jacobi, gauss-seidel, southwell "
              "or direct");
  }
  SolveOptions o;
  set_option(o, "--solver", std::string("jacobi"));
  EXPECT_EQ(input_error_of([&] { check_solve_options(o); }),
            "--solver: 'jacobi' is not a hierarchical solver: use gather-jacobi, gather-gs or "
            "shoot");
}

// A scene whose one face does not emit.
Scene dark_scene() {
  Scene scene = load_scene("furnace");
  Scene dark;
  dark.name = "dark";
  dark.materials = scene.materials;
  for (Material& m : dark.materials) m.Ke = RGB::Zero();
  dark.faces = scene.faces;
  dark.patches = scene.patches;
  for (Patch& p : dark.patches) p.E = RGB::Zero();
  return dark;
}

TEST(Solve, RefusesASceneWithoutEmitterOrPatches) {
  const Scene dark = dark_scene();
  ASSERT_FALSE(dark.has_emitter());
  const std::string no_emitter = input_error_of([&] { check_solvable(dark); });
  EXPECT_NE(no_emitter.find("dark: the scene has no emitter"), std::string::npos) << no_emitter;
  for (const Method m : {Method::flat, Method::hierarchical}) {
    EXPECT_EQ(input_error_of([&] { solve(dark, for_method(m)); }), no_emitter) << name_of(m);
  }
  Scene empty;
  empty.name = "empty";
  EXPECT_NE(input_error_of([&] { check_solvable(empty); }).find("empty: the scene has no patches"),
            std::string::npos);
}

TEST(Solve, KeepsTheHierarchicalSolverAndReportsFlatProgress) {
  const Scene scene = load_scene("furnace");
  std::unique_ptr<HierarchicalSolver> kept;
  SolveOptions h;
  set_option(h, "--max-refinements", int64_t{1});
  const Solution hier = solve(scene, h, {}, nullptr, &kept);
  ASSERT_NE(kept, nullptr);
  EXPECT_EQ(kept->hierarchy().links().size(), hier.hierarchical_stats().links);
  SolveOptions f;
  set_option(f, "--method", std::string("flat"));
  set_option(f, "--flat-subdiv", int64_t{3});
  std::vector<std::string> messages;
  solve(
      scene, f, [&](const std::string& m) { messages.push_back(m); }, nullptr, &kept);
  EXPECT_EQ(kept, nullptr);
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages.back(), "flat form-factor matrix, 54 elements: 100%");
}

}  // namespace
}  // namespace hrad
