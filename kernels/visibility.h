// Visibility between elements, over one Embree 3 scene of all patches.
//
// A pair's visible fraction is the fraction of stratified, jittered point pairs (one point on
// each element) whose segment no patch blocks; each segment is shortened by a small relative
// epsilon at both ends so that it cannot hit the two elements themselves. Rays are seeded
// from the pair's identity (kernels/random.h), so the answer does not depend on threads.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "scene/scene.h"

namespace hrad {

// Visibility rays an element pair or link traces by default (--rays), and the most any option
// lets one pair, patch or link trace (--rays, --dark-rays, --exposure-rays).
constexpr int kVisibilityRays = 16;
constexpr int kMaxRays = 1 << 20;

struct RayHit {
  int patch = -1;   // the patch hit
  double t = 0;     // ray parameter: point = origin + t * dir (the distance if dir is unit)
  Vec3 point = Vec3::Zero();
};

class Visibility {
 public:
  explicit Visibility(const Scene& scene);
  ~Visibility();
  Visibility(const Visibility&) = delete;
  Visibility& operator=(const Visibility&) = delete;

  // Fraction of the n point pairs between a and b that see each other (n rounded to a square
  // for stratification). key names the pair (pair_key). Thread-safe.
  double fraction(const Polygon& a, const Polygon& b, int n, uint64_t key) const;

  // The visible fraction weighted by the point form-factor kernel: the sum over the same n point
  // pairs as fraction() of w_k v_k over the sum of w_k, w_k = cos_a cos_b / (pi r^2 + A / n)
  // (the disc form of Wallace, Elmquist and Haines 1989, A the larger element's area), a ratio
  // estimator of the visibility a form factor needs, int G V / int G. fraction() estimates the
  // area average int V / (A_a A_b) instead, which counts a far pair as much as a near one: in
  // a furnished room the far pairs are the hidden ones, so it underestimates every partially
  // hidden link's transfer and a closed scene loses power. In [0, 1]; fraction() where no pair
  // lies in front of both ends.
  double weighted_fraction(const Polygon& a, const Polygon& b, int n, uint64_t key) const;

  // The visible share of the transfer from a to b by directions, for a near pair (a shared
  // edge, a small gap: hierarchy/hierarchy.h, link_visibility), where the point kernel is far
  // from uniform over the two and weighted_fraction's bounded weights flatten it: at a
  // touching pair the point pairs near the edge carry most of the transfer and little of that
  // weight, so a blocker away from the edge (a lamp in its housing) hides too much of the
  // link. Here, at n stratified points x_k on a (n rounded to a square; uniform in area),
  // cosine-distributed directions are drawn until one meets b, at most kMaxDirectionDraws,
  // so that the point it meets follows the point kernel from x_k; that segment is traced
  // (v_k). With F_k the exact point factor from x_k to b
  // (point_polygon_ff) and p_k = 1 - (1 - F_k)^kMaxDirectionDraws the chance that a draw met
  // b, share is the ratio sum F_k v_k / p_k over sum F_k / p_k, over the points whose draw
  // met b: exactly 1 when nothing blocks. factor is the mean of F_k, an estimate of the
  // unoccluded F_ab; met the number of the points whose draw met b. Below kMinKernelFactor
  // no direction is drawn (met 0): too few would meet b. Thread-safe.
  struct KernelShare {
    double share = 0;
    double factor = 0;
    int points = 0;  // n rounded to a square
    int met = 0;
  };
  static constexpr int kMaxDirectionDraws = 32;
  static constexpr double kMinKernelFactor = 0.05;
  KernelShare kernel_sampled_share(const Polygon& a, const Polygon& b, int n, uint64_t key) const;

  // The visible share of the transfer from the differential area at x (unit normal nx) to
  // polygon s, int_s G V / int_s G: n stratified, jittered points y_k uniform in area on s (n
  // rounded to a square), each segment x..y_k weighted by kernel_weight's cos_x cos_y / (pi r^2
  // + A_s / n), as weighted_fraction weighs a pair. Points of s behind x, or x behind them,
  // weigh nothing; 1 when none weighs anything (x sees no part of s: its factor is 0). For a
  // final gather at points (solvers/final_gather.h). Thread-safe.
  double point_weighted_fraction(const Vec3& x, const Vec3& nx, const Polygon& s, int n,
                                 uint64_t key) const;

  // True if no patch blocks the open segment p..q (shortened by the relative epsilon).
  bool segment_visible(const Vec3& p, const Vec3& q) const;
  // The same between points on surfaces of unit normals n_p and n_q, whose planes the ends
  // leave by a clearance even for a grazing segment (as fraction() does).
  bool segment_visible(const Vec3& p, const Vec3& q, const Vec3& n_p, const Vec3& n_q) const;
  // The same for n segments at once (p[i]..q[i], normals n_p[i], n_q[i]), traced in 16-wide
  // packets: visible[i] 1 or 0, as segment_visible would answer it.
  void segments_visible(const Vec3* p, const Vec3* q, const Vec3* n_p, const Vec3* n_q, int n,
                        uint8_t* visible) const;

  // Nearest hit along a ray (dir need not be unit); nullopt if none. Front and back faces.
  std::optional<RayHit> intersect(const Vec3& origin, const Vec3& dir,
                                  double t_max = 1e30) const;

  // The shortened segments fraction(a, b, n, key) traces, in its order: the same rays without
  // the sampling around them, for benchmarks and tests. A pair too close to shorten is left out.
  std::vector<std::array<Vec3, 2>> segments(const Polygon& a, const Polygon& b, int n,
                                            uint64_t key) const;

  // Rays traced so far, over every thread.
  uint64_t rays() const;
  // For benchmarks: the raw Embree scene handle (RTCScene), whose coordinates are relative to
  // rtc_origin() (the centre of the scene's bounding box, so that single precision resolves
  // the scene's own size wherever it lies).
  void* rtc_scene() const;
  Vec3 rtc_origin() const;

 private:
  // fraction (kernel false: every pair weighs 1) and weighted_fraction (kernel true).
  double visible_share(const Polygon& a, const Polygon& b, int n, uint64_t key,
                       bool kernel) const;

  // Adds n to the calling thread's ray count.
  void count_rays(uint64_t n) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Set flush-to-zero and denormals-are-zero in the calling thread (Embree requires it in every
// tracing thread); cheap, idempotent.
void enable_ftz_daz();

}  // namespace hrad
