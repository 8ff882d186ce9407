// Checks on the input geometry that need exact arithmetic: which faces pass through or
// overlap each other (a light-leak risk). The only door to CGAL (intersections_cgal.cpp);
// no CGAL type crosses this header.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "scene/geometry.h"

namespace hrad {

// One triangle of an input face. Edge k runs from v[k] to v[(k + 1) % 3]; on_outline[k] says
// whether it lies on the face's outline (false for a diagonal added when the face was cut into
// triangles), since only the outline may touch another face without a warning.
struct FaceTriangle {
  std::array<Vec3, 3> v;
  int face = -1;
  std::array<bool, 3> on_outline{true, true, true};
};

enum class FaceContact {
  kCrossing,         // the interiors of two non-coplanar faces cross along a segment
  kCoplanarOverlap,  // two coplanar faces share a region of positive area
};

struct FaceIntersection {
  int face_a = -1, face_b = -1;  // face_a < face_b
  FaceContact contact = FaceContact::kCrossing;
};

// Every pair of distinct faces whose interiors meet, once, sorted by (face_a, face_b). Faces that
// merely touch (share an edge or a vertex, or meet only along the outline of one of them) are not
// reported, nor crossings that stay within a relative 1e-5 of either face's outline (vertices
// that were meant to coincide but were printed with too few digits). Exact predicates and
// constructions, so an exact touch is never mistaken for a crossing.
// The search stops once kMaxFaceIntersections pairs are found: a few hundred faces that all
// overlap would otherwise cost hundreds of thousands of exact intersections (a hang found by
// fuzzing), and a list that long says no more than its first entries.
inline constexpr std::size_t kMaxFaceIntersections = 100;
std::vector<FaceIntersection> find_face_intersections(const std::vector<FaceTriangle>& triangles);

}  // namespace hrad
