#include "reference/monte_carlo.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "kernels/random.h"
#include "kernels/sampling.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {
namespace {

// Emitting patches chosen in proportion to their power (E summed over channels, times area).
struct EmitterTable {
  std::vector<int> patch;
  std::vector<double> cdf;       // cumulative probability, last = 1
  std::vector<double> pdf_area;  // per scene patch: P(choose it) / area; 0 if not emitting

  explicit EmitterTable(const Scene& scene) : pdf_area(scene.patches.size(), 0.0) {
    double total = 0;
    for (size_t i = 0; i < scene.patches.size(); ++i) {
      const Patch& p = scene.patches[i];
      const double power = p.E.sum() * p.poly.area;
      if (power > 0) {
        patch.push_back(static_cast<int>(i));
        total += power;
        cdf.push_back(total);
      }
    }
    HRAD_CHECK(!patch.empty());
    for (size_t k = 0; k < patch.size(); ++k) {
      const Patch& p = scene.patches[static_cast<size_t>(patch[k])];
      pdf_area[static_cast<size_t>(patch[k])] = p.E.sum() * p.poly.area / total / p.poly.area;
      cdf[k] /= total;
    }
    cdf.back() = 1.0;
  }

  int choose(double u) const {
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
    return patch[static_cast<size_t>(
        std::min<std::ptrdiff_t>(it - cdf.begin(), std::ptrdiff_t(patch.size()) - 1))];
  }
};

class PathTracer {
 public:
  PathTracer(const Scene& scene, const Visibility& visibility, const MonteCarloOptions& o)
      : scene_(scene), visibility_(visibility), lights_(scene), o_(o),
        offset_(ray_offset(scene)), other_side_(other_sides(scene)) {}

  // One estimate of H at x on patch `patch` (x on its front).
  RGB irradiance(const Vec3& x0, int patch0, Rng& rng, uint64_t& escaped) const {
    Vec3 x = x0;
    int cur = patch0;
    RGB T = RGB::Ones();  // product of the reflectances of the vertices after x0
    RGB H = RGB::Zero();
    for (int depth = 0; depth < o_.max_depth; ++depth) {
      const Vec3& n = scene_.patches[static_cast<size_t>(cur)].poly.normal;
      H += T * next_event(x, n, rng);

      // Cosine-weighted bounce (Malley's method): pdf cos(theta) / pi, so the estimate of the
      // integral of L_in cos is pi L_in.
      const double u1 = rng.uniform(), u2 = rng.uniform();
      const Vec3 dir = cosine_direction(n, u1, u2);
      const double cos_x = std::sqrt(std::max(0.0, 1 - u1));  // as cosine_direction draws it
      const auto hit = first_hit_leaving(visibility_, x, n, dir, cur, offset_);
      if (!hit) {
        ++escaped;
        break;
      }
      int hit_patch = hit->patch;
      double cos_z = -scene_.patches[static_cast<size_t>(hit_patch)].poly.normal.dot(dir);
      if (cos_z <= 0) {
        // A two-sided surface is two coincident patches back to back, and the ray reports
        // either: past the back of one, its twin facing the ray is what the path meets.
        const int twin = twin_patch(hit_patch, hit->point);
        if (twin >= 0) {
          hit_patch = twin;
          cos_z = -scene_.patches[static_cast<size_t>(twin)].poly.normal.dot(dir);
        }
      }
      if (cos_z <= 0) break;  // the back of a patch sends nothing
      const Patch& z = scene_.patches[static_cast<size_t>(hit_patch)];
      if (z.E.maxCoeff() > 0) {
        const double distance = (hit->point - x).norm();
        const double p_bounce = cos_x / kPi;
        const double p_light =
            lights_.pdf_area[static_cast<size_t>(hit_patch)] * distance * distance / cos_z;
        H += T * (p_bounce / (p_bounce + p_light)) * z.E;
      }
      T *= z.rho;
      if (T.maxCoeff() <= 0) break;
      if (depth + 1 >= o_.roulette_depth) {
        const double q = std::min(0.95, T.maxCoeff());
        if (rng.uniform() >= q) break;
        T /= q;
      }
      x = hit->point;
      cur = hit_patch;
    }
    return H;
  }

 private:
  // The patch of the other side of patch p's face (Face::input_face, Face::side) that holds x,
  // or -1 for a one-sided face.
  int twin_patch(int p, const Vec3& x) const {
    const int f = scene_.patches[static_cast<size_t>(p)].face;
    if (f < 0) return -1;
    const int g = other_side_[static_cast<size_t>(f)];
    if (g < 0) return -1;
    const Face& other = scene_.faces[static_cast<size_t>(g)];
    int best = -1;
    double best_outside = 1e300;
    for (int q = other.first_patch; q < other.first_patch + other.num_patches; ++q) {
      // How far x is outside q's convex polygon (0 inside): the largest edge violation.
      const Polygon& poly = scene_.patches[static_cast<size_t>(q)].poly;
      double outside = 0;
      for (int i = 0; i < poly.n; ++i) {
        const Vec3& a = poly.v[i];
        const Vec3& b = poly.v[(i + 1) % poly.n];
        const Vec3 inward = poly.normal.cross(b - a).normalized();
        outside = std::max(outside, -inward.dot(x - a));
      }
      if (outside < best_outside) best_outside = outside, best = q;
    }
    return best;
  }

  // Direct irradiance from one area sample of the emitters, MIS-weighted against the bounce.
  RGB next_event(const Vec3& x, const Vec3& n, Rng& rng) const {
    const int k = lights_.choose(rng.uniform());
    const Patch& light = scene_.patches[static_cast<size_t>(k)];
    const double u1 = rng.uniform(), u2 = rng.uniform();
    const Vec3 y = sample_polygon(light.poly, u1, u2);
    const Vec3 d = y - x;
    const double r2 = d.squaredNorm();
    if (!(r2 > 0)) return RGB::Zero();
    const double r = std::sqrt(r2);
    const Vec3 w = d / r;
    const double cos_x = n.dot(w), cos_y = -light.poly.normal.dot(w);
    if (cos_x <= 0 || cos_y <= 0) return RGB::Zero();
    if (!visibility_.segment_visible(x, y)) return RGB::Zero();
    const double p_area = lights_.pdf_area[static_cast<size_t>(k)];
    const double p_light = p_area * r2 / cos_y;
    const double p_bounce = cos_x / kPi;
    const double mis = p_light / (p_light + p_bounce);
    // L_e = E / pi; H = integral of L_e cos_x cos_y / r^2 dA.
    return (mis * cos_x * cos_y / (r2 * p_area * kPi)) * light.E;
  }

  const Scene& scene_;
  const Visibility& visibility_;
  EmitterTable lights_;
  MonteCarloOptions o_;
  double offset_ = 0;
  std::vector<int> other_side_;  // per face (other_sides)
};

// Welford's running mean and variance: stable for the many samples of a bright point.
struct Running {
  double mean = 0, m2 = 0;
  void add(double x, int count) {
    const double delta = x - mean;
    mean += delta / count;
    m2 += delta * (x - mean);
  }
  double standard_error(int count) const {
    return count > 1 ? std::sqrt(m2 / (count - 1) / count) : 0.0;
  }
};

}  // namespace

MonteCarloResult monte_carlo_radiosity(const Scene& scene, const Visibility& visibility,
                                       const EvaluationPoints& points, const MonteCarloOptions& o) {
  HRAD_CHECK_GE(o.samples, 1);
  HRAD_CHECK(scene.has_emitter());
  Stopwatch clock;
  const PathTracer tracer(scene, visibility, o);
  const size_t P = points.size();
  MonteCarloResult result;
  result.B.assign(P, RGB::Zero());
  result.standard_error.assign(P, RGB::Zero());
  result.standard_error_luminance.assign(P, 0.0);

  // A point's identity: its patch and its index among that patch's points.
  std::vector<uint64_t> key(P);
  {
    std::vector<uint64_t> seen(scene.patches.size(), 0);
    const uint64_t base = hash_combine(mix64(o.seed), 0x6d6f6e7465ull);  // "monte"
    for (size_t i = 0; i < P; ++i) {
      const auto p = static_cast<size_t>(points.patch[i]);
      key[i] = hash_combine(hash_combine(base, p), seen[p]++);
    }
  }

  const uint64_t rays_before = visibility.rays();
  std::atomic<uint64_t> escaped{0}, traced{0};
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, P, 1), [&](const tbb::blocked_range<size_t>& range) {
        uint64_t escaped_here = 0;
        for (size_t i = range.begin(); i != range.end(); ++i) {
          const int patch = points.patch[i];
          const Patch& p = scene.patches[static_cast<size_t>(patch)];
          Running channel[3], lum;
          if (p.rho.maxCoeff() > 0) {
            for (int s = 0; s < o.samples; ++s) {
              Rng rng(hash_combine(key[i], static_cast<uint64_t>(s)));
              const RGB B =
                  p.E + p.rho * tracer.irradiance(points.position[i], patch, rng, escaped_here);
              for (int c = 0; c < 3; ++c) channel[c].add(B[c], s + 1);
              lum.add(luminance(B), s + 1);
            }
            for (int c = 0; c < 3; ++c) {
              result.B[i][c] = channel[c].mean;
              result.standard_error[i][c] = channel[c].standard_error(o.samples);
            }
            result.standard_error_luminance[i] = lum.standard_error(o.samples);
            traced.fetch_add(static_cast<uint64_t>(o.samples), std::memory_order_relaxed);
          } else {
            result.B[i] = p.E;  // a black patch sends only its emission: exact, no noise
          }
        }
        escaped.fetch_add(escaped_here, std::memory_order_relaxed);
      });
  result.rays = visibility.rays() - rays_before;
  result.samples = traced.load();
  result.escaped = escaped.load();
  result.seconds = clock.seconds();
  return result;
}

}  // namespace hrad
