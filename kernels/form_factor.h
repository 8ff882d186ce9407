// Form-factor kernels.
//
// Point to polygon: Lambert's contour integral (Lambert 1760; see Baum, Rushmeier and Winget
// 1989, "Improving radiosity solutions through the use of analytically determined form
// factors"), the polygon first clipped to the point's front half-space.
// Area to area: adaptive quadrature of the point factor over the receiving polygon, or the
// double contour integral of Stokes' theorem with its inner line integral in closed form.
// Estimates for oracles: the point-to-disc factor of Hanrahan, Salzman and Aupperle 1991
// (also the SPLASH-2 radiosity program), and bounds of the point factor over an element.
//
// Conventions: F from a receiver r to a source s is the fraction of the power leaving r that
// arrives at s; a polygon's front is the side its normal points to; only fronts exchange.
#pragma once

#include <array>
#include <vector>

#include "scene/geometry.h"

namespace hrad {

// The pieces of the part of p in front of q's plane, as triangles and quads: p itself when all
// of it is in front, else the clipped polygon cut into a fan from its first vertex. A convex
// p cut by a plane leaves at most a pentagon (a quad and a triangle); any other input (a
// polygon off its plane by rounding, which can cross q's plane four times) leaves at most 8
// vertices, at most three pieces, so no input overruns the array. Vertices within
// plane_tolerance(p, q) of q's plane count as on it.
// The pieces' areas add up to at most p's times 1 + kFrontPiecesAreaSlack: a polygon whose
// clip would give more (a needle its vertices' rounding cannot resolve) is taken whole or not
// at all, by where its centroid lies.
struct FrontPieces {
  std::array<Polygon, 3> p;
  int count = 0;
};
constexpr double kFrontPiecesAreaSlack = 1e-6;
FrontPieces front_pieces(const Polygon& p, const Polygon& q);

// Exact form factor from the differential area at x (unit normal nx) to polygon s, counting
// only the part of s in front of x and only if x is in front of s by more than
// kPlaneTolerance times s's size (a point on s's plane sees none of it, whatever rounding says).
double point_polygon_ff(const Vec3& x, const Vec3& nx, const Polygon& s);

struct AreaFF {
  double F = 0;            // form factor from r to s
  double error = 0;        // estimated absolute error of F
  long evaluations = 0;    // point_polygon_ff calls
};

// Unoccluded form factor from polygon r to polygon s by adaptive quadrature of the point
// factor over the smaller of the two (over r when their areas are equal; the other
// direction by reciprocity), to rel_tol relative (or abs_tol absolute, whichever is looser).
// Correct where r and s share an edge or a vertex, where the integrand is singular.
// At most max_evaluations point factors: beyond them the answer comes back with its (too
// large) honest error estimate rather than running on. The default is reached only by
// degenerate input, never by the tolerances in use; the geometry fuzzer lowers it, since its
// near-degenerate pairs run 30 times slower under the sanitizers.
constexpr long kMaxFFEvaluations = 4'000'000;
AreaFF area_form_factor(const Polygon& r, const Polygon& s, double rel_tol = 1e-6,
                        double abs_tol = 1e-14, long max_evaluations = kMaxFFEvaluations);

// Unoccluded form factor from polygon r to polygon s by the double contour integral that
// Stokes' theorem makes of the area integral (Sparrow 1963; Siegel and Howell, "Thermal
// Radiation Heat Transfer", section 4.3):
//   A_r F_rs = 1/(2 pi) sum over the edges p of r and q of s of (u_p . u_q) int_p int_q ln|x - y|,
// over the parts of r and s in front of each other (front_pieces). The integral along q is in
// closed form; the one along p by adaptive Gauss-Legendre, to rel_tol relative or abs_tol
// absolute (the looser). Where the two touch (a shared edge or vertex) the integrand has only
// a logarithm's singularity in one dimension, which bisection resolves in a few dozen
// intervals, where the area rule needs cells at the scale of the distance over a whole
// polygon: the faces of a thin plate 5 mm apart took area_form_factor up to 5 x 10^5 point
// factors. evaluations counts the closed-form inner integrals, at most max_evaluations.
AreaFF contour_form_factor(const Polygon& r, const Polygon& s, double rel_tol = 1e-6,
                           double abs_tol = 1e-14, long max_evaluations = kMaxFFEvaluations);

// The distance between the segments p0 + s up (0 <= s <= Lp) and q0 + t uq (0 <= t <= Lq), up
// and uq unit vectors; parallel segments included. (The contour rule's intervals follow it.)
double segment_distance(const Vec3& p0, const Vec3& up, double Lp, const Vec3& q0, const Vec3& uq,
                        double Lq);

// Fixed-rule receiver average: the point factor averaged over an n x n grid of points of r
// (Gauss-Legendre in the parameter square, area-weighted). n*n evaluations.
double average_point_ff(const Polygon& r, const Polygon& s, int n);
// The largest n the options give the fixed rule (--quadrature, --flat-quadrature). The rule
// itself takes any n >= 1 (Newton on the Legendre recurrence); the rules up to
// kCachedGaussRules are computed once, a larger one again on each thread whenever n changes.
constexpr int kMaxQuadrature = 16;
constexpr int kCachedGaussRules = 32;
static_assert(kMaxQuadrature <= kCachedGaussRules, "every rule the options allow is cached");

// The n-point Gauss-Legendre rule on [0, 1] (nodes ascending, weights summing to 1), the one
// average_point_ff uses; thread-safe, the reference valid until the thread asks for another n
// above kCachedGaussRules.
struct GaussRule {
  std::vector<double> node, weight;
};
const GaussRule& gauss_legendre(int n);

// Point-to-disc estimate: the factor from the differential area at x (normal nx) to a disc of
// area `area` at y with normal ny facing it: area cos_x cos_y / (pi d^2 + area).
double point_disc_ff(const Vec3& x, const Vec3& nx, const Vec3& y, const Vec3& ny, double area);

// Cheap estimate of F from r to s and its spread: the disc factor from r's vertices and
// centroid to s (as a disc at its centroid).
struct FFEstimate {
  double F = 0;       // the estimate at r's centroid
  double F_min = 0;   // smallest over r's vertices and centroid
  double F_max = 0;   // largest over r's vertices and centroid
};
FFEstimate estimate_ff(const Polygon& r, const Polygon& s);

// Upper bound of the point factor from any point of r to s: the solid angle of the smallest
// sphere around s, seen from the nearest point of r's bounding sphere, over pi. Returns 1 when
// the spheres overlap.
double point_ff_upper_bound(const Polygon& r, const Polygon& s);

}  // namespace hrad
