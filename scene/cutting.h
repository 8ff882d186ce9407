// The cutting half of scene conditioning (Baum, Mann, Smith and Winget 1991, "Making radiosity
// usable: automatic preprocessing and meshing techniques for the generation of accurate
// radiosity solutions": surfaces are split along their intersections and contacts before
// meshing, so that no element straddles a contact line).
//
// Where the outline of a patch lies on another patch (a wall standing on a floor, a box on a
// table, a partition ending on a ceiling), where two patches cross, and where coplanar patches
// overlap, the patch it lies on is cut along those segments, so that each of its pieces is
// wholly on one side. The cuts are exact 2D predicates and constructions in the patch's plane
// (cutting_cgal.cpp, the only door to CGAL here); the pieces are triangles and convex quads.
// Which pieces no point of the scene can see is decided by rays, over Embree, in
// kernels/conditioning.h, which calls this and is what the commands call.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace hrad {

// A vertex of another patch within this distance, relative to the larger patch's size, of a
// patch's plane counts as on it, for contacts only: scene files print 6 or 7 digits, and a
// wall meant to stand on a floor may miss its plane by a rounding. (Front and behind, in every
// other stage, are kPlaneTolerance's.)
inline constexpr double kContactTolerance = 1e-7;

// The contact tolerance of a patch as a length: kContactTolerance of its size, and never less
// than the rounding of its coordinates (far from the origin a cut piece that thin is a shape
// the doubles cannot hold).
inline double contact_tolerance(const Polygon& a) {
  const double relative = kContactTolerance * polygon_size(a), rounding = coordinate_rounding(a);
  return relative > rounding ? relative : rounding;
}

// The hierarchy's default minimum element area, as a fraction of the scene's area (--min-area,
// HierarchicalOptions::min_area): here, the lowest stage that uses it, so that conditioning
// and refinement share one number.
inline constexpr double kMinAreaFraction = 2e-4;

// The least area of a strip when a long piece is cut into strips about as long as wide, as a
// fraction of the scene's area: the hierarchy's default minimum element area, so that squaring
// up never makes pieces the default refinement could not have made.
inline constexpr double kShapeMinArea = kMinAreaFraction;

// How a piece of the cut scene may be hidden (kernels/conditioning.cpp decides by rays).
enum class HiddenTest : uint8_t {
  kNone,             // kept: an uncut patch out of every contact, or an emitter
  kOnlyBacks,        // cut out of a patch: hidden if every way from it ends at a surface's back
                     // (the floor under a box); a ray that leaves the scene sees out
  kNoFrontOrEscape,  // back to back with a coplanar patch (a box's bottom on a floor): hidden if
                     // no way from it ends at a front; leaving the scene counts as unseen,
                     // since it looks into the other patch's back
  kCovered,          // lies on a coplanar patch of a smaller face facing the same way (a picture
                     // on a wall): left out, or every link would count the light there twice
};

// Cuts every patch of the scene along its contact and crossing segments, in place: patches
// become the pieces, each face keeps its order and index and holds its pieces (finish_scene is
// called again). Returns each new patch's hidden test; fills the report's cutting fields
// (patches_before/after, contact_pairs, segments, patches_cut, faces_cut, area_before,
// seconds_cut). The same scene gives the same pieces in the same order, at any thread count.
std::vector<HiddenTest> cut_along_contacts(Scene& scene, ConformReport& report);

// One line for a summary: what was cut and what left out.
std::string conform_summary(const ConformReport& report);

}  // namespace hrad
