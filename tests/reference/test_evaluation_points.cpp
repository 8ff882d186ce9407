// Evaluation points: deterministic, stratified, counts proportional to area with a minimum,
// and an area-preserving map of the square onto triangles and convex quads.
#include <gtest/gtest.h>

#include <cmath>

#include "reference/evaluation_points.h"
#include "util/check.h"

namespace hrad {
namespace {

// A convex quad whose s- and t- edges both change length (no parallel sides), so the
// bilinear map's area density varies in both s and t.
Polygon skewed_quad() {
  return make_quad(Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(2.2, 1.5, 0), Vec3(0.4, 2, 0));
}

// Area of the part of a convex polygon in the plane z = 0 with x < c (clip and shoelace).
double area_left_of(const Polygon& p, double c) {
  std::vector<Vec3> out;
  for (int i = 0; i < p.n; ++i) {
    const Vec3& a = p.v[i];
    const Vec3& b = p.v[(i + 1) % p.n];
    const bool ain = a.x() < c, bin = b.x() < c;
    if (ain) out.push_back(a);
    if (ain != bin) out.push_back(a + (c - a.x()) / (b.x() - a.x()) * (b - a));
  }
  double area = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const Vec3& a = out[i];
    const Vec3& b = out[(i + 1) % out.size()];
    area += 0.5 * (a.x() * b.y() - b.x() * a.y());
  }
  return area;
}

// The image of a fine midpoint grid of the square must spread over the polygon as its area
// does. With an m x m grid each point stands for area A / m^2, and a cut x < c misplaces at most
// the points of the cells it crosses (about m of them, A / m in all): with m = 400, a fraction
// error of at most about 1 / m = 2.5e-3, while a map that is not area-preserving (the plain
// bilinear map of this quad) is off by several percent.
void expect_area_preserving(const Polygon& p) {
  const int m = 400;
  double min_x = 1e300, max_x = -1e300;
  for (int i = 0; i < p.n; ++i) {
    min_x = std::min(min_x, p.v[i].x());
    max_x = std::max(max_x, p.v[i].x());
  }
  for (const double frac : {0.2, 0.45, 0.7, 0.9}) {
    const double c = min_x + frac * (max_x - min_x);
    int left = 0;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) {
        const Vec3 x = sample_polygon(p, (i + 0.5) / m, (j + 0.5) / m);
        if (x.x() < c) ++left;
      }
    }
    EXPECT_NEAR(double(left) / (m * m), area_left_of(p, c) / p.area, 2.5e-3) << "cut at " << c;
  }
}

TEST(SamplePolygon, AreaPreservingOnSkewedQuad) { expect_area_preserving(skewed_quad()); }

TEST(SamplePolygon, AreaPreservingOnTriangle) {
  expect_area_preserving(make_triangle(Vec3(0, 0, 0), Vec3(2, 0.3, 0), Vec3(0.5, 1.7, 0)));
}

TEST(SamplePolygon, PlainBilinearMapIsNotAreaPreservingHere) {
  // Guards the test above: on this quad the bilinear map puts a cut's fraction off by far more
  // than the 2.5e-3 tolerance, so the test would catch a map that forgot the density.
  const Polygon p = skewed_quad();
  const int m = 400;
  int left = 0;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) left += p.point((i + 0.5) / m, (j + 0.5) / m).x() < 1.5 ? 1 : 0;
  }
  EXPECT_GT(std::abs(double(left) / (m * m) - area_left_of(p, 1.5) / p.area), 1e-2);
}

TEST(EvaluationPoints, Deterministic) {
  const Scene scene = load_scene("cornell");
  const EvaluationPoints a = make_evaluation_points(scene, {});
  const EvaluationPoints b = make_evaluation_points(scene, {});
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.patch[i], b.patch[i]);
    EXPECT_EQ(a.position[i], b.position[i]);  // bit for bit
    EXPECT_EQ(a.weight[i], b.weight[i]);
  }
  EvaluationPointOptions other;
  other.seed = 7;
  const EvaluationPoints c = make_evaluation_points(scene, other);
  ASSERT_EQ(c.size(), a.size());
  EXPECT_NE(c.position[0], a.position[0]);  // the seed matters
}

TEST(EvaluationPoints, CountsProportionalToAreaWithMinimum) {
  const Scene scene = load_scene("cornell");
  EvaluationPointOptions o;
  o.total = 2000;
  o.min_per_patch = 24;
  const EvaluationPoints pts = make_evaluation_points(scene, o);
  std::vector<int> count(scene.patches.size(), 0);
  std::vector<double> weight(scene.patches.size(), 0.0);
  for (size_t i = 0; i < pts.size(); ++i) {
    ++count[size_t(pts.patch[i])];
    weight[size_t(pts.patch[i])] += pts.weight[i];
  }
  const double total_area = scene.total_area();
  bool some_at_minimum = false, some_above = false;
  for (size_t p = 0; p < scene.patches.size(); ++p) {
    const double area = scene.patches[p].poly.area;
    const long share = std::lround(o.total * area / total_area);
    EXPECT_EQ(count[p], std::max<long>(o.min_per_patch, share)) << "patch " << p;
    some_at_minimum = some_at_minimum || share < o.min_per_patch;
    some_above = some_above || share > o.min_per_patch;
    // The weights of a patch add up to its area (a sum of count equal terms: rounding only).
    EXPECT_NEAR(weight[p], area, 1e-12 * area) << "patch " << p;
  }
  // The Cornell Box has small faces (the blocks' sides at this total) and large ones.
  EXPECT_TRUE(some_at_minimum);
  EXPECT_TRUE(some_above);
}

TEST(EvaluationPoints, PointsLieOnTheirPatch) {
  const Scene scene = load_scene("cornell");
  const EvaluationPoints pts = make_evaluation_points(scene, {});
  for (size_t i = 0; i < pts.size(); ++i) {
    const Polygon& poly = scene.patches[size_t(pts.patch[i])].poly;
    const double size = polygon_size(poly);
    EXPECT_NEAR((pts.position[i] - poly.centroid).dot(poly.normal), 0.0, 1e-9 * size);
    for (int k = 0; k < poly.n; ++k) {
      const Vec3 edge = poly.v[(k + 1) % poly.n] - poly.v[k];
      EXPECT_GT(edge.cross(pts.position[i] - poly.v[k]).dot(poly.normal), 0.0) << "point " << i;
    }
  }
}

// On the unit-square faces of the furnace the map is the identity in (s, t), so the strata are
// the rows of equal-area cells themselves: every cell must hold exactly one point.
TEST(EvaluationPoints, OnePointPerStratum) {
  const Scene scene = load_scene("furnace");
  for (const int k : {16, 23, 50}) {  // a square, a prime, and rows of unequal counts
    EvaluationPointOptions o;
    o.total = 0;
    o.min_per_patch = k;
    const EvaluationPoints pts = make_evaluation_points(scene, o);
    ASSERT_EQ(pts.size(), 6u * k);
    const int rows = int(std::lround(std::sqrt(double(k))));
    for (size_t p = 0; p < 6; ++p) {
      const Polygon& poly = scene.patches[p].poly;
      const Vec3 es = poly.v[1] - poly.v[0], et = poly.v[3] - poly.v[0];
      std::vector<int> hits(size_t(k), 0);
      for (size_t i = 0; i < pts.size(); ++i) {
        if (size_t(pts.patch[i]) != p) continue;
        const Vec3 d = pts.position[i] - poly.v[0];
        const double s = d.dot(es) / es.squaredNorm(), t = d.dot(et) / et.squaredNorm();
        // Row r covers u2 in [placed_r / k, placed_{r+1} / k), with placed_r = floor(k r / rows).
        int r = 0;
        while (r + 1 < rows && t >= double((k * (r + 1)) / rows) / k) ++r;
        const int first = (k * r) / rows, cols = (k * (r + 1)) / rows - first;
        const int c = std::min(cols - 1, int(s * cols));
        ++hits[size_t(first + c)];
      }
      for (int cell = 0; cell < k; ++cell)
        EXPECT_EQ(hits[size_t(cell)], 1) << "k " << k << " cell " << cell;
    }
  }
}

}  // namespace
}  // namespace hrad
