#include "apps/solve_options.h"

#include <unistd.h>

#include <cstdio>
#include <optional>
#include <string>

#include "apps/commands.h"
#include "apps/scene_option.h"
#include "kernels/thread_limit.h"
#include "reference/error_metrics.h"
#include "render/ply.h"

namespace hrad::app {

void add_solve_options(CLI::App* cmd, SolveSettings& s) {
  add_scene_argument(cmd, s.scene, s.import, &s.no_conform);
  add_table_flags(cmd, solve_option_table(), s.flags);
  // Outputs.
  cmd->add_option("--json", s.json, "write the solve JSON here");
  cmd->add_option("--reference", s.reference,
                  "add the error against this reference file (hrad reference) as \"error\"");
  cmd->add_option("--ply", s.ply, "write the leaf mesh with vertex radiosity as PLY");
  const std::string view_default =
      s.renders ? std::string(name_of(kRenderViewGather)) +
                      " where the solve has a final gather (hierarchical, --gather-rays > 0), "
                      "else none"
                : "none";
  cmd->add_option("--view-gather", s.view_gather,
                  "what users see by the final gather (hierarchical): vertices (the smooth "
                  "reconstruction's vertex values, the PLY's colours and each face's "
                  "radiosity_gathered), " +
                      std::string(s.renders ? "pixels (also every camera sample's hit point), "
                                            : "") +
                      "or none (the leaves' nodal averages) (default " + view_default + ")");
}

int solve_exit_status(const SolveRun& run) {
  const Solution& sol = run.solution;
  if (sol.trusted()) return 0;
  std::string why;
  for (size_t k = 0; k < sol.untrusted_reasons.size(); ++k) {
    why += (k ? "; " : "") + sol.untrusted_reasons[k];
  }
  std::fprintf(stderr, "hrad: untrusted answer (exit status 3): %s\n", why.c_str());
  return kExitUntrusted;
}

TerminalProgress::TerminalProgress() : tty_(isatty(STDERR_FILENO) != 0) {}

TerminalProgress::~TerminalProgress() {
  if (*shown_) std::fprintf(stderr, "\n");
}

ProgressCallback TerminalProgress::callback() {
  if (!tty_) return {};
  return [shown = shown_](const std::string& message) {
    std::fprintf(stderr, "\r%s   ", message.c_str());
    *shown = true;
  };
}

void limit_threads(int n) {
  static std::unique_ptr<tbb::global_control> control;  // for the whole process
  if (n > 0) control = thread_limit(n);
}

void print_warnings(const Scene& scene) {
  for (const auto& w : scene.warnings) std::fprintf(stderr, "hrad: warning: %s\n", w.c_str());
}

void apply_solve_options(SolveSettings& s) {
  s.options = SolveOptions{};
  apply_table_flags(solve_option_table(), s.flags, s.options);
  check_solve_options(s.options);
}

std::unique_ptr<SolveRun> run_solve(SolveSettings& s) {
  apply_solve_options(s);
  const ViewUse use = s.renders ? ViewUse::render : ViewUse::solve;
  std::optional<ViewGather> requested;
  if (!s.view_gather.empty()) requested = parse_name<ViewGather>(s.view_gather, "--view-gather");
  // Before the solve, which may be long; view_solution checks it again.
  choose_view_gather(s.options.method, s.options.hier.gather_rays, use, requested);
  limit_threads(s.options.threads);
  auto owned = std::make_unique<SolveRun>();
  SolveRun& run = *owned;
  run.scene = load_input_scene(s.scene, s.import, s.no_conform);
  print_warnings(run.scene);
  check_solvable(run.scene);  // before the reference is read: solve() checks it again
  // A wrong reference is refused before the solve, which may be long.
  Reference reference;
  if (!s.reference.empty()) {
    reference = read_reference_file(s.reference);
    if (s.no_conform && reference.scene_hash != run.scene.content_hash) {
      // A reference of the conditioned scene (as `hrad reference` makes by default) also
      // measures the uncut solve, at the same points.
      Scene conditioned = run.scene;
      conform_scene(conditioned);
      if (reference.scene_hash == conditioned.content_hash) {
        reference = reference_for_uncut_scene(reference, conditioned, run.scene);
      }
    }
    check_reference_scene(reference, run.scene, s.reference);
  }
  {
    TerminalProgress progress;
    // The reference's points, for the method's own B there (the hierarchical final gather).
    const SurfacePoints points = surface_points(reference.points);
    run.solution = solve(run.scene, s.options, progress.callback(),
                         s.reference.empty() ? nullptr : &points, &run.solver);
  }
  run.view = view_solution(run.scene, run.solution, run.solver.get(), use, requested,
                           /*reconstruct=*/!s.reference.empty() || !s.ply.empty());
  run.json = solution_json(run.scene, run.solution);
  if (!s.reference.empty()) {
    run.json["error"] = error_json(solution_error(run.scene, run.solution, reference), reference);
    run.json["error"]["reference"]["file"] = s.reference;
    run.json["error"]["view"] =
        view_error_json(run.scene, *run.view.reconstruction, run.view.mode, reference);
  }
  return owned;
}

void write_solve_outputs(const SolveSettings& s, const SolveRun& run, bool to_stdout) {
  const nlohmann::json& j = run.json;
  const CoreStats& st = run.solution.core_stats();
  for (const std::string& w : st.warnings) std::fprintf(stderr, "hrad: warning: %s\n", w.c_str());
  if (!s.json.empty() || to_stdout) emit_json(s.json, j);
  if (!s.ply.empty()) write_ply(s.ply, *run.view.reconstruction);
  // One screen: what was solved, what it cost, whether power balances.
  const bool flat = std::holds_alternative<FlatStats>(run.solution.stats);
  const auto text = [](const nlohmann::json& value) { return value.dump(); };
  const std::string links = flat ? "-" : text(run.solution.hierarchical_stats().links);
  const Power& p = run.solution.power;
  const RGB balance = (p.emitted - p.absorbed - p.escaped).abs() / p.emitted.max(1e-300);
  std::fprintf(
      stderr,
      "hrad: %s by %s (%s): %s elements, %s leaves, %s links, %s form factors, %s rays\n"
      "hrad: %s iterations, residual %s, %.3f s, peak memory %.1f MB\n"
      "hrad: power emitted %.6g, absorbed %.6g, escaped %.6g (R+G+B); balance error %.2e\n",
      run.scene.name.c_str(), name_of(run.solution.method),
      flat ? run.solution.flat_stats().solver.c_str() : "-", text(st.elements).c_str(),
      text(st.leaves).c_str(), links.c_str(), text(st.form_factors).c_str(), text(st.rays).c_str(),
      text(st.iterations).c_str(), text(st.residual).c_str(), st.seconds.at("total"),
      static_cast<double>(st.peak_memory_bytes) / 1e6, p.emitted.sum(), p.absorbed.sum(),
      p.escaped.sum(), balance.maxCoeff());
  if (run.scene.conform) {
    std::fprintf(stderr, "hrad: %s\n", conform_summary(*run.scene.conform).c_str());
  }
  if (!flat && run.solution.hierarchical_stats().dark_patches > 0) {
    const HierarchicalStats& h = run.solution.hierarchical_stats();
    std::fprintf(stderr,
                 "hrad: %llu patches no light reaches left out (%.3g%% of the area; B = 0)\n",
                 static_cast<unsigned long long>(h.dark_patches), 100 * h.dark_area_fraction);
  }
  if (st.energy_balance) {
    const EnergyBalanceStats& b = *st.energy_balance;
    std::fprintf(stderr,
                 "hrad: escaped %.3g%% of the emission; the geometry lets escape %.3g%% and "
                 "sends %.3g%% onto the backs of one-sided faces (+- %.2g%%)\n",
                 100 * b.solution_escape_fraction, 100 * b.geometric_escape_fraction,
                 100 * b.back_face_fraction, 100 * b.departure_standard_error);
  }
  if (!flat && run.solution.hierarchical_stats().view_gather) {
    const FinalGatherStats& g = run.solution.hierarchical_stats().view_gather->vertices;
    std::fprintf(stderr,
                 "hrad: view gather at %llu vertices: %llu rays, %.3f s (--view-gather)\n",
                 static_cast<unsigned long long>(g.points),
                 static_cast<unsigned long long>(g.rays), g.seconds);
  }
  if (j.contains("error")) {
    // Percent to three figures; "null" where the reference has no signal.
    const auto percent = [](const nlohmann::json& v) {
      if (!v.is_number()) return std::string("null");
      char figure[32];
      std::snprintf(figure, sizeof figure, "%.3g%%", 100 * v.get<double>());
      return std::string(figure);
    };
    const nlohmann::json& e = j["error"];
    std::string line =
        "hrad: luminance L1 of B against " + s.reference + ": " + percent(e["L1"]["luminance"]);
    if (e.contains("leaves")) {
      line += " by the final gather (the leaves' constants: " +
              percent(e["leaves"]["L1"]["luminance"]) + ")";
    }
    if (e.contains("view")) {
      line += "; the smooth reconstruction " + percent(e["view"]["L1"]["luminance"]);
    }
    if (e.contains("noise")) {
      line += "; the reference's noise alone " + percent(e["noise"]["L1"]["luminance"]);
    }
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

}  // namespace hrad::app
