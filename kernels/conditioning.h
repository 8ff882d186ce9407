// Scene conditioning (Baum, Mann, Smith and Winget 1991): cut the faces along their contacts
// and crossings (scene/cutting.h, exact, CGAL), then leave out the pieces no point of the scene
// can see, by rays over Embree. On by default in every command that takes a scene
// (`--no-conform` to compare); a face's results are then over its visible pieces.
#pragma once

#include "scene/cutting.h"
#include "scene/scene.h"

namespace hrad {

// A piece is tested by rays from its centroid and from the points halfway to its corners, in
// kConformTestDirections fixed directions about its normal (cosine-distributed on the
// hemisphere, Fibonacci-spaced, the grazing ones left out). The answer does not depend on the
// threads. A piece that sees the scene only through a gap narrower than these rays resolve can
// be taken for hidden: the energy-balance check (solvers/energy_balance.h) would show its loss.
inline constexpr int kConformTestDirections = 48;

// Cuts and leaves out in place (faces keep their order and index; a face with no visible piece
// keeps zero patches and area 0), sets scene.conform and returns the same report. Emitters are
// never left out.
const ConformReport& conform_scene(Scene& scene);

}  // namespace hrad
