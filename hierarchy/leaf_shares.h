// Leaf shares: each link's transfer divided over its receiver's leaves by their own form
// factors to its source, and what its source sends weighed over the source's leaves the same
// way, instead of the same irradiance at every leaf and the leaves' area average.
//
// A link r <- s at an inner element r hands every leaf l below r the irradiance F_rs B_s, the
// average of the leaves' own F_ls B_s. The average is right (the link's power is right), the
// leaves are not: a leaf next to s gets too little, a far one too much. In a closed scene the
// leaves' factor sums then spread about 1 (stats.leaf_factor_sums: 0.88 .. 1.19 on a uniform
// furnace 2 x 1 x 0.5 at the f oracle's default), and reflection turns the spread into error
// where every leaf should be alike, growing as rho / (1 - rho) (5.3% at rho = 0.9). On the
// source's side, an inner s sends its leaves' area average, where a leaf next to r sends more
// of its power to r than a far one: the shooting sums spread the same way, and where the
// brighter leaves are the short ones, power is lost (next to a contact, most).
//
// Receiving. The share of leaf l in link i is w_l = A_r f_l / sum_k A_k f_k over r's leaves k,
// with f_l the leaf's unoccluded factor to s (leaf_shares.cpp, leaf_factor: Lambert's point
// factor at the leaf's centroid, or a 2 x 2 Gauss rule of it over a leaf near s). The areas
// weigh the w_l to 1 exactly, so the link carries the same power as before, only divided over
// its receiver as the kernel divides it: each leaf gets F_rs w_l B_s >= 0. What it gets
// besides the average, t_ls = F_rs (w_l - 1) summed over the links of l's ancestors from s
// (one, unless s links to two of them), is a list a leaf, and the gather adds sum_s t_ls B_s
// at l (LeafShares::received).
//
// Sending. Leaf m of an inner source s sends r the share w'_m of s's power by its own factor
// to r (w'_m = A_s f'_m / sum_k A_k f'_k), so s sends B_sent = sum_m (A_m / A_s) w'_m B_m
// instead of its average. The part past the average, u_mr = F (A_m / A_s)(w'_m - 1) summed
// over links, is irradiance at r, and the gather adds sum_m u_mr B_m there (sent_to).
//
// Both, where both ends are inner, give a leaf of r F (w_l B_s + B_sent - B_s), the product
// F w_l B_sent to first order but below zero where w_l is small and s's leaves facing r are
// dark (the geometry fuzzer found such a scene). Since B_sent >= w'_min B_s for any radiosity
// >= 0, a link that takes a part alpha of its sending shares gives every leaf at least
// F B_s (w_min - alpha (1 - w'_min)): such a link takes alpha = min(1, w_min / (1 - w'_min)),
// its receiving shares whole. Every leaf's irradiance is then >= 0 by construction.
//
// Uniform radiosity is exact wherever the leaves' factors are (gathering sums 1 in a closed
// scene; the shooting sums keep part of their spread where a link sends by its leaves only
// in part), and every link's power still adds up: sum_l A_l t_ls = 0 and sum_m u_mr = 0, to
// rounding. Each link keeps its one visible fraction (a shadow inside an element stays the
// oracle's to resolve). Links with a cluster at either end keep the average: their ends are
// apart by --cluster-separation bounding spheres, where the factor varies less over a
// receiver.
//
// The shares are derived from the links, like Links::receiver_begin: the hierarchy derives
// them again after every refinement round that changed the links (Hierarchy::compute_shares,
// a step of its own after the renumbering), and no split carries them.
#pragma once

#include <cstdint>
#include <vector>

#include "hierarchy/element.h"
#include "hierarchy/link.h"

namespace hrad {

// Sparse values a (leaf, node) pair, by leaf and by node (an element at a link's other end).
struct LeafNodeTable {
  // The entries of element e are [leaf_begin[e], leaf_begin[e + 1]) (size elements + 1, empty
  // for every node that is not a leaf): a node and a value each.
  std::vector<uint32_t> leaf_begin;
  std::vector<uint32_t> node;
  std::vector<float> value;
  // The same by node: entry indices of node n are by_node[node_begin[n] .. node_begin[n + 1]),
  // with their leaves in by_node_leaf.
  std::vector<uint32_t> node_begin;
  std::vector<uint32_t> by_node;
  std::vector<uint32_t> by_node_leaf;

  size_t size() const { return value.size(); }
  size_t bytes() const;
};

struct LeafShares {
  // Receiving: leaf l's t_ls a source element s; the gather adds sum_s t_ls B_s at l.
  LeafNodeTable receive;
  // Sending: what source leaf m sends a receiving element r past its ancestors' average, u_mr
  // per unit of B_m; the gather adds sum_m u_mr B_m at r.
  LeafNodeTable send;
  long point_evaluations = 0;  // Lambert point factors the shares took
  double seconds = 0;

  bool empty() const { return receive.size() == 0 && send.size() == 0; }
  size_t bytes() const { return receive.bytes() + send.bytes(); }
  // What a gather adds at leaf l from its ancestors' links, with radiosity X: sum_s t_ls X_s.
  RGB received(uint32_t leaf, const std::vector<RGB>& X) const {
    RGB sum = RGB::Zero();
    for (uint32_t k = receive.leaf_begin[leaf]; k < receive.leaf_begin[leaf + 1]; ++k) {
      sum += static_cast<double>(receive.value[k]) * X[receive.node[k]];
    }
    return sum;
  }
  // What a gather adds at element r from the leaves of its inner sources: sum_m u_mr X_m.
  RGB sent_to(uint32_t r, const std::vector<RGB>& X) const {
    RGB sum = RGB::Zero();
    for (uint32_t j = send.node_begin[r]; j < send.node_begin[r + 1]; ++j) {
      sum += static_cast<double>(send.value[send.by_node[j]]) * X[send.by_node_leaf[j]];
    }
    return sum;
  }
  // Everything a gather adds at element e, with radiosity X: received at a leaf, sent_to at
  // any surface element (both are empty lists elsewhere); zero when the shares are off.
  RGB at(uint32_t e, const std::vector<RGB>& X) const {
    if (empty()) return RGB::Zero();
    return received(e, X) + sent_to(e, X);
  }
};

// The shares of every link between surface elements whose receiver has leaves below it, in
// parallel over receiving patches; the same at any thread count. Links grouped by receiver.
LeafShares leaf_shares(const Elements& elements, const Links& links, const PatchRanges& ranges);

}  // namespace hrad
