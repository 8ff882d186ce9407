// Writes the dense hall (experiments/dense_hall.h) nearest to a face count, as OBJ and MTL, for
// the dense scale study (experiments/scale/dense_series.py) and runs by hand.
//
// Usage: study_write_dense_hall OUT.obj FACES [SEED [JITTER]]
// The material library goes beside OUT.obj, named as it with .mtl; k and the actual face count
// are printed on standard output. Bad arguments, or a file that cannot be written, exit with
// status 2.
#include <cstdint>
#include <cstdio>
#include <string>

#include "experiments/dense_hall.h"
#include "util/check.h"
#include "util/output_file.h"
#include "util/parse_number.h"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 5) {
    std::fprintf(stderr, "usage: %s OUT.obj FACES [SEED [JITTER]]\n", argv[0]);
    return 2;
  }
  try {
    const hrad::ObjOutput out = hrad::obj_output(argv[1]);
    const long faces = static_cast<long>(hrad::parse_whole(argv[2], "FACES", 1, 100000000));
    hrad::DenseHallParams params;
    params.k = hrad::dense_hall_k_for_faces(faces);
    if (argc > 3) params.seed = hrad::parse_whole(argv[3], "SEED", 0, UINT64_MAX);
    if (argc > 4) params.jitter = hrad::parse_real(argv[4], "JITTER");  // the generator checks [0, 1]
    hrad::install_interrupt_cleanup();
    hrad::write_text_file(out.mtl, hrad::dense_hall_mtl());
    hrad::write_text_file(out.obj, hrad::dense_hall_obj(params, out.mtl_name));
    std::printf("%s: %ld faces (k = %ld, seed %llu, jitter %g; asked for %ld)\n", out.obj.c_str(),
                hrad::dense_hall_faces(params), params.k,
                static_cast<unsigned long long>(params.seed), params.jitter, faces);
  } catch (const hrad::InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", argv[0], e.what());
    return 2;
  }
  return 0;
}
