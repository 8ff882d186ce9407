#include "experiments/furnished_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <vector>

#include "kernels/random.h"
#include "scene/geometry.h"
#include "util/check.h"

namespace hrad {
namespace {

// Material roles; a scene has the first 6 to 10 of them, and the light.
enum Role { kFloor, kWall, kCeiling, kWood, kFabric, kPlastic, kMetal, kBook, kScreen, kKeycap };
constexpr int kRoles = 10, kMinMaterials = 6, kLight = kRoles;
const char* const kNames[kRoles + 1] = {"floor", "wall", "ceiling", "wood",   "fabric", "plastic",
                                        "metal", "book", "screen",  "keycap", "light"};
// What a role the scene has no material for uses instead.
constexpr int kFallback[kRoles] = {kFloor,   kWall,    kCeiling, kWood,    kFabric,
                                   kPlastic, kPlastic, kWood,    kPlastic, kPlastic};
constexpr double kMinReflectance = 0.05;

void check_params(const FurnishedSceneParams& p) {
  if (p.faces < kFurnishedMinFaces || p.faces > kFurnishedMaxFaces) {
    throw input_error("furnished scene", 0,
                      std::to_string(p.faces) + " faces; give " +
                          std::to_string(kFurnishedMinFaces) + " to " +
                          std::to_string(kFurnishedMaxFaces));
  }
  if (!(p.max_reflectance >= kMinReflectance && p.max_reflectance <= 1)) {
    char r[32];
    std::snprintf(r, sizeof r, "%g", p.max_reflectance);
    throw input_error("furnished scene", 0,
                      std::string("max reflectance ") + r + "; give a value in [0.05, 1]");
  }
}

// sqrt, unlike hypot, is correctly rounded everywhere.
double length(double x, double y) { return std::sqrt(x * x + y * y); }

double draw(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }
int draw_int(Rng& rng, int lo, int hi) {
  return lo + static_cast<int>(rng.uniform() * double(hi - lo + 1));
}

struct Palette {
  int count = 0;  // materials besides the light
  double kd[kRoles][3];
};

// Every channel uniform in [0.05, R], one in five set to R itself (the clamp of RenderPark's
// MGF rule); the ceiling white at R.
Palette palette(const FurnishedSceneParams& p) {
  Rng rng(hash_combine(0x6d746cull, p.seed));  // "mtl"
  Palette pal;
  pal.count = draw_int(rng, kMinMaterials, kRoles);
  const double R = p.max_reflectance;
  for (int m = 0; m < kRoles; ++m) {
    for (double& c : pal.kd[m]) {
      c = draw(rng, kMinReflectance, R);
      if (m == kCeiling || rng.uniform() < 0.2) c = R;
    }
  }
  return pal;
}

// A rotation about z by a random angle, cos and sin from t = tan(angle / 2) in (-t_max, t_max)
// by the rational parametrisation (no libm function decides the coordinates); when `askew`,
// any angle in (-90, 90) degrees at least 3.4 degrees from the axes.
void rotation(Rng& rng, double t_max, bool askew, double* c, double* s) {
  double t = draw(rng, -t_max, t_max);
  if (askew) t = (t < 0 ? -1 : 1) * (0.03 + 0.91 * std::abs(t / t_max));
  *c = (1 - t * t) / (1 + t * t);
  *s = 2 * t / (1 + t * t);
}

// A placement: local (x, y, z) to o + (c x - s y, s x + c y, z). z is only translated, so a
// local height h is the world height o.z + h exactly.
struct Frame {
  Vec3 o = Vec3::Zero();
  double c = 1, s = 0;
  Vec3 at(double x, double y, double z) const {
    return {o.x() + c * x - s * y, o.y() + s * x + c * y, o.z() + z};
  }
  // A frame placed at local (x, y, z) of this one, turned by (c2, s2) against it.
  Frame child(double x, double y, double z, double c2 = 1, double s2 = 0) const {
    return {at(x, y, z), c * c2 - s * s2, s * c2 + c * s2};
  }
};

class Writer {
 public:
  Writer(bool two_sided, int materials) : sides_(two_sided ? 2 : 1), materials_(materials) {}

  void line(const std::string& s) { out_ += s + '\n'; }
  void object(const char* kind, long n) {
    line(std::string("o ") + kind + "_" + std::to_string(n));
  }
  void material(int role) {
    const int m = role == kLight || role < materials_ ? role : kFallback[role];
    if (m == material_) return;
    line(std::string("usemtl ") + kNames[m]);
    material_ = m;
  }
  long vertex(const Vec3& p) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out_ += buf;
    return ++vertices_;
  }
  // A face counter-clockwise seen from its front, and its reversed twin when two-sided.
  void face(std::initializer_list<long> v) {
    for (int side = 0; side < sides_; ++side) {
      out_ += 'f';
      for (size_t i = 0; i < v.size(); ++i) {
        out_ += ' ';
        out_ += std::to_string(side == 0 ? v.begin()[i] : v.begin()[v.size() - 1 - i]);
      }
      out_ += '\n';
      ++faces_;
    }
  }
  // The box [x0, x1] x [y0, y1] x [z0, z1] of frame f, its faces outward; the bottom only when
  // `bottom`.
  void box(const Frame& f, double x0, double x1, double y0, double y1, double z0, double z1,
           int role, bool bottom = true) {
    material(role);
    long c[8];  // corner k: x from bit 0, y from bit 1, z from bit 2
    for (int k = 0; k < 8; ++k) {
      c[k] = vertex(f.at(k & 1 ? x1 : x0, k & 2 ? y1 : y0, k & 4 ? z1 : z0));
    }
    face({c[4], c[5], c[7], c[6]});  // +z
    face({c[0], c[1], c[5], c[4]});  // -y
    face({c[2], c[6], c[7], c[3]});  // +y
    face({c[0], c[4], c[6], c[2]});  // -x
    face({c[1], c[3], c[7], c[5]});  // +x
    if (bottom) face({c[0], c[2], c[3], c[1]});
  }

  long faces() const { return faces_; }
  int sides() const { return sides_; }
  // Whether `n` more faces (one side each) bring the count nearer `limit` (or as near).
  bool nearer(long n, long limit) const { return n * sides_ <= 2 * (limit - faces_); }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
  int sides_, materials_;
  long vertices_ = 0, faces_ = 0;
  int material_ = -1;
};

// Faces a piece writes, one side each.
constexpr long kBoxFaces = 6, kTableFaces = 6 + 4 * 6, kChairFaces = 2 + 4 * 5, kMonitorFaces = 12,
               kCableFaces = 1;
// Books the filling adds to a table's stack at most, and cables through its top.
constexpr int kMaxStack = 10, kMaxCables = 6;
// The workstations' share of the faces the room and lights leave.
constexpr double kWorkstationShare = 0.45;
// A workstation's cell: the table and its chair stay within 1.24 m of the table's centre.
constexpr double kCell = 2.5;

// A stack of books lying on a table top: where the next one goes.
struct Stack {
  Frame base;      // on the table top, z = the table's height
  double top = 0;  // the stack's height above base
};

struct Table {
  Frame f;
  double length = 0, depth = 0, height = 0;
  Stack left, right;
  int cables = 0;
};

struct Circle {
  double x, y, r;
};

class Generator {
 public:
  Generator(const FurnishedSceneParams& p, const std::string& mtllib)
      : p_(p),
        rng_(hash_combine(0x6675726eull, p.seed)),  // "furn"
        w_(p.two_sided, palette(p).count) {
    w_.line("# hrad furnished scene (experiments/furnished_scene.cpp), seed " +
            std::to_string(p.seed) + ", target " + std::to_string(p.faces) + " faces, " +
            (p.two_sided ? "two-sided" : "one-sided"));
    w_.line("# z up, metres");
    w_.line("mtllib " + mtllib);
  }

  std::string run() {
    room();
    lights();
    const long after_room = w_.faces();
    workstations(after_room + static_cast<long>(kWorkstationShare * (p_.faces - after_room)));
    shelves();
    fill();
    return w_.take();
  }

 private:
  // The room's size grows with the faces there are to place (a side each), about as their
  // square root, from 4 x 3 m to 12 x 10 m; the seed draws a fifth of the range.
  void room() {
    const double single = double(p_.faces) / w_.sides();
    const double t = std::sqrt(std::clamp((single - 50) / (kFurnishedMaxFaces - 50), 0.0, 1.0));
    W_ = 4 + 8 * (0.8 * t + 0.2 * rng_.uniform());
    D_ = 3 + 7 * (0.8 * t + 0.2 * rng_.uniform());
    H_ = draw(rng_, 2.6, 3.2);
    // Tiles of about 2.5 m; the same coordinate is the same double on every surface (xs[n] is
    // W itself), so the shell is closed.
    const auto cuts = [](double len, int n) {
      std::vector<double> v(n + 1);
      for (int i = 0; i <= n; ++i) v[i] = i == n ? len : len * i / n;
      return v;
    };
    const int nx = std::max(2, static_cast<int>(W_ / 2.5 + 0.5));
    const int ny = std::max(2, static_cast<int>(D_ / 2.5 + 0.5));
    const int rows = nx >= 3 ? 2 : 1;
    const std::vector<double> xs = cuts(W_, nx), ys = cuts(D_, ny), zs = cuts(H_, rows);
    // ni x nj quads on the grid P(i, j), i <= ni, j <= nj, fronts along dP/di x dP/dj (inward).
    const auto tile = [&](const char* name, int role, int ni, int nj, auto P) {
      w_.line(std::string("g ") + name);
      w_.material(role);
      const long first = w_.vertex(P(0, 0));
      for (int k = 1; k < (ni + 1) * (nj + 1); ++k) w_.vertex(P(k % (ni + 1), k / (ni + 1)));
      const auto at = [&](int i, int j) { return first + j * (ni + 1) + i; };
      for (int j = 0; j < nj; ++j) {
        for (int i = 0; i < ni; ++i)
          w_.face({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    };
    const double W = W_, D = D_, H = H_;
    tile("floor", kFloor, nx, ny, [&](int i, int j) { return Vec3(xs[i], ys[j], 0); });
    tile("ceiling", kCeiling, ny, nx, [&](int i, int j) { return Vec3(xs[j], ys[i], H); });
    tile("wall_south", kWall, rows, nx, [&](int i, int j) { return Vec3(xs[j], 0, zs[i]); });
    tile("wall_north", kWall, nx, rows, [&](int i, int j) { return Vec3(xs[i], D, zs[j]); });
    tile("wall_west", kWall, ny, rows, [&](int i, int j) { return Vec3(0, ys[i], zs[j]); });
    tile("wall_east", kWall, rows, ny, [&](int i, int j) { return Vec3(W, ys[j], zs[i]); });
  }

  // A grid of slabs, one per 3.2 m or so each way, 0.5 mm thick, 1 to 10 mm below the ceiling.
  void lights() {
    const int lx = std::max(1, static_cast<int>(W_ / 3.2)),
              ly = std::max(1, static_cast<int>(D_ / 3.2));
    const bool long_ones = rng_.uniform() < 0.5;
    const double a = long_ones ? 0.6 : 0.3, b = long_ones ? 0.15 : 0.3;  // half sizes
    const double top = H_ - draw(rng_, 0.001, 0.01), bottom = top - 0.0005;
    long n = 0;
    for (int j = 0; j < ly; ++j) {
      for (int i = 0; i < lx; ++i) {
        w_.object("light", ++n);
        Frame f;
        f.o = Vec3(W_ * (i + 0.5) / lx, D_ * (j + 0.5) / ly, 0);
        w_.box(f, -a, a, -b, b, bottom, top, kLight);
      }
    }
  }

  // One workstation per cell of at least kCell (a table, its chair, a monitor, books, a cable and
  // a keyboard), as long as the count stays near `limit`; the first table is weighed against
  // the whole target, so that the smallest scenes have one.
  void workstations(long limit) {
    const auto cells = [](double len, double* margin) {
      *margin = len - 1.0 >= kCell ? 0.5 : std::max(0.05, (len - kCell) / 2);
      return std::max(1, static_cast<int>((len - 2 * *margin) / kCell));
    };
    double mx, my;
    const int cx = cells(W_, &mx), cy = cells(D_, &my);
    const double cw = (W_ - 2 * mx) / cx, cd = (D_ - 2 * my) / cy;
    for (int k = 0; k < cx * cy; ++k) {
      if (!w_.nearer(kTableFaces, k == 0 ? p_.faces : limit)) return;
      Table t;
      t.length = draw(rng_, 1.3, 1.8);
      t.depth = draw(rng_, 0.7, 0.85);
      t.height = draw(rng_, 0.72, 0.76);
      const double chair_x = draw(rng_, -0.15, 0.15),
                   chair_y = -t.depth / 2 - draw(rng_, 0.1, 0.25);
      // Within this circle about the table's centre: the table, and the chair however turned.
      const double r = std::max(length(t.length / 2, t.depth / 2),
                                length(std::abs(chair_x) + 0.42, std::abs(chair_y) + 0.42));
      const double x = mx + cw * (k % cx + 0.5) + draw(rng_, -1, 1) * std::max(0.0, cw / 2 - r);
      const double y = my + cd * (k / cx + 0.5) + draw(rng_, -1, 1) * std::max(0.0, cd / 2 - r);
      keep_out_.push_back({x, y, r});
      t.f.o = Vec3(x, y, 0);
      rotation(rng_, 1, true, &t.f.c, &t.f.s);
      table(t, k + 1);
      double c, s;
      rotation(rng_, 0.2, false, &c, &s);
      if (w_.nearer(kChairFaces, limit)) chair(t.f.child(chair_x, chair_y, 0, c, s), k + 1);
      if (w_.nearer(kMonitorFaces, limit)) monitor(t, k + 1);
      t.left.base = t.f.child(-t.length / 2 + 0.22, -0.02, t.height);
      t.right.base = t.f.child(t.length / 2 - 0.22, -0.02, t.height);
      for (int b = draw_int(rng_, 1, 3); b > 0 && w_.nearer(kBoxFaces, limit); --b) {
        book(t.left, k + 1);
      }
      if (w_.nearer(kCableFaces, limit)) cable(t, k + 1);
      keyboard(t, k + 1, limit);
      tables_.push_back(t);
    }
  }

  // The top slab and four legs reaching 1-20 mm below the floor and into the slab.
  void table(const Table& t, long n) {
    w_.object("table", n);
    const double thick = draw(rng_, 0.025, 0.04), leg = draw(rng_, 0.04, 0.06);
    const double inset = draw(rng_, 0.04, 0.1);
    w_.box(t.f, -t.length / 2, t.length / 2, -t.depth / 2, t.depth / 2, t.height - thick, t.height,
           kWood);
    for (int k = 0; k < 4; ++k) {
      const double x = (k & 1 ? 1 : -1) * (t.length / 2 - inset - leg / 2);
      const double y = (k & 2 ? 1 : -1) * (t.depth / 2 - inset - leg / 2);
      w_.box(t.f, x - leg / 2, x + leg / 2, y - leg / 2, y + leg / 2, -draw(rng_, 0.001, 0.02),
             t.height - thick * draw(rng_, 0.3, 0.7), kMetal);
    }
  }

  // A seat quad facing up; a back quad leaning back, sharing the seat's corner A and dropping
  // below the seat at its other bottom corner, so that it crosses the seat; four legs standing
  // on the floor (open at the bottom) and crossing the seat. The sitter faces +y.
  void chair(const Frame& f, long n) {
    w_.object("chair", n);
    w_.material(kFabric);
    const double s = draw(rng_, 0.42, 0.48) / 2, z = draw(rng_, 0.44, 0.48);
    const double high = draw(rng_, 0.4, 0.5), lean = high * draw(rng_, 0.1, 0.2);
    const double drop = draw(rng_, 0.02, 0.04), in = draw(rng_, 0.01, 0.03);
    const long a = w_.vertex(f.at(-s, -s, z)), b = w_.vertex(f.at(s, -s, z));
    const long c = w_.vertex(f.at(s, s, z)), d = w_.vertex(f.at(-s, s, z));
    w_.face({a, b, c, d});
    const long a_up = w_.vertex(f.at(-s, -s - lean, z + high));
    const long b_up = w_.vertex(f.at(s, -s + in - lean, z - drop + high));
    const long b_low = w_.vertex(f.at(s, -s + in, z - drop));
    w_.face({a, a_up, b_up, b_low});
    const double leg = draw(rng_, 0.025, 0.035);
    for (int k = 0; k < 4; ++k) {
      const double x = (k & 1 ? 1 : -1) * (s - 0.02 - leg / 2);
      const double y = (k & 2 ? 1 : -1) * (s - 0.02 - leg / 2);
      w_.box(f, x - leg / 2, x + leg / 2, y - leg / 2, y + leg / 2, 0, z + 0.012, kMetal, false);
    }
  }

  // A base plate on the table top and the screen standing on it, both touching exactly.
  void monitor(const Table& t, long n) {
    w_.object("monitor", n);
    double c, s;
    rotation(rng_, 0.05, false, &c, &s);
    const Frame f = t.f.child(draw(rng_, -0.05, 0.05), t.depth / 2 - 0.16, t.height, c, s);
    const double plate = 0.015, width = draw(rng_, 0.5, 0.6) / 2, deep = draw(rng_, 0.015, 0.025);
    w_.box(f, -0.11, 0.11, -0.09, 0.09, 0, plate, kPlastic);
    w_.box(f, -width, width, -deep, deep, plate, plate + draw(rng_, 0.32, 0.38), kScreen);
  }

  // A book lying on the stack, its bottom the top of the one below (the same double).
  void book(Stack& st, long n) {
    w_.object("books", n);
    double c, s;
    rotation(rng_, 0.1, false, &c, &s);
    const Frame f = st.base.child(0, 0, st.top, c, s);
    const double a = draw(rng_, 0.14, 0.21) / 2, b = draw(rng_, 0.18, 0.26) / 2;
    const double thick = draw(rng_, 0.015, 0.05);
    w_.box(f, -a, a, -b, b, 0, thick, kBook);
    st.top += thick;
  }

  // A vertical cable quad, 12 mm wide, through the table top near its back right corner.
  void cable(Table& t, long n) {
    w_.object("cable", n);
    w_.material(kPlastic);
    double c, s;
    rotation(rng_, 1, false, &c, &s);
    const Frame f = t.f.child(t.length / 2 - 0.12 - 0.025 * t.cables, t.depth / 2 - 0.08, 0, c, s);
    const double lo = t.height - draw(rng_, 0.2, 0.4), hi = t.height + draw(rng_, 0.01, 0.05);
    w_.face({w_.vertex(f.at(-0.006, 0, lo)), w_.vertex(f.at(0.006, 0, lo)),
             w_.vertex(f.at(0.006, 0, hi)), w_.vertex(f.at(-0.006, 0, hi))});
    ++t.cables;
  }

  // A body on the table top's front edge and rows of keys whose bottoms sit 1-2 mm inside it;
  // as many keys (10 to 108) as keep the count near `limit`, none if fewer would.
  void keyboard(const Table& t, long n, long limit) {
    const int rows = draw_int(rng_, 5, 6), cols_drawn = draw_int(rng_, 14, 18);
    const long spare = (limit - w_.faces()) / w_.sides() - kBoxFaces;
    const int cols = static_cast<int>(std::min<long>(cols_drawn, (spare + 3) / (kBoxFaces * rows)));
    if (cols < 2) return;
    w_.object("keyboard", n);
    const double pitch = 0.019, key = draw(rng_, 0.0155, 0.017) / 2, margin = 0.012;
    const double a = cols * pitch / 2 + margin, b = rows * pitch / 2 + margin;
    const double body = draw(rng_, 0.018, 0.028);
    double c, s;
    rotation(rng_, 0.06, false, &c, &s);
    const Frame f = t.f.child(draw(rng_, -0.05, 0.05), -t.depth / 2 + 0.06 + b, t.height, c, s);
    w_.box(f, -a, a, -b, b, 0, body, kPlastic);
    for (int j = 0; j < rows; ++j) {
      for (int i = 0; i < cols; ++i) {
        const double x = (i - (cols - 1) / 2.0) * pitch, y = (j - (rows - 1) / 2.0) * pitch;
        w_.box(f, x - key, x + key, y - key, y + key, body - draw(rng_, 0.001, 0.002),
               body + draw(rng_, 0.005, 0.008), kKeycap);
      }
    }
  }

  // Units along the walls, 0.45 m clear of the corners and of the workstations: a back panel
  // whose back lies in the wall's plane, sides and boards standing on the floor, and books
  // standing on every board but the top one, until the count nears the target.
  void shelves() {
    long n = 0;
    for (int wall = 0; wall < 4; ++wall) {
      // Local x along the wall, y into the room; (c, s) exactly 0 or +-1 keeps the back exact.
      const double len = wall % 2 == 0 ? W_ : D_;
      static const double kC[4] = {1, 0, -1, 0}, kS[4] = {0, 1, 0, -1};
      for (double at = 0.45 + draw(rng_, 0, 0.3);;) {
        const double width = draw(rng_, 0.8, 1.2), deep = draw(rng_, 0.3, 0.4);
        const int boards = draw_int(rng_, 5, 7);
        if (at + width > len - 0.45) break;
        Frame f;
        f.c = kC[wall], f.s = kS[wall];
        f.o = wall == 0   ? Vec3(at, 0, 0)
              : wall == 1 ? Vec3(W_, at, 0)
              : wall == 2 ? Vec3(W_ - at, D_, 0)
                          : Vec3(0, D_ - at, 0);
        bool clear = true;  // the footprint [0, width] x [0, deep] 5 cm from every circle
        for (const Circle& k : keep_out_) {
          const double dx = k.x - f.o.x(), dy = k.y - f.o.y();
          const double x = f.c * dx + f.s * dy, y = f.c * dy - f.s * dx;  // k's centre, local
          const double ox = x - std::clamp(x, 0.0, width), oy = y - std::clamp(y, 0.0, deep);
          clear = clear && length(ox, oy) > k.r + 0.05;
        }
        const double gap = rng_.uniform() < 0.3 ? 0 : draw(rng_, 0.02, 0.4);
        if (clear) {
          if (w_.faces() + (3 + boards) * kBoxFaces * w_.sides() > p_.faces) return;
          if (!shelf(f, width, deep, boards, ++n)) return;
        }
        at += width + gap;
      }
    }
  }

  // One unit; false once a book would take the count away from the target.
  bool shelf(const Frame& f, double width, double deep, int boards, long n) {
    w_.object("shelf", n);
    const double panel = draw(rng_, 0.018, 0.025), high = draw(rng_, 1.6, std::min(2.2, H_ - 0.4));
    w_.box(f, 0, width, 0, panel, 0, high, kWood);
    w_.box(f, 0, panel, panel, deep, 0, high, kWood);
    w_.box(f, width - panel, width, panel, deep, 0, high, kWood);
    std::vector<double> tops(boards);
    for (int k = 0; k < boards; ++k) {
      const double z = (high - panel) * k / (boards - 1);
      tops[k] = k == boards - 1 ? high : z + panel;
      w_.box(f, panel, width - panel, panel, deep, k == boards - 1 ? high - panel : z, tops[k],
             kWood);
    }
    w_.object("shelf_books", n);
    const double space = (high - panel) / (boards - 1) - panel;
    for (int k = 0; k + 1 < boards; ++k) {
      for (double x = panel + draw(rng_, 0, 0.02);;) {
        const double thick = draw(rng_, 0.012, 0.045);
        if (x + thick > width - panel) break;
        if (!w_.nearer(kBoxFaces, p_.faces)) return false;
        const double back = rng_.uniform() < 0.5 ? panel : panel + draw(rng_, 0.002, 0.03);
        const double front = std::min(deep, back + draw(rng_, 0.14, 0.25));
        w_.box(f, x, x + thick, back, front, tops[k],
               tops[k] + draw(rng_, 0.15, std::min(0.3, space - 0.02)), kBook);
        x += thick + (rng_.uniform() < 0.3 ? 0 : draw(rng_, 0.0005, 0.003));
      }
    }
    return true;
  }

  // What the target still wants: books on the tables' right-hand stacks, then cables, a table
  // at a time.
  void fill() {
    for (int round = 0; round < kMaxStack; ++round) {
      for (size_t k = 0; k < tables_.size() && w_.nearer(kBoxFaces, p_.faces); ++k) {
        book(tables_[k].right, long(k) + 1);
      }
    }
    for (int round = 0; round < kMaxCables; ++round) {
      for (size_t k = 0; k < tables_.size() && w_.nearer(kCableFaces, p_.faces); ++k) {
        cable(tables_[k], long(k) + 1);
      }
    }
  }

  const FurnishedSceneParams& p_;
  Rng rng_;
  Writer w_;
  double W_ = 0, D_ = 0, H_ = 0;
  std::vector<Table> tables_;
  std::vector<Circle> keep_out_;  // the workstations' footprints, which shelves stay out of
};

}  // namespace

std::string furnished_scene_obj(const FurnishedSceneParams& p, const std::string& mtllib) {
  check_params(p);
  return Generator(p, mtllib).run();
}

std::string furnished_scene_mtl(const FurnishedSceneParams& p) {
  check_params(p);
  const Palette pal = palette(p);
  char buf[128];
  std::snprintf(buf, sizeof buf, ", max reflectance %.9g\n", p.max_reflectance);
  std::string out = "# hrad furnished scene (experiments/furnished_scene.cpp), seed " +
                    std::to_string(p.seed) + buf;
  for (int m = 0; m < pal.count; ++m) {
    std::snprintf(buf, sizeof buf, "newmtl %s\nKd %.9g %.9g %.9g\n", kNames[m], pal.kd[m][0],
                  pal.kd[m][1], pal.kd[m][2]);
    out += buf;
  }
  out += "newmtl light\nKd 0 0 0\nKe 3 3 3\n";
  return out;
}

}  // namespace hrad
