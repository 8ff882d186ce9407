// Shooting over links with push-pull, in Southwell order over patches (the progressive
// refinement of Cohen, Chen, Wallace and Greenberg 1988 on the links of Hanrahan, Salzman and
// Aupperle 1991). Each element holds its unshot radiosity U (area average over its leaves);
// a shot sends, over every link whose source lies in the patch, rho_r F_rs U_s to the
// receiver, which pushes it down to its leaves and pulls it up. One iteration is as many shots
// as there are patches; the residual is the unshot power over the power leaving surfaces.
// With clusters, a shot also sends the patch's share over the links of every cluster above it
// (Gatherer::share); what clusters receive is held there and goes down to their patches when
// the sweep ends.
#include <tbb/parallel_for.h>

#include <algorithm>

#include "hierarchy/numerical_guard.h"
#include "hierarchy/push_pull.h"
#include "solvers/hier_diagnose.h"
#include "solvers/hier_iterate.h"
#include "util/timer.h"

namespace hrad {

IterationResult shoot(Hierarchy& h, const IterationParams& params, GatherState& state) {
  const Elements& el = h.elements();
  const Links& links = h.links();
  const PatchRanges& ranges = h.ranges();
  const Scene& scene = h.scene();
  const size_t n = el.size();
  const uint32_t C = static_cast<uint32_t>(el.num_clusters());
  const uint32_t num_patches = static_cast<uint32_t>(ranges.patches());
  const Clustering mode = h.clustering();
  const Gatherer g(el, links, mode);
  std::vector<RGB>& B = h.B;

  IterationResult result;
  Stopwatch setup;
  LinksBySource by_source;
  by_source.build(links, n);
  state.H.assign(n, RGB::Zero());
  state.H_total.assign(n, RGB::Zero());
  state.H_lobe.assign(C, LobeRGB{});
  for (LobeRGB& l : state.H_lobe) l.fill(RGB::Zero());
  state.H_in.assign(num_patches, RGB::Zero());
  std::vector<RGB> dH(n, RGB::Zero()), dH_total(n, RGB::Zero());
  std::vector<LobeRGB> dH_lobe(state.H_lobe), dH_lobe_total;
  result.seconds_solve += setup.seconds();
  {
    Stopwatch push_pull_time;
    push_pull_all(scene, el, ranges, state.H, state.H_total, B);  // B = E
    h.pull_clusters();
    result.seconds_push_pull += push_pull_time.seconds();
  }
  std::vector<RGB> U = B;
  const float* scale = state.scale();
  auto unshot_power = [&](uint32_t p) {
    return U[ranges.root(p)].sum() * el.area(ranges.root(p));
  };
  std::vector<uint8_t> touched(num_patches, 0);
  std::vector<uint32_t> touched_list;
  bool clusters_pending = false;

  // A shot's transfer x over link i: to a surface at once, to a cluster when the sweep ends.
  const auto deliver = [&](size_t i, const RGB& x) {
    const uint32_t r = links.receiver[i];
    if (g.oriented_cluster(r)) {
      g.add_to_lobes(i, x, dH_lobe[r]);
      clusters_pending = true;
    } else {
      dH[r] += static_cast<double>(links.F[i]) * x;
      if (el.is_cluster(r)) {
        clusters_pending = true;
      } else {
        touched[el.patch[r]] = 1;
      }
    }
  };
  // Adds patch p's pushed irradiance dH (its elements' own, plus `in` from the clusters above)
  // to its leaves' radiosity and unshot radiosity, and pulls both up.
  const auto receive = [&](uint32_t p, const RGB& in) {
    const RGB& rho = scene.patches[p].rho;
    push(el, ranges, p, dH, dH_total, in);
    for (uint32_t e = ranges.root(p); e < ranges.end(p); ++e) {
      state.H[e] += dH[e];
      dH[e] = RGB::Zero();
      if (el.is_leaf(e)) {
        const RGB dB = rho * dH_total[e] * (scale != nullptr ? double(scale[e]) : 1.0);
        B[e] += dB;
        check_radiosity(el, e, B[e], "a shot: rho dH at a leaf");
        U[e] += dB;
      }
    }
    pull(el, ranges, p, B);
    pull(el, ranges, p, U);
  };

  ConvergenceMonitor monitor(params.tol, params.max_iterations, params.budget);
  const double B_bound = radiosity_bound(scene);
  for (;;) {
    for (uint32_t step = 0; step < num_patches; ++step) {
      Stopwatch solve;
      uint32_t shooter = 0;
      double best = -1;
      for (uint32_t p = 0; p < num_patches; ++p) {
        const double power = unshot_power(p);
        if (power > best) best = power, shooter = p;
      }
      if (!(best > 0)) break;
      // Serial and in index order: the sums land in one fixed order.
      for (uint32_t s = ranges.root(shooter); s < ranges.end(shooter); ++s) {
        if ((U[s] == 0).all()) continue;
        for (uint32_t j = by_source.begin[s]; j < by_source.begin[s + 1]; ++j) {
          deliver(by_source.order[j], U[s]);
        }
      }
      // The leaves' shares (hierarchy/leaf_shares.h): receiving leaves of links from this
      // patch's elements take theirs of each element's unshot radiosity; this patch's leaves
      // send what they hold past their ancestors' average to the receiving elements.
      const LeafShares& shares = h.shares();
      if (!shares.empty()) {
        const LeafNodeTable& in = shares.receive;
        const LeafNodeTable& out = shares.send;
        for (uint32_t s = ranges.root(shooter); s < ranges.end(shooter); ++s) {
          if ((U[s] == 0).all()) continue;
          for (uint32_t j = in.node_begin[s]; j < in.node_begin[s + 1]; ++j) {
            const uint32_t leaf = in.by_node_leaf[j];
            dH[leaf] += static_cast<double>(in.value[in.by_node[j]]) * U[s];
            touched[el.patch[leaf]] = 1;
          }
          for (uint32_t k = out.leaf_begin[s]; k < out.leaf_begin[s + 1]; ++k) {
            dH[out.node[k]] += static_cast<double>(out.value[k]) * U[s];
            touched[el.patch[out.node[k]]] = 1;
          }
        }
      }
      // The clusters holding the patch send its share of what they carry.
      const uint32_t root = ranges.root(shooter);
      for (uint32_t c = el.parent[root]; c != kNoElement; c = el.parent[c]) {
        for (uint32_t j = by_source.begin[c]; j < by_source.begin[c + 1]; ++j) {
          const uint32_t i = by_source.order[j];
          deliver(i, g.share(i, root) * U[root]);
        }
      }
      for (uint32_t s = ranges.root(shooter); s < ranges.end(shooter); ++s) U[s] = RGB::Zero();
      touched_list.clear();
      for (uint32_t p = 0; p < num_patches; ++p) {
        if (touched[p]) touched_list.push_back(p), touched[p] = 0;
      }
      result.seconds_solve += solve.seconds();

      Stopwatch push_pull_time;
      tbb::parallel_for(size_t(0), touched_list.size(),
                        [&](size_t t) { receive(touched_list[t], RGB::Zero()); });
      result.seconds_push_pull += push_pull_time.seconds();
    }
    if (clusters_pending) {
      // What reached clusters this sweep goes down to every patch below them.
      Stopwatch push_pull_time;
      std::vector<RGB> in(num_patches);
      push_clusters(el, mode, dH, dH_total, dH_lobe, dH_lobe_total);
      for (uint32_t p = 0; p < num_patches; ++p) {
        in[p] = handed_down(el, mode, ranges.root(p), dH_total, dH_lobe, dH_lobe_total);
      }
      tbb::parallel_for(uint32_t(0), num_patches, [&](uint32_t p) {
        if ((in[p] != 0).any()) receive(p, in[p]);
      });
      for (uint32_t c = 0; c < C; ++c) {
        state.H[c] += dH[c];
        dH[c] = RGB::Zero();
        if (mode == Clustering::oriented) {
          for (int k = 0; k < 6; ++k) state.H_lobe[c][k] += dH_lobe[c][k];
          dH_lobe[c].fill(RGB::Zero());
        }
      }
      clusters_pending = false;
      result.seconds_push_pull += push_pull_time.seconds();
    }
    double unshot = 0, leaving = 0;
    for (uint32_t p = 0; p < num_patches; ++p) {
      unshot += unshot_power(p);
      leaving += B[ranges.root(p)].abs().sum() * el.area(ranges.root(p));
    }
    ++result.iterations;
    double max_B = 0;
    for (uint32_t e = 0; e < n; ++e) {
      if (el.is_leaf(e)) max_B = std::max(max_B, B[e].maxCoeff());
    }
    if (B_bound > 0 && max_B > B_bound) {
      result.stopped_by = "diverged";
      result.message = above_bound(h, max_B, B_bound);
      break;
    }
    result.residual = leaving > 0 ? unshot / leaving : 0;
    result.history.push_back(result.residual);
    const std::string stop = monitor.add(result.residual, leaving);
    if (!stop.empty()) {
      result.stopped_by = stop;
      if (stop == "diverged") result.message = monitor.reason() + "; " + describe_growth(h, B);
      result.converged = stop == "tol";
      break;
    }
  }
  Stopwatch push_pull_time;
  h.pull_clusters();
  if (C > 0) hand_down_clusters(h, state);
  for (uint32_t p = 0; p < num_patches; ++p) {
    push(el, ranges, p, state.H, state.H_total, C > 0 ? state.H_in[p] : RGB(RGB::Zero()));
  }
  if (scale != nullptr) {
    for (uint32_t e = C; e < n; ++e) {
      if (el.is_leaf(e)) state.H_total[e] *= static_cast<double>(scale[e]);
    }
  }
  result.seconds_push_pull += push_pull_time.seconds();
  return result;
}

}  // namespace hrad
