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

#include "reference/evaluation_points.h"
#include "reference/monte_carlo.h"
#include "scene/scene.h"

namespace hrad {

struct Reference {
  std::string kind;        // "flat" or "montecarlo"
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

struct ReferenceOptions {
  EvaluationPointOptions points;
  // flat
  int flat_subdiv = 16;
  int flat_rays = 16;
  double flat_ff_tol = 1e-4;
  // montecarlo
  MonteCarloOptions montecarlo;
  uint64_t seed = 1;  // the flat visibility rays and the Monte Carlo streams
};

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
