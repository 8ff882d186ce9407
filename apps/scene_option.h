// SCENE and the import options, registered the same way on every command that takes a scene
// (solve, render, formfactors, reference, info), and scene conditioning's --no-conform on those
// that condition the scene (all but formfactors, which measures the faces as given).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "kernels/conditioning.h"
#include "scene/scene.h"

namespace hrad::app {

inline void add_scene_argument(CLI::App* cmd, std::string& scene, ImportOptions& import,
                               bool* no_conform = nullptr) {
  cmd->add_option("scene", scene,
                  "OBJ or MGF file (.obj, .mgf), or a built-in scene: cornell, cube, furnace[:RHO]")
      ->required();
  cmd->add_flag("--two-sided", import.two_sided,
                "every face two-sided: two patches back to back (for files whose orientation is "
                "arbitrary)");
  cmd->add_flag("--one-sided", import.one_sided,
                "every face one-sided, whatever MGF 'sides' says (as RenderPark solves)");
  cmd->add_flag("--keep-duplicates", import.keep_duplicates,
                "keep coincident duplicate faces (default: dropped, the first kept, with a warning)");
  cmd->add_option("--tessellation", import.tessellation,
                  "MGF sph, cyl, cone, ring, torus: segments of a full circle (default " +
                      std::to_string(ImportOptions{}.tessellation) + ")")
      ->check(CLI::Range(kMinTessellation, kMaxTessellation));
  if (no_conform != nullptr) {
    cmd->add_flag("--no-conform", *no_conform,
                  "the faces as given: no cutting along contacts and crossings, nothing left out "
                  "as hidden (default: conditioned, kernels/conditioning.h)");
  }
}

// The scene as the commands take it: loaded, then conditioned unless no_conform.
inline Scene load_input_scene(const std::string& spec, const ImportOptions& import,
                              bool no_conform) {
  Scene scene = load_scene(spec, import);
  if (!no_conform) conform_scene(scene);
  return scene;
}

}  // namespace hrad::app
