// A generated scene family for scale series (issue 13, clustering): a hall with n boxes. The
// hall is a closed rectangular room whose floor, ceiling and walls are tiled into quads of one
// cell (so its own faces grow with the scene); one ceiling tile in nine is a lamp. The boxes
// (5 faces each, open at the bottom) stand on the floor, one to a cell of a jittered grid,
// about one in six stacked on another box, some pairs pushed together until they touch along a
// vertical edge. The hall grows with n at a constant density of boxes per floor area, so the
// face count goes from 10^3 to 10^6 and beyond by the one parameter n, while what a face sees
// stays alike.
//
// Geometry is in integer millimetres (written as metres with three decimals), y up, so that
// contacts (a stacked box on its carrier's top, touching edges, boxes on the floor) are exact
// in the file. Every reflectance is below 1; the same parameters give the same text.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hrad {

struct ScaleSceneParams {
  long boxes = 100;  // n, stacked ones included; at least 1
  uint64_t seed = 1;
};

// One box: [lo, hi] in millimetres, its material (index into kScaleSceneMaterials), and the
// box it stands on (-1: the floor).
struct ScaleSceneBox {
  int64_t lo[3], hi[3];
  int material = 0;
  long below = -1;
};

// Where everything is, before it is written: the hall [0, width] x [0, height] x [0, depth]
// (millimetres), cells_x x cells_z floor and ceiling tiles of cell x cell, wall_rows tiles up
// each wall, the lamps' ceiling tiles and the boxes in file order (the ones on the floor
// first, cell by cell, then the stacked ones).
struct ScaleSceneLayout {
  long cells_x = 0, cells_z = 0;
  int wall_rows = 0;
  int64_t cell = 0, width = 0, depth = 0, height = 0;
  long lamps = 0;
  std::vector<ScaleSceneBox> boxes;
};

// Materials by index: the hall's (floor, wall, ceiling, lamp), then the boxes' colours.
constexpr int kScaleFloor = 0, kScaleWall = 1, kScaleCeiling = 2, kScaleLamp = 3,
              kScaleFirstBox = 4, kScaleBoxMaterials = 5;
extern const char* const kScaleSceneMaterials[kScaleFirstBox + kScaleBoxMaterials];

// Throws InputError if params.boxes < 1.
ScaleSceneLayout scale_scene_layout(const ScaleSceneParams& params);

// The OBJ text, its materials from `mtllib MTLLIB` (the text of scale_scene_mtl()).
std::string scale_scene_obj(const ScaleSceneParams& params,
                            const std::string& mtllib = "scale.mtl");
std::string scale_scene_mtl();

// The number of faces of the OBJ text, exactly, without generating it (it does not depend on
// the seed): 2 cells_x cells_z (floor, ceiling) + 2 wall_rows (cells_x + cells_z) + 5 n.
long scale_scene_faces(const ScaleSceneParams& params);

// The parameters whose face count is nearest to `faces` (the smaller n on a tie); throws
// InputError if `faces` is below the smallest scene's count (scale_scene_faces of one box).
ScaleSceneParams scale_scene_params_for_faces(long faces, uint64_t seed = 1);

}  // namespace hrad
