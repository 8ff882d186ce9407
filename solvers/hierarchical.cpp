// Hierarchical radiosity with multigridding (Hanrahan, Salzman and Aupperle 1991, section 5):
// link and refine with B = E, solve, re-run the oracle with the new radiosity, refine, solve
// again, until the oracle is satisfied everywhere or the round limit is reached.
#include "solvers/hierarchical.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "hierarchy/hierarchy.h"
#include "hierarchy/oracle.h"
#include "hierarchy/push_pull.h"
#include "solvers/hier_iterate.h"
#include "solvers/options.h"
#include "util/check.h"
#include "util/output_file.h"
#include "util/timer.h"

namespace hrad {

namespace {

// The relative change of B that ends a solve a refinement round follows (iterate()).
constexpr double kRoundSolveTol = 1e-3;

// Every value within the range of its row of the options table (solvers/options.h), the one
// place that knows them; no check here needs two options at once.
void check_options(const HierarchicalOptions& o) { check_method_options(o); }

void write_links_obj(const std::string& path, const Hierarchy& h) {
  const Elements& el = h.elements();
  const Links& links = h.links();
  std::ostringstream out;
  out.precision(9);
  out << "# hrad links: receiver centroid to source centroid, " << links.size() << " links\n";
  for (size_t i = 0; i < links.size(); ++i) {
    const Vec3& r = el.centroid(links.receiver[i]);
    const Vec3& s = el.centroid(links.source[i]);
    out << "v " << r.x() << ' ' << r.y() << ' ' << r.z() << "\nv " << s.x() << ' ' << s.y() << ' '
        << s.z() << '\n';
  }
  for (size_t i = 0; i < links.size(); ++i) out << "l " << 2 * i + 1 << ' ' << 2 * i + 2 << '\n';
  write_text_file(path, out.str());
}

// Every leaf's form-factor sums over the links at it and at its ancestors: gathering (sum of
// F_rs, what the leaf's irradiance is made of) and shooting (sum of F_sr = F_rs A_r / A_s over
// the links whose source is the leaf or an ancestor, where its power goes), both with the
// leaves' shares (hierarchy/leaf_shares.h). With exact factors a closed scene has both 1 at
// every point. Without the shares a hierarchy has them right on average over each patch
// only, since a link at an inner element carries the element's average factor to all of its
// leaves; the spread is what a closed scene of reflectance rho turns into an error, of second
// order in the spread since the mean is right but growing fast with rho (the furnace at
// rho = 0.9: sums 0.85 .. 1.20 give B 6.5% high), and into energy gained or lost. With them
// what is left is the rule the shares take the leaves' factors by. In an open scene both are
// the fraction of the view that reaches surfaces.
// shoot, if given, gets every element's shooting sum (size elements; the leaves' are what
// their power's share the links carry: 1 - it escapes); gather_out every leaf's gathering sum
// (0 for inner elements and clusters).
LeafFactorSums leaf_factor_sums(const Scene& scene, const Hierarchy& h,
                                std::vector<double>* shoot = nullptr,
                                std::vector<double>* gather_out = nullptr) {
  const Elements& el = h.elements();
  const Links& links = h.links();
  const uint32_t C = static_cast<uint32_t>(el.num_clusters());
  const Clustering mode = h.clustering();
  const Gatherer g(el, links, mode);
  // Gathering: the irradiance every leaf gets when every radiosity is 1, by the solvers' own
  // gather and push (through the clusters too).
  const std::vector<RGB> ones(el.size(), RGB::Ones());
  std::vector<LobeRGB> ones_lobe(C);
  for (LobeRGB& l : ones_lobe) l.fill(RGB::Ones());
  const NodeRadiosity R{ones, ones_lobe};
  std::vector<RGB> gather(el.size(), RGB::Zero()), shoot_direct(el.size(), RGB::Zero());
  std::vector<LobeRGB> gather_lobe(C), shoot_lobe(C);
  const LeafShares& shares = h.shares();
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, static_cast<uint32_t>(el.size()), 256),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t e = range.begin(); e != range.end(); ++e) {
                        if (g.oriented_cluster(e)) {
                          g.lobes_at(e, R, gather_lobe[e]);
                        } else {
                          gather[e] = g.at(e, R) + shares.at(e, ones);
                        }
                      }
                    });
  // Shooting: F_sr = F_rs A_r / A_s over the links whose source is the leaf or an ancestor; a
  // cluster source hands each patch inside its share (Gatherer::share: by area, or per lobe).
  for (LobeRGB& l : shoot_lobe) l.fill(RGB::Zero());
  for (size_t i = 0; i < links.size(); ++i) {
    const uint32_t r = links.receiver[i], s = links.source[i];
    const double power = static_cast<double>(links.F[i]) * el.area(r);
    if (mode == Clustering::oriented && el.is_cluster(s)) {
      const Vec3 d = el.centroid(r) - el.centroid(s);
      const double len = d.norm();
      const Vec3 w = d / (len > 0 ? len : 1);
      const std::array<double, 6> lw = lobe_weights(w);
      // Surface p inside gets power sum_k s_pk lw_k e_p / P_e (Gatherer::share), which the
      // hand-down's e_p a_k / ae_k per lobe (handed_down) gives from these lobes.
      const ClusterNode& node = el.cluster[s];
      double P = 0;
      for (int k = 0; k < 6; ++k) P += node.exposed_area[k] * lw[k];
      if (P > 0) {
        for (int k = 0; k < 6; ++k) {
          if (lw[k] > 0 && node.axis_area[k] > 0) {
            shoot_lobe[s][k] +=
                RGB::Constant(power * lw[k] * node.exposed_area[k] / (node.axis_area[k] * P));
          }
        }
      }
    } else {
      shoot_direct[s] += RGB::Constant(power / el.area(s));
    }
  }
  // The shares (hierarchy/leaf_shares.h): a receiving leaf's share moves power between the
  // receiver's leaves, taken from the source element (sum_l A_l t_ls / A_s at s, zero to
  // rounding); a sending leaf's goes from the leaf to the receiving element (u_mr A_r / A_m).
  for (uint32_t e = 0; e < el.size(); ++e) {
    if (shares.empty() || !el.is_leaf(e)) continue;
    const LeafNodeTable& in = shares.receive;
    for (uint32_t k = in.leaf_begin[e]; k < in.leaf_begin[e + 1]; ++k) {
      const uint32_t s = in.node[k];
      shoot_direct[s] += RGB::Constant(static_cast<double>(in.value[k]) * el.area(e) / el.area(s));
    }
    const LeafNodeTable& out = shares.send;
    for (uint32_t k = out.leaf_begin[e]; k < out.leaf_begin[e + 1]; ++k) {
      const uint32_t r = out.node[k];
      shoot_direct[e] += RGB::Constant(static_cast<double>(out.value[k]) * el.area(r) / el.area(e));
    }
  }
  std::vector<RGB> gather_total(el.size()), shoot_total(el.size());
  std::vector<LobeRGB> gather_lobe_total, shoot_lobe_total;
  push_clusters(el, mode, gather, gather_total, gather_lobe, gather_lobe_total);
  push_clusters(el, mode, shoot_direct, shoot_total, shoot_lobe, shoot_lobe_total);
  for (uint32_t p = 0; p < scene.patches.size(); ++p) {
    const uint32_t root = h.ranges().root(p);
    push(el, h.ranges(), p, gather, gather_total,
         handed_down(el, mode, root, gather_total, gather_lobe, gather_lobe_total));
    push(el, h.ranges(), p, shoot_direct, shoot_total,
         handed_down(el, mode, root, shoot_total, shoot_lobe, shoot_lobe_total));
  }
  const auto summary = [&](const std::vector<RGB>& total) {
    double lo = 0, hi = 0, sum = 0, area = 0;
    bool first = true;
    for (uint32_t e = 0; e < el.size(); ++e) {
      if (!el.is_leaf(e)) continue;
      const double x = total[e][0];
      lo = first ? x : std::min(lo, x);
      hi = first ? x : std::max(hi, x);
      first = false;
      sum += el.area(e) * x;
      area += el.area(e);
    }
    return FactorSumSummary{lo, hi, area > 0 ? sum / area : 0};
  };
  if (shoot != nullptr) {
    shoot->resize(el.size());
    for (uint32_t e = 0; e < el.size(); ++e) (*shoot)[e] = shoot_total[e][0];
  }
  if (gather_out != nullptr) {
    gather_out->assign(el.size(), 0.0);
    for (uint32_t e = 0; e < el.size(); ++e) {
      if (el.is_leaf(e)) (*gather_out)[e] = gather_total[e][0];
    }
  }
  LeafFactorSums sums;
  sums.gather = summary(gather_total);
  sums.shoot = summary(shoot_total);
  return sums;
}

// The leaves whose gathering sum is above 1 + kFactorSumTolerance, the largest first (at most
// kListedExcesses listed), each with the largest link at it or an ancestor.
void list_excesses(const Scene& scene, const Hierarchy& h, const std::vector<double>& gather,
                   LeafFactorSums& sums) {
  const Elements& el = h.elements();
  const Links& links = h.links();
  std::vector<uint32_t> above;
  for (uint32_t e = 0; e < el.size(); ++e) {
    if (el.is_leaf(e) && gather[e] > 1 + kFactorSumTolerance) above.push_back(e);
  }
  sums.leaves_above = above.size();
  double area = 0;
  for (const uint32_t e : above) area += el.area(e);
  sums.area_above_fraction = scene.total_area() > 0 ? area / scene.total_area() : 0;
  std::stable_sort(above.begin(), above.end(),
                   [&](uint32_t a, uint32_t b) { return gather[a] > gather[b]; });
  if (above.size() > kListedExcesses) above.resize(kListedExcesses);
  const auto face_of = [&](uint32_t e) {
    return el.is_cluster(e) ? -1 : scene.patches[el.patch[e]].face;
  };
  for (const uint32_t leaf : above) {
    FactorSumExcess x;
    x.leaf = leaf;
    x.face = face_of(leaf);
    x.line = scene.faces[static_cast<size_t>(x.face)].line;
    x.sum = gather[leaf];
    for (uint32_t a = leaf; a != kNoElement; a = el.parent[a]) {
      for (uint32_t i = links.receiver_begin[a]; i < links.receiver_begin[a + 1]; ++i) {
        if (links.F[i] > x.factor) {
          x.factor = links.F[i];
          x.source = links.source[i];
        }
      }
    }
    x.source_face = x.factor > 0 ? face_of(static_cast<uint32_t>(x.source)) : -1;
    x.source_line = x.source_face >= 0 ? scene.faces[static_cast<size_t>(x.source_face)].line : 0;
    sums.above.push_back(x);
  }
}

}  // namespace

uint64_t default_memory_budget() {
  constexpr uint64_t kCap = uint64_t(8) << 30;
  const uint64_t physical = physical_memory_bytes();
  return physical == 0 ? kCap : std::min(kCap, physical / 2);
}

HierarchicalSolver::HierarchicalSolver(const Scene& scene, const HierarchicalOptions& options,
                                       ProgressCallback progress)
    : scene_(scene), options_(options), progress_(std::move(progress)) {
  check_options(options_);
  // Without visibility every ray count is 0, the hierarchy's way of saying so, and rays is read
  // as such below.
  if (!options_.visibility) options_.rays = 0;
  start_ = std::chrono::steady_clock::now();
  oracle_ = make_oracle(options_.oracle);
  static_cast<RefineSettings&>(params_) = options_;
  params_.oracle = oracle_.get();
  params_.eps = options_.eps >= 0 ? options_.eps : oracle_->default_eps();
  params_.min_area =
      options_.min_area_abs >= 0 ? options_.min_area_abs : options_.min_area * scene.total_area();
  params_.clustering = options_.clustering;
  // A link the oracle keeps may carry up to eps of transport unrefined (rho_r B_s F <= eps, B_s
  // relative to the scene's radiosity scale), so its factor needs no absolute accuracy beyond
  // a small fraction of eps: kNearAbsPerEps of it. Without that floor a pair touching through
  // a sliver (F ~ 1e-14, bounded by 5e-7 from the sliver's area) took 114 M point evaluations
  // on the SPLASH room; the relative tolerance still holds wherever F is large.
  constexpr double kNearAbsPerEps = 1e-3;
  params_.near.abs = std::max(kNearFormFactorAbsTolerance, kNearAbsPerEps * params_.eps);
  params_.near.rel = options_.near_tol;
  params_.near.max_evaluations = options_.near_max_evaluations;
  params_.budget.max_links = options_.max_links;
  params_.budget.max_elements = options_.max_elements;
  params_.budget.max_memory =
      options_.max_memory > 0 ? options_.max_memory : default_memory_budget();
  params_.budget.time_limit = options_.time_limit;
  params_.budget.time_start = start_;
}

HierarchicalSolver::~HierarchicalSolver() = default;

nlohmann::json HierarchicalSolver::separation_tries_json() const {
  nlohmann::json tries = nlohmann::json::array();
  for (const SeparationTry& t : separation_tries_) {
    tries.push_back({{"separation", t.separation}, {"unresolved_cluster_links", t.unresolved}});
  }
  return tries;
}

void HierarchicalSolver::build() {
  do {
    prepare();           // the dark patches, the clusters, the exposure
    link();              // the initial links
    trace_visibility();  // their visible fractions
    refine_initial();    // the oracle's refinement at B = E
  } while (build_again_closer());
  compute_shares();  // the leaves' shares of the links
  check_factor_sums(!oracle_->uses_radiosity() || options_.max_refinements == 0 ||
                    !hierarchy_->counters().stopped_by.empty());
}

void HierarchicalSolver::prepare() {
  HRAD_CHECK(!hierarchy_);
  hierarchy_ = std::make_unique<Hierarchy>(scene_, params_);
  Hierarchy& h = *hierarchy_;
  h.find_dark_patches();
  h.build_clusters();
  h.measure_exposure();
  iteration_.tol = options_.tol;
  iteration_.max_iterations = options_.max_iterations;
  iteration_.budget = &h.params().budget;
}

void HierarchicalSolver::link() {
  HRAD_CHECK(hierarchy_);
  hierarchy_->link();
}

void HierarchicalSolver::trace_visibility() {
  HRAD_CHECK(hierarchy_);
  hierarchy_->trace_visibility();
}

uint64_t HierarchicalSolver::refine_initial() {
  HRAD_CHECK(hierarchy_);
  const uint64_t refined = hierarchy_->refine_initial();
  rounds_ = refined > 0 ? 1 : 0;
  return refined;
}

bool HierarchicalSolver::build_again_closer() {
  HRAD_CHECK(hierarchy_);
  // A budget that cannot hold the cluster links at this separation leaves some of them
  // carrying nothing (a dense hall of 10^5 faces, tall boxes 0.16 m apart: 33 million,
  // two thirds of the light lost). The far field is then taken closer, and the hierarchy
  // built again: a coarser answer that keeps its light, said in a warning. Not after a
  // time limit, which a second build would only pass further.
  const HierarchyCounters& c = hierarchy_->counters();
  if (c.unresolved_cluster_links == 0 || params_.cluster_separation <= 1 ||
      c.stopped_by == "time_limit") {
    return false;
  }
  const double closer = std::max(1.0, params_.cluster_separation * kSeparationStep);
  std::ostringstream w;
  w << "budget " << c.stopped_by << " reached with " << c.unresolved_cluster_links
    << " cluster links closer than " << params_.cluster_separation
    << " times their radii apart: built again at cluster separation " << closer
    << " (a coarser far field)";
  warnings_.push_back(w.str());
  separation_tries_.push_back({params_.cluster_separation, c.unresolved_cluster_links});
  params_.cluster_separation = closer;
  hierarchy_.reset();
  return true;
}

void HierarchicalSolver::compute_shares() {
  HRAD_CHECK(hierarchy_);
  hierarchy_->compute_shares();
}

const IterationResult& HierarchicalSolver::iterate() {
  HRAD_CHECK(hierarchy_);
  Hierarchy& h = *hierarchy_;
  const int round = solves_++;
  // Why refinement ends after this solve, where that is known before it runs: a budget
  // reached, the f oracle's only solve, a round that refined nothing (oracle_done_: the
  // radiosity of the round before is solved on), a round under refine_tol, max_refinements.
  std::string planned_stop;
  if (!h.counters().stopped_by.empty()) {
    planned_stop = h.counters().stopped_by;
  } else if (!oracle_->uses_radiosity() || oracle_done_) {
    planned_stop = "oracle_satisfied";
  } else if (last_round_) {
    planned_stop = "refine_tol";
  } else if (round >= options_.max_refinements) {
    planned_stop = "max_refinements";
  }
  // The last solve goes to tol. One that a refinement round follows only has to rank links
  // against eps (the oracles' defaults are 0.01 to 0.015), and the round changes the links
  // anyway: its B to kRoundSolveTol.
  iteration_.tol = planned_stop.empty() ? std::max(options_.tol, kRoundSolveTol) : options_.tol;
  last_ = options_.solver == HierSolver::shoot
              ? shoot(h, iteration_, state_)
              : gather(h, options_.solver == HierSolver::gather_gs, iteration_, state_);
  iterations_ += last_.iterations;
  history_.insert(history_.end(), last_.history.begin(), last_.history.end());
  seconds_solve_ += last_.seconds_solve;
  seconds_push_pull_ += last_.seconds_push_pull;
  if (!last_.converged) {
    std::ostringstream w;
    w << name_of(options_.solver) << " stopped by " << last_.stopped_by << " after "
      << last_.iterations << " iterations in refinement round " << round << ", residual "
      << last_.residual;
    if (!last_.message.empty()) w << ": " << last_.message;
    warnings_.push_back(w.str());
    if (last_.stopped_by == "diverged" || last_.stopped_by == "stalled") {
      refinement_stopped_by_ = "solver_" + last_.stopped_by;
      return last_;
    }
  }
  // A budget's stop comes first, then the time limit the solve may have reached.
  if (last_.stopped_by == "time_limit" && h.counters().stopped_by.empty()) {
    refinement_stopped_by_ = "time_limit";
  } else if (!planned_stop.empty()) {
    refinement_stopped_by_ = planned_stop;
  }
  return last_;
}

uint64_t HierarchicalSolver::refine() {
  HRAD_CHECK(hierarchy_);
  HRAD_CHECK(!done());
  Hierarchy& h = *hierarchy_;
  const size_t links_before = h.links().size();
  // The leaves whose factor sums the last round left above the tolerance send the links above
  // them back in this round's pass (check_factor_sums marked them).
  const uint64_t refined = h.refine_again(marked_.empty() ? nullptr : &marked_);
  h.compute_shares();
  if (progress_) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "refinement round %d: %llu refined, %zu elements, %zu links, residual %.2e",
                  solves_, static_cast<unsigned long long>(refined), h.elements().size(),
                  h.links().size(), last_.residual);
    progress_(line);
  }
  if (refined == 0) {
    // The solve before stopped at kRoundSolveTol (a solve to tol ends refinement, and refine
    // runs only before the end): the next, to tol, is the last.
    oracle_done_ = true;
  } else {
    ++rounds_;
    // The rounds converge to the oracle's fixed point: after the second, a few links in 10^4
    // (RenderPark's one-sided classroom's rounds refined 4,549, then 136, 5, 2 and none of
    // 2.95 M links; the 3 x 10^4-face scale hall's 22,592, 189, 3, 1, none of 11.3 M), and
    // every round costs a pass over all links and a solve (the last three rounds took 4% of
    // the classroom's time, 3% of the hall's, and moved face luminances by 2e-6).
    last_round_ = static_cast<double>(refined) < options_.refine_tol * links_before;
  }
  check_factor_sums(oracle_done_ || last_round_ || solves_ >= options_.max_refinements ||
                    !h.counters().stopped_by.empty());
  return refined;
}

void HierarchicalSolver::check_factor_sums(bool before_last_solve) {
  HRAD_CHECK(hierarchy_);
  // Without visibility nothing hides: a sum past 1 is the model's (overlapping sources all
  // seen), not a factor computed wrong, and the flat method solves the same system unguarded.
  if (!options_.factor_check || options_.rays == 0) return;
  Hierarchy& h = *hierarchy_;
  std::vector<double> gather;
  for (int pass = 0;; ++pass) {
    leaf_factor_sums(scene_, h, nullptr, &gather);
    // Above each leaf past the tolerance: its ancestors, surfaces and clusters.
    const Elements& el = h.elements();
    marked_.assign(el.size(), 0);
    uint64_t n = 0;
    for (uint32_t e = 0; e < el.size(); ++e) {
      if (!el.is_leaf(e) || !(gather[e] > 1 + kFactorSumTolerance)) continue;
      ++n;
      for (uint32_t a = el.parent[e]; a != kNoElement && !marked_[a]; a = el.parent[a]) {
        marked_[a] = 1;
      }
    }
    factor_sum_check_.leaves_flagged += n;
    if (n == 0) marked_.clear();
    // A round's marks go with its next pass (refine); before the last solve, passes of their
    // own.
    if (n == 0 || !before_last_solve || pass == kFactorSumPasses ||
        !h.counters().stopped_by.empty()) {
      break;
    }
    const uint64_t refined = h.refine_into(marked_);
    h.compute_shares();
    ++factor_sum_check_.passes;
    factor_sum_check_.links_refined += refined;
    if (refined == 0) break;
  }
  if (before_last_solve) {
    marked_.clear();
    // What refinement could not bring down (leaves at the minimum area, or a budget reached):
    // those leaves' own links by first hits, which share the directions among sources that
    // overlap in the leaf's view.
    std::vector<uint32_t> above;
    const Elements& el = h.elements();
    for (uint32_t e = 0; e < el.size(); ++e) {
      if (el.is_leaf(e) && gather[e] > 1 + kFactorSumTolerance) above.push_back(e);
    }
    if (!above.empty()) {
      factor_sum_check_.leaves_reintegrated += above.size();
      factor_sum_check_.links_reintegrated +=
          h.reintegrate_by_first_hits(above, kFirstHitRays, options_.seed);
      leaf_factor_sums(scene_, h, nullptr, &gather);
    }
  }
  // The guard, from the sums as they stand: a leaf where rho S >= 1 (it would give back at
  // least what it gathers) has its irradiance scaled by 1 / S, so that every leaf's rho S is
  // below 1 and a sweep a contraction in the maximum norm. Only there: elsewhere a sum a little
  // above 1 beside one a little below is the constant elements' spread, which a closed scene
  // averages out, and scaling every sum above 1 down lost light (scenes/hall.obj's loss went
  // from 0.55% to 1.24% of the emission).
  const Elements& el = h.elements();
  state_.leaf_scale.clear();
  for (uint32_t e = 0; e < gather.size(); ++e) {
    if (!el.is_leaf(e) || !(scene_.patches[el.patch[e]].rho.maxCoeff() * gather[e] >= 1)) continue;
    if (state_.leaf_scale.empty()) state_.leaf_scale.assign(gather.size(), 1.f);
    state_.leaf_scale[e] = static_cast<float>(1 / gather[e]);
  }
}

void HierarchicalSolver::run() {
  build();  // prepare, link, visibility, refine at B = E, shares
  for (;;) {
    iterate();  // gather or shoot, with push-pull
    if (done()) break;
    refine();  // a multigridding round: refine, shares, factor sums
    if (done()) break;
  }
  if (!options_.dump_links.empty()) write_links_obj(options_.dump_links, *hierarchy_);
}

Solution solve_hierarchical(const Scene& scene, const HierarchicalOptions& options,
                            ProgressCallback progress, const SurfacePoints* points,
                            std::unique_ptr<HierarchicalSolver>* keep) {
  auto solver = std::make_unique<HierarchicalSolver>(scene, options, std::move(progress));
  solver->run();
  Solution sol = solver->solution();
  if (points != nullptr) solver->add_point_radiosity(*points, sol);  // the final gather
  if (keep != nullptr) *keep = std::move(solver);
  return sol;
}

void HierarchicalSolver::add_point_radiosity(const SurfacePoints& points, Solution& sol) const {
  if (options_.gather_rays == 0) return;
  PointRadiosity at = radiosity_at(points);
  sol.point_B = std::move(at.B);
  sol.point_at = points;
  HierarchicalStats& st = std::get<HierarchicalStats>(sol.stats);
  st.final_gather = at.stats;
  st.rays += at.stats.rays;
  st.seconds["final_gather"] = at.stats.seconds;
  st.seconds["total"] += at.stats.seconds;
}

PointRadiosity HierarchicalSolver::radiosity_at(const SurfacePoints& points) const {
  HRAD_CHECK(hierarchy_);
  if (options_.gather_rays > 0) {
    return final_gather(*hierarchy_, points, point_rays(), options_.seed);
  }
  PointRadiosity out;
  out.B.reserve(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    out.B.push_back(hierarchy_->B[leaf_holding(*hierarchy_, static_cast<uint32_t>(points.patch[k]),
                                               points.position[k])]);
  }
  out.stats.points = points.size();
  return out;
}

std::unique_ptr<PointGather> HierarchicalSolver::point_gather() const {
  HRAD_CHECK(hierarchy_);
  if (options_.gather_rays == 0) return nullptr;
  return std::make_unique<PointGather>(*hierarchy_, point_rays(), options_.seed);
}

Solution HierarchicalSolver::solution() const {
  HRAD_CHECK(hierarchy_);
  const Hierarchy& h = *hierarchy_;
  const Scene& scene = scene_;
  const HierarchicalOptions& options = options_;
  const IterationResult& last = last_;
  const GatherState& state = state_;
  const RefineParams& params = params_;
  const std::string& refinement_stopped_by = refinement_stopped_by_;
  HierarchicalStats st;
  st.warnings = warnings_;
  std::vector<std::string>& warnings = st.warnings;
  const Elements& el = h.elements();
  const Links& links = h.links();
  Solution sol;
  sol.method = Method::hierarchical;
  for (uint32_t e = 0; e < el.size(); ++e) {
    if (el.is_leaf(e)) sol.leaves.add(el.poly[e], h.B[e], el.patch[e], el.level[e], e);
  }
  sol.face_B = face_averages(scene, sol.leaves);

  // Power: absorbed from the irradiance the last sweep gathered, escaped from the power the
  // links carry with the final radiosity; they add up to the emission at a fixed point.
  RGB leaving = RGB::Zero();
  for (uint32_t e = 0; e < el.size(); ++e) {
    if (!el.is_leaf(e)) continue;
    const Patch& p = scene.patches[el.patch[e]];
    const double A = el.area(e);
    sol.power.emitted += p.E * A;
    sol.power.absorbed += (1 - p.rho) * state.H_total[e] * A;
    leaving += h.B[e] * A;
  }
  const Gatherer g(el, links, h.clustering());
  const NodeRadiosity R = h.radiosity();
  // Summed in fixed blocks joined in a fixed order: the same bits at any thread count.
  RGB carried = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<size_t>(0, links.size(), size_t{1} << 14), RGB(RGB::Zero()),
      [&](const tbb::blocked_range<size_t>& range, RGB sum) {
        for (size_t i = range.begin(); i != range.end(); ++i) {
          sum += static_cast<double>(links.F[i]) * el.area(links.receiver[i]) * g.source_B(i, R);
        }
        return sum;
      },
      [](const RGB& a, const RGB& b) { return RGB(a + b); });
  if (!h.shares().empty()) {
    for (uint32_t e = 0; e < el.size(); ++e) carried += el.area(e) * h.shares().at(e, h.B);
  }
  // What the contraction guard took from the leaves it scaled (GatherState::leaf_scale) the
  // links carried but no leaf received: it leaves the solution as escaped power, where the
  // energy balance sees it.
  uint64_t guarded_leaves = 0;
  double guarded_area = 0, smallest_scale = 1;
  for (uint32_t e = 0; e < state.leaf_scale.size(); ++e) {
    const double c = state.leaf_scale[e];
    if (!el.is_leaf(e) || !(c < 1)) continue;
    carried -= (1 / c - 1) * state.H_total[e] * el.area(e);
    ++guarded_leaves;
    guarded_area += el.area(e);
    smallest_scale = std::min(smallest_scale, c);
  }
  sol.power.escaped = leaving - carried;
  const double emitted = sol.power.emitted.sum();
  const double imbalance = (sol.power.emitted - sol.power.absorbed - sol.power.escaped).abs().sum();

  const HierarchyCounters& c = h.counters();
  const RefineBudget& budget = h.params().budget;
  if (refinement_stopped_by == "max_links" || refinement_stopped_by == "max_elements" ||
      refinement_stopped_by == "max_memory" || refinement_stopped_by == "time_limit") {
    std::ostringstream w;
    w << "budget " << refinement_stopped_by << " reached: refinement stopped at " << el.size()
      << " elements and " << links.size() << " links; the answer is that hierarchy's, coarser "
      << "than the oracle asked";
    warnings.push_back(w.str());
  }
  if (c.unresolved_cluster_links > 0) {
    warnings.push_back(std::to_string(c.unresolved_cluster_links) +
                       " cluster links were kept by a budget before their ends were apart (no "
                       "far-field factor holds there): they carry nothing, and the light they "
                       "stand for is lost (see power.escaped)");
  }
  st.elements = el.size();
  st.leaves = sol.leaves.size();
  st.links = links.size();
  st.max_depth = h.max_depth();
  st.clusters = el.num_clusters();
  st.cluster_links = c.cluster_links;
  st.unresolved_cluster_links = c.unresolved_cluster_links;
  st.dark_patches = c.dark_patches;
  st.dark_area_fraction = scene.total_area() > 0 ? c.dark_area / scene.total_area() : 0;
  st.leaf_shares.entries = h.shares().receive.size() + h.shares().send.size();
  st.leaf_shares.bytes = h.shares().bytes();
  st.leaf_shares.point_evaluations = static_cast<uint64_t>(h.shares().point_evaluations);
  st.form_factors = c.form_factors;
  st.reciprocal_factors = c.reciprocal_factors;
  st.kernel_evaluations = c.ff_point_evaluations + st.leaf_shares.point_evaluations;
  st.oracle_estimates = c.estimates;
  st.occluded_pairs_dropped = c.occluded_dropped;
  st.hidden_links_revisited = c.hidden_revisited;
  st.hidden_links_split = c.hidden_split;
  st.rays = h.visibility().rays();
  st.bytes_per_link = Links::kBytesPerLink;
  st.link_bytes = links.bytes();
  st.iterations = iterations_;
  st.residual = last.residual;
  st.residual_history = history_;
  st.converged = last.converged;
  st.stopped_by = last.stopped_by;
  st.error_estimate = last.converged ? last.residual : error_estimate(last.history);
  st.refinement_rounds = rounds_;
  st.refinement_stopped_by = refinement_stopped_by;
  st.budget.max_links = budget.max_links;
  st.budget.max_elements = budget.max_elements;
  st.budget.max_memory = budget.max_memory;
  st.budget.time_limit = budget.time_limit;
  st.budget.estimated_memory_bytes = refinement_memory_bytes(el.size(), links.size());
  st.budget.peak_estimated_memory_bytes = c.peak_estimated_bytes;
  st.budget.stopped_by = c.stopped_by.empty() && last.stopped_by == "time_limit"
                             ? std::string("time_limit")
                             : c.stopped_by;
  st.power_imbalance = emitted > 0 ? imbalance / emitted : imbalance;
  // Each face's part of the escaped power: what its leaves send that the links do not carry
  // (the shooting sums hand a source's carried power to its leaves as the gathers take it).
  std::vector<double> shoot_sum, gather_sum;
  st.leaf_factor_sums = leaf_factor_sums(scene, h, &shoot_sum, &gather_sum);
  list_excesses(scene, h, gather_sum, st.leaf_factor_sums);
  st.factor_sum_check = factor_sum_check_;
  st.factor_sum_check.guarded_leaves = guarded_leaves;
  st.factor_sum_check.guarded_area_fraction =
      scene.total_area() > 0 ? guarded_area / scene.total_area() : 0;
  st.factor_sum_check.smallest_scale = smallest_scale;
  // Without visibility, or the check, a sum past 1 is no error of the method (the options say
  // so): listed in the stats, not warned about.
  if (st.leaf_factor_sums.leaves_above > 0 && options.factor_check && options.rays > 0) {
    const FactorSumExcess& x = st.leaf_factor_sums.above.front();
    std::ostringstream w;
    w << st.leaf_factor_sums.leaves_above << " leaves gather a factor sum above "
      << 1 + kFactorSumTolerance << " (where no sum may pass 1) after "
      << factor_sum_check_.passes << " passes of refinement above them; the largest, "
      << x.sum << ", at element " << x.leaf << " of the face at line " << x.line
      << ", whose largest link (F = " << x.factor << ") is from "
      << (x.source_face >= 0 ? "the face at line " + std::to_string(x.source_line)
                             : std::string("a cluster"))
      << " (stats.leaf_factor_sums.above lists them)";
    warnings.push_back(w.str());
  }
  sol.face_escaped.assign(scene.faces.size(), RGB::Zero());
  for (uint32_t e = 0; e < el.size(); ++e) {
    if (!el.is_leaf(e)) continue;
    sol.face_escaped[static_cast<size_t>(scene.patches[el.patch[e]].face)] +=
        h.B[e] * el.area(e) * (1 - shoot_sum[e]);
  }
  st.seconds = {
      {"clusters", c.seconds_clusters},
      {"linking", c.seconds_linking},
      {"refinement", c.seconds_refinement},
      {"visibility", c.seconds_visibility},
      {"shares", c.seconds_shares},
      {"solve", seconds_solve_},
      {"push_pull", seconds_push_pull_},
      {"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count()}};
  st.peak_memory_bytes = peak_memory_bytes();
  sol.stats = std::move(st);
  sol.extra["hierarchical"] = {{"oracle", oracle_->name()},
                               {"eps", params.eps},
                               {"min_area_abs", params.min_area},
                               {"solver", name_of(options.solver)},
                               {"clustering", clustering_name(params.clustering)},
                               {"cluster_separation", params.cluster_separation},
                               {"near_split", name_of(params.near_split)},
                               {"cluster_separation_tries", separation_tries_json()},
                               {"cluster_rays", params.cluster_rays},
                               {"dark_rays", params.dark_rays},
                               {"exposure_rays", params.exposure_rays},
                               {"leaf_shares", params.leaf_shares},
                               {"quadrature", params.quadrature},
                               {"rays", params.rays},
                               {"seed", params.seed}};
  return sol;
}

}  // namespace hrad
