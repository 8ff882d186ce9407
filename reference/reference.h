// Reference solutions at the evaluation points, and the files that keep them.
//
//   flat        a converged fine flat solution (solve_flat, direct LU) read at each point as
//               the B of the flat element containing it: piecewise constant, so its error at
//               a point includes the variation of B across that element
//   montecarlo  an independent path-traced estimate of B at each point, with its standard
//               error (reference/monte_carlo.h)
//
// A reference file is JSON: the scene's content hash (a file is refused for any other
// scene), the points (patch, position, weight), B per point (and standard errors for Monte
// Carlo), the kind, the settings and the cost.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kernels/random.h"
#include "kernels/visibility.h"
#include "reference/evaluation_points.h"
#include "reference/monte_carlo.h"
#include "scene/scene.h"
#include "solvers/form_factor_matrix.h"
#include "solvers/option_table.h"
#include "util/names.h"

namespace hrad {

// The two kinds of reference (`hrad reference --kind`).
enum class ReferenceKind : uint8_t { flat, montecarlo };

template <>
struct Names<ReferenceKind> {
  static constexpr NameTable<ReferenceKind, 2> table = {
      {{ReferenceKind::flat, "flat"}, {ReferenceKind::montecarlo, "montecarlo"}}};
};

struct Reference {
  std::string kind;        // "flat" or "montecarlo" (Names<ReferenceKind>)
  std::string scene;       // the scene's name, for messages
  std::string scene_hash;  // Scene::content_hash
  std::string evaluation;  // how B at a point was obtained, in words
  EvaluationPoints points;
  std::vector<RGB> B;
  std::vector<RGB> standard_error;               // montecarlo only (empty for flat)
  std::vector<double> standard_error_luminance;  // montecarlo only
  nlohmann::json settings = nlohmann::json::object();
  nlohmann::json cost = nlohmann::json::object();  // seconds, rays, samples
  bool has_standard_error() const { return !standard_error.empty(); }
};

// The flat reference's subdivision by default (--flat-subdiv; at most kMaxFlatSubdiv).
constexpr int kReferenceFlatSubdiv = 16;

// The options of `hrad reference` and hrad.reference(), set through reference_option_table()
// as the solve options are through solvers/options.h's.
struct ReferenceOptions {
  ReferenceKind kind = ReferenceKind::flat;
  int threads = 0;  // 0: all cores; make_reference limits TBB to this many while it runs
  EvaluationPointOptions points;
  // flat
  int flat_subdiv = kReferenceFlatSubdiv;
  int flat_rays = kVisibilityRays;
  double flat_ff_tol = kFormFactorTolerance;
  // montecarlo
  MonteCarloOptions montecarlo;
  uint64_t seed = kDefaultSeed;  // the flat visibility rays and the Monte Carlo streams
  // The options set through the table, canonical name and the caller's spelling, in order.
  GivenOptions given;
};

// name, type, range, default, the kinds each applies to ("flat", "montecarlo") and help.
const OptionTable<ReferenceOptions>& reference_option_table();

// Checks type and range and sets the option. Throws InputError naming `spelled`.
void set_reference_option(ReferenceOptions& options, const std::string& spelled,
                          const OptionValue& value);

// Every given option applies to the kind, and every value is in its row's range. Throws
// InputError.
void check_reference_options(const ReferenceOptions& options);

// The library's entry point for a reference, the one the command line and the Python module
// call: check_reference_options, check_solvable (scene/scene.h), the thread limit, then the
// reference of the chosen kind.
Reference make_reference(const Scene& scene, const ReferenceOptions& options);
// One kind each, after the same checks.
Reference make_flat_reference(const Scene& scene, const ReferenceOptions& options);
Reference make_montecarlo_reference(const Scene& scene, const ReferenceOptions& options);

nlohmann::json reference_json(const Reference& reference);

// Parses a reference file's JSON; `file` names it in messages. Throws InputError for a
// malformed file.
Reference reference_from_json(const nlohmann::json& j, const std::string& file);
Reference read_reference_file(const std::string& path);

// Throws InputError unless the reference was made for this scene (same content hash), and
// checks its points lie on patches that exist.
void check_reference_scene(const Reference& reference, const Scene& scene, const std::string& file);

// A reference made on the conditioned scene (kernels/conditioning.h), for a solve of the same file
// uncut (`--no-conform`): each point goes to the input patch of its face that holds it (the
// nearest, measured in its plane), so both solves are measured at the same points.
Reference reference_for_uncut_scene(const Reference& reference, const Scene& conditioned,
                                    const Scene& uncut);

}  // namespace hrad
