#include "hierarchy/leaf_shares.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

#include "kernels/form_factor.h"
#include "util/timer.h"

namespace hrad {

namespace {

// A leaf's unoccluded factor to a link's other end: Lambert's point factor at the leaf's
// centroid where their centroids are more than kRuleSizes times the sum of their sizes apart,
// else a 2 x 2 Gauss rule of it over the leaf (the kernel varies across a leaf near the other
// end, with a logarithm's singularity at a shared edge). Measured on the uneven furnace
// 2 x 1 x 0.5 at rho 0.5 (leaves' factor sums' spread about 1 / time of the shares / of the
// solve, f oracle): 7.9e-4 / 0.13 s / 0.81 s at 1; 2.5e-4 / 0.21 s at 2; 2.3e-5 / 0.9 s /
// 1.0 s with the rule everywhere. The B error it leaves is under 2e-5 at rho 0.9,
// which does not pay for more. The point-to-disc factor beyond four of the other end's sizes
// saved nothing and left 6e-4. Counts Lambert's factors in n.
constexpr double kRuleSizes = 1;
double leaf_factor(const Polygon& leaf, const Polygon& other, long& n) {
  if ((leaf.centroid - other.centroid).norm() > kRuleSizes * (leaf.size + other.size)) {
    ++n;
    return point_polygon_ff(leaf.centroid, leaf.normal, other);
  }
  n += 4;
  return average_point_ff(leaf, other, 2);
}

struct Entry {
  uint32_t leaf, node;
  double t;
};

// Sums of terms a (leaf, node) pair, each added in the order its terms come (the links'
// order), so the sums do not depend on the thread count. Most pairs have one term (a source
// linked to one ancestor of a leaf).
class Sums {
 public:
  void add(uint32_t leaf, uint32_t node, double t) { raw_.push_back({leaf, node, t}); }
  // The pairs in (leaf, node) order.
  std::vector<Entry> entries() {
    std::stable_sort(raw_.begin(), raw_.end(), [](const Entry& a, const Entry& b) {
      return a.leaf != b.leaf ? a.leaf < b.leaf : a.node < b.node;
    });
    std::vector<Entry> out;
    for (const Entry& e : raw_) {
      if (!out.empty() && out.back().leaf == e.leaf && out.back().node == e.node) {
        out.back().t += e.t;
      } else {
        out.push_back(e);
      }
    }
    return out;
  }

 private:
  std::vector<Entry> raw_;
};

void leaves_below(const Elements& el, uint32_t e, std::vector<uint32_t>& out) {
  if (el.is_leaf(e)) {
    out.push_back(e);
    return;
  }
  for (uint32_t k = 0; k < 4; ++k) leaves_below(el, el.first_child[e] + k, out);
}

// An element's leaves' unoccluded factors to `other` and their area-weighted sum.
double leaf_factors(const Elements& el, const std::vector<uint32_t>& leaves, const Polygon& other,
                    std::vector<double>& f, long& evaluations) {
  f.resize(leaves.size());
  double weighted = 0;
  for (size_t k = 0; k < leaves.size(); ++k) {
    f[k] = leaf_factor(el.poly[leaves[k]], other, evaluations);
    weighted += el.area(leaves[k]) * f[k];
  }
  return weighted;
}

// The entries of the links into one receiving patch: receiving, (leaf l of r, source s), the
// term F (w_l - 1); sending, (leaf m of s, r), the term alpha F (A_m / A_s)(w'_m - 1). A link
// whose ends are both inner takes alpha = min(1, w_min / (1 - w'_min)) of its sending shares:
// a leaf of r then gets F (w_l B_s + alpha (B_sent - B_s)) >= F B_s (w_min - alpha (1 -
// w'_min)) >= 0 whatever the radiosity (B_sent, a weighted average of s's leaves, is at least
// w'_min B_s). Each list in (leaf, node) order.
void patch_shares(const Elements& el, const Links& links, uint32_t begin, uint32_t end,
                  long& evaluations, std::vector<Entry>& receive, std::vector<Entry>& send) {
  Sums in, out;
  std::vector<uint32_t> r_leaves, s_leaves;
  std::vector<double> f, g;
  for (uint32_t r = begin; r < end; ++r) {
    const uint32_t first = links.receiver_begin[r], last = links.receiver_begin[r + 1];
    if (first == last) continue;
    const bool r_inner = !el.is_leaf(r);
    r_leaves.clear();
    if (r_inner) leaves_below(el, r, r_leaves);
    for (uint32_t i = first; i < last; ++i) {
      const uint32_t s = links.source[i];
      if (el.is_cluster(s) || links.F[i] <= 0) continue;
      const bool s_inner = !el.is_leaf(s);
      if (!r_inner && !s_inner) continue;
      const double F = links.F[i];
      double w_min = 0, r_scale = 0, s_scale = 0;
      if (r_inner) {
        const double weighted = leaf_factors(el, r_leaves, el.poly[s], f, evaluations);
        if (weighted > 0) {
          r_scale = el.area(r) / weighted;
          w_min = *std::min_element(f.begin(), f.end()) * r_scale;
        }
      }
      double alpha = 0;  // the part of the sending shares the link takes
      if (s_inner) {
        s_leaves.clear();
        leaves_below(el, s, s_leaves);
        const double weighted = leaf_factors(el, s_leaves, el.poly[r], g, evaluations);
        if (weighted > 0) {
          s_scale = el.area(s) / weighted;
          const double w_send_min = *std::min_element(g.begin(), g.end()) * s_scale;
          alpha = !r_inner || r_scale == 0 || w_send_min >= 1
                      ? 1
                      : std::min(1.0, w_min / (1 - w_send_min));
        }
      }
      if (r_scale > 0) {
        for (size_t k = 0; k < r_leaves.size(); ++k) {
          in.add(r_leaves[k], s, F * (f[k] * r_scale - 1));
        }
      }
      if (alpha > 0) {
        for (size_t k = 0; k < s_leaves.size(); ++k) {
          out.add(s_leaves[k], r,
                  alpha * F * el.area(s_leaves[k]) / el.area(s) * (g[k] * s_scale - 1));
        }
      }
    }
  }
  receive = in.entries();
  send = out.entries();
}

// A table from entries in any order; by leaf they keep that order (a stable counting sort).
LeafNodeTable make_table(const std::vector<std::vector<Entry>>& parts, size_t num_elements) {
  LeafNodeTable t;
  t.leaf_begin.assign(num_elements + 1, 0);
  for (const std::vector<Entry>& part : parts) {
    for (const Entry& e : part) ++t.leaf_begin[e.leaf + 1];
  }
  std::partial_sum(t.leaf_begin.begin(), t.leaf_begin.end(), t.leaf_begin.begin());
  t.node.resize(t.leaf_begin.back());
  t.value.resize(t.leaf_begin.back());
  std::vector<uint32_t> next(t.leaf_begin.begin(), t.leaf_begin.end() - 1);
  for (const std::vector<Entry>& part : parts) {
    for (const Entry& e : part) {
      const uint32_t k = next[e.leaf]++;
      t.node[k] = e.node;
      t.value[k] = static_cast<float>(e.t);
    }
  }
  t.node_begin.assign(num_elements + 1, 0);
  for (uint32_t n : t.node) ++t.node_begin[n + 1];
  std::partial_sum(t.node_begin.begin(), t.node_begin.end(), t.node_begin.begin());
  t.by_node.resize(t.size());
  t.by_node_leaf.resize(t.size());
  next.assign(t.node_begin.begin(), t.node_begin.end() - 1);
  for (uint32_t leaf = 0; leaf < num_elements; ++leaf) {
    for (uint32_t k = t.leaf_begin[leaf]; k < t.leaf_begin[leaf + 1]; ++k) {
      const uint32_t slot = next[t.node[k]]++;
      t.by_node[slot] = k;
      t.by_node_leaf[slot] = leaf;
    }
  }
  return t;
}

}  // namespace

size_t LeafNodeTable::bytes() const {
  return (leaf_begin.size() + node.size() + node_begin.size() + by_node.size() +
          by_node_leaf.size()) *
             sizeof(uint32_t) +
         value.size() * sizeof(float);
}

LeafShares leaf_shares(const Elements& el, const Links& links, const PatchRanges& ranges) {
  Stopwatch watch;
  const size_t num_patches = ranges.patches();
  std::vector<std::vector<Entry>> receive(num_patches), send(num_patches);
  std::vector<long> evaluations(num_patches, 0);
  tbb::parallel_for(size_t(0), num_patches, [&](size_t p) {
    const uint32_t q = static_cast<uint32_t>(p);
    long n = 0;
    patch_shares(el, links, ranges.root(q), ranges.end(q), n, receive[p], send[p]);
    evaluations[p] = n;
  });
  LeafShares s;
  s.receive = make_table(receive, el.size());
  s.send = make_table(send, el.size());
  s.point_evaluations = std::accumulate(evaluations.begin(), evaluations.end(), 0L);
  s.seconds = watch.seconds();
  return s;
}

}  // namespace hrad
