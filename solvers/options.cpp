#include "solvers/options.h"

#include <cmath>
#include <limits>
#include <type_traits>

#include "hierarchy/cluster.h"
#include "hierarchy/oracle.h"
#include "kernels/thread_limit.h"
#include "solvers/final_gather.h"
#include "solvers/trust.h"
#include "util/check.h"
#include "util/names.h"

namespace hrad {

namespace {

using Spec = OptionSpec<SolveOptions>;
using Setter = void (*)(SolveOptions&, const OptionValue&);
using Getter = std::optional<OptionValue> (*)(const SolveOptions&);

const std::string& as_text(const OptionValue& v) { return std::get<std::string>(v); }
bool as_flag(const OptionValue& v) { return std::get<bool>(v); }

// A checked value into a field of its type, and back (an enumeration by its name table).
template <class T>
void assign(T& field, const OptionValue& v) {
  if constexpr (std::is_same_v<T, bool>) {
    field = as_flag(v);
  } else if constexpr (std::is_enum_v<T>) {
    const std::optional<T> e = from_name<T>(as_text(v));
    HRAD_CHECK(e.has_value());  // the row's choices are the table's names
    field = *e;
  } else if constexpr (std::is_integral_v<T>) {
    field = static_cast<T>(option_int(v));
  } else if constexpr (std::is_floating_point_v<T>) {
    field = option_real(v);
  } else {
    field = as_text(v);
  }
}
template <class T>
OptionValue value_of(const T& field) {
  if constexpr (std::is_same_v<T, bool>) {
    return field;
  } else if constexpr (std::is_enum_v<T>) {
    return std::string(name_of(field));
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<int64_t>(field);
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<double>(field);
  } else {
    return field;
  }
}

// The field Inner of the struct Outer of SolveOptions (Outer null: a field of SolveOptions).
template <auto Outer, auto Inner>
struct Field {
  static auto& of(SolveOptions& o) {
    if constexpr (std::is_null_pointer_v<decltype(Outer)>) {
      return o.*Inner;
    } else {
      return (o.*Outer).*Inner;
    }
  }
  static const auto& of(const SolveOptions& o) { return of(const_cast<SolveOptions&>(o)); }
  static void set(SolveOptions& o, const OptionValue& v) { assign(of(o), v); }
  static std::optional<OptionValue> get(const SolveOptions& o) { return value_of(of(o)); }
};
template <auto Inner>
using Flat = Field<&SolveOptions::flat, Inner>;
template <auto Inner>
using Hier = Field<&SolveOptions::hier, Inner>;

// An option both methods take: set in both structs, read from the method's.
template <auto FlatField, auto HierField>
struct Both {
  static void set(SolveOptions& o, const OptionValue& v) {
    assign(o.flat.*FlatField, v);
    assign(o.hier.*HierField, v);
  }
  static std::optional<OptionValue> get(const SolveOptions& o) {
    return o.method == Method::flat ? value_of(o.flat.*FlatField) : value_of(o.hier.*HierField);
  }
};

Spec row(std::string name, OptionType type, double lo, double hi, std::vector<std::string> choices,
         std::optional<OptionValue> def, std::string def_text, unsigned methods, std::string help,
         Setter set, Getter get) {
  return option_row(std::move(name), type, lo, hi, std::move(choices), std::move(def),
                    std::move(def_text), methods, std::move(help), set, get);
}
// Rows whose default is their typed value's text.
template <class T>
Spec integer(std::string name, double lo, double hi, T def, unsigned methods, std::string help,
             Setter set, Getter get) {
  return row(std::move(name), OptionType::integer, lo, hi, {}, int64_t(def), "", methods,
             std::move(help), set, get);
}
Spec real(std::string name, double lo, double hi, double def, unsigned methods, std::string help,
          Setter set, Getter get) {
  return row(std::move(name), OptionType::real, lo, hi, {}, def, "", methods, std::move(help), set,
             get);
}
Spec text(std::string name, std::vector<std::string> choices, std::string def, unsigned methods,
          std::string help, Setter set, Getter get) {
  std::optional<OptionValue> value;
  if (!def.empty()) value = def;
  return row(std::move(name), OptionType::text, 0, 0, std::move(choices), std::move(value), "",
             methods, std::move(help), set, get);
}
Spec flag(std::string name, unsigned methods, std::string help, Setter set, Getter get) {
  return row(std::move(name), OptionType::flag, 0, 0, {}, false, "", methods, std::move(help), set,
             get);
}
// A row whose default's words say more than its value ("0 (none)").
Spec with_words(Spec s, std::string words) {
  s.default_text = std::move(words);
  return s;
}
// A row whose default is no one value: it depends on the method, or it is not a value ("the
// oracle's").
Spec words_only(Spec s, std::string words) {
  s.default_value.reset();
  s.default_text = std::move(words);
  return s;
}

// "1e-6 (hierarchical), 1e-12 (flat)": a default that depends on the method.
std::string per_method(const std::string& hierarchical, const std::string& flat) {
  return hierarchical + " (hierarchical), " + flat + " (flat)";
}

std::vector<std::string> solver_names() {
  std::vector<std::string> names = names_of<FlatSolver>();
  for (const std::string& n : names_of<HierSolver>()) names.push_back(n);
  return names;
}

// "a, b, c".
std::string listed(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::vector<Spec> make_rows() {
  const double inf = std::numeric_limits<double>::infinity();
  return {
      text("method", names_of<Method>(), name_of(Method::hierarchical), kAllMethods, "the method",
           &Field<nullptr, &SolveOptions::method>::set,
           &Field<nullptr, &SolveOptions::method>::get),
      words_only(text(
                     "solver", solver_names(), "", kAllMethods,
                     "flat: " + listed(names_of<FlatSolver>()) +
                         "; hierarchical: " + listed(names_of<HierSolver>()),
                     [](SolveOptions& o, const OptionValue& v) {
                       if (const auto f = from_name<FlatSolver>(as_text(v))) {
                         o.flat.solver = *f;
                         o.solver_of = Method::flat;
                       } else {
                         assign(o.hier.solver, v);
                         o.solver_of = Method::hierarchical;
                       }
                     },
                     [](const SolveOptions& o) -> std::optional<OptionValue> {
                       return o.method == Method::flat ? value_of(o.flat.solver)
                                                       : value_of(o.hier.solver);
                     }),
                 std::string(name_of(kFlatSolver)) + " (flat), " + name_of(kHierSolver) +
                     " (hierarchical)"),
      with_words(integer("threads", 0, kMaxThreads, 0, kAllMethods,
                         "worker threads; the answer does not depend on their number",
                         &Field<nullptr, &SolveOptions::threads>::set,
                         &Field<nullptr, &SolveOptions::threads>::get),
                 "0 (all cores)"),
      integer(
          "seed", 0, kMaxOptionCount, kDefaultSeed, kAllMethods, "seed of every random number",
          [](SolveOptions& o, const OptionValue& v) {
            Both<&FlatOptions::seed, &HierarchicalOptions::seed>::set(o, v);
            assign(o.balance.seed, v);
          },
          &Both<&FlatOptions::seed, &HierarchicalOptions::seed>::get),
      integer("rays", 1, kMaxRays, kVisibilityRays, kAllMethods,
              "visibility rays per element pair or link",
              &Both<&FlatOptions::rays, &HierarchicalOptions::rays>::set,
              &Both<&FlatOptions::rays, &HierarchicalOptions::rays>::get),
      flag(
          "no-visibility", kAllMethods, "treat every pair as unoccluded",
          [](SolveOptions& o, const OptionValue& v) {
            o.flat.visibility = o.hier.visibility = !as_flag(v);
          },
          [](const SolveOptions& o) -> std::optional<OptionValue> {
            return !(o.method == Method::flat ? o.flat.visibility : o.hier.visibility);
          }),
      words_only(real("tol", 1e-300, 1, kHierTol, kAllMethods,
                      "stopping rule of the iteration: relative change of B (hierarchical) or "
                      "residual (flat)",
                      &Both<&FlatOptions::tol, &HierarchicalOptions::tol>::set,
                      &Both<&FlatOptions::tol, &HierarchicalOptions::tol>::get),
                 per_method(default_number_text(kHierTol), default_number_text(kFlatTol))),
      words_only(
          integer("max-iterations", 1, 1e9, kHierMaxIterations, kAllMethods,
                  "iterations per solve at most",
                  &Both<&FlatOptions::max_iterations, &HierarchicalOptions::max_iterations>::set,
                  &Both<&FlatOptions::max_iterations, &HierarchicalOptions::max_iterations>::get),
          per_method(std::to_string(kHierMaxIterations), std::to_string(kFlatMaxIterations))),
      integer("balance-rays", 0, 1 << 30, kBalanceRays, kAllMethods,
              "rays measuring the power the geometry lets escape or sends onto the backs of "
              "one-sided faces at the solution's radiosity, against the power the solution lets "
              "escape (stats.energy_balance; warnings naming faces past " +
                  default_number_text(100 * kBalanceWarnFraction) +
                  "% of the emission); 0: no check",
              &Field<&SolveOptions::balance, &EnergyBalanceOptions::rays>::set,
              &Field<&SolveOptions::balance, &EnergyBalanceOptions::rays>::get),
      integer("flat-subdiv", 1, kMaxFlatSubdiv, kFlatSubdiv, kFlat,
              "n x n elements per patch (a piece cut by conditioning: elements of its input "
              "patch's n x n size)",
              &Flat<&FlatOptions::subdiv>::set, &Flat<&FlatOptions::subdiv>::get),
      real("ff-tol", kMinFormFactorTolerance, 1, kFormFactorTolerance, kFlat,
           "relative tolerance of each element form factor", &Flat<&FlatOptions::ff_tol>::set,
           &Flat<&FlatOptions::ff_tol>::get),
      integer("flat-quadrature", 0, kMaxQuadrature, 0, kFlat,
              "0 computes every factor adaptively to ff-tol; N > 0 uses the hierarchy's link "
              "rule: pairs far apart compared with their sizes by the fixed N x N receiver rule, "
              "near pairs adaptively (stats.ff_rule says which)",
              &Flat<&FlatOptions::quadrature>::set, &Flat<&FlatOptions::quadrature>::get),
      flag("per-emitter", kFlat,
           "solve once per emitting face from the kept LU factorization; per_emitter in the "
           "JSON lists each light's contribution per patch",
           &Flat<&FlatOptions::per_emitter>::set, &Flat<&FlatOptions::per_emitter>::get),
      text("oracle", oracle_names(), kOracle, kHierarchical,
           "refinement oracle: " + listed(oracle_names()), &Hier<&HierarchicalOptions::oracle>::set,
           &Hier<&HierarchicalOptions::oracle>::get),
      words_only(real("eps", 0, inf, 0, kHierarchical, "the oracle's threshold",
                      &Hier<&HierarchicalOptions::eps>::set,
                      [](const SolveOptions& o) -> std::optional<OptionValue> {
                        if (o.hier.eps < 0) return std::nullopt;  // the oracle's
                        return o.hier.eps;
                      }),
                 "the oracle's"),
      real("min-area", 0, 0.999999, kMinAreaFraction, kHierarchical,
           "minimum element area, as a fraction of the scene's area",
           &Hier<&HierarchicalOptions::min_area>::set, &Hier<&HierarchicalOptions::min_area>::get),
      words_only(real("min-area-abs", 0, inf, 0, kHierarchical,
                      "minimum element area in scene units (overrides min-area)",
                      &Hier<&HierarchicalOptions::min_area_abs>::set,
                      [](const SolveOptions& o) -> std::optional<OptionValue> {
                        if (o.hier.min_area_abs < 0) return std::nullopt;  // unset
                        return o.hier.min_area_abs;
                      }),
                 "unset"),
      integer("quadrature", 1, kMaxQuadrature, kQuadrature, kHierarchical,
              "receiver points per side of a link's form factor",
              &Hier<&HierarchicalOptions::quadrature>::set,
              &Hier<&HierarchicalOptions::quadrature>::get),
      text("clustering", names_of<Clustering>(), name_of(kClustering), kHierarchical,
           "clusters over the patches, refinement from the root cluster's link to itself: "
           "oriented (six orientation lobes, after Smits et al. 1994) or isotropic (Sillion "
           "1995); none links every pair of patches first, as hrad did before clustering",
           &Hier<&HierarchicalOptions::clustering>::set,
           &Hier<&HierarchicalOptions::clustering>::get),
      real("cluster-separation", 1, 1000, kClusterSeparation, kHierarchical,
           "a link with a cluster at an end is kept only when its ends are this many times "
           "the sum of their radii apart (closer: split); lower is cheaper and coarser",
           &Hier<&HierarchicalOptions::cluster_separation>::set,
           &Hier<&HierarchicalOptions::cluster_separation>::get),
      text("near-split", names_of<NearSplit>(), name_of(kNearSplit), kHierarchical,
           "which end a link with a cluster at an end splits where its ends are closer than "
           "--cluster-separation: larger (the larger bounding sphere's; a surface beside a "
           "small cluster is refined, whatever the light) or cluster (the cluster's: no surface "
           "is refined but by the oracle)",
           &Hier<&HierarchicalOptions::near_split>::set,
           &Hier<&HierarchicalOptions::near_split>::get),
      integer("cluster-rays", 1, kMaxClusterRays, kClusterRays, kHierarchical,
              "visibility rays a link with a cluster at an end traces (at most --rays), between "
              "the first of the " + std::to_string(kClusterSamples) +
                  " point pairs its factor draws (hierarchy/cluster.h)",
              &Hier<&HierarchicalOptions::cluster_rays>::set,
              &Hier<&HierarchicalOptions::cluster_rays>::get),
      integer("gather-rays", 0, kMaxGatherRays, kGatherRays, kHierarchical,
              "rays a point traces to each surface its final gather reaches, where a solve "
              "gives B at points (--reference): each point gathers over its leaf's and the "
              "leaf's ancestors' links with its own point factors and visibility "
              "(solvers/final_gather.h); 0: a point takes its leaf's constant B",
              &Hier<&HierarchicalOptions::gather_rays>::set,
              &Hier<&HierarchicalOptions::gather_rays>::get),
      integer("dark-rays", 0, kMaxRays, kDarkRays, kHierarchical,
              "rays each patch casts to find the patches no light can reach (the insides of "
              "closed two-sided solids), which stay out of the clusters and the links with "
              "B = 0 (stats.dark_patches, dark_area_fraction); 0 keeps every patch",
              &Hier<&HierarchicalOptions::dark_rays>::set,
              &Hier<&HierarchicalOptions::dark_rays>::get),
      integer("exposure-rays", 0, kMaxRays, kExposureRays, kHierarchical,
              "rays each patch in an oriented cluster casts to measure how much of its view "
              "leaves each cluster above it unblocked; a cluster sends the exposure-weighted "
              "radiosity of its surfaces and hands what it receives to the exposed ones "
              "(hierarchy/cluster.h); 0: by orientation alone, as before",
              &Hier<&HierarchicalOptions::exposure_rays>::set,
              &Hier<&HierarchicalOptions::exposure_rays>::get),
      flag(
          "no-leaf-shares", kHierarchical,
          "every leaf below a link gets the link's average irradiance, and every leaf of its "
          "source sends its ancestors' average, as before leaf shares (without them a closed "
          "scene's leaves' factor sums spread about 1: stats.leaf_factor_sums)",
          [](SolveOptions& o, const OptionValue& v) { o.hier.leaf_shares = !as_flag(v); },
          [](const SolveOptions& o) -> std::optional<OptionValue> { return !o.hier.leaf_shares; }),
      flag(
          "no-factor-check", kHierarchical,
          "no factor-sum check: leaves whose gathering sums pass " +
              default_number_text(1 + kFactorSumTolerance) +
              " send nothing back to refinement, and no contraction guard scales them "
              "(stats.factor_sum_check; off anyway with --no-visibility, where sums past 1 are "
              "the model's: nothing hides)",
          [](SolveOptions& o, const OptionValue& v) { o.hier.factor_check = !as_flag(v); },
          [](const SolveOptions& o) -> std::optional<OptionValue> { return !o.hier.factor_check; }),
      integer("max-refinements", 0, 1000, kMaxRefinements, kHierarchical,
              "multigridding rounds at most", &Hier<&HierarchicalOptions::max_refinements>::set,
              &Hier<&HierarchicalOptions::max_refinements>::get),
      real("refine-tol", 0, 0.999, kRefineTol, kHierarchical,
           "refinement ends after the solve of a round that refined fewer than this fraction "
           "of its links (stats.refinement_stopped_by refine_tol); 0 refines until the oracle "
           "splits none",
           &Hier<&HierarchicalOptions::refine_tol>::set,
           &Hier<&HierarchicalOptions::refine_tol>::get),
      words_only(
          text("dump-links", {}, "", kHierarchical, "write the links as OBJ line segments to FILE",
               &Hier<&HierarchicalOptions::dump_links>::set,
               &Hier<&HierarchicalOptions::dump_links>::get),
          "none"),
      with_words(integer("max-links", 0, kMaxOptionCount, 0, kHierarchical,
                         "budget: refinement stops at this many links, the solve finishes on the "
                         "hierarchy built so far, stats.refinement_stopped_by names it, with a "
                         "warning",
                         &Hier<&HierarchicalOptions::max_links>::set,
                         &Hier<&HierarchicalOptions::max_links>::get),
                 "0 (none)"),
      with_words(integer("max-elements", 0, kMaxOptionCount, 0, kHierarchical,
                         "budget: refinement stops at this many elements (as max-links)",
                         &Hier<&HierarchicalOptions::max_elements>::set,
                         &Hier<&HierarchicalOptions::max_elements>::get),
                 "0 (none)"),
      words_only(
          row("max-memory", OptionType::integer, 1, kMaxOptionCount, {}, std::nullopt, "", kHierarchical,
              "budget on the hierarchy's estimated memory in bytes, so a large scene never "
              "ends in an out-of-memory kill",
              &Hier<&HierarchicalOptions::max_memory>::set,
              [](const SolveOptions& o) -> std::optional<OptionValue> {
                if (o.hier.max_memory == 0) return std::nullopt;  // the default budget
                return static_cast<int64_t>(o.hier.max_memory);
              }),
          "half the physical memory, at most 8 GiB"),
      with_words(
          real("time-limit", 0, inf, 0, kHierarchical, "seconds for refinement and iteration",
               &Hier<&HierarchicalOptions::time_limit>::set,
               &Hier<&HierarchicalOptions::time_limit>::get),
          "0 (none)"),
  };
}

// The method's index among Names<Method>'s, the bit it has in OptionRow::methods.
size_t method_index(Method m) { return m == Method::flat ? 0 : 1; }

void finish_solution(const Scene& scene, const SolveOptions& s, Solution& solution) {
  check_energy_balance(scene, solution, s.balance);
  std::visit([&](auto& method_stats) { method_stats.conform = scene.conform; }, solution.stats);
  solution.untrusted_reasons = untrusted_reasons(solution);
}

}  // namespace

const OptionTable<SolveOptions>& solve_option_table() {
  static const OptionTable<SolveOptions> table({"method", "method", names_of<Method>()},
                                               make_rows());
  return table;
}

const OptionSpec<SolveOptions>* find_option(const std::string& spelled) {
  return solve_option_table().find(spelled);
}

void set_option(SolveOptions& options, const std::string& spelled, const OptionValue& value) {
  solve_option_table().set(options, spelled, value);
}

OptionValue parse_option_text(const std::string& spelled, const std::string& text) {
  return solve_option_table().parse(spelled, text);
}

void check_solve_options(const SolveOptions& o) {
  const OptionTable<SolveOptions>& table = solve_option_table();
  const size_t method = method_index(o.method);
  std::string solver_spelled = "--solver";
  for (const auto& [name, spelled] : o.given) {
    const Spec* spec = table.find(name);
    HRAD_CHECK(spec != nullptr);
    check_option_applies(*spec, spelled, method, table.selector());
    if (name == "solver") solver_spelled = spelled;
  }
  if (o.solver_of && *o.solver_of != o.method) {
    const std::string solver =
        *o.solver_of == Method::flat ? name_of(o.flat.solver) : name_of(o.hier.solver);
    const std::string theirs = o.method == Method::flat ? names_text(names_of<FlatSolver>())
                                                        : names_text(names_of<HierSolver>());
    throw input_error(solver_spelled, 0,
                      "'" + solver + "' is not a " + name_of(o.method) + " solver: use " + theirs);
  }
  table.check_values(o, method);
}

void check_method_options(const FlatOptions& options) {
  SolveOptions s;
  s.method = Method::flat;
  s.flat = options;
  solve_option_table().check_values(s, method_index(Method::flat));
}

void check_method_options(const HierarchicalOptions& options) {
  SolveOptions s;
  s.method = Method::hierarchical;
  s.hier = options;
  solve_option_table().check_values(s, method_index(Method::hierarchical));
}

Solution solve(const Scene& scene, const SolveOptions& s, ProgressCallback progress,
               const SurfacePoints* points, std::unique_ptr<HierarchicalSolver>* keep) {
  check_solve_options(s);
  check_solvable(scene);
  const auto threads = thread_limit(s.threads);
  if (keep != nullptr) keep->reset();
  Solution solution;
  if (s.method == Method::flat) {
    FlatOptions o = s.flat;
    o.progress = std::move(progress);
    solution = solve_flat(scene, o);
  } else {
    solution = solve_hierarchical(scene, s.hier, std::move(progress), points, keep);
  }
  finish_solution(scene, s, solution);
  return solution;
}

std::string options_markdown() { return solve_option_table().markdown(); }

nlohmann::json options_json() { return solve_option_table().json(); }

}  // namespace hrad
