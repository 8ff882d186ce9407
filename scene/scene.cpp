#include "scene/scene.h"

#include <array>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "scene/builtin.h"
#include "scene/mgf_import.h"
#include "scene/obj_import.h"
#include "util/check.h"

namespace hrad {
namespace {

// FNV-1a, 64 bit: a stable, platform-independent hash of the scene's bytes (little-endian
// doubles), so reference files can say which scene they belong to.
struct Fnv1a {
  std::uint64_t h = 14695981039346656037ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
  void number(double x) {
    if (x == 0) x = 0;  // -0 and +0 are the same geometry
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    for (int i = 0; i < 8; ++i) {
      const unsigned char b = static_cast<unsigned char>(u >> (8 * i));
      bytes(&b, 1);
    }
  }
  void integer(std::int64_t i) { number(static_cast<double>(i)); }
};

}  // namespace

double Scene::total_area() const {
  double a = 0;
  for (const auto& p : patches) a += p.poly.area;
  return a;
}

bool Scene::has_emitter() const {
  for (const auto& p : patches) {
    if (p.E.maxCoeff() > 0) return true;
  }
  return false;
}

void check_solvable(const Scene& scene) {
  if (scene.patches.empty()) {
    throw input_error(scene.name, 0,
                      "the scene has no patches (conditioning left every face out), so there is "
                      "nothing to solve; give it faces that are not hidden");
  }
  if (!scene.has_emitter()) {
    throw input_error(scene.name, 0,
                      "the scene has no emitter (no material with a positive Ke), so every "
                      "radiosity is zero; give a light a Ke");
  }
}

Scene load_scene(const std::string& spec, const ImportOptions& options) {
  if (auto scene = builtin_scene(spec)) {
    if (options.two_sided || options.one_sided || options.keep_duplicates) {
      throw input_error(spec, 0, "import options (--two-sided, --one-sided, --keep-duplicates) "
                                 "apply to scene files, not to built-in scenes");
    }
    return std::move(*scene);
  }
  if (!std::ifstream(spec)) {
    throw input_error(spec, 0,
                      std::string("cannot read the scene file: ") + std::strerror(errno) +
                          "; give the path of an OBJ or MGF file or a built-in name (" +
                          builtin_scene_names() + ")");
  }
  std::string ext = spec.size() >= 4 ? spec.substr(spec.size() - 4) : std::string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".mgf") return import_mgf_file(spec, options);
  return import_obj_file(spec, options);
}

std::vector<int> other_sides(const Scene& scene) {
  std::vector<std::array<int, 2>> sides;
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    const int in = scene.faces[f].input_face;
    if (in < 0) continue;
    if (static_cast<size_t>(in) >= sides.size()) sides.resize(static_cast<size_t>(in) + 1, {-1, -1});
    sides[static_cast<size_t>(in)][scene.faces[f].side != 0 ? 1 : 0] = static_cast<int>(f);
  }
  std::vector<int> other(scene.faces.size(), -1);
  for (const auto& s : sides) {
    if (s[0] >= 0 && s[1] >= 0) {
      other[static_cast<size_t>(s[0])] = s[1];
      other[static_cast<size_t>(s[1])] = s[0];
    }
  }
  return other;
}

void finish_scene(Scene& scene) {
  Fnv1a hash;
  hash.integer(static_cast<std::int64_t>(scene.faces.size()));
  hash.integer(static_cast<std::int64_t>(scene.patches.size()));
  for (std::size_t f = 0; f < scene.faces.size(); ++f) {
    Face& face = scene.faces[f];
    HRAD_CHECK_GE(face.num_patches, 0);  // 0: every piece hidden (ConformReport)
    HRAD_CHECK_LE(static_cast<std::size_t>(face.first_patch + face.num_patches),
                  scene.patches.size());
    face.area = 0;
    for (int i = face.first_patch; i < face.first_patch + face.num_patches; ++i) {
      HRAD_CHECK_EQ(scene.patches[i].face, static_cast<int>(f));
      face.area += scene.patches[i].poly.area;
    }
  }
  for (const Patch& p : scene.patches) {
    HRAD_CHECK(p.poly.n == 3 || p.poly.n == 4);
    hash.integer(p.face);
    hash.integer(p.poly.n);
    for (int k = 0; k < p.poly.n; ++k) {
      for (int d = 0; d < 3; ++d) hash.number(p.poly.v[k][d]);
    }
    for (int c = 0; c < 3; ++c) {
      hash.number(p.rho[c]);
      hash.number(p.E[c]);
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash.h));
  scene.content_hash = hex;
}

}  // namespace hrad
