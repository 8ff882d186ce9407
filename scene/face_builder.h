// The one place where input polygons become faces and patches, for every importer (OBJ, MGF):
// the checks (distinct vertices, zero area, a simple outline), triangulation by ear clipping of
// faces that are not triangles or convex planar quads, holes joined to their outline, two-sided
// surfaces as two faces back to back, coincident duplicates dropped, and the scene-wide checks
// at the end (faces passing through each other, faces that seem oriented at random).
//
// Near-planar quads are made planar here, once: a quad within kPlanarTolerance of its plane is
// projected onto its best-fit plane (the Newell normal through the vertex centroid), so no later
// stage sees a quad whose vertices are off its plane (the point-to-polygon kernel assumes a
// planar polygon). A quad beyond the tolerance is cut into triangles.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "util/check.h"
#include "scene/intersections.h"
#include "scene/scene.h"

namespace hrad {

// Relative to a face's size (its bounding-box diagonal): a quad off its plane by more than
// kPlanarTolerance is cut into triangles (within it, it is projected onto its plane); a face
// whose area vector is below kZeroArea * size^2 is degenerate.
inline constexpr double kPlanarTolerance = 1e-6;
inline constexpr double kZeroArea = 1e-12;
// A projection that moves a vertex by more than this (relative) is counted in the warning.
inline constexpr double kReportedPlanarMove = 1e-9;
// Above this a scene converges slowly and small errors in F are amplified by 1 / (1 - rho).
inline constexpr double kHighReflectance = 0.95;

// Where a statement is: an index into Scene::files and a line.
struct Site {
  int file = 0;
  int line = 0;
};

class FaceBuilder {
 public:
  FaceBuilder(Scene& scene, const ImportOptions& options);

  // The index of a file in Scene::files, added on first use.
  int file_index(const std::string& name);

  InputError error(const Site& at, const std::string& what) const;
  std::string warning(const Site& at, const std::string& what) const;
  void warn(const Site& at, const std::string& what);
  // "line N" in the same file as from, "FILE:N" otherwise.
  std::string other_place(const Site& from, const Site& other) const;

  // One input polygon, counter-clockwise seen from its front. two_sided: the surface reflects
  // and receives on both sides (ImportOptions override it). seams: a vertex may be visited
  // twice where the outline runs along a seam to a hole and back (MGF `f`); otherwise that is
  // an error.
  void add(const Site& at, const std::vector<Vec3>& outline, int material, int group,
           bool two_sided, bool seams = false);
  // A polygon with holes (MGF `fh`): each hole is joined to the outline by a seam that crosses
  // no edge, then the whole is cut into triangles.
  void add_with_holes(const Site& at, const std::vector<Vec3>& outer,
                      const std::vector<std::vector<Vec3>>& holes, int material, int group,
                      bool two_sided);

  // The scene-wide checks and summaries, then finish_scene. Throws if no face was added.
  void finish();

  int input_faces() const { return input_faces_; }

 private:
  void add_side(const Site& at, const std::vector<Vec3>& p,
                const std::vector<std::array<int, 3>>* cut, int material, int group, int side,
                int input_face = -1);
  // True for a coincident duplicate (dropped). Otherwise records the face; *back_of is then
  // the input face of a one-sided face this one is the reverse of (-1: none), whose back it
  // becomes (a two-sided export's reversed twin).
  bool is_duplicate(const Site& at, const std::vector<Vec3>& p, bool two_sided, int* back_of);
  void check_orientation();

  Scene& scene_;
  ImportOptions options_;
  int input_faces_ = 0;
  std::vector<FaceTriangle> triangles_;  // fronts only, for the crossing check
  std::vector<int> surface_;             // per face: the surface it is a side of
  int surfaces_ = 0;
  // Coincident faces: outline (canonical rotation) -> surface and the face's site.
  struct Seen {
    int surface;
    Site at;
    int input_face;  // its input face: a reversed twin becomes that surface's back
    bool has_back;   // two-sided already, or a reversed twin became its back
  };
  std::map<std::vector<std::array<double, 3>>, Seen> seen_;
  long duplicates_ = 0;
  long twins_ = 0;  // faces made the back of the face they reverse
  Site first_twin_, first_twin_of_;
  Site first_duplicate_, first_duplicate_of_;
  long projected_ = 0;
  double largest_move_ = 0;
  Site largest_move_at_;
  long splits_ = 0;
};

}  // namespace hrad
