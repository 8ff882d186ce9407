// PLY export of a solution's leaf mesh, for MeshLab, Blender and other mesh viewers.
//
// Binary little-endian PLY 1.0:
//   element vertex: float x y z; float nx ny nz; float radiosity_r radiosity_g radiosity_b
//                   (B, W/m^2 in scene units); uchar red green blue (the preview's tone map of
//                   B/pi: 2^exposure, clamp, sRGB)
//   element face:   list uchar int vertex_indices (a leaf, counter-clockwise seen from the
//                   front: its 3 or 4 corners; smooth also the vertices of smaller neighbours
//                   that lie inside its edges, so the mesh has no T-junctions)
// Smooth: the reconstruction's shared vertices with their vertex radiosity (T-vertices carry
// the value interpolated along the larger leaf's edge, so the colours have no jumps). Flat:
// every leaf has its own corners, all with the leaf's B.
#pragma once

#include <string>

#include "render/reconstruction.h"

namespace hrad {

struct PlyCounts {
  size_t vertices = 0, faces = 0;
};

// Writes through an OutputFile (nothing is left at path on failure). Throws InputError.
PlyCounts write_ply(const std::string& path, const Reconstruction& reconstruction,
                    Shading shading = Shading::smooth, double exposure = 0);

// The same from a solution's leaves (builds the reconstruction).
PlyCounts write_ply(const std::string& path, const Scene& scene, const LeafMesh& leaves,
                    Shading shading = Shading::smooth, double exposure = 0);

}  // namespace hrad
