#include "experiments/scale_scene.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "kernels/random.h"
#include "util/check.h"

namespace hrad {

const char* const kScaleSceneMaterials[kScaleFirstBox + kScaleBoxMaterials] = {
    "floor",     "wall",     "ceiling",   "lamp",    "box_red",
    "box_green", "box_blue", "box_white", "box_wood"};

namespace {

// One box to a cell of 2.5 m: 0.16 boxes a square metre, about an open-plan store room. The
// ceiling at 4 m stays above the tallest stack (1.8 + 0.8 m), the walls are two rows of tiles.
constexpr int64_t kCell = 2500, kHeight = 4000, kMargin = 150;
constexpr int kWallRows = 2;
constexpr double kAspect = 1.5;  // cells_x / cells_z
constexpr int kLampEvery = 3;    // the ceiling tiles (i, j) with i % 3 == j % 3 == 1 emit
constexpr int kTouchEvery = 7;   // the box of column i % 7 == 3 touches its right neighbour

struct Grid {
  long ground, stacked, nx, nz;
};

// About one box in six is stacked; the floor boxes fill the cells row by row, the hall as
// near kAspect as whole cells allow, at least 2 x 2 cells so that it has a lamp.
Grid grid_for(long boxes) {
  const long stacked = boxes / 6, ground = boxes - stacked;
  const long nz = std::max(2L, static_cast<long>(std::ceil(std::sqrt(ground / kAspect))));
  const long nx = std::max(2L, (ground + nz - 1) / nz);
  return {ground, stacked, nx, nz};
}

long faces_of(long boxes) {
  const Grid g = grid_for(boxes);
  return 2 * g.nx * g.nz + 2 * kWallRows * (g.nx + g.nz) + 5 * boxes;
}

void check_boxes(long boxes) {
  if (boxes < 1) {
    throw InputError("scale scene: " + std::to_string(boxes) + " boxes; give at least 1");
  }
}

// Millimetres to an integer in [lo, hi].
int64_t draw(Rng& rng, int64_t lo, int64_t hi) {
  return lo + static_cast<int64_t>(std::floor(rng.uniform() * double(hi - lo + 1)));
}

class ObjText {
 public:
  explicit ObjText(size_t reserve) { out_.reserve(reserve); }

  void line(const std::string& s) {
    out_ += s;
    out_ += '\n';
  }
  void material(int m) {
    if (m == material_) return;
    out_ += "usemtl ";
    out_ += kScaleSceneMaterials[m];
    out_ += '\n';
    material_ = m;
  }
  // A vertex in millimetres, written in metres; returns its OBJ index.
  long vertex(int64_t x, int64_t y, int64_t z) {
    out_ += 'v';
    for (int64_t c : {x, y, z}) {
      out_ += ' ';
      millimetres(c);
    }
    out_ += '\n';
    return ++vertices_;
  }
  void face(long a, long b, long c, long d) {
    out_ += 'f';
    for (long i : {a, b, c, d}) {
      out_ += ' ';
      integer(i);
    }
    out_ += '\n';
  }
  // The grid of nu x nw quads tiling o + s u + t w, (s, t) in [0, nu] x [0, nw], front along
  // u x w, in material `m`, except the tiles `lamp` says emit (written after the others).
  template <class IsLamp>
  void tiled(const int64_t o[3], const int64_t u[3], const int64_t w[3], long nu, long nw, int m,
             IsLamp lamp) {
    const long first = vertices_ + 1;
    for (long j = 0; j <= nw; ++j) {
      for (long i = 0; i <= nu; ++i) {
        vertex(o[0] + i * u[0] + j * w[0], o[1] + i * u[1] + j * w[1], o[2] + i * u[2] + j * w[2]);
      }
    }
    const auto at = [&](long i, long j) { return first + j * (nu + 1) + i; };
    for (int pass = 0; pass < 2; ++pass) {
      for (long j = 0; j < nw; ++j) {
        for (long i = 0; i < nu; ++i) {
          if (lamp(i, j) != (pass == 1)) continue;
          material(pass == 1 ? kScaleLamp : m);
          face(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
      }
    }
  }
  // A box open at the bottom, its faces outward.
  void box(const ScaleSceneBox& b) {
    material(b.material);
    long c[8];
    for (int k = 0; k < 8; ++k) {
      // Corner k: x from bit 0 of (k ^ k >> 1), y from bit 1, z from bit 2 (stress_scene's order).
      const bool x = ((k ^ (k >> 1)) & 1) != 0, y = (k & 2) != 0, z = (k & 4) != 0;
      c[k] = vertex(x ? b.hi[0] : b.lo[0], y ? b.hi[1] : b.lo[1], z ? b.hi[2] : b.lo[2]);
    }
    face(c[3], c[7], c[6], c[2]);  // top, +y
    face(c[0], c[3], c[2], c[1]);  // -z
    face(c[4], c[5], c[6], c[7]);  // +z
    face(c[0], c[4], c[7], c[3]);  // -x
    face(c[1], c[2], c[6], c[5]);  // +x
  }

  std::string take() { return std::move(out_); }

 private:
  void integer(int64_t v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out_.append(buf, r.ptr);
  }
  void millimetres(int64_t v) {
    if (v < 0) {
      out_ += '-';
      v = -v;
    }
    integer(v / 1000);
    const int f = static_cast<int>(v % 1000);
    const char frac[4] = {'.', char('0' + f / 100), char('0' + f / 10 % 10), char('0' + f % 10)};
    out_.append(frac, 4);
  }

  std::string out_;
  long vertices_ = 0;
  int material_ = -1;
};

}  // namespace

long scale_scene_faces(const ScaleSceneParams& params) {
  check_boxes(params.boxes);
  return faces_of(params.boxes);
}

ScaleSceneParams scale_scene_params_for_faces(long faces, uint64_t seed) {
  const long smallest = faces_of(1);
  if (faces < smallest) {
    throw InputError("scale scene: " + std::to_string(faces) + " faces; the smallest hall has " +
                     std::to_string(smallest));
  }
  // faces_of(n) >= 5 n, and is not quite monotone (the hall's cells jump as the grid's
  // rows change), so look at every n that can come near: about a millisecond per million faces.
  ScaleSceneParams best;
  best.seed = seed;
  long best_diff = -1;
  for (long n = 1; n <= faces / 5 + 1; ++n) {
    const long diff = std::labs(faces_of(n) - faces);
    if (best_diff < 0 || diff < best_diff) best_diff = diff, best.boxes = n;
  }
  return best;
}

ScaleSceneLayout scale_scene_layout(const ScaleSceneParams& params) {
  check_boxes(params.boxes);
  const Grid g = grid_for(params.boxes);
  ScaleSceneLayout L;
  L.cells_x = g.nx, L.cells_z = g.nz, L.wall_rows = kWallRows;
  L.cell = kCell, L.width = g.nx * kCell, L.depth = g.nz * kCell, L.height = kHeight;
  L.lamps = ((g.nx + kLampEvery - 2) / kLampEvery) * ((g.nz + kLampEvery - 2) / kLampEvery);
  L.boxes.reserve(params.boxes);
  Rng rng(hash_combine(0x7363616c65ull, params.seed));  // "scale"
  // Floor boxes, cell i at column i % nx, row i / nx: footprint 0.6-1.8 m, height 0.4-1.8 m,
  // jittered inside the cell 0.15 m from its edges. A box in column 3 mod 7 is pushed to its
  // cell's right edge and the next one to the same edge from the left, beginning in z where the
  // first ends: the two touch along a vertical edge. (Sides touching over an area would be
  // coplanar overlaps, which the import warns about as a light-leak risk, and a face-to-face
  // contact is what the boxes standing on the floor and on each other already have.)
  for (long i = 0; i < g.ground; ++i) {
    const long ix = i % g.nx, iz = i / g.nx;
    const int64_t cx = ix * kCell, cz = iz * kCell;
    ScaleSceneBox b;
    int64_t sx = draw(rng, 600, 1800), sz = draw(rng, 600, 1800);
    const int64_t h = draw(rng, 400, 1800);
    int64_t x = cx + draw(rng, kMargin, kCell - kMargin - sx);
    int64_t z = cz + draw(rng, kMargin, kCell - kMargin - sz);
    b.material = kScaleFirstBox + static_cast<int>(draw(rng, 0, kScaleBoxMaterials - 1));
    const bool touch_right = ix % kTouchEvery == 3 && ix + 1 < g.nx && i + 1 < g.ground;
    const bool touch_left = ix % kTouchEvery == 4;
    if (touch_right) {
      x = cx + kCell - sx;
      z = cz + kMargin;
      sz = std::min<int64_t>(sz, kCell - 2 * kMargin - 600);
    }
    if (touch_left) {
      x = cx;
      z = L.boxes.back().hi[2];
      sz = std::min(sz, cz + kCell - kMargin - z);
    }
    b.lo[0] = x, b.lo[1] = 0, b.lo[2] = z;
    b.hi[0] = x + sx, b.hi[1] = h, b.hi[2] = z + sz;
    L.boxes.push_back(b);
  }
  // Stacked boxes, spread evenly over the floor boxes (at most one on each: ground >= 5
  // stacked): 0.4-0.9 of the carrier's footprint, 0.3-0.8 m high, standing on its top.
  for (long k = 0; k < g.stacked; ++k) {
    const long below = (2 * k + 1) * g.ground / (2 * g.stacked);
    const ScaleSceneBox& c = L.boxes[below];
    ScaleSceneBox b;
    b.below = below;
    int64_t lo[3], hi[3];
    for (int a : {0, 2}) {
      const int64_t span = c.hi[a] - c.lo[a];
      const int64_t s = draw(rng, span * 4 / 10, span * 9 / 10);
      lo[a] = c.lo[a] + draw(rng, 0, span - s);
      hi[a] = lo[a] + s;
    }
    lo[1] = c.hi[1];
    hi[1] = lo[1] + draw(rng, 300, 800);
    std::copy(lo, lo + 3, b.lo);
    std::copy(hi, hi + 3, b.hi);
    b.material = kScaleFirstBox + static_cast<int>(draw(rng, 0, kScaleBoxMaterials - 1));
    L.boxes.push_back(b);
  }
  return L;
}

std::string scale_scene_mtl() {
  return "# hrad scale scene (experiments/scale_scene.cpp)\n"
         "newmtl floor\nKd 0.5 0.45 0.4\n"
         "newmtl wall\nKd 0.7 0.68 0.64\n"
         "newmtl ceiling\nKd 0.8 0.8 0.78\n"
         "newmtl lamp\nKd 0.6 0.6 0.6\nKe 5 5 4.6\n"
         "newmtl box_red\nKd 0.7 0.3 0.25\n"
         "newmtl box_green\nKd 0.3 0.6 0.35\n"
         "newmtl box_blue\nKd 0.3 0.4 0.7\n"
         "newmtl box_white\nKd 0.75 0.75 0.72\n"
         "newmtl box_wood\nKd 0.6 0.45 0.3\n";
}

std::string scale_scene_obj(const ScaleSceneParams& params, const std::string& mtllib) {
  const ScaleSceneLayout L = scale_scene_layout(params);
  const long faces = faces_of(params.boxes);
  ObjText w(static_cast<size_t>(faces) * 64 + 256);
  w.line("# hrad scale scene (experiments/scale_scene.cpp): a hall with " +
         std::to_string(params.boxes) + " boxes, seed " + std::to_string(params.seed) + ", " +
         std::to_string(faces) + " faces");
  w.line("mtllib " + mtllib);
  const long nx = L.cells_x, nz = L.cells_z;
  const int64_t c = L.cell, W = L.width, D = L.depth, H = L.height, r = H / L.wall_rows;
  const auto no_lamp = [](long, long) { return false; };
  // The hall, facing in; every tile edge is shared by exactly two tiles (T-free, closed).
  {
    const int64_t o[3] = {0, 0, 0}, u[3] = {0, 0, c}, v[3] = {c, 0, 0};
    w.tiled(o, u, v, nz, nx, kScaleFloor, no_lamp);
  }
  {
    const int64_t o[3] = {0, H, 0}, u[3] = {c, 0, 0}, v[3] = {0, 0, c};
    w.tiled(o, u, v, nx, nz, kScaleCeiling,
            [](long i, long j) { return i % kLampEvery == 1 && j % kLampEvery == 1; });
  }
  {
    const int64_t up[3] = {0, r, 0};
    const int64_t o0[3] = {0, 0, 0}, u0[3] = {c, 0, 0};   // z = 0, facing +z
    const int64_t o1[3] = {W, 0, D}, u1[3] = {-c, 0, 0};  // z = D, facing -z
    const int64_t o2[3] = {0, 0, D}, u2[3] = {0, 0, -c};  // x = 0, facing +x
    const int64_t o3[3] = {W, 0, 0}, u3[3] = {0, 0, c};   // x = W, facing -x
    w.tiled(o0, u0, up, nx, L.wall_rows, kScaleWall, no_lamp);
    w.tiled(o1, u1, up, nx, L.wall_rows, kScaleWall, no_lamp);
    w.tiled(o2, u2, up, nz, L.wall_rows, kScaleWall, no_lamp);
    w.tiled(o3, u3, up, nz, L.wall_rows, kScaleWall, no_lamp);
  }
  for (const ScaleSceneBox& b : L.boxes) w.box(b);
  return w.take();
}

}  // namespace hrad
