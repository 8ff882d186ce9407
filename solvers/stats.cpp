#include "solvers/stats.h"

#include <cmath>

namespace hrad {
namespace {

// The keys both methods write under the same name.
nlohmann::json core_json(const CoreStats& s) {
  nlohmann::json j = {{"elements", s.elements},
          {"leaves", s.leaves},
          {"form_factors", s.form_factors},
          {"rays", s.rays},
          {"iterations", s.iterations},
          {"residual", s.residual},
          {"converged", s.converged},
          {"seconds", s.seconds},
          {"peak_memory_bytes", s.peak_memory_bytes}};
  if (s.energy_balance) j["energy_balance"] = to_json(*s.energy_balance);
  j["conform"] = s.conform ? to_json(*s.conform) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json to_json(const FactorSumSummary& s) {
  return {{"min", s.min}, {"max", s.max}, {"area_mean", s.area_mean}};
}

}  // namespace

nlohmann::json to_json(const EnergyBalanceStats& b) {
  return {{"geometric_escape_fraction", b.geometric_escape_fraction},
          {"back_face_fraction", b.back_face_fraction},
          {"solution_escape_fraction", b.solution_escape_fraction},
          {"departure", b.departure},
          {"departure_standard_error", b.departure_standard_error},
          {"rays", b.rays},
          {"seconds", b.seconds}};
}

nlohmann::json to_json(const ConformReport& r) {
  return {{"segments", r.segments},
          {"contact_pairs", r.contact_pairs},
          {"patches_cut", r.patches_cut},
          {"faces_cut", r.faces_cut},
          {"patches_before", r.patches_before},
          {"patches_after", r.patches_after},
          {"pieces_tested", r.pieces_tested},
          {"pieces_dropped", r.pieces_dropped},
          {"faces_dropped", r.faces_dropped},
          {"slivers_dropped", r.slivers_dropped},
          {"sliver_area", r.sliver_area},
          {"rays", r.rays},
          {"area_before", r.area_before},
          {"area_dropped", r.area_dropped},
          {"seconds", {{"cut", r.seconds_cut}, {"hidden", r.seconds_hidden}}}};
}

const CoreStats& core_stats(const MethodStats& stats) {
  return std::visit([](const auto& s) -> const CoreStats& { return s; }, stats);
}

nlohmann::json to_json(const FlatStats& s) {
  nlohmann::json j = core_json(s);
  j["kernel_evaluations"] = s.kernel_evaluations;
  if (!s.warnings.empty()) {
    std::string w = s.warnings[0];
    for (size_t i = 1; i < s.warnings.size(); ++i) w += "; " + s.warnings[i];
    j["warning"] = w;
  }
  j["element_pairs"] = s.element_pairs;
  j["ff_rule"] = s.ff_rule;
  j["partly_occluded_pairs"] = s.partly_occluded_pairs;
  j["solver"] = s.solver;
  if (s.shots) j["shots"] = *s.shots;
  j["factorizations"] = s.factorizations;
  j["matrix_bytes"] = s.matrix_bytes;
  return j;
}

nlohmann::json to_json(const BudgetStats& b) {
  return {{"max_links", b.max_links},
          {"max_elements", b.max_elements},
          {"max_memory", b.max_memory},
          {"time_limit", b.time_limit},
          {"estimated_memory_bytes", b.estimated_memory_bytes},
          {"peak_estimated_memory_bytes", b.peak_estimated_memory_bytes},
          {"stopped_by", b.stopped_by}};
}

nlohmann::json to_json(const LeafShareStats& s) {
  return {{"entries", s.entries}, {"bytes", s.bytes}, {"point_evaluations", s.point_evaluations}};
}

nlohmann::json to_json(const LeafFactorSums& s) {
  nlohmann::json above = nlohmann::json::array();
  for (const FactorSumExcess& x : s.above) {
    above.push_back({{"leaf", x.leaf},
                     {"face", x.face},
                     {"line", x.line},
                     {"sum", x.sum},
                     {"source", x.source},
                     {"source_face", x.source_face},
                     {"source_line", x.source_line},
                     {"factor", x.factor}});
  }
  return {{"gather", to_json(s.gather)},
          {"shoot", to_json(s.shoot)},
          {"leaves_above", s.leaves_above},
          {"area_above_fraction", s.area_above_fraction},
          {"above", above}};
}

nlohmann::json to_json(const FactorSumCheck& c) {
  return {{"passes", c.passes},
          {"leaves_flagged", c.leaves_flagged},
          {"links_refined", c.links_refined},
          {"leaves_reintegrated", c.leaves_reintegrated},
          {"links_reintegrated", c.links_reintegrated},
          {"guarded_leaves", c.guarded_leaves},
          {"guarded_area_fraction", c.guarded_area_fraction},
          {"smallest_scale", c.smallest_scale}};
}

nlohmann::json to_json(const HierarchicalStats& s) {
  nlohmann::json j = core_json(s);
  j["ff_point_evaluations"] = s.kernel_evaluations;
  j["warnings"] = s.warnings;
  j["links"] = s.links;
  j["max_depth"] = s.max_depth;
  j["clusters"] = s.clusters;
  j["cluster_links"] = s.cluster_links;
  j["unresolved_cluster_links"] = s.unresolved_cluster_links;
  j["dark_patches"] = s.dark_patches;
  j["dark_area_fraction"] = s.dark_area_fraction;
  j["leaf_shares"] = to_json(s.leaf_shares);
  j["reciprocal_factors"] = s.reciprocal_factors;
  j["oracle_estimates"] = s.oracle_estimates;
  j["occluded_pairs_dropped"] = s.occluded_pairs_dropped;
  j["hidden_links_revisited"] = s.hidden_links_revisited;
  j["hidden_links_split"] = s.hidden_links_split;
  j["bytes_per_link"] = s.bytes_per_link;
  j["link_bytes"] = s.link_bytes;
  j["residual_history"] = s.residual_history;
  j["stopped_by"] = s.stopped_by;
  j["error_estimate"] = std::isfinite(s.error_estimate) ? nlohmann::json(s.error_estimate)
                                                         : nlohmann::json(nullptr);
  j["refinement_rounds"] = s.refinement_rounds;
  j["refinement_stopped_by"] = s.refinement_stopped_by;
  j["budget"] = to_json(s.budget);
  j["power_imbalance"] = s.power_imbalance;
  j["leaf_factor_sums"] = to_json(s.leaf_factor_sums);
  j["factor_sum_check"] = to_json(s.factor_sum_check);
  if (s.final_gather) j["final_gather"] = to_json(*s.final_gather);
  if (s.view_gather) j["view_gather"] = to_json(*s.view_gather);
  return j;
}

nlohmann::json to_json(const FinalGatherStats& g) {
  return {{"points", g.points},
          {"surface_links", g.surface_links},
          {"cluster_links", g.cluster_links},
          {"sources_opened", g.sources_opened},
          {"rays", g.rays},
          {"seconds", g.seconds}};
}

nlohmann::json to_json(const ViewGatherStats& g) {
  nlohmann::json j = {{"mode", g.mode}, {"vertices", to_json(g.vertices)}};
  uint64_t points = g.vertices.points, rays = g.vertices.rays;
  double seconds = g.vertices.seconds;
  if (g.pixels) {
    j["pixels"] = to_json(*g.pixels);
    points += g.pixels->points;
    rays += g.pixels->rays;
    seconds += g.pixels->seconds;
  }
  j["points"] = points;
  j["rays"] = rays;
  j["seconds"] = seconds;
  return j;
}

nlohmann::json to_json(const MethodStats& stats) {
  return std::visit([](const auto& s) { return to_json(s); }, stats);
}

}  // namespace hrad
