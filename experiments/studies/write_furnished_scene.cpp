// Writes the generated furnished room (experiments/furnished_scene.h) as OBJ and MTL, for tests,
// fuzzing seeds and runs by hand.
//
// Usage: study_write_furnished_scene --faces N --seed S [--one-sided] [--max-reflectance R]
//            --out DIR
// Writes DIR/furnished_N_S.obj and DIR/furnished_N_S.mtl (DIR is created if missing) and prints
// the OBJ's path and its face count on standard output. Bad arguments, or a file that cannot be
// written, exit with status 2.
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include "experiments/furnished_scene.h"
#include "util/check.h"
#include "util/parse_number.h"
#include "util/output_file.h"

namespace {



// The text starts with a comment line, so every face line follows a newline.
long count_faces(const std::string& obj) {
  long n = 0;
  for (size_t at = 0; (at = obj.find("\nf ", at)) != std::string::npos; ++at) ++n;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage =
      "usage: %s --faces N --seed S [--one-sided] [--max-reflectance R] --out DIR\n";
  try {
    hrad::FurnishedSceneParams params;
    const char *faces = nullptr, *seed = nullptr, *out = nullptr;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const bool has_value = i + 1 < argc;
      if (a == "--one-sided") {
        params.two_sided = false;
      } else if (a == "--faces" && has_value) {
        faces = argv[++i];
      } else if (a == "--seed" && has_value) {
        seed = argv[++i];
      } else if (a == "--max-reflectance" && has_value) {
        params.max_reflectance = hrad::parse_real(argv[++i], "--max-reflectance");
      } else if (a == "--out" && has_value) {
        out = argv[++i];
      } else {
        std::fprintf(stderr, usage, argv[0]);
        return 2;
      }
    }
    if (faces == nullptr || seed == nullptr || out == nullptr) {
      std::fprintf(stderr, usage, argv[0]);
      return 2;
    }
    params.faces = static_cast<long>(
        hrad::parse_whole(faces, "--faces", hrad::kFurnishedMinFaces, hrad::kFurnishedMaxFaces));
    params.seed = hrad::parse_whole(seed, "--seed", 0, UINT64_MAX);
    std::error_code error;
    std::filesystem::create_directories(out, error);
    if (error) {
      throw hrad::InputError(std::string(out) + ": cannot create the folder: " + error.message());
    }
    const std::string stem =
        "furnished_" + std::to_string(params.faces) + "_" + std::to_string(params.seed);
    const std::string obj = (std::filesystem::path(out) / (stem + ".obj")).string();
    const std::string mtl = (std::filesystem::path(out) / (stem + ".mtl")).string();
    hrad::install_interrupt_cleanup();
    const std::string text = hrad::furnished_scene_obj(params, stem + ".mtl");
    hrad::write_text_file(mtl, hrad::furnished_scene_mtl(params));
    hrad::write_text_file(obj, text);
    std::printf("%s: %ld faces (asked for %ld, seed %llu, %s)\n", obj.c_str(), count_faces(text),
                params.faces, static_cast<unsigned long long>(params.seed),
                params.two_sided ? "two-sided" : "one-sided");
  } catch (const hrad::InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", argv[0], e.what());
    return 2;
  }
  return 0;
}
