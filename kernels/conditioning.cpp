#include "kernels/conditioning.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "kernels/sampling.h"
#include "kernels/visibility.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {
namespace {

// Fibonacci points on the hemisphere about z, cosine-distributed (u = sin^2 of the polar angle
// uniform), those within 3 degrees of grazing left out: the fixed directions of the test.
std::vector<Vec3> test_directions() {
  std::vector<Vec3> dirs;
  const double golden = kPi * (3 - std::sqrt(5.0));
  for (int i = 0; i < kConformTestDirections; ++i) {
    const double u = (i + 0.5) / kConformTestDirections;
    const double r = std::sqrt(u), z = std::sqrt(1 - u);
    if (z < 0.05) continue;
    dirs.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return dirs;
}

// True if the piece is hidden by its test; rays counts the rays traced.
bool hidden(const Scene& scene, const Visibility& visibility, const std::vector<Vec3>& dirs,
            double offset, int patch, HiddenTest test, uint64_t& rays) {
  const Polygon& poly = scene.patches[static_cast<size_t>(patch)].poly;
  Vec3 t1, t2;
  orthonormal_basis(poly.normal, t1, t2);
  Vec3 points[5] = {poly.centroid};
  for (int k = 0; k < poly.n; ++k) points[k + 1] = 0.5 * (poly.centroid + poly.v[k]);
  for (int i = 0; i <= poly.n; ++i) {
    for (const Vec3& d : dirs) {
      const Vec3 dir = d.x() * t1 + d.y() * t2 + d.z() * poly.normal;
      ++rays;
      const auto hit = first_hit_leaving(visibility, points[i], poly.normal, dir, patch, offset);
      if (!hit) {
        if (test == HiddenTest::kNoFrontOrEscape) continue;
        return false;  // sees out of the scene
      }
      if (scene.patches[static_cast<size_t>(hit->patch)].poly.normal.dot(dir) < 0) {
        return false;  // sees a front
      }
    }
  }
  return true;
}

}  // namespace

const ConformReport& conform_scene(Scene& scene) {
  ConformReport report;
  const std::vector<HiddenTest> tests = cut_along_contacts(scene, report);
  HRAD_CHECK_EQ(tests.size(), scene.patches.size());
  const Stopwatch watch;
  std::vector<int> candidates;
  std::vector<uint8_t> is_hidden(scene.patches.size(), 0);
  for (size_t p = 0; p < tests.size(); ++p) {
    if (tests[p] == HiddenTest::kCovered) {
      is_hidden[p] = 1;  // no ray needed
    } else if (tests[p] != HiddenTest::kNone) {
      candidates.push_back(static_cast<int>(p));
    }
  }
  report.pieces_tested = candidates.size();
  if (!candidates.empty()) {
    const Visibility visibility(scene);
    const std::vector<Vec3> dirs = test_directions();
    const double offset = ray_offset(scene);
    std::vector<uint64_t> rays(candidates.size(), 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size()), [&](const auto& range) {
      for (size_t c = range.begin(); c != range.end(); ++c) {
        const int p = candidates[c];
        is_hidden[static_cast<size_t>(p)] =
            hidden(scene, visibility, dirs, offset, p, tests[static_cast<size_t>(p)], rays[c]);
      }
    });
    for (uint64_t r : rays) report.rays += r;
  }

  std::vector<Patch> patches;
  patches.reserve(scene.patches.size());
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    Face& face = scene.faces[f];
    const int first = static_cast<int>(patches.size());
    for (int i = face.first_patch; i < face.first_patch + face.num_patches; ++i) {
      const Patch& patch = scene.patches[static_cast<size_t>(i)];
      if (is_hidden[static_cast<size_t>(i)]) {
        ++report.pieces_dropped;
        report.area_dropped += patch.poly.area;
        report.face_area_dropped[f] += patch.poly.area;
      } else {
        patches.push_back(patch);
      }
    }
    if (face.num_patches > 0 && static_cast<int>(patches.size()) == first) ++report.faces_dropped;
    face.first_patch = first;
    face.num_patches = static_cast<int>(patches.size()) - first;
  }
  scene.patches = std::move(patches);
  finish_scene(scene);
  report.patches_after = scene.patches.size();
  report.seconds_hidden = watch.seconds();
  scene.conform = std::move(report);
  return *scene.conform;
}

}  // namespace hrad
