// Scenes known by name, so that `hrad solve cornell` needs no file at run time.
//
//   cornell      the Cornell Box of scenes/cornell_box.obj/.mtl (embedded at build time), with
//                the camera of the Cornell data page
//   furnace      the closed unit cube [0,1]^3 seen from inside: six inward quads, each emitting
//                E = 1 (Ke = 1/pi) with reflectance rho = 0.5; the exact answer is
//                B = E / (1 - rho) everywhere
//   furnace:RHO  the same with reflectance RHO in [0, 1)
//   cube         the closed unit cube seen from inside: the floor (y = 0) emits E = 1, and every
//                face, the floor too, has reflectance 0.5; in a closed scene of one reflectance
//                the total power is sum_i B_i A_i = E A_floor / (1 - rho) = 2
#pragma once

#include <optional>
#include <string>

#include "scene/scene.h"

namespace hrad {

// The built-in scene SPEC names, finished (finish_scene), or nullopt if SPEC is not a built-in
// name. Throws InputError for a built-in name with a bad parameter (furnace:abc).
std::optional<Scene> builtin_scene(const std::string& spec);

// "cornell, cube, furnace, furnace:RHO": for messages.
const char* builtin_scene_names();

}  // namespace hrad
