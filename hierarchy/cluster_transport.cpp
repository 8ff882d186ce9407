// Transport through the clusters (hierarchy/cluster.h): a receiver's gather over its links with
// the clusters' lobe radiosities (Gatherer), and push and pull through the cluster tree.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "hierarchy/cluster.h"

namespace hrad {

Gatherer::Gatherer(const Elements& el, const Links& links, Clustering mode)
    : el_(el), links_(links), mode_(mode) {
  if (mode_ != Clustering::oriented || el_.num_clusters() == 0) return;
  centroid_.resize(el_.size());
  for (size_t e = 0; e < el_.size(); ++e) centroid_[e] = el_.poly[e].centroid;
}

RGB Gatherer::lobe_B(uint32_t s, const std::array<double, 6>& lw, const NodeRadiosity& B) const {
  const std::array<double, 6>& a = el_.cluster[s].exposed_area;
  double P = 0;
  RGB sum = RGB::Zero();
  for (int k = 0; k < 6; ++k) {
    const double w = a[k] * lw[k];
    P += w;
    sum += w * B.B_lobe[s][k];
  }
  return P > 0 ? RGB(sum / P) : RGB(RGB::Zero());
}

RGB Gatherer::source_B(size_t i, const NodeRadiosity& B) const {
  const uint32_t s = links_.source[i];
  if (!oriented_cluster(s)) return B.B[s];
  const uint32_t r = links_.receiver[i];
  const Vec3 d = centroid_[r] - centroid_[s];
  const double len = d.norm();
  if (!(len > 0)) return B.B[s];
  return lobe_B(s, lobe_weights(d / len), B);
}

double Gatherer::share(size_t i, uint32_t root) const {
  const uint32_t s = links_.source[i];
  const double A = el_.poly[root].area;
  if (mode_ != Clustering::oriented) return A / el_.poly[s].area;
  const uint32_t r = links_.receiver[i];
  const Vec3 d = centroid_[r] - centroid_[s];
  const double len = d.norm();
  if (!(len > 0)) return A / el_.poly[s].area;
  const std::array<double, 6> lw = lobe_weights(d / len);
  const std::array<double, 6> ns = normal_shares(el_.poly[root].normal);
  const std::array<double, 6>& a = el_.cluster[s].exposed_area;
  double P = 0, mine = 0;
  for (int k = 0; k < 6; ++k) {
    P += a[k] * lw[k];
    mine += ns[k] * lw[k];
  }
  return P > 0 ? A * exposure_in(el_, s, root) * mine / P : 0;
}

void Gatherer::add_to_lobes(size_t i, const RGB& x, LobeRGB& H) const {
  const uint32_t r = links_.receiver[i], s = links_.source[i];
  const Vec3 d = centroid_[s] - centroid_[r];
  const double len = d.norm();
  if (!(len > 0)) {
    add_to_every_lobe(i, x, H);
    return;
  }
  const Vec3 w = d / len;
  add_to_lobes(i, x, w, lobe_weights(w), H);
}

void Gatherer::add_to_every_lobe(size_t i, const RGB& x, LobeRGB& H) const {
  // A cluster's link to itself (kept by a budget) comes from no one direction: every lobe
  // gets the same irradiance, so every surface inside gets F x.
  const RGB G = static_cast<double>(links_.F[i]) * x;
  for (RGB& h : H) h += G;
}

void Gatherer::add_to_lobes(size_t i, const RGB& x, const Vec3& w, const std::array<double, 6>& lw,
                            LobeRGB& H) const {
  const uint32_t r = links_.receiver[i];
  const double P = projected_area(el_, Clustering::oriented, r, w);
  if (!(P > 0)) return;
  // F_rs = G P_r / A_r with G the irradiance on a surface facing the source: lobe k of the
  // receiver takes G w_k.
  const RGB G = (static_cast<double>(links_.F[i]) * el_.poly[r].area / P) * x;
  for (int k = 0; k < 6; ++k) {
    if (lw[k] > 0) H[k] += lw[k] * G;
  }
}

void Gatherer::lobes_at(uint32_t r, const NodeRadiosity& B, LobeRGB& H) const {
  for (RGB& h : H) h = RGB::Zero();
  for (uint32_t i = links_.receiver_begin[r], end = links_.receiver_begin[r + 1]; i < end; ++i) {
    // The link's direction once for both ends: the source's lobes towards r are the receiver's
    // towards s with each axis's two lobes swapped (the same doubles as source_B's, negated).
    const uint32_t s = links_.source[i];
    const Vec3 d = centroid_[s] - centroid_[r];
    const double len = d.norm();
    if (!(len > 0)) {
      add_to_every_lobe(i, B.B[s], H);
      continue;
    }
    const Vec3 w = d / len;
    const std::array<double, 6> lw = lobe_weights(w);
    if (!oriented_cluster(s)) {
      add_to_lobes(i, B.B[s], w, lw, H);
      continue;
    }
    const std::array<double, 6> lw_s = {lw[1], lw[0], lw[3], lw[2], lw[5], lw[4]};
    add_to_lobes(i, lobe_B(s, lw_s, B), w, lw, H);
  }
}

RGB Gatherer::at(uint32_t r, const NodeRadiosity& B) const {
  if (oriented_cluster(r)) {
    LobeRGB H;
    lobes_at(r, B, H);
    const std::array<double, 6>& a = el_.cluster[r].axis_area;
    RGB sum = RGB::Zero();
    for (int k = 0; k < 6; ++k) sum += a[k] * H[k];
    return el_.poly[r].area > 0 ? RGB(sum / el_.poly[r].area) : RGB(RGB::Zero());
  }
  RGB H = RGB::Zero();
  for (uint32_t i = links_.receiver_begin[r], end = links_.receiver_begin[r + 1]; i < end; ++i) {
    H += static_cast<double>(links_.F[i]) * source_B(i, B);
  }
  return H;
}

void push_clusters(const Elements& el, Clustering mode, const std::vector<RGB>& X,
                   std::vector<RGB>& X_total, const std::vector<LobeRGB>& X_lobe,
                   std::vector<LobeRGB>& X_lobe_total) {
  const uint32_t n = static_cast<uint32_t>(el.num_clusters());
  // With exposure each cluster's lobes go down level by level (handed_down): no totals.
  const bool lobe_totals = mode == Clustering::oriented && el.cluster_exposure.empty();
  if (lobe_totals) X_lobe_total.resize(n);
  for (uint32_t c = 0; c < n; ++c) {
    const uint32_t p = el.parent[c];
    X_total[c] = p == kNoElement ? X[c] : RGB(X[c] + X_total[p]);
    if (lobe_totals) {
      for (int k = 0; k < 6; ++k) {
        X_lobe_total[c][k] =
            p == kNoElement ? X_lobe[c][k] : RGB(X_lobe[c][k] + X_lobe_total[p][k]);
      }
    }
  }
}

RGB handed_down(const Elements& el, Clustering mode, uint32_t root, const std::vector<RGB>& X_total,
                const std::vector<LobeRGB>& X_lobe, const std::vector<LobeRGB>& X_lobe_total) {
  const uint32_t p = el.parent[root];
  if (p == kNoElement) return RGB::Zero();
  if (mode != Clustering::oriented) return X_total[p];
  const std::array<double, 6> s = normal_shares(el.poly[root].normal);
  RGB sum = RGB::Zero();
  if (el.cluster_exposure.empty()) {
    for (int k = 0; k < 6; ++k) sum += s[k] * X_lobe_total[p][k];
    return sum;
  }
  // Each cluster above hands lobe k to its surfaces by exposure, scaled so that the lobe's
  // power is kept: e a_k / ae_k (ClusterNode::exposed_area).
  for (uint32_t c = p; c != kNoElement; c = el.parent[c]) {
    const ClusterNode& node = el.cluster[c];
    const double e = exposure_in(el, c, root);
    for (int k = 0; k < 6; ++k) {
      if (s[k] > 0 && node.exposed_area[k] > 0) {
        sum += (s[k] * e * node.axis_area[k] / node.exposed_area[k]) * X_lobe[c][k];
      }
    }
  }
  return sum;
}

void pull_clusters(const Elements& el, Clustering mode, std::vector<RGB>& B,
                   std::vector<LobeRGB>& B_lobe) {
  const uint32_t n = static_cast<uint32_t>(el.num_clusters());
  const bool oriented = mode == Clustering::oriented;
  const bool exposure = !el.cluster_exposure.empty();
  // Without exposure a cluster's lobes are its children's; with it, below.
  const bool child_lobes = oriented && !exposure;
  if (oriented) B_lobe.resize(n);
  for (uint32_t c = n; c-- > 0;) {
    const ClusterNode& node = el.cluster[c];
    RGB sum = RGB::Zero();
    LobeRGB lobe;
    for (RGB& x : lobe) x = RGB::Zero();
    for (uint32_t child : node.child) {
      const double A = el.poly[child].area;
      sum += A * B[child];
      if (!child_lobes) continue;
      if (el.is_cluster(child)) {
        const std::array<double, 6>& a = el.cluster[child].axis_area;
        for (int k = 0; k < 6; ++k) lobe[k] += a[k] * B_lobe[child][k];
      } else {
        const std::array<double, 6> s = normal_shares(el.poly[child].normal);
        for (int k = 0; k < 6; ++k) lobe[k] += (A * s[k]) * B[child];
      }
    }
    const double A = el.poly[c].area;
    B[c] = A > 0 ? RGB(sum / A) : RGB(RGB::Zero());
    if (child_lobes) {
      for (int k = 0; k < 6; ++k) {
        const double a = node.axis_area[k];
        B_lobe[c][k] = a > 0 ? RGB(lobe[k] / a) : RGB(RGB::Zero());
      }
    }
  }
  if (!oriented || !exposure) return;
  // With exposure a cluster's lobe radiosity weighs each patch inside by its own exposure
  // there, which differs from level to level: summed over the patches, not the children.
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 16),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t c = range.begin(); c != range.end(); ++c) {
                        LobeRGB lobe;
                        for (RGB& x : lobe) x = RGB::Zero();
                        for_each_exposed_share(
                            el, c, [&](uint32_t root, int k, double w) { lobe[k] += w * B[root]; });
                        for (int k = 0; k < 6; ++k) {
                          const double a = el.cluster[c].exposed_area[k];
                          B_lobe[c][k] = a > 0 ? RGB(lobe[k] / a) : RGB(RGB::Zero());
                        }
                      }
                    });
}

}  // namespace hrad
