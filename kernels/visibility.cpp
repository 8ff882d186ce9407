// Visibility between elements by ray casting over Embree 3.
//
// Hanrahan, Salzman and Aupperle 1991 ("A rapid hierarchical radiosity algorithm"): the
// visible fraction of a link is estimated from rays between jittered points of the two
// elements. Points are stratified on each element and the strata are paired by a random
// permutation, a Latin hypercube design over the two elements (McKay, Beckman and Conover
// 1979), whose variance never exceeds sigma^2 / (N - 1) (Owen 1997). Rays are traced by
// Embree (Wald et al. 2014) with the watertight triangle test of Woop, Benthin and Wald 2013.
#include "kernels/visibility.h"

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>

#if defined(__SSE__) || defined(_M_X64)
#include <pmmintrin.h>
#include <xmmintrin.h>
#define HRAD_HAVE_SSE_CSR 1
#endif

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/form_factor.h"
#include "kernels/random.h"
#include "kernels/sampling.h"
#include "util/check.h"

namespace hrad {

namespace {

// Each segment loses at least this fraction of its length at both ends, so that it cannot hit
// the two elements themselves, nor their neighbours across a shared edge, whose planes it
// crosses just outside the shortened segment.
constexpr double kRelativeEpsilon = 1e-4;

// Embree works in single precision: a point is known to about one float ulp (2^-23 relative)
// of the largest coordinate, u. An end must also end up this many u off its own element's
// plane, or a segment arriving at a grazing angle finds its crossing of that plane (a ray
// parameter known only to about u / |n . d|) inside the shortened segment.
// The ends themselves are computed in double precision from the scene's coordinates, so they
// are off their planes by a few double ulps of those (a box 5e-5 high at 1e7 from the origin,
// a finding of the geometry fuzzer: 1.9e-9 each, more than the float clearance about the
// scene's centre); the clearance is kEndClearance times the larger of the two resolutions.
constexpr double kFloatResolution = 0x1.0p-23;
constexpr double kDoubleResolution = 0x1.0p-52;
constexpr double kEndClearance = 32;

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error";
}

// FTZ/DAZ once per thread; Embree's kernels assume it, and re-writing MXCSR on every call
// would cost more than a short occlusion query.
void ensure_ftz_daz() {
  thread_local bool done = false;
  if (!done) {
    enable_ftz_daz();
    done = true;
  }
}

// Uniform in (0, 1) from one 32-bit draw: finer than any stratum needs, half the cost of a
// 53-bit uniform in the hot loop, and never exactly on an element's edge, where the point
// would also lie on the neighbour's plane.
inline double jitter(Rng& rng) { return (static_cast<double>(rng.next()) + 0.5) * 0x1.0p-32; }

// n samples rounded to N = m x m strata of the unit square (m at least 1), one jittered point
// in each.
struct Strata {
  explicit Strata(int n)
      : m(std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(n)))))),
        N(m * m),
        inv_m(1.0 / m) {
    HRAD_CHECK_GT(n, 0);
  }
  // The two coordinates of stratum k's point, one draw each: callers name them in the order
  // they draw them (as function arguments the order would be the compiler's).
  double s(int k, Rng& rng) const { return ((k % m) + jitter(rng)) * inv_m; }
  double t(int k, Rng& rng) const { return ((k / m) + jitter(rng)) * inv_m; }
  int m, N;
  double inv_m;
};

// The weight of a point pair in weighted_fraction: the form factor of a disc of area disc at q
// seen from p, cos_p cos_q disc / (pi r^2 + disc) (Wallace, Elmquist and Haines 1989), without
// the constant disc: the point kernel cos_p cos_q / (pi r^2) far away, bounded where the pair
// nearly touches (a shared edge, where the kernel itself is not integrable by samples).
inline double kernel_weight(const Vec3& p, const Vec3& n_p, const Vec3& q, const Vec3& n_q,
                            double disc) {
  // cos_p cos_q = (n_p . d)(-n_q . d) / r^2: no square root, one division.
  const Vec3 d = q - p;
  const double r2 = d.squaredNorm();
  if (!(r2 > 0)) return 0;
  const double dp = n_p.dot(d), dq = -n_q.dot(d);
  if (!(dp > 0 && dq > 0)) return 0;
  return dp * dq / (r2 * (kPi * r2 + disc));
}

inline void set_ray(RTCRay& ray, const Vec3& org, const Vec3& dir, float tnear, float tfar) {
  ray.org_x = static_cast<float>(org.x());
  ray.org_y = static_cast<float>(org.y());
  ray.org_z = static_cast<float>(org.z());
  ray.tnear = tnear;
  ray.dir_x = static_cast<float>(dir.x());
  ray.dir_y = static_cast<float>(dir.y());
  ray.dir_z = static_cast<float>(dir.z());
  ray.time = 0.0f;
  ray.tfar = tfar;
  ray.mask = 0xffffffffu;
  ray.id = 0;
  ray.flags = 0;
}

}  // namespace

void enable_ftz_daz() {
#ifdef HRAD_HAVE_SSE_CSR
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
}

struct Visibility::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Embree's single precision resolves 2^-23 of the largest coordinate it is given: a scene
  // 1e5 from the origin would be known to a centimetre, and segments between elements closer
  // than the clearance that follows (below) could not be traced at all. So Embree gets
  // coordinates relative to the centre of the scene's bounding box, and its resolution is
  // that of the scene's own size wherever the scene lies.
  Vec3 center = Vec3::Zero();
  double extent = 0;  // largest coordinate magnitude of the patches about center

  // Each thread's count of rays on a cache line of its own: one shared atomic, next to impl_
  // on one line, took a sixth of visible_share's time on two threads.
  struct alignas(64) RayCount {
    uint64_t n = 0;
  };
  tbb::enumerable_thread_specific<RayCount> rays;

  std::mutex error_mutex;
  std::string first_error;  // from the error callback, which may run on Embree's threads

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  static void on_error(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->error_mutex);
    if (self->first_error.empty()) {
      self->first_error = std::string(error_name(code)) + (message ? std::string(": ") + message : "");
    }
  }

  // Throws if Embree reported anything since the device was made (callback or error code).
  void throw_if_failed(const char* during) {
    const RTCError code = rtcGetDeviceError(device);
    std::lock_guard<std::mutex> lock(error_mutex);
    if (code == RTC_ERROR_NONE && first_error.empty()) return;
    const std::string what = first_error.empty() ? error_name(code) : first_error;
    throw std::runtime_error(std::string("Embree failed while ") + during + ": " + what);
  }

  // The segment p..q shortened at both ends (p', q'), p on a plane of normal n_p and q on one
  // of normal n_q (zero if unknown); false if it is too short or too grazing to shorten, when
  // the ends are within float resolution of each other's planes and nothing between them can
  // be told from them.
  bool shorten(const Vec3& p, const Vec3& q, const Vec3& n_p, const Vec3& n_q, Vec3& p_short,
               Vec3& q_short) const {
    const Vec3 d = q - p;
    const double clearance =
        kEndClearance *
        std::max(kFloatResolution * std::max(extent, std::max((p - center).cwiseAbs().maxCoeff(),
                                                              (q - center).cwiseAbs().maxCoeff())),
                 kDoubleResolution * std::max(p.cwiseAbs().maxCoeff(), q.cwiseAbs().maxCoeff()));
    // How fast the segment leaves each end's plane, per unit of ray parameter; the division
    // only where the relative epsilon would leave an end too close to its plane.
    const double length = (n_p.isZero() || n_q.isZero()) ? d.norm() : 0;
    const double rate_p = n_p.isZero() ? length : std::abs(n_p.dot(d));
    const double rate_q = n_q.isZero() ? length : std::abs(n_q.dot(d));
    const double e_p = kRelativeEpsilon * rate_p >= clearance ? kRelativeEpsilon : clearance / rate_p;
    const double e_q = kRelativeEpsilon * rate_q >= clearance ? kRelativeEpsilon : clearance / rate_q;
    if (!(e_p + e_q < 0.5)) return false;  // also catches 0 / 0 and x / 0
    p_short = p + e_p * d;
    q_short = q - e_q * d;
    return true;
  }

  bool occluded(RTCIntersectContext& context, const Vec3& p_short, const Vec3& q_short) const {
    alignas(16) RTCRay ray;
    set_ray(ray, p_short - center, q_short - p_short, 0.0f, 1.0f);
    rtcOccluded1(scene, &context, &ray);
    return ray.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
  }

  // Calls f(p', q', w) for every shortened segment of the stratified pairs of a and b, in a
  // fixed order drawn from the pair's key, w the pair's weight (kernel_weight with kKernel,
  // else 1); returns the number of pairs (m * m) and adds the weights of the pairs too short
  // to trace (counted as seen) to *untraced_weight if given.
  template <bool kKernel, class F>
  int for_each_segment(const Polygon& a, const Polygon& b, int n, uint64_t key, F&& f,
                       double* untraced_weight = nullptr) const {
    const Strata strata(n);
    const int N = strata.N;
    Rng rng(key);
    // The stratum on b paired with stratum k on a: a Fisher-Yates shuffle, bounded draws by
    // Lemire's multiply-shift (its bias, below 2^-32 * N, is far under the sampling noise).
    thread_local std::vector<uint32_t> partner;
    partner.resize(static_cast<size_t>(N));
    for (int k = 0; k < N; ++k) partner[static_cast<size_t>(k)] = static_cast<uint32_t>(k);
    for (int k = N - 1; k > 0; --k) {
      const auto j = static_cast<size_t>((static_cast<uint64_t>(rng.next()) *
                                          static_cast<uint64_t>(k + 1)) >> 32);
      std::swap(partner[static_cast<size_t>(k)], partner[j]);
    }
    const double disc = std::max(a.area, b.area) / N;
    for (int k = 0; k < N; ++k) {
      const int kb = static_cast<int>(partner[static_cast<size_t>(k)]);
      const double sa = strata.s(k, rng), ta = strata.t(k, rng);
      const double sb = strata.s(kb, rng), tb = strata.t(kb, rng);
      const Vec3 p = a.point(sa, ta), q = b.point(sb, tb);
      const double w = kKernel ? kernel_weight(p, a.normal, q, b.normal, disc) : 1.0;
      Vec3 p_short, q_short;
      if (shorten(p, q, a.normal, b.normal, p_short, q_short)) {
        f(p_short, q_short, w);
      } else if (untraced_weight != nullptr) {
        *untraced_weight += w;
      }
    }
    return N;
  }
};

Visibility::Visibility(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  ensure_ftz_daz();
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) {
    // Embree 3 has no message for a device that failed to exist, only the code.
    throw std::runtime_error(std::string("Embree: rtcNewDevice failed: ") +
                             error_name(rtcGetDeviceError(nullptr)));
  }
  rtcSetDeviceErrorFunction(impl_->device, &Impl::on_error, impl_.get());

  impl_->scene = rtcNewScene(impl_->device);
  // Robust traversal: rays through the shared edges of neighbouring patches must not leak.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  Eigen::AlignedBox3d box;
  for (const Patch& patch : scene.patches) {
    for (int c = 0; c < patch.poly.n; ++c) box.extend(patch.poly.v[static_cast<size_t>(c)]);
  }
  const Vec3 center = box.isEmpty() ? Vec3::Zero() : Vec3(box.center());
  impl_->center = center;
  double extent = 0;
  const size_t num_patches = scene.patches.size();
  HRAD_CHECK_LE(num_patches, static_cast<size_t>(std::numeric_limits<uint32_t>::max() / 4));
  if (num_patches > 0) {
    // One quad mesh, one primitive per patch (primID = patch index); a triangle is the quad
    // (v0, v1, v2, v2), whose second half (v2, v3, v1) Embree sees as degenerate and skips.
    RTCGeometry mesh = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_QUAD);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * num_patches));
    auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(uint32_t), num_patches));
    if (!vertices || !indices) {
      rtcReleaseGeometry(mesh);
      impl_->throw_if_failed("allocating the patch buffers");
      throw std::runtime_error("Embree failed while allocating the patch buffers");
    }
    for (size_t i = 0; i < num_patches; ++i) {
      const Polygon& poly = scene.patches[i].poly;
      HRAD_CHECK(poly.n == 3 || poly.n == 4);
      for (int c = 0; c < 4; ++c) {
        const Vec3 v = poly.v[static_cast<size_t>(std::min(c, poly.n - 1))] - center;
        for (int axis = 0; axis < 3; ++axis) {
          vertices[12 * i + 3 * static_cast<size_t>(c) + static_cast<size_t>(axis)] =
              static_cast<float>(v[axis]);
          extent = std::max(extent, std::abs(v[axis]));
        }
        indices[4 * i + static_cast<size_t>(c)] = static_cast<uint32_t>(4 * i) + static_cast<uint32_t>(c);
      }
    }
    rtcCommitGeometry(mesh);
    const unsigned geom_id = rtcAttachGeometry(impl_->scene, mesh);
    rtcReleaseGeometry(mesh);
    HRAD_CHECK_EQ(geom_id, 0u);
  }
  rtcCommitScene(impl_->scene);
  impl_->throw_if_failed("building the scene");
  impl_->extent = extent;
}

Visibility::~Visibility() = default;

namespace {

// Up to 16 shortened segments (origins relative to the Embree scene's centre) traced as one
// packet: rays of one link start in one small region and aim at another, coherent enough that
// 16-wide packets beat single rays (Embree takes every packet size on every CPU). Embree wants
// the packet and its valid mask aligned to 64 bytes.
class Packet16 {
 public:
  explicit Packet16(RTCScene scene) : scene_(scene) { rtcInitIntersectContext(&context_); }
  int size() const { return lanes_; }
  void add(const Vec3& origin, const Vec3& d) {
    packet_.org_x[lanes_] = static_cast<float>(origin.x());
    packet_.org_y[lanes_] = static_cast<float>(origin.y());
    packet_.org_z[lanes_] = static_cast<float>(origin.z());
    packet_.dir_x[lanes_] = static_cast<float>(d.x());
    packet_.dir_y[lanes_] = static_cast<float>(d.y());
    packet_.dir_z[lanes_] = static_cast<float>(d.z());
    packet_.tnear[lanes_] = 0.0f;
    packet_.tfar[lanes_] = 1.0f;
    packet_.time[lanes_] = 0.0f;
    packet_.mask[lanes_] = 0xffffffffu;
    packet_.id[lanes_] = 0;
    packet_.flags[lanes_] = 0;
    valid_[lanes_] = -1;
    ++lanes_;
  }
  // Traces the lanes added; blocked(l) then says whether lane l hit something. add() starts a
  // new packet after it.
  void trace() {
    for (int l = lanes_; l < 16; ++l) valid_[l] = 0;
    rtcOccluded16(valid_, scene_, &context_, &packet_);
    traced_ = lanes_;
    lanes_ = 0;
  }
  int traced() const { return traced_; }
  bool blocked(int l) const { return packet_.tfar[l] < 0.0f; }  // -inf on a hit

 private:
  RTCScene scene_;
  RTCIntersectContext context_;
  alignas(64) RTCRay16 packet_{};
  alignas(64) int valid_[16] = {};
  int lanes_ = 0, traced_ = 0;
};

// Weighted segments traced 16 at a time: the weights of those that pass (seen) and of all
// (total), the segments blocked and cast.
class WeightedPackets {
 public:
  explicit WeightedPackets(RTCScene scene) : packet_(scene) {}
  // A segment from origin (relative to the Embree scene's centre) along d, of weight w.
  void add(const Vec3& origin, const Vec3& d, double w) {
    weight_[packet_.size()] = w;
    packet_.add(origin, d);
    if (packet_.size() == 16) trace();
  }
  // Traces what is left.
  void finish() {
    if (packet_.size() > 0) trace();
  }
  double seen = 0, total = 0;
  int blocked = 0, cast = 0;

 private:
  void trace() {
    packet_.trace();
    for (int l = 0; l < packet_.traced(); ++l) {
      if (packet_.blocked(l)) {
        ++blocked;
      } else {
        seen += weight_[l];
      }
      total += weight_[l];
    }
    cast += packet_.traced();
  }
  Packet16 packet_;
  double weight_[16];
};

}  // namespace

double Visibility::visible_share(const Polygon& a, const Polygon& b, int n, uint64_t key,
                                 bool kernel) const {
  ensure_ftz_daz();
  WeightedPackets packets(impl_->scene);
  const auto add = [&](const Vec3& p, const Vec3& q, double w) {
    packets.add(p - impl_->center, q - p, w);
  };
  double untraced = 0;
  const int N = kernel ? impl_->for_each_segment<true>(a, b, n, key, add, &untraced)
                       : impl_->for_each_segment<false>(a, b, n, key, add, &untraced);
  packets.finish();
  count_rays(static_cast<uint64_t>(packets.cast));
  const double seen = packets.seen + untraced, total = packets.total + untraced;
  // No pair in front of both ends (a grazing pair): the plain fraction. (With unit weights
  // seen / total is that fraction exactly: both are whole numbers.)
  if (!(total > 0)) return static_cast<double>(N - packets.blocked) / N;
  return std::min(1.0, seen / total);
}

double Visibility::point_weighted_fraction(const Vec3& x, const Vec3& nx, const Polygon& s, int n,
                                           uint64_t key) const {
  ensure_ftz_daz();
  const Strata strata(n);
  const int N = strata.N;
  Rng rng(key);
  const PolygonSampler sample(s);
  const double disc = s.area / N;
  WeightedPackets packets(impl_->scene);
  double untraced = 0;  // too short or too grazing to trace: seen, as fraction() counts it
  for (int k = 0; k < N; ++k) {
    const double u = strata.s(k, rng), v = strata.t(k, rng);
    const Vec3 y = sample(u, v);
    const double w = kernel_weight(x, nx, y, s.normal, disc);
    if (!(w > 0)) continue;
    Vec3 p_short, q_short;
    if (impl_->shorten(x, y, nx, s.normal, p_short, q_short)) {
      packets.add(p_short - impl_->center, q_short - p_short, w);
    } else {
      untraced += w;
    }
  }
  packets.finish();
  count_rays(static_cast<uint64_t>(packets.cast));
  const double seen = packets.seen + untraced, total = packets.total + untraced;
  return total > 0 ? std::min(1.0, seen / total) : 1.0;
}

Visibility::KernelShare Visibility::kernel_sampled_share(const Polygon& a, const Polygon& b, int n,
                                                         uint64_t key) const {
  ensure_ftz_daz();
  const Strata strata(n);
  const int N = strata.N;
  Rng rng(key);
  thread_local std::vector<Vec3> points;
  thread_local std::vector<double> factors;
  points.resize(static_cast<size_t>(N));
  factors.resize(static_cast<size_t>(N));
  double factor = 0;
  const PolygonSampler sample_a(a);
  for (int k = 0; k < N; ++k) {
    // t before s: the order these draws had as function arguments under GCC, which
    // evaluates them right to left, kept so that the answers stay as they were.
    const double v = strata.t(k, rng), u = strata.s(k, rng);
    const Vec3 x = sample_a(u, v);
    points[static_cast<size_t>(k)] = x;
    factors[static_cast<size_t>(k)] = point_polygon_ff(x, a.normal, b);
    factor += factors[static_cast<size_t>(k)];
  }
  KernelShare out;
  out.points = N;
  out.factor = factor / N;
  // Too small a factor for the draws to meet b at most points: the caller keeps the estimate
  // it has (at F = kMinKernelFactor a point's draws meet b with probability 0.81).
  if (!(out.factor >= kMinKernelFactor)) return out;
  Vec3 t1, t2;
  orthonormal_basis(a.normal, t1, t2);
  Packet16 packet(impl_->scene);
  double lane_weight[16];
  double seen = 0, total = 0;
  int cast = 0;
  const auto trace = [&] {
    packet.trace();
    for (int l = 0; l < packet.traced(); ++l) {
      if (!packet.blocked(l)) seen += lane_weight[l];
    }
    cast += packet.traced();
  };
  for (int k = 0; k < N; ++k) {
    const double F = factors[static_cast<size_t>(k)];
    if (!(F > 0)) continue;
    const Vec3& x = points[static_cast<size_t>(k)];
    // Drawn until a direction meets b.
    for (int draw = 0; draw < kMaxDirectionDraws; ++draw) {
      const double u1 = jitter(rng), u2 = jitter(rng);
      const Vec3 d = cosine_direction(a.normal, t1, t2, u1, u2);
      const double t = ray_polygon_t(b, x, d);
      if (!(t > 0)) continue;
      const double p = F < 1 ? 1 - std::pow(1 - F, kMaxDirectionDraws) : 1.0;
      const double w = F / p;
      ++out.met;
      total += w;
      Vec3 p_short, q_short;
      if (impl_->shorten(x, x + t * d, a.normal, b.normal, p_short, q_short)) {
        lane_weight[packet.size()] = w;
        packet.add(p_short - impl_->center, q_short - p_short);
        if (packet.size() == 16) trace();
      } else {
        seen += w;  // too short or too grazing to trace: seen, as segment_visible has it
      }
      break;
    }
  }
  if (packet.size() > 0) trace();
  count_rays(static_cast<uint64_t>(cast));
  out.share = total > 0 ? std::min(1.0, seen / total) : 0.0;
  return out;
}

double Visibility::fraction(const Polygon& a, const Polygon& b, int n, uint64_t key) const {
  return visible_share(a, b, n, key, false);
}

double Visibility::weighted_fraction(const Polygon& a, const Polygon& b, int n,
                                     uint64_t key) const {
  return visible_share(a, b, n, key, true);
}

void Visibility::segments_visible(const Vec3* p, const Vec3* q, const Vec3* n_p, const Vec3* n_q,
                                  int n, uint8_t* visible) const {
  ensure_ftz_daz();
  Packet16 packet(impl_->scene);
  int lane_of[16];
  int cast = 0;
  const auto trace = [&] {
    packet.trace();
    for (int l = 0; l < packet.traced(); ++l) visible[lane_of[l]] = packet.blocked(l) ? 0 : 1;
    cast += packet.traced();
  };
  for (int i = 0; i < n; ++i) {
    Vec3 p_short, q_short;
    visible[i] = 1;  // too short or too grazing to trace: as segment_visible
    if (!impl_->shorten(p[i], q[i], n_p[i], n_q[i], p_short, q_short)) continue;
    lane_of[packet.size()] = i;
    packet.add(p_short - impl_->center, q_short - p_short);
    if (packet.size() == 16) trace();
  }
  if (packet.size() > 0) trace();
  count_rays(static_cast<uint64_t>(cast));
}

std::vector<std::array<Vec3, 2>> Visibility::segments(const Polygon& a, const Polygon& b, int n,
                                                      uint64_t key) const {
  std::vector<std::array<Vec3, 2>> out;
  impl_->for_each_segment<false>(
      a, b, n, key, [&](const Vec3& p, const Vec3& q, double) { out.push_back({p, q}); });
  return out;
}

bool Visibility::segment_visible(const Vec3& p, const Vec3& q) const {
  return segment_visible(p, q, Vec3::Zero(), Vec3::Zero());
}

bool Visibility::segment_visible(const Vec3& p, const Vec3& q, const Vec3& n_p,
                                 const Vec3& n_q) const {
  ensure_ftz_daz();
  Vec3 p_short, q_short;
  if (!impl_->shorten(p, q, n_p, n_q, p_short, q_short)) return true;
  count_rays(1);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  return !impl_->occluded(context, p_short, q_short);
}

std::optional<RayHit> Visibility::intersect(const Vec3& origin, const Vec3& dir,
                                            double t_max) const {
  ensure_ftz_daz();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  alignas(16) RTCRayHit rayhit;
  set_ray(rayhit.ray, origin - impl_->center, dir, 0.0f,
          static_cast<float>(std::min(t_max, double(FLT_MAX))));
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rayhit);
  count_rays(1);
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.patch = static_cast<int>(rayhit.hit.primID);
  hit.t = rayhit.ray.tfar;
  hit.point = origin + hit.t * dir;
  return hit;
}

void Visibility::count_rays(uint64_t n) const { impl_->rays.local().n += n; }

uint64_t Visibility::rays() const {
  uint64_t total = 0;
  for (const Impl::RayCount& c : impl_->rays) total += c.n;
  return total;
}

void* Visibility::rtc_scene() const { return impl_->scene; }
Vec3 Visibility::rtc_origin() const { return impl_->center; }

}  // namespace hrad
