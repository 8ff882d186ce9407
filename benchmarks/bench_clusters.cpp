// Clustering on the scale series' halls (experiments/scale_scene.h): building the cluster tree
// (patches per second) and refinement from the root cluster's self-link with B = E (links
// created per second), for the isotropic and the oriented transfer.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "experiments/scale_scene.h"
#include "hierarchy/cluster.h"
#include "hierarchy/hierarchy.h"
#include "scene/scene.h"

namespace {

// The hall of about `faces` faces, written once to the temporary folder and loaded.
const hrad::Scene& hall(long faces) {
  static std::map<long, hrad::Scene> scenes;
  auto it = scenes.find(faces);
  if (it != scenes.end()) return it->second;
  const hrad::ScaleSceneParams p = hrad::scale_scene_params_for_faces(faces);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "hrad_bench_clusters";
  std::filesystem::create_directories(dir);
  const std::string name = "hall_" + std::to_string(faces);
  std::ofstream(dir / (name + ".mtl")) << hrad::scale_scene_mtl();
  std::ofstream(dir / (name + ".obj")) << hrad::scale_scene_obj(p, name + ".mtl");
  return scenes.emplace(faces, hrad::load_scene((dir / (name + ".obj")).string())).first->second;
}

void BM_ClusterBuild(benchmark::State& state) {
  const hrad::Scene& scene = hall(state.range(0));
  for (auto _ : state) {
    hrad::Elements el;
    hrad::build_nodes(scene, hrad::Clustering::oriented, el);
    benchmark::DoNotOptimize(el.num_clusters());
  }
  state.counters["patches"] = static_cast<double>(scene.patches.size());
  state.counters["patches/s"] = benchmark::Counter(
      static_cast<double>(scene.patches.size()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClusterBuild)->Arg(1000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMillisecond);

void BM_ClusteredRefinement(benchmark::State& state) {
  const hrad::Scene& scene = hall(state.range(0));
  const auto oracle = hrad::make_oracle("bf");
  hrad::RefineParams p;
  p.oracle = oracle.get();
  p.eps = oracle->default_eps();
  p.min_area = 2e-4 * scene.total_area();
  p.clustering = state.range(1) ? hrad::Clustering::oriented : hrad::Clustering::isotropic;
  uint64_t links = 0;
  for (auto _ : state) {
    hrad::Hierarchy h(scene, p);
    h.build();
    links += h.counters().links_created;
    benchmark::DoNotOptimize(h.links().size());
  }
  state.counters["links"] = static_cast<double>(links) / static_cast<double>(state.iterations());
  state.counters["links_created/s"] =
      benchmark::Counter(static_cast<double>(links), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClusteredRefinement)
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Args({3000, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
