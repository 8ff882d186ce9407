#include "reference/evaluation_points.h"

#include <algorithm>
#include <cmath>

#include "kernels/random.h"
#include "util/check.h"

namespace hrad {

int points_on_patch(double area, double total_area, const EvaluationPointOptions& o) {
  HRAD_CHECK_GT(total_area, 0.0);
  const long share = std::lround(static_cast<double>(o.total) * area / total_area);
  return static_cast<int>(std::max<long>(o.min_per_patch, share));
}

EvaluationPoints make_evaluation_points(const Scene& scene, const EvaluationPointOptions& o) {
  HRAD_CHECK_GE(o.min_per_patch, 1);
  HRAD_CHECK_GE(o.total, 0);
  EvaluationPoints pts;
  const double total_area = scene.total_area();
  for (size_t pi = 0; pi < scene.patches.size(); ++pi) {
    const Polygon& poly = scene.patches[pi].poly;
    const int k = points_on_patch(poly.area, total_area, o);
    // Rows along t (u2), as many as make the cells of a quad roughly square in the patch.
    double aspect = 1;  // length along t over length along s
    if (poly.n == 4) {
      const double ls = 0.5 * ((poly.v[1] - poly.v[0]).norm() + (poly.v[2] - poly.v[3]).norm());
      const double lt = 0.5 * ((poly.v[3] - poly.v[0]).norm() + (poly.v[2] - poly.v[1]).norm());
      if (ls > 0 && lt > 0) aspect = lt / ls;
    }
    const int rows = std::clamp(static_cast<int>(std::lround(std::sqrt(k * aspect))), 1, k);
    Rng rng(hash_combine(mix64(o.seed), static_cast<uint64_t>(pi)));
    const double weight = poly.area / k;
    int placed = 0;
    for (int r = 0; r < rows; ++r) {
      // Row r holds the cells placed .. placed + cols - 1 of k; its band of u2 is as tall as
      // its share, so every cell has area 1 / k.
      const int cols = (k * (r + 1)) / rows - (k * r) / rows;
      const double v0 = static_cast<double>(placed) / k;
      const double height = static_cast<double>(cols) / k;
      for (int c = 0; c < cols; ++c) {
        const double u1 = (c + rng.uniform()) / cols;
        const double u2 = v0 + height * rng.uniform();
        pts.patch.push_back(static_cast<int32_t>(pi));
        pts.position.push_back(sample_polygon(poly, u1, u2));
        pts.weight.push_back(weight);
      }
      placed += cols;
    }
    HRAD_CHECK_EQ(placed, k);
  }
  return pts;
}

}  // namespace hrad
