// The visibility kernel against bare Embree, in rays per second, on the Cornell Box.
//
// Both trace exactly the same rays: the kernel's fraction() over the initial links between
// the patches' first-level children (16 rays a pair), and rtcOccluded1 over the segments
// fraction() would trace (Visibility::segments), precomputed so that only the Embree loop is
// timed. The kernel pays for sampling but traces 16-ray packets; the ratio kernel / bare must
// stay >= 0.7. The "blocked" counters of the two must agree: the same rays, the same answers.
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>

#include <cstdio>
#include <vector>

#include "kernels/random.h"
#include "kernels/visibility.h"

namespace hrad {
namespace {

constexpr int kRaysPerPair = 16;

struct Element {
  Polygon poly;
  uint64_t key;
};

struct Workload {
  Scene scene;
  std::vector<Element> elements;
  std::vector<std::pair<int, int>> pairs;  // receiver, source: each sees the other's front
};

const Workload& cornell() {
  static const Workload w = [] {
    Workload out;
    out.scene = load_scene("cornell");
    for (size_t i = 0; i < out.scene.patches.size(); ++i) {
      const auto children = split4(out.scene.patches[i].poly);
      for (uint64_t c = 0; c < 4; ++c)
        out.elements.push_back({children[c], element_key(static_cast<uint32_t>(i), c, 1)});
    }
    const int n = static_cast<int>(out.elements.size());
    for (int r = 0; r < n; ++r)
      for (int s = 0; s < n; ++s)
        if (r != s && has_part_in_front(out.elements[r].poly, out.elements[s].poly) &&
            has_part_in_front(out.elements[s].poly, out.elements[r].poly))
          out.pairs.emplace_back(r, s);
    return out;
  }();
  return w;
}

uint64_t key_of(const Workload& w, const std::pair<int, int>& pair) {
  return pair_key(1, w.elements[pair.first].key, w.elements[pair.second].key);
}

// The sum of one fraction over the workload's pairs.
double sweep(const Workload& w, const Visibility& vis,
             double (Visibility::*fraction)(const Polygon&, const Polygon&, int, uint64_t) const) {
  double visible = 0;
  for (const auto& pair : w.pairs) {
    visible += (vis.*fraction)(w.elements[pair.first].poly, w.elements[pair.second].poly,
                               kRaysPerPair, key_of(w, pair));
  }
  return visible;
}

void BM_VisibilityFraction(benchmark::State& state) {
  const Workload& w = cornell();
  const Visibility vis(w.scene);
  double visible = 0;
  for (auto _ : state) {
    visible = sweep(w, vis, &Visibility::fraction);
    benchmark::DoNotOptimize(visible);
  }
  const auto rays = static_cast<int64_t>(vis.rays());
  state.SetItemsProcessed(rays);
  state.counters["rays"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["pairs"] = static_cast<double>(w.pairs.size());
  // Blocked rays a sweep (fractions are multiples of 1/16, so this is exact): the bare loop
  // must report the same number.
  state.counters["blocked"] =
      kRaysPerPair * (static_cast<double>(w.pairs.size()) - visible);
}

// The same pairs by weighted_fraction, the fraction links and flat factors use: the point
// kernel a ray on top of fraction's work.
void BM_VisibilityWeightedFraction(benchmark::State& state) {
  const Workload& w = cornell();
  const Visibility vis(w.scene);
  for (auto _ : state) {
    const double visible = sweep(w, vis, &Visibility::weighted_fraction);
    benchmark::DoNotOptimize(visible);
  }
  const auto rays = static_cast<int64_t>(vis.rays());
  state.SetItemsProcessed(rays);
  state.counters["rays"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}

// The same pairs by kernel_sampled_share, which links use for near pairs: a pair whose factor
// is below kMinKernelFactor costs its 16 point factors alone, the others their direction
// draws and rays too. "met": the share of all points whose directions met the other element (on
// this machine: 4.0 us a pair against weighted_fraction's 1.1 us, met 0.107).
void BM_VisibilityKernelSampledShare(benchmark::State& state) {
  const Workload& w = cornell();
  const Visibility vis(w.scene);
  double met = 0, points = 0;
  for (auto _ : state) {
    double share = 0;
    met = 0, points = 0;
    for (const auto& pair : w.pairs) {
      const Visibility::KernelShare k = vis.kernel_sampled_share(
          w.elements[pair.first].poly, w.elements[pair.second].poly, kRaysPerPair, key_of(w, pair));
      share += k.share;
      met += k.met;
      points += kRaysPerPair;
    }
    benchmark::DoNotOptimize(share);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * w.pairs.size()));
  state.counters["pairs"] = static_cast<double>(w.pairs.size());
  state.counters["met"] = points > 0 ? met / points : 0;
}

void BM_BareOccluded1(benchmark::State& state) {
  const Workload& w = cornell();
  const Visibility vis(w.scene);
  // The rays as the kernel builds them: origin p', direction q' - p', parameters 0..1.
  std::vector<RTCRay> rays;
  for (const auto& pair : w.pairs) {
    for (const auto& seg : vis.segments(w.elements[pair.first].poly, w.elements[pair.second].poly,
                                        kRaysPerPair, key_of(w, pair))) {
      const Vec3 d = seg[1] - seg[0];
      const Vec3 o = seg[0] - vis.rtc_origin();
      RTCRay ray{};
      ray.org_x = static_cast<float>(o.x());
      ray.org_y = static_cast<float>(o.y());
      ray.org_z = static_cast<float>(o.z());
      ray.dir_x = static_cast<float>(d.x());
      ray.dir_y = static_cast<float>(d.y());
      ray.dir_z = static_cast<float>(d.z());
      ray.tnear = 0.0f;
      ray.tfar = 1.0f;
      ray.mask = 0xffffffffu;
      rays.push_back(ray);
    }
  }
  const auto scene = static_cast<RTCScene>(vis.rtc_scene());
  enable_ftz_daz();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  int64_t unblocked = 0;
  for (auto _ : state) {
    unblocked = 0;
    for (const RTCRay& r : rays) {
      RTCRay ray = r;
      rtcOccluded1(scene, &context, &ray);
      unblocked += ray.tfar >= 0.0f;
    }
    benchmark::DoNotOptimize(unblocked);
  }
  const auto total = static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(rays.size());
  state.SetItemsProcessed(total);
  state.counters["rays"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  state.counters["pairs"] = static_cast<double>(w.pairs.size());
  state.counters["blocked"] = static_cast<double>(static_cast<int64_t>(rays.size()) - unblocked);
}

BENCHMARK(BM_VisibilityFraction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VisibilityWeightedFraction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VisibilityKernelSampledShare)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BareOccluded1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hrad

BENCHMARK_MAIN();
