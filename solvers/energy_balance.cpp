#include "solvers/energy_balance.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>
#include <vector>

#include "kernels/random.h"
#include "kernels/sampling.h"
#include "kernels/visibility.h"
#include "util/timer.h"

namespace hrad {

namespace {

// A leaf's identity for its random stream: its patch and its vertices (docs/design.md: geometric
// identity, never array positions).
uint64_t leaf_key(uint64_t seed, int patch, const Polygon& p) {
  uint64_t h = hash_combine(mix64(seed ^ 0x656e65726779ull), static_cast<uint64_t>(patch));
  for (int i = 0; i < p.n; ++i) {
    for (int k = 0; k < 3; ++k) {
      uint64_t bits;
      const double x = p.v[i][k];
      std::memcpy(&bits, &x, sizeof bits);
      h = hash_combine(h, bits);
    }
  }
  return h;
}

struct LeafTally {
  int rays = 0;
  int escaped = 0;
  std::vector<int> back;  // the face of each ray that met a one-sided face from behind
};

// Whether each face is the only side of its input face: such a face absorbs what reaches its
// back, where no patch receives it.
std::vector<uint8_t> one_sided_faces(const Scene& scene) {
  const std::vector<int> other = other_sides(scene);
  std::vector<uint8_t> one(scene.faces.size());
  for (size_t k = 0; k < one.size(); ++k) one[k] = other[k] < 0;
  return one;
}

}  // namespace

EnergyBalance energy_balance(const Scene& scene, const Solution& solution,
                             const EnergyBalanceOptions& o) {
  EnergyBalance b;
  const LeafMesh& leaves = solution.leaves;
  b.emitted = solution.power.emitted;
  b.solution = solution.power.escaped;
  b.face_geometric.assign(scene.faces.size(), RGB::Zero());
  b.face_back.assign(scene.faces.size(), RGB::Zero());
  b.face_solution = solution.face_escaped;
  if (leaves.size() == 0 || o.rays <= 0) return b;

  // Rays in proportion to the power a leaf sends out (the variance of sum B A e is then
  // least), at least min_rays a leaf.
  double power = 0;
  for (size_t k = 0; k < leaves.size(); ++k) power += leaves.B[k].sum() * leaves.poly[k].area;
  const double offset = ray_offset(scene);
  const Visibility visibility(scene);
  const std::vector<uint8_t> one_sided = one_sided_faces(scene);

  std::vector<LeafTally> tally(leaves.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size()), [&](const auto& range) {
    enable_ftz_daz();
    for (size_t k = range.begin(); k != range.end(); ++k) {
      const Polygon& p = leaves.poly[k];
      if (!(p.area > 0)) continue;
      const double share = power > 0 ? leaves.B[k].sum() * p.area / power : 0.0;
      const long wanted = std::lround(double(o.rays) * share);
      const int side = std::max(1, static_cast<int>(std::ceil(
                                       std::sqrt(double(std::max<long>(wanted, o.min_rays))))));
      Rng rng(leaf_key(o.seed, leaves.patch[k], p));
      LeafTally t;
      for (int i = 0; i < side; ++i) {
        for (int j = 0; j < side; ++j) {
          const double u = (i + rng.uniform()) / side, v = (j + rng.uniform()) / side;
          const Vec3 x = sample_polygon(p, u, v);
          const double u1 = rng.uniform(), u2 = rng.uniform();
          const Vec3 dir = cosine_direction(p.normal, u1, u2);
          const auto hit = first_hit_leaving(visibility, x, p.normal, dir, leaves.patch[k], offset);
          ++t.rays;
          if (!hit) {
            ++t.escaped;
          } else {
            const Patch& q = scene.patches[static_cast<size_t>(hit->patch)];
            if (dir.dot(q.poly.normal) > 0 && one_sided[static_cast<size_t>(q.face)]) {
              t.back.push_back(q.face);
            }
          }
        }
      }
      tally[k] = t;
    }
  });

  // Summed in leaf order, so the total does not depend on the threads.
  RGB variance = RGB::Zero();
  for (size_t k = 0; k < leaves.size(); ++k) {
    const LeafTally& t = tally[k];
    if (t.rays == 0) continue;
    const double e = double(t.escaped) / t.rays;
    const double back = double(t.back.size()) / t.rays;
    const RGB leaving = leaves.B[k] * leaves.poly[k].area;
    b.geometric += leaving * e;
    b.back += leaving * back;
    // Of what the geometry loses, escaped or on a back (a multinomial share): stratified
    // sampling has at most the variance of independent sampling, a bound.
    const double lost = e + back;
    variance += leaving.square() * lost * (1 - lost) / std::max(1, t.rays - 1);
    b.face_geometric[static_cast<size_t>(scene.patches[static_cast<size_t>(leaves.patch[k])].face)] +=
        leaving * lost;
    for (const int f : t.back) b.face_back[static_cast<size_t>(f)] += leaving / t.rays;
    b.rays += t.rays;
  }
  b.standard_error = variance.sqrt();
  const double emitted = b.emitted.sum();
  b.departure = emitted > 0 ? (b.solution - b.geometric - b.back).sum() / emitted : 0;
  return b;
}

EnergyBalanceStats energy_balance_stats(const EnergyBalance& b) {
  const double emitted = b.emitted.sum();
  const auto share = [&](const RGB& x) { return emitted > 0 ? x.sum() / emitted : 0.0; };
  EnergyBalanceStats st;
  st.geometric_escape_fraction = share(b.geometric);
  st.back_face_fraction = share(b.back);
  st.solution_escape_fraction = share(b.solution);
  st.departure = b.departure;
  st.departure_standard_error = share(b.standard_error);
  st.rays = static_cast<uint64_t>(b.rays);
  return st;
}

namespace {

// The three faces of largest |value(f)|, as " F (line L)VERB x%", x the share of the emission.
template <class Value, class Verb>
void name_faces(std::ostringstream& w, const Scene& scene, size_t n, double emitted,
                const Value& value, const Verb& verb) {
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return std::abs(value(x)) > std::abs(value(y)); });
  for (size_t i = 0; i < std::min<size_t>(3, order.size()); ++i) {
    const size_t f = order[i];
    w << (i ? ", " : " ") << f;
    if (scene.faces[f].line > 0) w << " (line " << scene.faces[f].line << ")";
    w << verb(f) << 100 * std::abs(value(f)) / emitted << "%";
  }
}

}  // namespace

std::string back_face_warning(const Scene& scene, const EnergyBalance& b,
                              const EnergyBalanceOptions& o) {
  const double emitted = b.emitted.sum();
  if (!(emitted > 0) || !(b.back.sum() > o.warn_fraction * emitted)) return {};
  std::ostringstream w;
  w.precision(3);
  w << "energy balance: " << 100 * b.back.sum() / emitted
    << "% of the emitted power reaches the backs of one-sided faces, which absorb it (the model "
       "loses it, not the method); most on faces";
  name_faces(w, scene, b.face_back.size(), emitted, [&](size_t f) { return b.face_back[f].sum(); },
             [](size_t) { return " "; });
  w << " (turn them to face the light, or make them two-sided)";
  return w.str();
}

std::string energy_balance_warning(const Scene& scene, const EnergyBalance& b,
                                   const EnergyBalanceOptions& o) {
  const double emitted = b.emitted.sum();
  if (!(emitted > 0)) return {};
  const double se = b.standard_error.sum() / emitted;
  if (std::abs(b.departure) <= o.warn_fraction + 3 * se) return {};
  std::ostringstream w;
  w.precision(3);
  w << "energy balance: the solution lets " << 100 * b.solution.sum() / emitted
    << "% of the emitted power escape, the geometry " << 100 * b.geometric.sum() / emitted
    << "%";
  if (b.back.sum() > 0) {
    w << " and the backs of one-sided faces absorb " << 100 * b.back.sum() / emitted << "%";
  }
  w << " (+- " << 100 * se << "%): the solution "
    << (b.departure > 0 ? "loses " : "creates ") << 100 * std::abs(b.departure)
    << "% of the emission";
  if (b.face_solution.size() == b.face_geometric.size()) {
    const auto gap = [&](size_t f) { return (b.face_solution[f] - b.face_geometric[f]).sum(); };
    w << "; most in faces";
    name_faces(w, scene, b.face_geometric.size(), emitted, gap,
               [&](size_t f) { return gap(f) > 0 ? " loses " : " gains "; });
  }
  w << " (the faces touching or crossing others, or coarse links: see stats.energy_balance)";
  return w.str();
}

void check_energy_balance(const Scene& scene, Solution& solution,
                          const EnergyBalanceOptions& options) {
  if (options.rays <= 0) return;
  const Stopwatch watch;
  const EnergyBalance b = energy_balance(scene, solution, options);
  EnergyBalanceStats st = energy_balance_stats(b);
  st.seconds = watch.seconds();
  const std::string w = energy_balance_warning(scene, b, options);
  const std::string back = back_face_warning(scene, b, options);
  std::visit(
      [&](auto& method_stats) {
        method_stats.energy_balance = st;
        if (!back.empty()) method_stats.warnings.push_back(back);
        if (!w.empty()) method_stats.warnings.push_back(w);
      },
      solution.stats);
}

}  // namespace hrad
