// The input model: materials, OBJ faces and the planar patches they become.
//
// Units and conventions (docs/design.md): one OBJ face is one input patch, counter-clockwise seen
// from its front; surfaces are one-sided. Kd is the reflectance rho, Ke the emitted radiance,
// so the emitted radiosity is E = pi * Ke.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scene/geometry.h"

namespace hrad {

struct Material {
  std::string name;
  RGB rho = RGB::Zero();  // diffuse reflectance, each channel in [0, 1]
  RGB Ke = RGB::Zero();   // emitted radiance; E = pi * Ke
};

// A planar convex polygon the hierarchy is built on: an OBJ face, or a triangle of one that
// had to be split (more than four vertices, or a non-convex or non-planar quad).
struct Patch {
  Polygon poly;
  int face = -1;      // index into Scene::faces
  int material = -1;  // index into Scene::materials
  RGB rho = RGB::Zero();
  RGB E = RGB::Zero();  // emitted radiosity, pi * Ke
  // A piece cut by scene conditioning: the area of the input patch it was cut from, so that a
  // uniform flat mesh can give it elements of that patch's size (0: as given, not cut).
  double cut_from_area = 0;
};

// One side of one input face (an OBJ `f`, an MGF `f`/`fh`, or one facet of a tessellated MGF
// primitive) as the user wrote it; results are reported per face. A two-sided surface (MGF
// `sides 2`, `--two-sided`) is two faces, front then back, back to back: the back is the
// front's polygon reversed, with its own patches, so it reflects and receives on its own side.
struct Face {
  int first_patch = 0;
  int num_patches = 0;
  int line = 0;  // line of the statement in its file (0 for built-in scenes)
  int material = -1;
  double area = 0;
  int file = 0;         // index into Scene::files: the file holding `line`
  int group = -1;       // index into Scene::groups, -1 outside every group
  int input_face = -1;  // the input face this side belongs to, counting input faces from 0
  int side = 0;         // 0: the front (or only) side; 1: the back of a two-sided surface
};

// An object group: OBJ `o`/`g`, MGF `o` (nested: parent is the enclosing group).
struct Group {
  std::string name;
  int parent = -1;
};

// MGF primitives' segments of a full circle, at least and at most (--tessellation's range).
inline constexpr int kMinTessellation = 3;
inline constexpr int kMaxTessellation = 4096;

// How a scene file is read (the options every command that takes a SCENE accepts).
struct ImportOptions {
  bool two_sided = false;        // every face two-sided (for OBJ files with arbitrary orientation)
  bool one_sided = false;        // every face one-sided, whatever MGF `sides` says
  bool keep_duplicates = false;  // keep coincident duplicate faces instead of dropping them
  int tessellation = 16;         // MGF primitives: segments of a full circle
  // > 0: refuse a scene of more faces, and an MGF file whose arrays and includes expand to more
  // than 100 entities a face (a bound on runaway arrays; the fuzz target sets it).
  long max_faces = 0;
};

struct Camera {
  Vec3 from{0, 0, 0}, at{0, 0, 1}, up{0, 1, 0};
  double fov_deg = 40;  // vertical field of view
  int width = 512, height = 512;
};

// What scene conditioning (kernels/conditioning.h) did to a scene: the faces it cut along their
// contacts and crossings, and the pieces no point of the scene can see that it left out.
struct ConformReport {
  size_t patches_before = 0, patches_after = 0;
  size_t contact_pairs = 0;   // ordered pairs (patch cut, patch cutting) with a segment
  size_t segments = 0;        // cut segments inside patches
  size_t patches_cut = 0;     // patches split into more than one piece
  size_t faces_cut = 0;       // faces with a patch cut
  size_t pieces_tested = 0;   // pieces the hidden test traced rays from (not the covered ones)
  size_t pieces_dropped = 0;  // pieces (or whole patches) left out as hidden
  size_t faces_dropped = 0;   // faces with no visible piece left (Face::num_patches 0)
  // Cut pieces thinner than the contact tolerance, left out (not in area_dropped), and their
  // area in scene units.
  size_t slivers_dropped = 0;
  double sliver_area = 0;
  uint64_t rays = 0;          // rays of the hidden test
  double area_before = 0, area_dropped = 0;
  double seconds_cut = 0, seconds_hidden = 0;
  std::vector<double> face_area_dropped;  // per face, in scene units
};

// What the MGF import met and repaired, following its reference parser and RenderPark (whose
// rules: docs/formats.md, "MGF 2.0"): entities it does not know (ignored), material colours clipped to
// the RGB gamut, and materials whose rd + rs reached 1 in a channel, scaled below it.
struct MgfReport {
  struct Unknown {
    std::string entity;
    long count = 0;
    int file = 0, line = 0;  // the first one (Scene::files index, line)
  };
  long unknown_entities = 0;
  std::vector<Unknown> unknown;  // per entity name, in the order first met
  long colours_clipped = 0;      // materials whose reflectance or emission left the gamut
  long materials_scaled = 0;     // materials whose max over RGB of Rd + Rs was >= 1
  // Faces that make no polygon (fewer than three vertices, zero area, self-intersecting),
  // skipped; the first one's site and why.
  long faces_skipped = 0;
  int skipped_file = 0, skipped_line = 0;
  std::string skipped_why;
};

struct Scene {
  std::string name;         // built-in name or OBJ path
  std::string content_hash; // hash of the patches and materials (hex), for reference files
  std::vector<Material> materials;
  std::vector<Face> faces;
  std::vector<Patch> patches;
  std::vector<Group> groups;
  std::vector<std::string> files;  // the scene file, then the files it includes (Face::file)
  std::vector<std::string> warnings;  // reported repairs and risks, in the order found
  std::optional<Camera> camera;
  std::optional<ConformReport> conform;  // set once the scene is conditioned
  std::optional<MgfReport> mgf;          // set by the MGF import

  double total_area() const;
  bool has_emitter() const;
};

// Throws InputError (naming the scene) unless a radiosity solve or reference of it means
// something: it has patches, and one of them emits (else every radiosity is zero). The library's
// entry points (solve, make_reference) call it first; the command line and the Python module
// reach it through them.
void check_solvable(const Scene& scene);

// SCENE as the command line takes it: an OBJ or MGF path (by its extension, .obj or .mgf), or
// a built-in name (`cornell`, `cube`, `furnace`, `furnace:RHO`). Throws InputError on bad input.
Scene load_scene(const std::string& spec, const ImportOptions& options = {});

// Per face, the face that is the other side of its surface (same input_face, the other side),
// or -1 for a one-sided face. The two sides need not be next to each other (a reversed twin
// made a back: scene/face_builder.h).
std::vector<int> other_sides(const Scene& scene);

// After faces and patches are filled (importer, built-ins): face areas and content_hash.
void finish_scene(Scene& scene);

}  // namespace hrad
