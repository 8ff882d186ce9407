// MGF 2.0 import (Greg Ward's Materials and Geometry Format, the format of RenderPark's and
// Radiance's test scenes).
//
// Read: `#`, `v` with `p` and `n`, `f`, `fh`, `c` with `cxy`, `cspec`, `cct`, `cmix`; `m` with
// `rd`, `td`, `rs`, `ts`, `ed`, `sides`, `ir`; `xf` with every option (-t -rx -ry -rz -s -mx
// -my -mz -i -a), nested and with arrays; `o` (kept as the scene's object groups); `i` includes
// (relative to the including file's folder, with a transform); and the primitives `sph`, `cyl`,
// `cone`, `ring`, `torus`, `prism`, tessellated with ImportOptions::tessellation segments a full
// circle (vertices on the exact surface, so areas come out a little small: see docs/formats.md).
//
// Conventions (scene/colour.h): colours become linear RGB on Radiance's primaries with white
// E; `rd` is the reflectance's luminance, `ed` the emittance in lm/m^2, E = RGB(ed) / 183.07.
// The non-diffuse parts (`rs`, `ts`, `td`) are left out, with one warning saying how much
// reflectance that drops. A material with `sides 2` (MGF's default) makes two-sided surfaces:
// two faces back to back.
//
// As MGF's own parser and RenderPark read a file: an entity not known is skipped (counted in
// Scene::mgf, one warning); `cspec` samples and `cmix` weights may be negative, and only a
// material's final colour is clipped to the gamut; where the largest channel of Rd + Rs reaches
// 1, both are scaled so that it is 1 - 1e-6 (a warning per material).
#pragma once

#include <string>

#include "scene/obj_import.h"
#include "scene/scene.h"

namespace hrad {

// The text of an included file at a path (already joined to the including file's folder), or
// nullopt with *why set.
using IncludeLookup =
    std::function<std::optional<NamedText>(const std::string& path, std::string* why)>;

// Imports MGF text; Scene::name is mgf.name. Calls finish_scene.
Scene import_mgf(const NamedText& mgf, const IncludeLookup& find_include,
                 const ImportOptions& options = {});

// Reads the MGF file at path, and the files it includes.
Scene import_mgf_file(const std::string& path, const ImportOptions& options = {});

}  // namespace hrad
