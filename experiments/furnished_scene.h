// A generated furnished room with the defects real office exports have, for tests and fuzzing:
// a closed room (floor, ceiling and four walls, tiled into quads) lit by thin ceiling slabs
// (0.5 mm thick, just below the ceiling), and furniture rotated by random angles about z:
// tables whose legs pierce the floor and the table top, chairs whose seat, back and legs cross
// and share a vertex, keyboards whose keys sink into the body, monitors and books lying on the
// table tops (touching exactly), cables piercing the table tops, and shelves standing on the
// floor with their backs in the plane of a wall, full of books standing on the boards. Every
// face can be written twice, the second reversed, as two-sided exports do; some reflectances
// are exactly max_reflectance, as RenderPark's MGF rule makes them.
//
// Coordinates are metres written in full double precision (%.17g), z up; contacts meant to be
// exact are exact in the file (the same doubles on both sides). Pieces are added until the face
// count nears the target; the room grows with the target. The same parameters give the same
// text; no transcendental function is used, so the text does not depend on the maths library
// (a build that fuses multiplies and adds, e.g. with -march=native, rounds differently).
#pragma once

#include <cstdint>
#include <string>

namespace hrad {

constexpr long kFurnishedMinFaces = 100, kFurnishedMaxFaces = 30000;

struct FurnishedSceneParams {
  // Target face count as written (reversed twins included), kFurnishedMinFaces to
  // kFurnishedMaxFaces; the scene has it within 15%.
  long faces = 1000;
  uint64_t seed = 1;
  bool two_sided = true;  // every face also written reversed ("f d c b a" after "f a b c d")
  // The largest Kd component of any material, in [0.05, 1]; the ceiling has it in every channel
  // and other channels get it at random (RenderPark's MGF rule gives 0.999999 where rd + rs >= 1).
  double max_reflectance = 0.999999;
};

// The OBJ text, its materials from `mtllib MTLLIB` (the text of furnished_scene_mtl() for the
// same parameters). Both throw InputError if faces or max_reflectance is out of range.
std::string furnished_scene_obj(const FurnishedSceneParams& p,
                                const std::string& mtllib = "furnished.mtl");
// 6 to 10 diffuse materials drawn from the seed in [0.05, max_reflectance], and `light` (Kd 0,
// Ke 3).
std::string furnished_scene_mtl(const FurnishedSceneParams& p);

}  // namespace hrad
