#include "experiments/dense_hall.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "kernels/random.h"
#include "util/check.h"

namespace hrad {
namespace {

constexpr int64_t kSide = 100000, kHeight = 30000;  // millimetres
constexpr double kFill = 0.6;                        // a box's footprint over its cell's area
constexpr int64_t kLowest = 500, kTallest = 6000;    // box heights
constexpr double kLampSide = 0.25;                   // a lamp's side over its ceiling cell's

const char* const kMaterials[] = {"floor", "wall", "ceiling", "lamp",
                                  "box_a", "box_b", "box_c", "box_d"};
constexpr int kFirstBox = 4, kBoxMaterials = 4;

void check(const DenseHallParams& p) {
  if (p.k < 1) throw InputError("dense hall: k = " + std::to_string(p.k) + "; give at least 1");
  if (!(p.jitter >= 0 && p.jitter <= 1)) {
    throw InputError("dense hall: jitter " + std::to_string(p.jitter) + " is outside [0, 1]");
  }
}

long lamps_per_side(long k) { return std::max(1L, k / 4); }

// The OBJ text as it is written: vertices in millimetres, faces by their vertex indices.
struct Writer {
  std::string text;
  long vertices = 0;
  int material = -1;

  long vertex(int64_t x, int64_t y, int64_t z) {
    char line[112];
    const auto mm = [](int64_t v, char* out) {
      return std::snprintf(out, 32, "%s%lld.%03lld", v < 0 ? "-" : "",
                           static_cast<long long>(std::llabs(v) / 1000),
                           static_cast<long long>(std::llabs(v) % 1000));
    };
    char a[32], b[32], c[32];
    mm(x, a), mm(y, b), mm(z, c);
    std::snprintf(line, sizeof line, "v %s %s %s\n", a, b, c);
    text += line;
    return ++vertices;
  }
  void use(int m) {
    if (m == material) return;
    text += "usemtl ";
    text += kMaterials[m];
    text += '\n';
    material = m;
  }
  // A quad from four corners given counter-clockwise about its front.
  void quad(int m, const int64_t (&c)[4][3]) {
    use(m);
    long v[4];
    for (int i = 0; i < 4; ++i) v[i] = vertex(c[i][0], c[i][1], c[i][2]);
    char line[96];
    std::snprintf(line, sizeof line, "f %ld %ld %ld %ld\n", v[0], v[1], v[2], v[3]);
    text += line;
  }
};

}  // namespace

long dense_hall_faces(const DenseHallParams& params) {
  check(params);
  const long l = lamps_per_side(params.k);
  return 6 + l * l + 5 * params.k * params.k;
}

long dense_hall_k_for_faces(long faces) {
  long best = 1;
  for (long k = 1; 5 * (k - 1) * (k - 1) <= faces; ++k) {
    const DenseHallParams p{k, 1, 0};
    if (std::labs(dense_hall_faces(p) - faces) < std::labs(dense_hall_faces({best, 1, 0}) - faces)) {
      best = k;
    }
  }
  return best;
}

std::string dense_hall_mtl() {
  return "# The dense hall's materials (experiments/dense_hall.h)\n"
         "newmtl floor\nKd 0.45 0.42 0.40\n"
         "newmtl wall\nKd 0.70 0.70 0.68\n"
         "newmtl ceiling\nKd 0.80 0.80 0.80\n"
         "newmtl lamp\nKd 0.80 0.80 0.80\nKe 40 38 34\n"
         "newmtl box_a\nKd 0.60 0.25 0.20\n"
         "newmtl box_b\nKd 0.25 0.55 0.30\n"
         "newmtl box_c\nKd 0.25 0.30 0.60\n"
         "newmtl box_d\nKd 0.65 0.60 0.50\n";
}

std::string dense_hall_obj(const DenseHallParams& params, const std::string& mtllib) {
  check(params);
  Writer w;
  w.text.reserve(static_cast<size_t>(dense_hall_faces(params)) * 160);
  w.text += "# dense hall, k = " + std::to_string(params.k) +
            ", seed " + std::to_string(params.seed) + " (experiments/dense_hall.h)\n";
  w.text += "mtllib " + mtllib + "\n";
  const int64_t S = kSide, H = kHeight;
  // The room, every face towards the inside.
  w.quad(0, {{0, 0, 0}, {0, 0, S}, {S, 0, S}, {S, 0, 0}});  // floor, +y
  w.quad(2, {{0, H, 0}, {S, H, 0}, {S, H, S}, {0, H, S}});  // ceiling, -y
  w.quad(1, {{0, 0, 0}, {S, 0, 0}, {S, H, 0}, {0, H, 0}});  // z = 0, +z
  w.quad(1, {{0, 0, S}, {0, H, S}, {S, H, S}, {S, 0, S}});  // z = S, -z
  w.quad(1, {{0, 0, 0}, {0, H, 0}, {0, H, S}, {0, 0, S}});  // x = 0, +x
  w.quad(1, {{S, 0, 0}, {S, 0, S}, {S, H, S}, {S, H, 0}});  // x = S, -x
  // Lamps on the ceiling's plane, facing down, centred in an l x l grid.
  const long l = lamps_per_side(params.k);
  const int64_t lamp_cell = S / l, lamp = static_cast<int64_t>(kLampSide * lamp_cell);
  for (long j = 0; j < l; ++j) {
    for (long i = 0; i < l; ++i) {
      const int64_t x0 = i * lamp_cell + (lamp_cell - lamp) / 2, z0 = j * lamp_cell + (lamp_cell - lamp) / 2;
      w.quad(3, {{x0, H, z0}, {x0 + lamp, H, z0}, {x0 + lamp, H, z0 + lamp}, {x0, H, z0 + lamp}});
    }
  }
  // Boxes: footprint side sqrt(kFill) of the cell, moved off the centre by up to `jitter` of
  // the margin left in each direction; open at the bottom, faces outward.
  Rng rng(hash_combine(0x64656e7365ull, params.seed));  // "dense"
  const int64_t cell = S / params.k;
  const int64_t side = static_cast<int64_t>(std::sqrt(kFill) * static_cast<double>(cell));
  const int64_t margin = (cell - side) / 2;
  const auto offset = [&]() {
    return static_cast<int64_t>(std::lround((2 * rng.uniform() - 1) * params.jitter * margin));
  };
  for (long j = 0; j < params.k; ++j) {
    for (long i = 0; i < params.k; ++i) {
      const int64_t dx = offset(), dz = offset();
      const int64_t h = kLowest + static_cast<int64_t>(rng.uniform() * (kTallest - kLowest));
      const int m = kFirstBox + static_cast<int>(rng.uniform() * kBoxMaterials) % kBoxMaterials;
      const int64_t x0 = i * cell + margin + dx, x1 = x0 + side;
      const int64_t z0 = j * cell + margin + dz, z1 = z0 + side;
      w.quad(m, {{x0, h, z0}, {x0, h, z1}, {x1, h, z1}, {x1, h, z0}});  // top, +y
      w.quad(m, {{x0, 0, z0}, {x0, h, z0}, {x1, h, z0}, {x1, 0, z0}});  // -z
      w.quad(m, {{x0, 0, z1}, {x1, 0, z1}, {x1, h, z1}, {x0, h, z1}});  // +z
      w.quad(m, {{x0, 0, z0}, {x0, 0, z1}, {x0, h, z1}, {x0, h, z0}});  // -x
      w.quad(m, {{x1, 0, z0}, {x1, h, z0}, {x1, h, z1}, {x1, 0, z1}});  // +x
    }
  }
  return std::move(w.text);
}

}  // namespace hrad
