#include "reference/reference.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "reference/error_metrics.h"
#include "kernels/visibility.h"
#include "solvers/flat.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {
namespace {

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

Reference make_flat_reference(const Scene& scene, const ReferenceOptions& o) {
  Stopwatch clock;
  Reference ref = base_reference(scene, "flat", o);
  FlatOptions fo;
  fo.subdiv = o.flat_subdiv;
  fo.solver = "direct";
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
  ref.settings["solver"] = "direct";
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
  Stopwatch clock;
  Reference ref = base_reference(scene, "montecarlo", o);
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
  if (r.kind != "flat" && r.kind != "montecarlo") {
    malformed(file, "\"kind\" is \"" + r.kind + "\", not flat or montecarlo");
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
