// Gathering over links with push-pull (Hanrahan, Salzman and Aupperle 1991, section 5).
// Jacobi: every element gathers from the previous sweep's radiosity, then every patch
// pushes and pulls. With clusters, they gather first, push down through the cluster tree and
// hand each patch's root its part; after the patches, the clusters pull their radiosity up.
// Gauss-Seidel: patch by patch in index order, each gathering from the latest radiosity (its
// elements in parallel: a planar patch never links to itself, so they read only other
// patches) and pushing and pulling before the next patch gathers; runs of patches that do not
// read each other gather together (gauss_seidel_runs).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hierarchy/push_pull.h"
#include "solvers/hier_diagnose.h"
#include "solvers/hier_iterate.h"
#include "util/timer.h"

namespace hrad {

std::vector<uint32_t> gauss_seidel_runs(const Links& links, const PatchRanges& ranges) {
  std::vector<uint32_t> starts;
  const uint32_t P = static_cast<uint32_t>(ranges.patches());
  uint32_t p0 = 0;
  for (uint32_t p = 0; p < P; ++p) {
    bool depends = false;
    if (p > p0) {
      if (ranges.end(p) - ranges.root(p0) > kGaussSeidelRun) {
        depends = true;
      } else {
        for (uint32_t r = ranges.root(p); r < ranges.end(p) && !depends; ++r) {
          for (uint32_t i = links.receiver_begin[r]; i < links.receiver_begin[r + 1]; ++i) {
            const uint32_t s = links.source[i];
            if (s >= ranges.root(p0) && s < ranges.root(p)) {
              depends = true;
              break;
            }
          }
        }
      }
    }
    if (p == 0 || depends) {
      starts.push_back(p);
      p0 = p;
    }
  }
  starts.push_back(P);
  return starts;
}

std::string ConvergenceMonitor::add(double residual, double size) {
  history_.push_back(residual);
  size_.push_back(size);
  const int n = static_cast<int>(history_.size());
  if (!std::isfinite(residual)) {
    reason_ = "the change of B is not finite";
    return "diverged";
  }
  if (residual <= tol_) return "tol";
  growing_ = (n > 1 && residual > history_[n - 2]) ? growing_ + 1 : 0;
  best_ = std::min(best_, residual);
  // A contraction shrinks the change every sweep; growth for several sweeps to well above the
  // best seen means the iteration runs away.
  if (growing_ >= 5 && residual > 10 * best_) {
    reason_ = "the change of B grew for 5 sweeps to over 10 times its smallest";
    return "diverged";
  }
  // Less than 0.1% decrease over 100 sweeps: the limit would be reached without converging.
  constexpr int kWindow = 100;
  if (n > kWindow && residual > 0.999 * history_[n - 1 - kWindow]) {
    const double before = size_[n - 1 - kWindow];
    if (before > 0 && size > 1.5 * before) {
      std::ostringstream m;
      m << "B grew geometrically, by " << size / before << " times over the last " << kWindow
        << " sweeps while its relative change stayed at " << residual
        << ": rho times some leaves' factor sums exceeds 1 (see stats.leaf_factor_sums)";
      reason_ = m.str();
      return "diverged";
    }
    return "stalled";
  }
  if (n >= max_) return "max_iterations";
  if (budget_ != nullptr && budget_->out_of_time()) return "time_limit";
  return "";
}

double error_estimate(const std::vector<double>& history) {
  const size_t k = history.size();
  if (k == 0) return 0;
  const double r = history.back();
  if (k < 3 || !(r > 0)) return r;
  const size_t m = std::min<size_t>(10, k - 1);
  const double before = history[k - 1 - m];
  if (!(before > r)) return std::numeric_limits<double>::infinity();
  const double q = std::pow(r / before, 1.0 / static_cast<double>(m));
  return r * q / (1 - q);
}

double radiosity_bound(const Scene& scene) {
  // B = E + rho F B with row sums of F at most 1 keeps every B below max E / (1 - max rho);
  // ten times that is far outside what form-factor error can add, so beyond it the iteration
  // runs away (rho >= 1 leaves no bound).
  double max_E = 0, max_rho = 0;
  for (const Patch& p : scene.patches) {
    max_E = std::max(max_E, p.E.maxCoeff());
    max_rho = std::max(max_rho, p.rho.maxCoeff());
  }
  return max_rho < 1 ? 10 * max_E / (1 - max_rho) : 0;
}

std::string above_bound(const Hierarchy& h, double max_B, double bound) {
  std::ostringstream m;
  m << "a leaf's radiosity reached " << max_B << ", above the bound " << bound
    << " (10 max E / (1 - max rho)) that a contraction cannot exceed; "
    << describe_growth(h, h.B);
  return m.str();
}

void hand_down_clusters(const Hierarchy& h, GatherState& state) {
  const Elements& el = h.elements();
  const PatchRanges& ranges = h.ranges();
  push_clusters(el, h.clustering(), state.H, state.H_total, state.H_lobe, state.H_lobe_total);
  state.H_in.resize(ranges.patches());
  for (uint32_t p = 0; p < ranges.patches(); ++p) {
    state.H_in[p] = handed_down(el, h.clustering(), ranges.root(p), state.H_total,
                                state.H_lobe, state.H_lobe_total);
  }
}

void gather_clusters(const Hierarchy& h, const Gatherer& g, GatherState& state) {
  const Elements& el = h.elements();
  const uint32_t C = static_cast<uint32_t>(el.num_clusters());
  const NodeRadiosity R = h.radiosity();
  state.H_lobe.resize(C);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, C, 64),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t c = range.begin(); c != range.end(); ++c) {
                        if (g.oriented_cluster(c)) {
                          g.lobes_at(c, R, state.H_lobe[c]);
                          state.H[c] = RGB::Zero();
                        } else {
                          state.H[c] = g.at(c, R);
                        }
                      }
                    });
  hand_down_clusters(h, state);
}

IterationResult gather(Hierarchy& h, bool gauss_seidel, const IterationParams& params,
                       GatherState& state) {
  const Elements& el = h.elements();
  const Links& links = h.links();
  const PatchRanges& ranges = h.ranges();
  const Scene& scene = h.scene();
  const size_t n = el.size();
  const uint32_t C = static_cast<uint32_t>(el.num_clusters());
  state.H.assign(n, RGB::Zero());
  state.H_total.assign(n, RGB::Zero());
  state.H_in.assign(ranges.patches(), RGB::Zero());
  std::vector<RGB>& B = h.B;
  const Gatherer g(el, links, h.clustering());
  const NodeRadiosity R = h.radiosity();
  const LeafShares& shares = h.shares();
  // An element's irradiance over its links with the leaves' shares (hierarchy/leaf_shares.h):
  // what its sources' leaves send it past their average, and at a leaf its shares of its
  // ancestors' links.
  const auto at = [&](uint32_t r) { return RGB(g.at(r, R) + shares.at(r, B)); };

  const std::vector<uint32_t> gs_runs =
      gauss_seidel ? gauss_seidel_runs(links, ranges) : std::vector<uint32_t>();

  IterationResult result;
  ConvergenceMonitor monitor(params.tol, params.max_iterations, params.budget);
  const double B_bound = radiosity_bound(scene);
  for (;;) {
    LeafSums sums;
    if (C > 0) {
      // Clusters gather from the radiosity at the start of the sweep (Jacobi-like in both
      // orders, so that a cluster's link to its neighbours reads one consistent state).
      Stopwatch solve;
      gather_clusters(h, g, state);
      result.seconds_solve += solve.seconds();
    }
    if (gauss_seidel) {
      for (size_t b = 0; b + 1 < gs_runs.size(); ++b) {
        const uint32_t p0 = gs_runs[b], p1 = gs_runs[b + 1];
        Stopwatch solve;
        // The patches' element ranges follow each other (PatchRanges).
        tbb::parallel_for(tbb::blocked_range<uint32_t>(ranges.root(p0), ranges.end(p1 - 1), 64),
                          [&](const tbb::blocked_range<uint32_t>& range) {
                            for (uint32_t r = range.begin(); r != range.end(); ++r)
                              state.H[r] = at(r);
                          });
        result.seconds_solve += solve.seconds();
        Stopwatch push_pull_time;
        for (uint32_t p = p0; p < p1; ++p) {
          const LeafSums s = push_pull(el, ranges, p, scene.patches[p].E, scene.patches[p].rho,
                                       state.H, state.H_total, B, state.H_in[p], state.scale());
          sums.area_B += s.area_B;
          sums.area_change += s.area_change;
          sums.max_B = std::max(sums.max_B, s.max_B);
        }
        result.seconds_push_pull += push_pull_time.seconds();
      }
    } else {
      Stopwatch solve;
      tbb::parallel_for(tbb::blocked_range<uint32_t>(C, static_cast<uint32_t>(n), 256),
                        [&](const tbb::blocked_range<uint32_t>& range) {
                          for (uint32_t r = range.begin(); r != range.end(); ++r)
                            state.H[r] = at(r);
                        });
      result.seconds_solve += solve.seconds();
      Stopwatch push_pull_time;
      sums = push_pull_all(scene, el, ranges, state.H, state.H_total, B, state.H_in,
                           state.scale());
      result.seconds_push_pull += push_pull_time.seconds();
    }
    if (C > 0) {
      Stopwatch push_pull_time;
      h.pull_clusters();
      result.seconds_push_pull += push_pull_time.seconds();
    }
    ++result.iterations;
    result.residual = sums.area_B > 0 ? sums.area_change / sums.area_B : 0;
    result.history.push_back(result.residual);
    if (B_bound > 0 && sums.max_B > B_bound) {
      result.stopped_by = "diverged";
      result.message = above_bound(h, sums.max_B, B_bound);
      return result;
    }
    const std::string stop = monitor.add(result.residual, sums.area_B);
    if (!stop.empty()) {
      result.stopped_by = stop;
      if (stop == "diverged") result.message = monitor.reason() + "; " + describe_growth(h, B);
      result.converged = stop == "tol";
      return result;
    }
  }
}

}  // namespace hrad
