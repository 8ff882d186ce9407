// A generated scene family for dense scenes at scale: one closed hall, 100 x 100 x 30 m, whose
// floor, ceiling and walls are each a single face, with k x k open-bottom boxes of random
// heights on the floor, one to a cell, each covering 60% of its cell (jittered inside it), and
// a grid of floor(k / 4)^2 lamps (at least one) lying on the ceiling. Faces: 6 + lamps + 5 k^2
// (k = 20: 2,031; k = 141: 100,636; k = 447: 1,000,094).
//
// Unlike the scale series' hall (experiments/scale_scene.h), whose floor is tiled into cells,
// here the conditioning must cut the one floor face along every box's outline (4 k^2
// segments) and the ceiling along every lamp (coplanar overlaps, the covered pieces dropped),
// and what a box sees is more and more boxes as k grows. Geometry in integer millimetres
// (written as metres with three decimals), y up, so that every contact is exact in the file.
// Every reflectance is below 1; the same parameters give the same text.
#pragma once

#include <cstdint>
#include <string>

namespace hrad {

struct DenseHallParams {
  long k = 20;          // boxes per side, at least 1
  uint64_t seed = 1;
  double jitter = 1.0;  // how far a box may move off its cell's centre, as a fraction of its
                        // free margin (0: every box centred, the outlines on shared lines)
};

// Throws InputError for k < 1 or jitter outside [0, 1].
std::string dense_hall_obj(const DenseHallParams& params, const std::string& mtllib);
std::string dense_hall_mtl();
long dense_hall_faces(const DenseHallParams& params);
// The k whose hall has the face count nearest to `faces`.
long dense_hall_k_for_faces(long faces);

}  // namespace hrad
