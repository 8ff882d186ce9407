#include "reference/reference.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "kernels/thread_limit.h"
#include "kernels/visibility.h"
#include "reference/error_metrics.h"
#include "solvers/flat.h"
#include "solvers/options.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {
namespace {

// The kinds' bits in OptionRow::methods (bit k is Names<ReferenceKind>'s k-th kind).
constexpr unsigned kFlatKind = 1u, kMonteCarloKind = 2u, kAllKinds = 3u;
constexpr double kMaxCount = std::numeric_limits<int>::max();  // the fields are ints

using Spec = OptionSpec<ReferenceOptions>;
using Setter = void (*)(ReferenceOptions&, const OptionValue&);
using Getter = std::optional<OptionValue> (*)(const ReferenceOptions&);

Spec row(std::string name, OptionType type, double lo, double hi, std::vector<std::string> choices,
         OptionValue def, unsigned kinds, std::string help, Setter set, Getter get) {
  return option_row(std::move(name), type, lo, hi, std::move(choices), std::move(def), "", kinds,
                    std::move(help), set, get);
}

// A row whose default's words say more than its value.
Spec with_words(Spec s, std::string words) {
  s.default_text = std::move(words);
  return s;
}

std::vector<Spec> make_reference_rows() {
  using O = ReferenceOptions;
  using V = std::optional<OptionValue>;
  return {
      row(
          "kind", OptionType::text, 0, 0, names_of<ReferenceKind>(),
          std::string(name_of(ReferenceKind::flat)), kAllKinds,
          "flat (a fine flat solution) or montecarlo (path traced)",
          [](O& o, const OptionValue& v) {
            o.kind = *from_name<ReferenceKind>(std::get<std::string>(v));
          },
          [](const O& o) -> V { return std::string(name_of(o.kind)); }),
      row(
          "samples", OptionType::integer, 1, kMaxCount, {}, int64_t{kMonteCarloSamples},
          kMonteCarloKind, "paths per evaluation point",
          [](O& o, const OptionValue& v) { o.montecarlo.samples = int(option_int(v)); },
          [](const O& o) -> V { return int64_t{o.montecarlo.samples}; }),
      row(
          "flat-subdiv", OptionType::integer, 1, kMaxFlatSubdiv, {}, int64_t{kReferenceFlatSubdiv},
          kFlatKind, "n x n elements per patch",
          [](O& o, const OptionValue& v) { o.flat_subdiv = int(option_int(v)); },
          [](const O& o) -> V { return int64_t{o.flat_subdiv}; }),
      row(
          "rays", OptionType::integer, 1, kMaxRays, {}, int64_t{kVisibilityRays}, kFlatKind,
          "visibility rays per element pair",
          [](O& o, const OptionValue& v) { o.flat_rays = int(option_int(v)); },
          [](const O& o) -> V { return int64_t{o.flat_rays}; }),
      row(
          "ff-tol", OptionType::real, kMinFormFactorTolerance, 1, {}, kFormFactorTolerance,
          kFlatKind, "relative tolerance of each element form factor",
          [](O& o, const OptionValue& v) { o.flat_ff_tol = option_real(v); },
          [](const O& o) -> V { return o.flat_ff_tol; }),
      row(
          "points", OptionType::integer, 0, kMaxCount, {}, int64_t{kEvaluationPoints}, kAllKinds,
          "evaluation points over the scene, shared out by area",
          [](O& o, const OptionValue& v) { o.points.total = int(option_int(v)); },
          [](const O& o) -> V { return int64_t{o.points.total}; }),
      row(
          "min-points", OptionType::integer, 1, kMaxCount, {}, int64_t{kMinPointsPerPatch},
          kAllKinds, "evaluation points on a patch at least",
          [](O& o, const OptionValue& v) { o.points.min_per_patch = int(option_int(v)); },
          [](const O& o) -> V { return int64_t{o.points.min_per_patch}; }),
      with_words(row(
                     "threads", OptionType::integer, 0, kMaxThreads, {}, int64_t{0}, kAllKinds,
                     "worker threads; the answer does not depend on their number",
                     [](O& o, const OptionValue& v) { o.threads = int(option_int(v)); },
                     [](const O& o) -> V { return int64_t{o.threads}; }),
                 "0 (all cores)"),
      row(
          "seed", OptionType::integer, 0, kMaxOptionCount, {}, static_cast<int64_t>(kDefaultSeed),
          kAllKinds, "seed of the flat visibility rays and the Monte Carlo paths",
          [](O& o, const OptionValue& v) { o.seed = static_cast<uint64_t>(option_int(v)); },
          [](const O& o) -> V { return static_cast<int64_t>(o.seed); }),
  };
}

size_t kind_index(ReferenceKind k) { return k == ReferenceKind::flat ? 0 : 1; }

// What every reference of a scene needs before it starts, whichever entry point made it: the
// options for the kind being made, and a scene with something to solve.
void check_reference_input(const Scene& scene, const ReferenceOptions& o, ReferenceKind kind) {
  reference_option_table().check(o, kind_index(kind));
  check_solvable(scene);
}

constexpr const char* kFormat = "hrad-reference";
constexpr int kVersion = 1;

nlohmann::json points_settings(const EvaluationPointOptions& o) {
  return {{"total", o.total}, {"min_per_patch", o.min_per_patch}, {"seed", o.seed}};
}

Reference base_reference(const Scene& scene, const std::string& kind, const ReferenceOptions& o) {
  Reference ref;
  ref.kind = kind;
  ref.scene = scene.name;
  ref.scene_hash = scene.content_hash;
  ref.points = make_evaluation_points(scene, o.points);
  ref.settings["points"] = points_settings(o.points);
  ref.settings["seed"] = o.seed;
  return ref;
}

// Reading: every failure names the file and the key, and says how to get a good file.
[[noreturn]] void malformed(const std::string& file, const std::string& what) {
  throw input_error(file, 0,
                    "not a valid hrad reference file: " + what +
                        "; make one with `hrad reference SCENE --kind flat|montecarlo --out FILE`");
}

const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) malformed(file, std::string("no \"") + key + "\"");
  return j.at(key);
}

RGB rgb_of(const nlohmann::json& j, const std::string& file, const char* key, size_t i) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
      !j[2].is_number()) {
    malformed(file, std::string("\"") + key + "\"[" + std::to_string(i) + "] is not [r, g, b]");
  }
  return RGB(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

std::vector<RGB> rgb_array(const nlohmann::json& parent, const char* key, size_t count,
                           const std::string& file) {
  const nlohmann::json& a = member(parent, key, file);
  if (!a.is_array() || a.size() != count) {
    malformed(file, std::string("\"") + key + "\" must hold one [r, g, b] per point (" +
                        std::to_string(count) + ")");
  }
  std::vector<RGB> out;
  out.reserve(count);
  for (size_t i = 0; i < count; ++i) out.push_back(rgb_of(a[i], file, key, i));
  return out;
}

std::vector<double> number_array(const nlohmann::json& parent, const char* key, size_t count,
                                 const std::string& file) {
  const nlohmann::json& a = member(parent, key, file);
  if (!a.is_array() || a.size() != count) {
    malformed(file, std::string("\"") + key + "\" must hold one number per point (" +
                        std::to_string(count) + ")");
  }
  std::vector<double> out(count);
  for (size_t i = 0; i < count; ++i) {
    if (!a[i].is_number())
      malformed(file, std::string("\"") + key + "\"[" + std::to_string(i) + "] is not a number");
    out[i] = a[i].get<double>();
  }
  return out;
}

nlohmann::json rgb_list(const std::vector<RGB>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const RGB& c : v) a.push_back(to_json(c));
  return a;
}

}  // namespace

const OptionTable<ReferenceOptions>& reference_option_table() {
  static const OptionTable<ReferenceOptions> table({"kind", "kind", names_of<ReferenceKind>()},
                                                   make_reference_rows());
  return table;
}

void set_reference_option(ReferenceOptions& options, const std::string& spelled,
                          const OptionValue& value) {
  reference_option_table().set(options, spelled, value);
}

void check_reference_options(const ReferenceOptions& options) {
  reference_option_table().check(options, kind_index(options.kind));
}

Reference make_reference(const Scene& scene, const ReferenceOptions& o) {
  return o.kind == ReferenceKind::flat ? make_flat_reference(scene, o)
                                       : make_montecarlo_reference(scene, o);
}

Reference make_flat_reference(const Scene& scene, const ReferenceOptions& o) {
  check_reference_input(scene, o, ReferenceKind::flat);
  const auto threads = thread_limit(o.threads);
  Stopwatch clock;
  Reference ref = base_reference(scene, name_of(ReferenceKind::flat), o);
  FlatOptions fo;
  fo.subdiv = o.flat_subdiv;
  fo.solver = FlatSolver::direct;
  fo.rays = o.flat_rays;
  fo.ff_tol = o.flat_ff_tol;
  fo.seed = o.seed;
  const Solution sol = solve_flat(scene, fo);
  size_t outside = 0;
  ref.B = evaluate_at_points(scene, sol.leaves, ref.points, &outside);
  HRAD_CHECK_EQ(outside, size_t(0));  // the flat mesh tiles every patch
  ref.evaluation =
      "piecewise constant: B of the flat element (subdiv x subdiv per patch, direct LU) that "
      "contains the point";
  ref.settings["flat_subdiv"] = o.flat_subdiv;
  ref.settings["solver"] = name_of(fo.solver);
  ref.settings["rays"] = o.flat_rays;
  ref.settings["ff_tol"] = o.flat_ff_tol;
  const CoreStats& st = sol.core_stats();
  ref.cost = {{"seconds", clock.seconds()},
              {"rays", st.rays},
              {"samples", 0},
              {"elements", st.elements},
              {"form_factors", st.form_factors},
              {"residual", st.residual}};
  return ref;
}

Reference make_montecarlo_reference(const Scene& scene, const ReferenceOptions& o) {
  check_reference_input(scene, o, ReferenceKind::montecarlo);
  const auto threads = thread_limit(o.threads);
  Stopwatch clock;
  Reference ref = base_reference(scene, name_of(ReferenceKind::montecarlo), o);
  const Visibility visibility(scene);
  MonteCarloOptions mo = o.montecarlo;
  mo.seed = o.seed;
  const MonteCarloResult mc = monte_carlo_radiosity(scene, visibility, ref.points, mo);
  ref.B = mc.B;
  ref.standard_error = mc.standard_error;
  ref.standard_error_luminance = mc.standard_error_luminance;
  ref.evaluation =
      "path traced at the point: mean of the samples, with the standard error of that mean";
  ref.settings["estimator"] =
      "next-event estimation to the emitters and cosine-weighted bounces, combined by the "
      "balance heuristic; Russian roulette";
  ref.settings["samples"] = mo.samples;
  ref.settings["roulette_depth"] = mo.roulette_depth;
  ref.settings["max_depth"] = mo.max_depth;
  ref.cost = {{"seconds", clock.seconds()},
              {"rays", mc.rays},
              {"samples", mc.samples},
              {"escaped", mc.escaped}};
  return ref;
}

nlohmann::json reference_json(const Reference& r) {
  nlohmann::json position = nlohmann::json::array();
  for (const Vec3& x : r.points.position) position.push_back({x[0], x[1], x[2]});
  nlohmann::json j = {
      {"format", kFormat},
      {"version", kVersion},
      {"kind", r.kind},
      {"scene", r.scene},
      {"scene_hash", r.scene_hash},
      {"evaluation", r.evaluation},
      {"settings", r.settings},
      {"cost", r.cost},
      {"points",
       {{"count", r.points.size()},
        {"patch", r.points.patch},
        {"position", position},
        {"weight", r.points.weight}}},
      {"B", rgb_list(r.B)},
  };
  if (r.has_standard_error()) {
    j["standard_error"] = rgb_list(r.standard_error);
    j["standard_error_luminance"] = r.standard_error_luminance;
  }
  return j;
}

Reference reference_from_json(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object() || j.value("format", std::string()) != kFormat) {
    malformed(file, std::string("\"format\" is not \"") + kFormat + "\"");
  }
  if (member(j, "version", file) != kVersion) {
    malformed(file, "version " + j.at("version").dump() + " (this hrad reads version " +
                        std::to_string(kVersion) + ")");
  }
  Reference r;
  const auto string_of = [&](const char* key) {
    const nlohmann::json& v = member(j, key, file);
    if (!v.is_string()) malformed(file, std::string("\"") + key + "\" is not a string");
    return v.get<std::string>();
  };
  r.kind = string_of("kind");
  if (!from_name<ReferenceKind>(r.kind)) {
    malformed(file, "\"kind\" is \"" + r.kind + "\", not " + names_text(names_of<ReferenceKind>()));
  }
  r.scene = string_of("scene");
  r.scene_hash = string_of("scene_hash");
  r.evaluation = string_of("evaluation");
  r.settings = member(j, "settings", file);
  r.cost = member(j, "cost", file);

  const nlohmann::json& pts = member(j, "points", file);
  const nlohmann::json& patch = member(pts, "patch", file);
  if (!patch.is_array()) malformed(file, "\"points\".\"patch\" is not an array");
  const size_t n = patch.size();
  for (size_t i = 0; i < n; ++i) {
    if (!patch[i].is_number_integer())
      malformed(file, "\"patch\"[" + std::to_string(i) + "] is not an integer");
    r.points.patch.push_back(patch[i].get<int32_t>());
  }
  for (const RGB& x : rgb_array(pts, "position", n, file)) r.points.position.push_back(x.matrix());
  r.points.weight = number_array(pts, "weight", n, file);
  r.B = rgb_array(j, "B", n, file);
  if (r.kind == "montecarlo") {
    r.standard_error = rgb_array(j, "standard_error", n, file);
    r.standard_error_luminance = number_array(j, "standard_error_luminance", n, file);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!(r.points.weight[i] > 0) || !std::isfinite(r.points.weight[i]) ||
        !r.B[i].isFinite().all()) {
      malformed(file, "point " + std::to_string(i) +
                          " has a weight that is not positive or a B that is not finite");
    }
  }
  return r;
}

Reference read_reference_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw input_error(path, 0,
                      "cannot read the reference file; make one with `hrad reference SCENE "
                      "--kind flat|montecarlo --out FILE`");
  }
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    malformed(path, std::string("not JSON (") + e.what() + ")");
  }
  return reference_from_json(j, path);
}

Reference reference_for_uncut_scene(const Reference& ref, const Scene& conditioned,
                                    const Scene& uncut) {
  HRAD_CHECK_EQ(conditioned.faces.size(), uncut.faces.size());
  Reference out = ref;
  out.scene_hash = uncut.content_hash;
  for (size_t i = 0; i < ref.points.size(); ++i) {
    const int f = conditioned.patches[static_cast<size_t>(ref.points.patch[i])].face;
    const Face& face = uncut.faces[static_cast<size_t>(f)];
    int best = face.first_patch;
    double best_d = std::numeric_limits<double>::infinity();
    for (int p = face.first_patch; p < face.first_patch + face.num_patches; ++p) {
      const Polygon& poly = uncut.patches[static_cast<size_t>(p)].poly;
      double d = 0;  // how far outside the polygon's edges, in its plane
      for (int k = 0; k < poly.n; ++k) {
        const Vec3 e = poly.v[(k + 1) % poly.n] - poly.v[k];
        const Vec3 inward = poly.normal.cross(e).normalized();
        d = std::max(d, -(ref.points.position[i] - poly.v[k]).dot(inward));
      }
      if (d < best_d) {
        best_d = d;
        best = p;
      }
    }
    out.points.patch[i] = best;
  }
  return out;
}

void check_reference_scene(const Reference& r, const Scene& scene, const std::string& file) {
  if (r.scene_hash != scene.content_hash) {
    throw input_error(file, 0,
                      "this reference was made for the scene '" + r.scene + "' (content hash " +
                          r.scene_hash + "), not for '" + scene.name + "' (content hash " +
                          scene.content_hash +
                          "); make a reference for this scene with "
                          "`hrad reference " +
                          scene.name + " --kind flat|montecarlo --out FILE`");
  }
  for (size_t i = 0; i < r.points.size(); ++i) {
    if (r.points.patch[i] < 0 || static_cast<size_t>(r.points.patch[i]) >= scene.patches.size()) {
      malformed(file, "point " + std::to_string(i) + " names patch " +
                          std::to_string(r.points.patch[i]) + ", which the scene does not have");
    }
  }
}

}  // namespace hrad
