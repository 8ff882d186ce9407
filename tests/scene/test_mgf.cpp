// MGF import: the shared RenderPark scenes against RenderPark's own figures, every primitive
// against its closed-form area, transforms (nested, -i, arrays, mirrors), includes, fh, sides,
// colours and emission, errors with file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "util/check.h"
#include "scene/colour.h"
#include "scene/mgf_import.h"
#include "scene/scene.h"
#include "tests/scene/bad_input_cases.h"
#include "tests/shared_data.h"

namespace hrad {
namespace {

using testing::contains;

using testing::all;

// MGF text and the files it may include, all in memory ("dir/..." paths).
Scene mgf(const std::string& text, const std::map<std::string, std::string>& files = {},
          const ImportOptions& options = {}) {
  return import_mgf({"dir/main.mgf", text},
                    [&](const std::string& path, std::string* why) -> std::optional<NamedText> {
                      const auto it = files.find(path);
                      if (it == files.end()) {
                        *why = "No such file or directory";
                        return std::nullopt;
                      }
                      return NamedText{path, it->second};
                    },
                    options);
}

std::string error_of(const std::string& text, const std::map<std::string, std::string>& files = {}) {
  try {
    mgf(text, files);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(imported)";
}

double area(const Scene& s) {
  double a = 0;
  for (const auto& p : s.patches) a += p.poly.area;
  return a;
}

RGB power(const Scene& s) {
  RGB e = RGB::Zero();
  for (const auto& p : s.patches) e += p.poly.area * p.E;
  return e;
}

// A grey one-sided material and a unit square in z = 0 facing +z.
const std::string kGrey = "m grey =\n\tc\n\trd 0.5\n\tsides 1\n";
const std::string kSquare =
    "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\nv d =\n\tp 0 1 0\n";

Vec3 centroid_of(const Scene& s) {
  Vec3 c = Vec3::Zero();
  double a = 0;
  for (const auto& p : s.patches) {
    c += p.poly.area * p.poly.centroid;
    a += p.poly.area;
  }
  return c / a;
}

// ---- the shared scenes, against RenderPark (../shared/reference/peers.md) ----

struct Peer {
  const char* name;
  long faces;  // after tessellation at 16 segments (RenderPark's office3 figure counts its own)
  double area;
  RGB power;
};

// RenderPark's figures are printed to 5 or 6 significant digits.
constexpr double kPeerTol = 5e-5;

TEST(MgfScenes, ImportAsRenderParkCountsThem) {
  const Peer peers[] = {{"cube", 66, 728.248, RGB(1106.69, 1090.92, 1050.50)},
                        {"office2", 422, 108.822, RGB(14.312, 14.227, 13.492)},
                        {"office3", 12463, 142.121, RGB(91.014, 91.135, 91.446)},
                        {"classroom", 5250, 402.480, RGB(3.7716, 3.7716, 3.4287)}};
  for (const auto& peer : peers) {
    SCOPED_TRACE(peer.name);
    ImportOptions o;
    o.one_sided = true;       // as RenderPark solves
    o.keep_duplicates = true;  // RenderPark keeps the classroom's 16 duplicates
    const std::string path = testing::shared_path(std::string("scenes/mgf/") + peer.name + ".mgf");
    HRAD_SKIP_UNLESS_PRESENT(path);
    const Scene s = load_scene(path, o);
    EXPECT_EQ(static_cast<long>(s.faces.size()), peer.faces);
    // The classroom has 564 quads up to 0.006 off their plane, which hrad cuts into two
    // triangles: folded, they have more area than the quad's projection (its Newell area),
    // which is what RenderPark counts.
    const double tol = std::string(peer.name) == "classroom" ? 2e-4 : kPeerTol;
    EXPECT_NEAR(area(s), peer.area, tol * peer.area);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(power(s)[c], peer.power[c], kPeerTol * peer.power[c]);
  }
}

// An independent count of office3's faces: its f lines plus each primitive's facets at 16
// segments (sphere 16 x 8, cylinder, cone and ring 16), from the file's keywords alone.
TEST(MgfScenes, Office3FacesAreItsFacesPlusTessellatedPrimitives) {
  const std::string path = testing::shared_path("scenes/mgf/office3.mgf");
  HRAD_SKIP_UNLESS_PRESENT(path);
  std::ifstream in(path);
  std::map<std::string, long> n;
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string k;
    s >> k;
    ++n[k];
  }
  const long expected = n["f"] + 128 * n["sph"] + 16 * (n["cyl"] + n["cone"] + n["ring"]);
  const Scene s = load_scene(path);
  long inputs = 0;
  for (const auto& f : s.faces) inputs += f.side == 0;
  EXPECT_EQ(inputs, expected);
  // MGF's default is two-sided; office3 never says otherwise.
  EXPECT_EQ(s.faces.size(), 2u * static_cast<std::size_t>(expected));
  EXPECT_EQ(s.groups.size(), 115u);
}

// ---- primitives: the tessellated area against the closed forms ----

// The area of a tessellated primitive has vertices on the exact surface: a circle of N segments
// is the inscribed N-gon. Its area is exact to rounding (1e-12); the continuous surface is
// larger by the stated factors (docs/formats.md).
constexpr double kRound = 1e-12;

double sinc(double x) { return std::sin(x) / x; }

Scene primitive(const std::string& line, int N = 16, const std::string& extra = "") {
  ImportOptions o;
  o.tessellation = N;
  return mgf(kGrey + "v c =\n\tp 1 2 3\n\tn 0 0 1\nv c2 =\n\tp 1 2 7\n" + extra + line + "\n", {}, o);
}

TEST(MgfPrimitives, SphereAreaAndOrientation) {
  for (int N : {8, 16, 64}) {
    SCOPED_TRACE(N);
    const double r = 2;
    const Scene s = primitive("sph c 2", N);
    const int M = N / 2;
    double exact = 0;  // the polytope: N trapezoids (triangles at the poles) a band
    for (int k = 0; k < M; ++k) {
      const double t0 = kPi * k / M, t1 = kPi * (k + 1) / M;
      const double p0 = r * std::sin(t0), p1 = r * std::sin(t1);
      const double dz = r * (std::cos(t0) - std::cos(t1));
      exact += N * (p0 + p1) * std::sin(kPi / N) *
               std::sqrt(dz * dz + std::pow((p0 - p1) * std::cos(kPi / N), 2));
    }
    EXPECT_NEAR(area(s), exact, kRound * exact);
    const double sphere = 4 * kPi * r * r;
    // docs/formats.md: 3.2% below at N = 16, about 8.2 / N^2 (12.4% at N = 8, 0.2% at 64).
    EXPECT_LT(sphere - area(s), 8.3 / (N * N) * sphere);
    EXPECT_GT(sphere - area(s), 7.9 / (N * N) * sphere);
    EXPECT_EQ(s.faces.size(), static_cast<std::size_t>(N * M));
    for (const auto& p : s.patches) EXPECT_GT((p.poly.centroid - Vec3(1, 2, 3)).dot(p.poly.normal), 0);
  }
  const Scene in = primitive("sph c -2");
  for (const auto& p : in.patches) EXPECT_LT((p.poly.centroid - Vec3(1, 2, 3)).dot(p.poly.normal), 0);
}

TEST(MgfPrimitives, CylinderConeRingTorusPrism) {
  const int N = 16;
  const double x = kPi / N;
  // Cylinder r = 0.5 from z = 3 to 7: 2 pi r h sinc(pi/N).
  const Scene cyl = primitive("cyl c 0.5 c2");
  EXPECT_NEAR(area(cyl), 2 * kPi * 0.5 * 4 * sinc(x), kRound);
  for (const auto& p : cyl.patches) {
    EXPECT_NEAR(p.poly.normal.z(), 0, 1e-15);
    EXPECT_GT((p.poly.centroid - Vec3(1, 2, p.poly.centroid.z())).dot(p.poly.normal), 0);
  }
  // Frustum r 1 -> 0.5 over h = 4: N trapezoids of sides 2 r sin(pi/N), slant between chord
  // midpoints sqrt(h^2 + (dr cos(pi/N))^2).
  const Scene cone = primitive("cone c 1 c2 0.5");
  EXPECT_NEAR(area(cone), N * 1.5 * std::sin(x) * std::hypot(4.0, 0.5 * std::cos(x)), kRound);
  // To an apex: triangles.
  const Scene apex = primitive("cone c 1 c2 0");
  EXPECT_NEAR(area(apex), N * std::sin(x) * std::hypot(4.0, std::cos(x)), kRound);
  for (const auto& p : apex.patches) EXPECT_EQ(p.poly.n, 3);
  // Ring (annulus 1..2) and disc, facing the vertex normal: pi (r1^2 - r0^2) sinc(2 pi / N).
  const Scene ring = primitive("ring c 1 2");
  EXPECT_NEAR(area(ring), kPi * 3 * sinc(2 * x), kRound);
  const Scene disc = primitive("ring c 0 2");
  EXPECT_NEAR(area(disc), kPi * 4 * sinc(2 * x), kRound);
  for (const auto& p : disc.patches) EXPECT_NEAR(p.poly.normal.z(), 1, 1e-15);
  // Torus rmin 1, rmax 3: R = 2, a = 1; each quad an isosceles trapezoid of parallel sides
  // 2 rho sin(pi/N) at the two radii rho = R + a cos(psi) of a tube segment, summed as for the
  // sphere's bands.
  const Scene torus = primitive("torus c 1 3");
  double exact = 0;
  for (int j = 0; j < N; ++j) {
    const double p0 = 2 + std::cos(2 * x * j), p1 = 2 + std::cos(2 * x * (j + 1));
    const double dz = std::sin(2 * x * (j + 1)) - std::sin(2 * x * j);
    exact += N * (p0 + p1) * std::sin(x) * std::sqrt(dz * dz + std::pow((p0 - p1) * std::cos(x), 2));
  }
  EXPECT_NEAR(area(torus), exact, kRound * exact);
  // Stated in docs/formats.md: 2.2% below 4 pi^2 R a at N = 16.
  EXPECT_NEAR(area(torus) / (4 * kPi * kPi * 2), 0.978, 1e-3);
  // Prism: a unit square extruded 2 (the spec's example, every face outward).
  const Scene prism = mgf(kGrey + kSquare + "prism a d c b 2\n");
  EXPECT_NEAR(area(prism), 2 + 4 * 2, kRound);
  EXPECT_EQ(prism.faces.size(), 6u);
  const Vec3 mid = centroid_of(prism);
  for (const auto& p : prism.patches) EXPECT_GT((p.poly.centroid - mid).dot(p.poly.normal), 0);
  EXPECT_NEAR(mid.z(), 1, 1e-15);  // extruded against the base's normal (a d c b faces -z)
  const Scene inward = mgf(kGrey + kSquare + "prism a d c b -2\n");
  const Vec3 mid2 = centroid_of(inward);
  for (const auto& p : inward.patches) EXPECT_LT((p.poly.centroid - mid2).dot(p.poly.normal), 0);
}

TEST(MgfPrimitives, TessellationSetsTheSegments) {
  EXPECT_EQ(primitive("cyl c 1 c2", 5).faces.size(), 5u);
  EXPECT_EQ(primitive("cyl c 1 c2", 64).faces.size(), 64u);
  EXPECT_NEAR(area(primitive("cyl c 1 c2", 4096)), 2 * kPi * 4, 2 * kPi * 4 * 1e-6);
}

// ---- transforms ----

TEST(MgfTransforms, NestedContextsApplyInnerFirst) {
  // Inner: rotate 90 about z; outer: translate (10, 0, 0), scale 2 (applied after the inner).
  const Scene s = mgf(kGrey + kSquare + "xf -t 10 0 0 -s 2\nxf -rz 90\nf a b c d\nxf\nxf\n");
  ASSERT_EQ(s.patches.size(), 1u);
  const Polygon& p = s.patches[0].poly;
  // b = (1,0,0) -> rz 90 -> (0,1,0) -> +10 -> (10,1,0) -> *2 -> (20,2,0).
  EXPECT_LT((p.v[1] - Vec3(20, 2, 0)).norm(), 1e-14);
  EXPECT_NEAR(p.area, 4, 1e-14);
  EXPECT_NEAR(p.normal.z(), 1, 1e-15);
}

TEST(MgfTransforms, MirrorKeepsTheMirroredFront) {
  const Scene s = mgf(kGrey + kSquare + "xf -mz\nf a b c d\nxf\n");
  ASSERT_EQ(s.patches.size(), 1u);
  // The square faced +z; mirrored in z it still lies in z = 0 but its mirror image faces -z.
  EXPECT_NEAR(s.patches[0].poly.normal.z(), -1, 1e-15);
}

TEST(MgfTransforms, RepeatAndArrays) {
  // -i 3 -rz 30 is -rz 90.
  const Scene r = mgf(kGrey + kSquare + "xf -i 3 -rz 30\nf a b c d\nxf\n");
  EXPECT_LT((r.patches[0].poly.v[1] - Vec3(0, 1, 0)).norm(), 1e-14);
  // The spec's 3 x 5 grid: offset (1, 1, 10), steps 3 in x and 3 in y.
  const Scene g = mgf(kGrey + kSquare + "xf -t 1 1 10 -a 3 -t 3 0 0 -a 5 -t 0 3 0\nf a b c d\nxf\n");
  ASSERT_EQ(g.faces.size(), 15u);
  std::vector<std::pair<double, double>> corners;
  for (const auto& p : g.patches) corners.push_back({p.poly.v[0].x(), p.poly.v[0].y()});
  std::sort(corners.begin(), corners.end());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 5; ++j) {
      EXPECT_NEAR(corners[i * 5 + j].first, 1 + 3 * i, 1e-14);
      EXPECT_NEAR(corners[i * 5 + j].second, 1 + 3 * j, 1e-14);
    }
  }
  for (const auto& p : g.patches) EXPECT_NEAR(p.poly.v[0].z(), 10, 1e-14);
  // An array nested in an array: 2 x 3 instances of a 2-instance array.
  const Scene n = mgf(kGrey + kSquare +
                      "xf -a 2 -t 0 0 5\nxf -a 3 -t 2 0 0\nxf -a 2 -t 0 2 0\nf a b c d\nxf\nxf\nxf\n");
  EXPECT_EQ(n.faces.size(), 12u);
  EXPECT_TRUE(n.warnings.empty()) << all(n.warnings);
}

// ---- includes ----

TEST(MgfIncludes, RelativePathsAndTransforms) {
  const std::map<std::string, std::string> files = {
      {"dir/parts/square.mgf", kSquare + "f a b c d\ni more/tri.mgf -t 0 0 1\n"},
      {"dir/parts/more/tri.mgf", "v t1 =\n\tp 0 0 0\nv t2 =\n\tp 1 0 0\nv t3 =\n\tp 0 1 0\nf t1 t2 t3\n"}};
  const Scene s = mgf(kGrey + "i parts/square.mgf -t 5 0 0\ni parts/square.mgf -rz 90 -t 0 0 3\n", files);
  ASSERT_EQ(s.faces.size(), 4u) << all(s.warnings);
  ASSERT_EQ(s.files.size(), 3u);
  EXPECT_EQ(s.files[1], "dir/parts/square.mgf");
  EXPECT_EQ(s.files[2], "dir/parts/more/tri.mgf");
  // First include: square at x + 5; its triangle at x + 5, z + 1.
  EXPECT_LT((s.patches[0].poly.v[1] - Vec3(6, 0, 0)).norm(), 1e-14);
  EXPECT_LT((s.patches[1].poly.v[1] - Vec3(6, 0, 1)).norm(), 1e-14);
  // Second: rotated 90 about z, then up 3; the triangle's -t 0 0 1 comes first: z = 4.
  EXPECT_LT((s.patches[3].poly.v[1] - Vec3(0, 1, 4)).norm(), 1e-14);
  EXPECT_EQ(s.faces[1].file, 2);
  EXPECT_EQ(s.faces[1].line, 7);
}

TEST(MgfIncludes, ErrorsNameTheIncludedFileAndLine) {
  const std::map<std::string, std::string> files = {{"dir/bad.mgf", kSquare + "f a b nope\n"}};
  const std::string e = error_of(kGrey + "\ni bad.mgf\n", files);
  EXPECT_TRUE(contains(e, "dir/bad.mgf:9: unknown vertex 'nope'")) << e;
  const std::string missing = error_of(kGrey + "i gone.mgf\n");
  EXPECT_TRUE(contains(missing, "dir/main.mgf:5: cannot read the included file 'dir/gone.mgf'"))
      << missing;
  const std::string self = error_of("i main.mgf\n", {{"dir/main.mgf", "i main.mgf\n"}});
  EXPECT_TRUE(contains(self, "nest deeper")) << self;
}

TEST(MgfIncludes, AFileIncludedTwiceHasItsDuplicatesDropped) {
  const std::map<std::string, std::string> files = {{"dir/sq.mgf", kSquare + "f a b c d\nf b c d a\n"}};
  const Scene s = mgf(kGrey + "i sq.mgf\ni sq.mgf\n", files);
  EXPECT_EQ(s.faces.size(), 1u);
  ASSERT_EQ(s.warnings.size(), 1u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "3 coincident duplicate faces")) << s.warnings[0];
  ImportOptions keep;
  keep.keep_duplicates = true;
  EXPECT_EQ(mgf(kGrey + "i sq.mgf\ni sq.mgf\n", files, keep).faces.size(), 4u);
}

// ---- faces with holes, seams, sides ----

TEST(MgfFaces, FaceWithHoles) {
  const std::string v =
      "v o1 =\n\tp 0 0 0\nv o2 =\n\tp 4 0 0\nv o3 =\n\tp 4 4 0\nv o4 =\n\tp 0 4 0\n"
      "v h1 =\n\tp 1 1 0\nv h2 =\n\tp 2 1 0\nv h3 =\n\tp 2 2 0\nv h4 =\n\tp 1 2 0\n"
      "v k1 =\n\tp 3 3 0\nv k2 =\n\tp 3.5 3 0\nv k3 =\n\tp 3.5 3.5 0\n";
  // Holes in either order: the importer runs them against the outline.
  const Scene s = mgf(kGrey + v + "fh o1 o2 o3 o4 - h1 h2 h3 h4 - k3 k2 k1\n");
  ASSERT_EQ(s.faces.size(), 1u);
  EXPECT_NEAR(area(s), 16 - 1 - 0.125, 1e-13);
  for (const auto& p : s.patches) EXPECT_NEAR(p.poly.normal.z(), 1, 1e-15);
  // No triangle covers a hole: their centroids lie outside both.
  for (const auto& p : s.patches) {
    const Vec3 c = p.poly.centroid;
    EXPECT_FALSE(c.x() > 1 && c.x() < 2 && c.y() > 1 && c.y() < 2);
  }
  // The same by a seam in an `f` (MGF 1.0's way).
  const Scene seam = mgf(kGrey + v + "f o1 o2 o3 o4 h4 h3 h2 h1 h4 o4\n");
  EXPECT_NEAR(area(seam), 15, 1e-13);
  const std::string e = error_of(kGrey + v + "fh o1 o2 o3 o4 -\n");
  EXPECT_TRUE(contains(e, "dir/main.mgf:27: hole 1 of 'fh' needs at least three")) << e;
}

TEST(MgfFaces, SidesTwoIsTwoFacesBackToBack) {
  const std::string two = "m w =\n\tc\n\trd 0.5\n\tsides 2\n";
  const Scene s = mgf(two + kSquare + "f a b c d\n");
  ASSERT_EQ(s.faces.size(), 2u);
  EXPECT_EQ(s.faces[0].side, 0);
  EXPECT_EQ(s.faces[1].side, 1);
  EXPECT_EQ(s.faces[0].input_face, s.faces[1].input_face);
  const Polygon &f = s.patches[0].poly, &b = s.patches[1].poly;
  EXPECT_EQ(f.normal, -b.normal);
  EXPECT_EQ(f.area, b.area);
  EXPECT_EQ(s.patches[1].rho[0], s.patches[0].rho[0]);
  // MGF's default is two-sided; --one-sided overrides it, and --two-sided makes sides 1 two.
  EXPECT_EQ(mgf("m w =\n\trd 0.5\n" + kSquare + "f a b c d\n").faces.size(), 2u);
  ImportOptions one;
  one.one_sided = true;
  EXPECT_EQ(mgf(two + kSquare + "f a b c d\n", {}, one).faces.size(), 1u);
  ImportOptions both;
  both.two_sided = true;
  EXPECT_EQ(mgf(kGrey + kSquare + "f a b c d\n", {}, both).faces.size(), 2u);
  // A two-sided face given again reversed is its own back: a duplicate.
  const Scene again = mgf(two + kSquare + "f a b c d\nf d c b a\n");
  EXPECT_EQ(again.faces.size(), 2u);
  // A split face keeps its triangles back to back.
  const Scene hex = mgf(two + kSquare + "v e =\n\tp 0.5 1.5 0\nf a b c e d\n");
  ASSERT_EQ(hex.faces.size(), 2u);
  EXPECT_NEAR(hex.faces[0].area, 1.25, 1e-15);
  for (int k = hex.faces[1].first_patch; k < hex.faces[1].first_patch + hex.faces[1].num_patches; ++k)
    EXPECT_NEAR(hex.patches[k].poly.normal.z(), -1, 1e-15);
}

// ---- colours and emission ----

TEST(MgfColour, GreyIsEqualChannelsAndEdIsLuminousEmittance) {
  // ed 183.07 lm/m^2 of white is E = 1 W/m^2 in every channel (kWhiteEfficacy).
  const Scene s = mgf("m lamp =\n\tc\n\ted 183.07\n\tsides 1\n" + kSquare + "f a b c d\n");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.patches[0].E[c], 1, 1e-12);
  EXPECT_NEAR(s.materials[0].Ke[0], 1 / kPi, 1e-12);
  const Scene g = mgf(kGrey + kSquare + "f a b c d\n");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(g.patches[0].rho[c], 0.5, 1e-12);
}

TEST(MgfColour, LuminanceIsKeptOnThePrimaries) {
  // A coloured rd keeps its luminance: Y = 0.2651 R + 0.6701 G + 0.0648 B (Radiance's
  // primaries, white E), to the 4 digits those coefficients have.
  const RGB c = chromaticity_to_rgb({0.4, 0.35}, 0.3);
  EXPECT_NEAR(0.2651 * c[0] + 0.6701 * c[1] + 0.0648 * c[2], 0.3, 1e-4);
  // The primaries themselves.
  const RGB red = chromaticity_to_rgb({0.640, 0.330}, 1);
  EXPECT_NEAR(red[1], 0, 1e-12);
  EXPECT_NEAR(red[2], 0, 1e-12);
  EXPECT_NEAR(red[0], 1 / 0.2651, 1e-3);
}

TEST(MgfColour, BlackBodySpectrumAndMix) {
  // CIE illuminant A is a black body at 2856 K: (0.44757, 0.40745). The fitted matching
  // functions are good to about 0.002 in a chromaticity.
  const Chromaticity a = blackbody_chromaticity(2856);
  EXPECT_NEAR(a.x, 0.44757, 2e-3);
  EXPECT_NEAR(a.y, 0.40745, 2e-3);
  const Chromaticity d = blackbody_chromaticity(6504);
  EXPECT_NEAR(d.x, 0.3135, 2e-3);
  // A flat spectrum is the equal-energy white E.
  const Chromaticity e = spectrum_chromaticity(380, 780, {1, 1, 1});
  EXPECT_NEAR(e.x, 1.0 / 3, 2e-3);
  EXPECT_NEAR(e.y, 1.0 / 3, 2e-3);
  // cmix adds XYZ at the given luminances: equal parts of two colours.
  const Chromaticity m = mix_chromaticities({1, 1}, {{0.6, 0.3}, {0.2, 0.4}});
  const double X = 0.6 / 0.3 + 0.2 / 0.4, Z = 0.1 / 0.3 + 0.4 / 0.4;
  EXPECT_NEAR(m.x, X / (X + 2 + Z), 1e-15);
  EXPECT_NEAR(m.y, 2 / (X + 2 + Z), 1e-15);
  // Through the file: named colours, cmix, cct, cspec.
  const Scene s = mgf(
      "c red =\n\tcxy 0.6 0.3\nc blue =\n\tcxy 0.2 0.4\nm w =\n\tc\n\t\tcmix 1 red 1 blue\n\trd "
      "0.4\n\tsides 1\nm k =\n\tc\n\t\tcct 2856\n\ted 100\n\tsides 1\nm sp =\n\tc\n\t\tcspec 380 "
      "780 1 1\n\trd 0.2\n\tsides 1\n" +
      kSquare + "m w\nf a b c d\nm k\nf a d c b\nm sp\nv e =\n\tp 0 0 1\nf a b e\n");
  ASSERT_EQ(s.faces.size(), 3u);
  EXPECT_LT((s.patches[0].rho - chromaticity_to_rgb(m, 0.4)).abs().maxCoeff(), 1e-12);
  EXPECT_LT((s.patches[1].E - chromaticity_to_rgb(a, 100 / kWhiteEfficacy)).abs().maxCoeff(), 1e-12);
  EXPECT_NEAR(s.patches[2].rho.mean(), 0.2, 0.01);
}

TEST(MgfColour, NonDiffusePartsAreReported) {
  const Scene s = mgf("m shiny =\n\tc\n\trd 0.3\n\trs 0.2 0.05\n\tts 0.1 0\n\tsides 1\n" + kSquare +
                      "f a b c d\n");
  ASSERT_EQ(s.warnings.size(), 1u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "at most 0.3 of the light")) << s.warnings[0];
}

// ---- RenderPark's reading rules ----

// An entity MGF's parser does not know is skipped, as RenderPark does (a real office file has a
// bare path inside a comment block): the rest is read, one warning gives the count and the first.
TEST(MgfRules, UnknownEntitiesAreSkippedCountedAndListed) {
  const Scene s = mgf(kGrey + "/usr/people/room_table.rad\n" + kSquare + "bogus 1 2\n" +
                      "f a b c d\nbogus\n");
  ASSERT_EQ(s.faces.size(), 1u);
  ASSERT_TRUE(s.mgf);
  EXPECT_EQ(s.mgf->unknown_entities, 3);
  ASSERT_EQ(s.mgf->unknown.size(), 2u);
  EXPECT_EQ(s.mgf->unknown[0].entity, "/usr/people/room_table.rad");
  EXPECT_EQ(s.mgf->unknown[0].count, 1);
  EXPECT_EQ(s.mgf->unknown[0].line, 5);
  EXPECT_EQ(s.mgf->unknown[1].entity, "bogus");
  EXPECT_EQ(s.mgf->unknown[1].count, 2);
  EXPECT_EQ(s.mgf->unknown[1].line, 14);
  ASSERT_EQ(s.warnings.size(), 1u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "dir/main.mgf:5: 3 entities of 2 kind(s)")) << s.warnings[0];
}

// A face that makes no polygon is skipped and counted, as RenderPark skips a degenerate face
// and reads on: fewer than three vertices, fewer than three distinct ones, collinear ones.
TEST(MgfRules, FacesThatMakeNoPolygonAreSkipped) {
  const Scene s = mgf(kGrey + kSquare + "f a b\nf a b a\nv e =\n\tp 2 0 0\nf a b e\nf a b c d\n");
  ASSERT_EQ(s.faces.size(), 1u);
  EXPECT_EQ(s.faces[0].line, 18);
  EXPECT_EQ(s.mgf->faces_skipped, 3);
  EXPECT_EQ(s.mgf->skipped_line, 13);
  ASSERT_EQ(s.warnings.size(), 1u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "3 face(s) make no polygon and were skipped")) << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[0], "dir/main.mgf:13: a face needs at least three vertices"))
      << s.warnings[0];
  // Nothing else: still an error.
  EXPECT_TRUE(contains(error_of(kGrey + kSquare + "f a b a\n"), "dir/main.mgf: the file has no faces"));
}

// cspec samples may be negative (MGF's illums.mgf: the CIE daylight basis S1, S2, to be mixed
// by cmix with weights of either sign); only the colour a material uses must be in the gamut.
TEST(MgfRules, NegativeSpectralSamplesAndWeightsAreAccepted) {
  // A nearly flat spectrum whose last sample, at 780 nm where the matching functions are below
  // 1e-4 of their peak, is negative: white to the fit's 0.002.
  const Chromaticity c = spectrum_chromaticity(380, 780, {1, 1, 1, 1, -0.8});
  EXPECT_NEAR(c.x, 1.0 / 3, 2e-3);
  EXPECT_NEAR(c.y, 1.0 / 3, 2e-3);
  // A spectrum of negative luminance keeps X / (X + Y + Z): the same xy as its negative.
  const Chromaticity n = spectrum_chromaticity(380, 780, {-0.2, -1, -0.4});
  const Chromaticity p = spectrum_chromaticity(380, 780, {0.2, 1, 0.4});
  EXPECT_NEAR(n.x, p.x, 1e-12);
  EXPECT_NEAR(n.y, p.y, 1e-12);
  EXPECT_THROW(spectrum_chromaticity(380, 780, {0, 0, 0}), std::invalid_argument);
  // 1.2 parts white less 0.2 parts red, in XYZ at those luminances.
  const Chromaticity m = mix_chromaticities({1.2, -0.2}, {{1.0 / 3, 1.0 / 3}, {0.6, 0.3}});
  const double X = 1.2 - 0.2 * 0.6 / 0.3, Z = 1.2 - 0.2 * 0.1 / 0.3;
  EXPECT_NEAR(m.x, X / (X + 1 + Z), 1e-15);
  EXPECT_NEAR(m.y, 1 / (X + 1 + Z), 1e-15);
  // Through the file: a basis spectrum with negative samples, mixed, used; no warning.
  const Scene s = mgf(
      "c s0 =\n\tcspec 380 780 1 1 1\nc s1 =\n\tcspec 380 780 0.5 0.1 -0.3\nm day =\n\tc\n"
      "\t\tcmix 1 s0 0.05 s1\n\trd 0.5\n\tsides 1\n" + kSquare + "f a b c d\n");
  ASSERT_EQ(s.faces.size(), 1u);
  EXPECT_TRUE(s.warnings.empty()) << all(s.warnings);
  EXPECT_EQ(s.mgf->colours_clipped, 0);
  EXPECT_GT(s.patches[0].rho.minCoeff(), 0.4);
  // The same basis spectrum alone as a material's colour leaves the gamut: clipped at 0, reported.
  const Scene clipped = mgf("m b =\n\tc\n\t\tcspec 380 780 -1 0.2 1\n\trd 0.1\n\tsides 1\n" +
                            kSquare + "f a b c d\n");
  EXPECT_EQ(clipped.mgf->colours_clipped, 1);
  EXPECT_GE(clipped.patches[0].rho.minCoeff(), 0.0);
  ASSERT_EQ(clipped.warnings.size(), 1u) << all(clipped.warnings);
  EXPECT_TRUE(contains(clipped.warnings[0], "dir/main.mgf:14: material 'b': a colour is outside "
                                            "the RGB gamut"))
      << clipped.warnings[0];
}

// RenderPark: where the largest channel of Rd + Rs reaches 1, Rd and Rs are scaled so that it is
// 1 - 1e-6. cube.mgf's red wall: rd 0.29 of (0.5, 0.3) with a white rs 0.4.
TEST(MgfRules, ReflectanceReachingOneIsScaledBelowIt) {
  const Scene s = mgf(
      "m red =\n\tc\n\t\tcxy 0.5 0.3\n\trd 0.29\n\tc\n\t\tcxy 0.333333 0.333333\n\trs 0.4 "
      "0.01\n\tsides 1\nm grey =\n\tc\n\trd 0.6\n\trs 0.4 0\n\tsides 1\nm dull =\n\tc\n\trd "
      "0.6\n\trs 0.3 0\n\tsides 1\n" + kSquare + "m red\nf a b c d\nm grey\nf a d c b\nm dull\n"
      "v e =\n\tp 0 0 1\nf a b e\n");
  ASSERT_EQ(s.faces.size(), 3u);
  const RGB rd = chromaticity_to_rgb({0.5, 0.3}, 0.29);
  const RGB rs = chromaticity_to_rgb({0.333333, 0.333333}, 0.4);
  const double most = (rd + rs).maxCoeff();
  ASSERT_GT(most, 1.2);  // the red channel: 0.824 + 0.4
  EXPECT_LT((s.patches[0].rho - rd * (1 - 1e-6) / most).abs().maxCoeff(), 1e-12);
  // RenderPark's figure for this wall, to its 3 digits (docs: peers).
  EXPECT_NEAR(s.patches[0].rho[0], 0.673, 5e-4);
  EXPECT_NEAR(s.patches[0].rho[1], 0.072, 5e-4);
  EXPECT_NEAR(s.patches[0].rho[2], 0.156, 5e-4);
  // Grey 0.6 + 0.4 is exactly 1: scaled to 0.6 (1 - 1e-6); 0.6 + 0.3 is left alone.
  EXPECT_LT((s.patches[1].rho - RGB::Constant(0.6 * (1 - 1e-6))).abs().maxCoeff(), 1e-12);
  EXPECT_LT((s.patches[2].rho - RGB::Constant(0.6)).abs().maxCoeff(), 1e-12);
  EXPECT_EQ(s.mgf->materials_scaled, 2);
  int scaled = 0;
  for (const auto& w : s.warnings) scaled += contains(w, "rd + rs reaches");
  EXPECT_EQ(scaled, 2) << all(s.warnings);
  EXPECT_TRUE(contains(all(s.warnings), "dir/main.mgf:28: material 'red': rd + rs reaches"))
      << all(s.warnings);
}

// ---- errors ----

TEST(MgfErrors, NameFileAndLine) {
  const std::pair<std::string, std::string> cases[] = {
      {"f a b c\n", "main.mgf:1: unknown vertex 'a'"},
      {kGrey + "v a =\n\tp 0 0\n", "main.mgf:6: 'p' needs three numbers"},
      {kGrey + "v a =\n\tp 0 0 x\n", "main.mgf:6: cannot read 'x' as a number"},
      {kGrey + "rd 1.5\n", "main.mgf:5: 'rd' 1.5 is above 1"},
      {kGrey + "xf -q 1\n", "main.mgf:5: unknown transform option '-q'"},
      {kGrey + "xf -t 1 2\n", "main.mgf:5: transform option '-t' needs 3 values"},
      {kGrey + "xf\n", "main.mgf:5: 'xf' ends a transform context, but none is open"},
      {kGrey + "o\n", "main.mgf:5: 'o' ends an object, but none is open"},
      {kGrey + "cspec 380 780 0 0\n", "main.mgf:5: the spectrum has no luminance"},
      {kGrey + "m nope\n", "main.mgf:5: 'nope' is not defined"},
      {kGrey + kSquare + "ring a 0 1\n", "main.mgf:13: vertex 'a' needs a normal"},
      {kGrey + kSquare + "cyl a 1 a\n", "main.mgf:13: the two end vertices coincide"},
      {kGrey + kSquare + "sides 3\n", "main.mgf:13: 'sides' is 1 or 2"},
      {kGrey + "c\n\tcxy 0.7 0.5\n", "main.mgf:6: chromaticity (0.7, 0.5) is not a colour"},
      {kGrey + kSquare + "xf -a 0 -t 1 0 0\n", "main.mgf:13: -a needs a whole number"},
      {kGrey, "main.mgf: the file has no faces"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string e = error_of(text);
    EXPECT_TRUE(contains(e, "dir/" + expected)) << expected << "\ngot: " << e;
  }
}

TEST(MgfErrors, LoadSceneReadsMgfByItsExtension) {
  try {
    load_scene("/nonexistent/room.mgf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "/nonexistent/room.mgf")) << e.what();
  }
}

}  // namespace
}  // namespace hrad
