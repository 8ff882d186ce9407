#include "solvers/options.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "hierarchy/cluster.h"
#include "hierarchy/oracle.h"
#include "solvers/trust.h"
#include "util/check.h"

namespace hrad {

namespace {

constexpr double kHuge = 9.0e18;  // the largest count an option takes (fits int64 and uint64)

int64_t as_int(const OptionValue& v) { return std::get<int64_t>(v); }
double as_real(const OptionValue& v) {
  return std::holds_alternative<int64_t>(v) ? static_cast<double>(std::get<int64_t>(v))
                                            : std::get<double>(v);
}
const std::string& as_text(const OptionValue& v) { return std::get<std::string>(v); }
bool as_flag(const OptionValue& v) { return std::get<bool>(v); }

OptionSpec integer(std::string name, double lo, double hi, std::string def, unsigned methods,
                   std::string help, void (*set)(SolveOptions&, const OptionValue&)) {
  return {std::move(name), OptionType::integer, lo,      hi, {},
          std::move(def),  std::move(help),     methods, set};
}
OptionSpec real(std::string name, double lo, double hi, std::string def, unsigned methods,
                std::string help, void (*set)(SolveOptions&, const OptionValue&)) {
  return {std::move(name), OptionType::real, lo,      hi, {},
          std::move(def),  std::move(help),  methods, set};
}
OptionSpec text(std::string name, std::vector<std::string> choices, std::string def,
                unsigned methods, std::string help,
                void (*set)(SolveOptions&, const OptionValue&)) {
  return {std::move(name), OptionType::text, 0,       0,  std::move(choices),
          std::move(def),  std::move(help),  methods, set};
}
OptionSpec flag(std::string name, unsigned methods, std::string help,
                void (*set)(SolveOptions&, const OptionValue&)) {
  return {std::move(name), OptionType::flag, 0, 0, {}, "off", std::move(help), methods, set};
}

std::vector<OptionSpec> make_table() {
  const double inf = std::numeric_limits<double>::infinity();
  return {
      text("method", {"flat", "hierarchical"}, "hierarchical", kAllMethods, "the method",
           [](SolveOptions& o, const OptionValue& v) { o.method = as_text(v); }),
      text("solver",
           {"jacobi", "gauss-seidel", "southwell", "direct", "gather-jacobi", "gather-gs", "shoot"},
           "direct (flat), gather-gs (hierarchical)", kAllMethods,
           "flat: jacobi, gauss-seidel, southwell, direct; hierarchical: gather-jacobi, "
           "gather-gs, shoot",
           [](SolveOptions& o, const OptionValue& v) { o.solver = as_text(v); }),
      integer("threads", 0, 4096, "0 (all cores)", kAllMethods,
              "worker threads; the answer does not depend on their number",
              [](SolveOptions& o, const OptionValue& v) { o.threads = int(as_int(v)); }),
      integer("seed", 0, kHuge, "1", kAllMethods, "seed of every random number",
              [](SolveOptions& o, const OptionValue& v) { o.seed = uint64_t(as_int(v)); }),
      integer("rays", 1, 1 << 20, "16", kAllMethods, "visibility rays per element pair or link",
              [](SolveOptions& o, const OptionValue& v) { o.rays = int(as_int(v)); }),
      flag("no-visibility", kAllMethods, "treat every pair as unoccluded",
           [](SolveOptions& o, const OptionValue& v) { o.no_visibility = as_flag(v); }),
      real("tol", 1e-300, 1, "1e-6 (hierarchical), 1e-12 (flat)", kAllMethods,
           "stopping rule of the iteration: relative change of B (hierarchical) or residual "
           "(flat)",
           [](SolveOptions& o, const OptionValue& v) { o.tol = as_real(v); }),
      integer("max-iterations", 1, 1e9, "1000 (hierarchical), 100000 (flat)", kAllMethods,
              "iterations per solve at most",
              [](SolveOptions& o, const OptionValue& v) { o.max_iterations = int(as_int(v)); }),
      integer("balance-rays", 0, 1 << 30, "65536", kAllMethods,
              "rays measuring the power the geometry lets escape or sends onto the backs of "
              "one-sided faces at the solution's radiosity, against the power the solution lets "
              "escape (stats.energy_balance; warnings naming faces past 1% of the emission); "
              "0: no check",
              [](SolveOptions& o, const OptionValue& v) { o.balance_rays = long(as_int(v)); }),
      integer("flat-subdiv", 1, 256, "4", kFlat,
              "n x n elements per patch (a piece cut by conditioning: elements of its input "
              "patch's n x n size)",
              [](SolveOptions& o, const OptionValue& v) { o.flat.subdiv = int(as_int(v)); }),
      real("ff-tol", 1e-14, 1, "1e-4", kFlat, "relative tolerance of each element form factor",
           [](SolveOptions& o, const OptionValue& v) { o.flat.ff_tol = as_real(v); }),
      integer("flat-quadrature", 0, 16, "0", kFlat,
              "0 computes every factor adaptively to ff-tol; N > 0 uses the hierarchy's link "
              "rule: pairs far apart compared with their sizes by the fixed N x N receiver rule, "
              "near pairs adaptively (stats.ff_rule says which)",
              [](SolveOptions& o, const OptionValue& v) { o.flat.quadrature = int(as_int(v)); }),
      flag("per-emitter", kFlat,
           "solve once per emitting face from the kept LU factorization; per_emitter in the "
           "JSON lists each light's contribution per patch",
           [](SolveOptions& o, const OptionValue& v) { o.flat.per_emitter = as_flag(v); }),
      text("oracle", oracle_names(), "bf", kHierarchical, "refinement oracle: f, bf, error",
           [](SolveOptions& o, const OptionValue& v) { o.hier.oracle = as_text(v); }),
      real("eps", 0, inf, "the oracle's", kHierarchical, "the oracle's threshold",
           [](SolveOptions& o, const OptionValue& v) { o.hier.eps = as_real(v); }),
      real("min-area", 0, 0.999999, "2e-4", kHierarchical,
           "minimum element area, as a fraction of the scene's area",
           [](SolveOptions& o, const OptionValue& v) { o.hier.min_area = as_real(v); }),
      real("min-area-abs", 0, inf, "unset", kHierarchical,
           "minimum element area in scene units (overrides min-area)",
           [](SolveOptions& o, const OptionValue& v) { o.hier.min_area_abs = as_real(v); }),
      integer("quadrature", 1, 16, "4", kHierarchical,
              "receiver points per side of a link's form factor",
              [](SolveOptions& o, const OptionValue& v) { o.hier.quadrature = int(as_int(v)); }),
      text("clustering", {"none", "isotropic", "oriented"}, "oriented", kHierarchical,
           "clusters over the patches, refinement from the root cluster's link to itself: "
           "oriented (six orientation lobes, after Smits et al. 1994) or isotropic (Sillion "
           "1995); none links every pair of patches first, as hrad did before clustering",
           [](SolveOptions& o, const OptionValue& v) { o.hier.clustering = as_text(v); }),
      real("cluster-separation", 1, 1000, "3", kHierarchical,
           "a link with a cluster at an end is kept only when its ends are this many times "
           "the sum of their radii apart (closer: split); lower is cheaper and coarser",
           [](SolveOptions& o, const OptionValue& v) { o.hier.cluster_separation = as_real(v); }),
      integer("cluster-rays", 1, kMaxClusterRays, std::to_string(kClusterRays), kHierarchical,
              "visibility rays a link with a cluster at an end traces (at most --rays), between "
              "the first of the 16 point pairs its factor draws (hierarchy/cluster.h)",
              [](SolveOptions& o, const OptionValue& v) { o.hier.cluster_rays = int(as_int(v)); }),
      integer("gather-rays", 0, kMaxGatherRays, std::to_string(kGatherRays), kHierarchical,
              "rays a point traces to each surface its final gather reaches, where a solve "
              "gives B at points (--reference): each point gathers over its leaf's and the "
              "leaf's ancestors' links with its own point factors and visibility "
              "(solvers/final_gather.h); 0: a point takes its leaf's constant B",
              [](SolveOptions& o, const OptionValue& v) { o.hier.gather_rays = int(as_int(v)); }),
      integer("dark-rays", 0, 1048576, "64", kHierarchical,
              "rays each patch casts to find the patches no light can reach (the insides of "
              "closed two-sided solids), which stay out of the clusters and the links with "
              "B = 0 (stats.dark_patches, dark_area_fraction); 0 keeps every patch",
              [](SolveOptions& o, const OptionValue& v) { o.hier.dark_rays = int(as_int(v)); }),
      integer("exposure-rays", 0, 1048576, "16", kHierarchical,
              "rays each patch in an oriented cluster casts to measure how much of its view "
              "leaves each cluster above it unblocked; a cluster sends the exposure-weighted "
              "radiosity of its surfaces and hands what it receives to the exposed ones "
              "(hierarchy/cluster.h); 0: by orientation alone, as before",
              [](SolveOptions& o, const OptionValue& v) { o.hier.exposure_rays = int(as_int(v)); }),
      flag("no-leaf-shares", kHierarchical,
           "every leaf below a link gets the link's average irradiance, and every leaf of its "
           "source sends its ancestors' average, as before leaf shares (without them a closed "
           "scene's leaves' factor sums spread about 1: stats.leaf_factor_sums)",
           [](SolveOptions& o, const OptionValue& v) { o.hier.leaf_shares = !as_flag(v); }),
      flag("no-factor-check", kHierarchical,
           "no factor-sum check: leaves whose gathering sums pass 1.05 send nothing back to "
           "refinement, and no contraction guard scales them (stats.factor_sum_check; off "
           "anyway with --no-visibility, where sums past 1 are the model's: nothing hides)",
           [](SolveOptions& o, const OptionValue& v) { o.hier.factor_check = !as_flag(v); }),
      integer(
          "max-refinements", 0, 1000, "12", kHierarchical, "multigridding rounds at most",
          [](SolveOptions& o, const OptionValue& v) { o.hier.max_refinements = int(as_int(v)); }),
      real("refine-tol", 0, 0.999, "1e-4", kHierarchical,
           "refinement ends after the solve of a round that refined fewer than this fraction "
           "of its links (stats.refinement_stopped_by refine_tol); 0 refines until the oracle "
           "splits none",
           [](SolveOptions& o, const OptionValue& v) { o.hier.refine_tol = as_real(v); }),
      text("dump-links", {}, "none", kHierarchical, "write the links as OBJ line segments to FILE",
           [](SolveOptions& o, const OptionValue& v) { o.hier.dump_links = as_text(v); }),
      integer(
          "max-links", 0, kHuge, "0 (none)", kHierarchical,
          "budget: refinement stops at this many links, the solve finishes on the "
          "hierarchy built so far, stats.refinement_stopped_by names it, with a warning",
          [](SolveOptions& o, const OptionValue& v) { o.hier.max_links = uint64_t(as_int(v)); }),
      integer(
          "max-elements", 0, kHuge, "0 (none)", kHierarchical,
          "budget: refinement stops at this many elements (as max-links)",
          [](SolveOptions& o, const OptionValue& v) { o.hier.max_elements = uint64_t(as_int(v)); }),
      integer(
          "max-memory", 1, kHuge, "half the physical memory, at most 8 GiB", kHierarchical,
          "budget on the hierarchy's estimated memory in bytes, so a large scene never ends "
          "in an out-of-memory kill",
          [](SolveOptions& o, const OptionValue& v) { o.hier.max_memory = uint64_t(as_int(v)); }),
      real("time-limit", 0, inf, "0 (none)", kHierarchical, "seconds for refinement and iteration",
           [](SolveOptions& o, const OptionValue& v) { o.hier.time_limit = as_real(v); }),
  };
}

std::string canonical(const std::string& spelled) {
  std::string s = spelled;
  while (!s.empty() && s.front() == '-') s.erase(s.begin());
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}

const char* type_name(OptionType t) {
  switch (t) {
    case OptionType::integer:
      return "an integer";
    case OptionType::real:
      return "a number";
    case OptionType::text:
      return "text";
    case OptionType::flag:
      return "a flag (true or false)";
  }
  return "?";
}

std::string methods_text(unsigned m) {
  if (m == kAllMethods) return "all";
  return m == kFlat ? "flat" : "hierarchical";
}

std::string number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(15);
  s << x;
  return s.str();
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

}  // namespace

const std::vector<OptionSpec>& solve_option_table() {
  static const std::vector<OptionSpec> table = make_table();
  return table;
}

const OptionSpec* find_option(const std::string& spelled) {
  const std::string name = canonical(spelled);
  for (const OptionSpec& o : solve_option_table()) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

void set_option(SolveOptions& options, const std::string& spelled, const OptionValue& value) {
  const OptionSpec* spec = find_option(spelled);
  if (!spec) throw input_error(spelled, 0, "unknown option");
  const bool type_ok =
      (spec->type == OptionType::integer && std::holds_alternative<int64_t>(value)) ||
      (spec->type == OptionType::real &&
       (std::holds_alternative<int64_t>(value) || std::holds_alternative<double>(value))) ||
      (spec->type == OptionType::text && std::holds_alternative<std::string>(value)) ||
      (spec->type == OptionType::flag && std::holds_alternative<bool>(value));
  if (!type_ok) throw input_error(spelled, 0, std::string("takes ") + type_name(spec->type));
  if (spec->type == OptionType::integer || spec->type == OptionType::real) {
    const double x = as_real(value);
    // Integers compare as integers: near 9e18 a double cannot tell n from n + 1.
    const bool inside =
        spec->type == OptionType::integer
            ? as_int(value) >= static_cast<int64_t>(spec->min) &&
                  (std::isinf(spec->max) || as_int(value) <= static_cast<int64_t>(spec->max))
            : x >= spec->min && x <= spec->max;
    if (!inside) {
      throw input_error(spelled, 0,
                        (std::holds_alternative<int64_t>(value) ? std::to_string(as_int(value))
                                                                : number_text(x)) +
                            " is out of range [" + number_text(spec->min) + ", " +
                            number_text(spec->max) + "]");
    }
  }
  if (spec->type == OptionType::text && !spec->choices.empty() &&
      std::find(spec->choices.begin(), spec->choices.end(), as_text(value)) ==
          spec->choices.end()) {
    throw input_error(spelled, 0,
                      "'" + as_text(value) + "' is not one of " + join(spec->choices, ", "));
  }
  spec->set(options, value);
  options.given.emplace_back(spec->name, spelled);
}

OptionValue parse_option_text(const std::string& spelled, const std::string& text) {
  const OptionSpec* spec = find_option(spelled);
  if (!spec) throw input_error(spelled, 0, "unknown option");
  const auto bad = [&] {
    return input_error(spelled, 0, "'" + text + "' is not " + type_name(spec->type));
  };
  switch (spec->type) {
    case OptionType::integer: {
      char* end = nullptr;
      errno = 0;
      const long long x = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno == ERANGE) throw bad();
      return int64_t(x);
    }
    case OptionType::real: {
      char* end = nullptr;
      const double x = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(x)) throw bad();
      return x;
    }
    case OptionType::flag:
      if (text == "true" || text == "1" || text.empty()) return true;
      if (text == "false" || text == "0") return false;
      throw bad();
    case OptionType::text:
      return text;
  }
  throw bad();
}

void check_solve_options(const SolveOptions& o) {
  const unsigned method = o.method == "flat"           ? kFlat
                          : o.method == "hierarchical" ? kHierarchical
                                                       : 0u;
  if (method == 0) {
    throw input_error("--method", 0,
                      "'" + o.method + "' is not a method: use flat or hierarchical");
  }
  for (const auto& [name, spelled] : o.given) {
    const OptionSpec* spec = find_option(name);
    HRAD_CHECK(spec);
    if (!(spec->methods & method)) {
      throw input_error(spelled, 0,
                        "applies to the " + methods_text(spec->methods) + " method only, not to " +
                            o.method + ": add --method " + methods_text(spec->methods) +
                            " or leave it out");
    }
  }
  const std::string solver =
      o.solver.empty() ? (method == kFlat ? "direct" : "gather-gs") : o.solver;
  const bool flat_solver =
      solver == "jacobi" || solver == "gauss-seidel" || solver == "southwell" || solver == "direct";
  const bool hier_solver = solver == "gather-jacobi" || solver == "gather-gs" || solver == "shoot";
  if (method == kFlat && !flat_solver) {
    throw input_error("--solver", 0,
                      "'" + solver +
                          "' is not a flat solver: use jacobi, gauss-seidel, "
                          "southwell or direct");
  }
  if (method == kHierarchical && !hier_solver) {
    throw input_error("--solver", 0,
                      "'" + solver +
                          "' is not a hierarchical solver: use gather-jacobi, "
                          "gather-gs or shoot");
  }
}

FlatOptions flat_options(const SolveOptions& s) {
  FlatOptions o = s.flat;
  o.solver = s.solver.empty() ? "direct" : s.solver;
  o.rays = s.rays;
  o.visibility = !s.no_visibility;
  o.seed = s.seed;
  if (s.tol >= 0) o.tol = s.tol;
  if (s.max_iterations > 0) o.max_iterations = s.max_iterations;
  return o;
}

HierarchicalOptions hierarchical_options(const SolveOptions& s) {
  HierarchicalOptions o = s.hier;
  if (s.tol >= 0) o.tol = s.tol;
  if (s.max_iterations > 0) o.max_iterations = s.max_iterations;
  o.solver = s.solver.empty() ? "gather-gs" : s.solver;
  o.rays = s.no_visibility ? 0 : s.rays;
  o.seed = s.seed;
  return o;
}

void finish_solution(const Scene& scene, const SolveOptions& s, Solution& solution) {
  check_energy_balance(scene, solution, energy_balance_options(s));
  std::visit([&](auto& method_stats) { method_stats.conform = scene.conform; }, solution.stats);
  solution.untrusted_reasons = untrusted_reasons(solution);
}

Solution solve(const Scene& scene, const SolveOptions& s, ProgressCallback progress,
               const SurfacePoints* points) {
  check_solve_options(s);
  Solution solution;
  if (s.method == "flat") {
    FlatOptions o = flat_options(s);
    o.progress = std::move(progress);
    solution = solve_flat(scene, o);
  } else {
    solution = solve_hierarchical(scene, hierarchical_options(s), std::move(progress), points);
  }
  finish_solution(scene, s, solution);
  return solution;
}

EnergyBalanceOptions energy_balance_options(const SolveOptions& s) {
  EnergyBalanceOptions o;
  o.rays = s.balance_rays;
  o.seed = s.seed;
  return o;
}

std::string options_markdown() {
  std::ostringstream out;
  out << "| option | type | range | default | methods | meaning |\n";
  out << "|---|---|---|---|---|---|\n";
  for (const OptionSpec& o : solve_option_table()) {
    std::string range;
    if (o.type == OptionType::integer || o.type == OptionType::real) {
      range = number_text(o.min) + " … " + number_text(o.max);
    } else if (o.type == OptionType::text && !o.choices.empty()) {
      range = join(o.choices, ", ");
    }
    const char* type = o.type == OptionType::integer ? "integer"
                       : o.type == OptionType::real  ? "number"
                       : o.type == OptionType::text  ? "text"
                                                     : "flag";
    out << "| `--" << o.name << "` | " << type << " | " << range << " | " << o.default_text << " | "
        << methods_text(o.methods) << " | " << o.help << " |\n";
  }
  return out.str();
}

nlohmann::json options_json() {
  nlohmann::json rows = nlohmann::json::array();
  for (const OptionSpec& o : solve_option_table()) {
    nlohmann::json methods = nlohmann::json::array();
    if (o.methods & kFlat) methods.push_back("flat");
    if (o.methods & kHierarchical) methods.push_back("hierarchical");
    const char* type = o.type == OptionType::integer ? "integer"
                       : o.type == OptionType::real  ? "real"
                       : o.type == OptionType::text  ? "text"
                                                     : "flag";
    nlohmann::json row = {{"name", o.name},
                          {"type", type},
                          {"default", o.default_text},
                          {"help", o.help},
                          {"methods", methods}};
    if (o.type == OptionType::integer || o.type == OptionType::real) {
      row["min"] = o.min;
      row["max"] = std::isinf(o.max) ? nlohmann::json(nullptr) : nlohmann::json(o.max);
    }
    if (!o.choices.empty()) row["choices"] = o.choices;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace hrad
