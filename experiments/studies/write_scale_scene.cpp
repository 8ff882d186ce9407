// Writes the generated hall with n boxes (experiments/scale_scene.h) nearest to a face count,
// as OBJ and MTL, for the scale series (experiments/scale/scale_series.py) and runs by hand.
//
// Usage: study_write_scale_scene OUT.obj FACES [SEED]
// The material library goes beside OUT.obj, named as it with .mtl; the scene's box count and
// its actual face count are printed on standard output. Bad arguments, or a file that cannot
// be written, exit with status 2.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "experiments/scale_scene.h"
#include "util/check.h"
#include "util/parse_number.h"
#include "util/output_file.h"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s OUT.obj FACES [SEED]\n", argv[0]);
    return 2;
  }
  try {
    const hrad::ObjOutput out = hrad::obj_output(argv[1]);
    // 10^8 faces is some 6 GB of text: beyond what any run of the series can solve.
    const long faces = static_cast<long>(hrad::parse_whole(argv[2], "FACES", 1, 100000000));
    const uint64_t seed = argc > 3 ? hrad::parse_whole(argv[3], "SEED", 0, UINT64_MAX) : 1;
    hrad::install_interrupt_cleanup();
    const hrad::ScaleSceneParams params = hrad::scale_scene_params_for_faces(faces, seed);
    hrad::write_text_file(out.mtl, hrad::scale_scene_mtl());
    hrad::write_text_file(out.obj, hrad::scale_scene_obj(params, out.mtl_name));
    std::printf("%s: %ld faces (%ld boxes, seed %llu; asked for %ld)\n", out.obj.c_str(),
                hrad::scale_scene_faces(params), params.boxes,
                static_cast<unsigned long long>(seed), faces);
  } catch (const hrad::InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", argv[0], e.what());
    return 2;
  }
  return 0;
}
