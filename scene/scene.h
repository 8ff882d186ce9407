// The input model: materials, OBJ faces and the planar patches they become.
//
// Units and conventions (DESIGN.md): one OBJ face is one input patch, counter-clockwise seen
// from its front; surfaces are one-sided. Kd is the reflectance rho, Ke the emitted radiance,
// so the emitted radiosity is E = pi * Ke.
#pragma once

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
};

// One OBJ face as the user wrote it; results are reported per face.
struct Face {
  int first_patch = 0;
  int num_patches = 0;
  int line = 0;  // line of the `f` statement in the OBJ file (0 for built-in scenes)
  int material = -1;
  double area = 0;
};

struct Camera {
  Vec3 from{0, 0, 0}, at{0, 0, 1}, up{0, 1, 0};
  double fov_deg = 40;  // vertical field of view
  int width = 512, height = 512;
};

struct Scene {
  std::string name;         // built-in name or OBJ path
  std::string content_hash; // hash of the patches and materials (hex), for reference files
  std::vector<Material> materials;
  std::vector<Face> faces;
  std::vector<Patch> patches;
  std::vector<std::string> warnings;  // reported repairs and risks, in the order found
  std::optional<Camera> camera;

  double total_area() const;
  bool has_emitter() const;
};

// SCENE as the command line takes it: an OBJ path, or a built-in name (`cornell`, `cube`,
// `furnace`, `furnace:RHO`). Throws InputError on bad input.
Scene load_scene(const std::string& spec);

// After faces and patches are filled (importer, built-ins): face areas and content_hash.
void finish_scene(Scene& scene);

}  // namespace hrad
