#include "render/camera.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "kernels/visibility.h"
#include "util/check.h"

namespace hrad {

PinholeCamera::PinholeCamera(const Camera& camera) : camera_(camera) {
  if (camera.width <= 0 || camera.height <= 0) {
    throw input_error("--size", 0,
                      "image size must be positive (got " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height) + ")");
  }
  if (!(camera.fov_deg > 0 && camera.fov_deg < 180)) {
    throw input_error("--fov", 0, "vertical field of view must be in (0, 180) degrees");
  }
  const Vec3 view = camera.at - camera.from;
  if (!(view.norm() > 0) || !view.allFinite()) {
    throw input_error("--camera-at", 0, "the camera must look at a point other than its own");
  }
  forward_ = view.normalized();
  const Vec3 side = forward_.cross(camera.up);
  if (!(side.norm() > 1e-9 * camera.up.norm()) || !camera.up.allFinite()) {
    throw input_error("--camera-up", 0, "the up vector must not be parallel to the view direction");
  }
  // Right-handed: with forward +z and up +y the image's right is -x (the Cornell Box's red
  // wall at x = 556 appears on the left, as on its data page).
  right_ = side.normalized();
  up_ = right_.cross(forward_);
  tan_half_ = std::tan(0.5 * camera.fov_deg * kPi / 180);
}

Ray PinholeCamera::ray(double x, double y) const {
  const double h = camera_.height, w = camera_.width;
  const double sx = (2 * x - w) / h * tan_half_;
  const double sy = (h - 2 * y) / h * tan_half_;
  return {camera_.from, (forward_ + sx * right_ + sy * up_).normalized()};
}

// ---- the default camera ----
//
// A scene file rarely says which way is up (OBJ exports are usually y up, MGF scenes z up,
// and a room may be rotated off the axes), and a camera that guesses from the file's axes
// looks at a close-up of one wall. So the default view is read off the geometry:
//
// 1. The vertical axis is the direction holding the largest area of faces that face along it
//    (either way): the floor and the ceiling, table tops, seats and shelves are horizontal, and
//    in a room at least as wide as it is high they outweigh either pair of opposite walls.
//    The candidates are the world axes and the normals of the largest patches, so that a room
//    rotated off the axes still works; a face counts by its area times a weight falling from
//    1 along the candidate to 0 at 10 degrees off it, and the winner is refined to the
//    principal direction of the normals it counted (snapped to a world axis within half a
//    degree). A tie within 2% goes to the candidate the emitters face along, then to the
//    earlier candidate (z, y, x first).
// 2. Its sign (which way is up), by the first of these cues that is decisive:
//    a. the emitters (by power): lights hang from the ceiling and shine down. If their
//       power-weighted normals lean along the axis by more than half, up is against them;
//       else if their power-weighted mean height is off the middle by more than a tenth of
//       the height, up is toward them (a lamp tessellated as a sphere, or a two-sided one).
//    b. the furniture: the faces that are neither in the box's two horizontal planes (the
//       floor and the ceiling) nor span 90% of its height (walls) mostly stand on the floor,
//       so their area-weighted mean height lies below the middle; off by more than 3% of the
//       height, up is away from it.
//    c. one-sided facing area: seen from inside, floors and table tops face up and ceilings
//       down; where one side has more than 10% more such area (no ceiling, objects without
//       bottoms), up is the way more of it faces.
//    The fallback is the sign that makes the axis's largest world component positive.
// 3. The eye and view: in the box of the scene along (across 1, across 2, up), where across 1
//    is the direction of the largest wall area orthogonal to up, the candidates are the four
//    corners a little in from the walls (12% and 25% of the room's width and depth) and the
//    middles of the four walls (12% in), all at 60% of the height, each looking at the
//    centre of the floor plan at 30% of the height; then four views from outside the box,
//    above its corners, looking at its centre (for a scene that is an object, not a room).
//    Each is scored by a grid of probe rays over its own view: the share of rays that meet a
//    front face farther than 3% of the box's diagonal, times the square root of the number of
//    faces they meet. A view from inside furniture meets back faces (or a few faces close
//    by), a close-up of one wall meets one face, a room seen from outside meets back faces:
//    all score low. The highest score wins, the earlier candidate on a tie, so the camera is
//    deterministic; with no front face seen from anywhere, the first candidate is taken.
// A scene's own camera (the Cornell Box has the one of its data page) comes before all this.
namespace {

constexpr double kDegree = kPi / 180;
constexpr double kDefaultFov = 60;

// How much a face of unit normal n faces along the axis d (either way): 1 along it, falling
// linearly in the cosine to 0 at 10 degrees off it.
double along(const Vec3& n, const Vec3& d) {
  static const double c0 = std::cos(10 * kDegree);
  const double c = std::abs(n.dot(d));
  return c <= c0 ? 0 : (c - c0) / (1 - c0);
}

// The area facing along d, over the patches given (by index).
double area_along(const Scene& scene, const std::vector<int>& patches, const Vec3& d) {
  double sum = 0;
  for (int i : patches) sum += scene.patches[i].poly.area * along(scene.patches[i].poly.normal, d);
  return sum;
}

// A unit direction up to sign, in one canonical sign: its largest component positive.
Vec3 canonical(const Vec3& d) {
  int k = 0;
  d.cwiseAbs().maxCoeff(&k);
  return d[k] < 0 ? Vec3(-d) : d;
}

// d snapped to a world axis if it lies within half a degree of one.
Vec3 snap(const Vec3& d) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) > std::cos(0.5 * kDegree))
      return d[k] < 0 ? Vec3(-Vec3::Unit(k)) : Vec3::Unit(k);
  }
  return d;
}

// The axis (up to sign, canonical) holding the largest area of the patches given facing along
// it, among the world axes and the patches' own normals, all taken orthogonal to `normal_to`
// when it is non-zero (then only the normals within 10 degrees of that plane are candidates).
Vec3 dominant_axis(const Scene& scene, const std::vector<int>& patches, const Vec3& normal_to,
                   const std::vector<double>& emitter_power) {
  const bool planar = normal_to.squaredNorm() > 0;
  auto flatten = [&](Vec3 d) -> std::optional<Vec3> {
    if (planar) d -= d.dot(normal_to) * normal_to;
    const double len = d.norm();
    if (!(len > 1e-6)) return std::nullopt;
    return canonical(d / len);
  };
  std::vector<Vec3> candidates;
  auto add = [&](const Vec3& d) {
    const auto c = flatten(d);
    if (!c) return;
    for (const Vec3& e : candidates) {
      if (std::abs(e.dot(*c)) > std::cos(1 * kDegree)) return;  // one already stands for it
    }
    candidates.push_back(*c);
  };
  for (int k : {2, 1, 0}) add(Vec3::Unit(k));
  // The largest patches, largest first (ties by index), up to 256 candidates.
  std::vector<int> by_area = patches;
  std::stable_sort(by_area.begin(), by_area.end(), [&](int a, int b) {
    return scene.patches[a].poly.area > scene.patches[b].poly.area;
  });
  static const double s0 = std::sin(10 * kDegree);
  for (int i : by_area) {
    if (candidates.size() >= 256) break;
    const Vec3& n = scene.patches[i].poly.normal;
    if (planar && std::abs(n.dot(normal_to)) > s0) continue;
    add(n);
  }
  if (candidates.empty()) return Vec3::Zero();
  std::vector<double> score(candidates.size());
  size_t best = 0;
  for (size_t c = 0; c < candidates.size(); ++c) {
    score[c] = area_along(scene, patches, candidates[c]);
    if (score[c] > score[best]) best = c;
  }
  // Near ties (a cubical room): the candidate the emitters face along most, then the earlier.
  auto lit = [&](const Vec3& d) {
    double sum = 0;
    for (int i : patches) sum += emitter_power[i] * along(scene.patches[i].poly.normal, d);
    return sum;
  };
  size_t pick = best;
  double pick_lit = lit(candidates[best]);
  for (size_t c = 0; c < candidates.size(); ++c) {
    if (c == best || score[c] < 0.98 * score[best]) continue;
    const double l = lit(candidates[c]);
    if (l > pick_lit * (1 + 1e-9) || (l >= pick_lit * (1 - 1e-9) && c < pick)) {
      pick = c;
      pick_lit = l;
    }
  }
  // Refined: the principal direction of the normals it counted (in the plane, if one).
  const Vec3 d = candidates[pick];
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (int i : patches) {
    const double w = scene.patches[i].poly.area * along(scene.patches[i].poly.normal, d);
    if (w <= 0) continue;
    Vec3 n = scene.patches[i].poly.normal;
    if (planar) n -= n.dot(normal_to) * normal_to;
    m += w * n * n.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  if (eig.info() != Eigen::Success) return d;
  const Vec3 refined = eig.eigenvectors().col(2);
  if (!(std::abs(refined.dot(d)) > std::cos(10 * kDegree))) return d;
  const auto r = flatten(refined);
  return r ? canonical(snap(*r)) : d;
}

// Which way along the axis is up (+1 or -1): rule 2 above.
double up_sign(const Scene& scene, const std::vector<int>& patches, const Vec3& axis,
               const std::vector<double>& emitter_power) {
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  for (int i : patches) {
    const Polygon& p = scene.patches[i].poly;
    for (int k = 0; k < p.n; ++k) {
      lo = std::min(lo, p.v[k].dot(axis));
      hi = std::max(hi, p.v[k].dot(axis));
    }
  }
  const double height = hi - lo, mid = 0.5 * (lo + hi);
  // a. The emitters.
  double power = 0, facing = 0, at = 0;
  for (int i : patches) {
    const double w = emitter_power[i];
    if (w <= 0) continue;
    power += w;
    facing += w * scene.patches[i].poly.normal.dot(axis);
    at += w * scene.patches[i].poly.centroid.dot(axis);
  }
  // b. The furniture.
  double area = 0, moment = 0, up_area = 0, down_area = 0;
  for (int i : patches) {
    const Polygon& p = scene.patches[i].poly;
    const double c = p.normal.dot(axis);
    const double w = p.area * along(p.normal, axis);
    if (c > 0)
      up_area += w;
    else
      down_area += w;
    if (emitter_power[i] > 0) continue;
    double plo = std::numeric_limits<double>::max(), phi = -plo;
    for (int k = 0; k < p.n; ++k) {
      plo = std::min(plo, p.v[k].dot(axis));
      phi = std::max(phi, p.v[k].dot(axis));
    }
    // Not the floor or the ceiling (in the box's planes), nor a wall (floor to ceiling).
    if (phi - lo <= 1e-3 * height || hi - plo <= 1e-3 * height) continue;
    if (phi - plo > 0.9 * height) continue;
    area += p.area;
    moment += p.area * (p.centroid.dot(axis) - mid);
  }
  if (!(height > 0)) return up_area >= down_area ? 1 : -1;
  if (power > 0) {
    if (std::abs(facing) > 0.5 * power) return facing > 0 ? -1 : 1;
    const double off = at / power - mid;
    if (std::abs(off) > 0.1 * height) return off > 0 ? 1 : -1;
  }
  if (area > 0) {
    const double off = moment / area;
    if (std::abs(off) > 0.03 * height) return off < 0 ? 1 : -1;
  }
  if (up_area > 1.1 * down_area) return 1;
  if (down_area > 1.1 * up_area) return -1;
  int k = 0;
  axis.cwiseAbs().maxCoeff(&k);
  return axis[k] < 0 ? -1 : 1;
}

// Rule 3's score of a view: the share of an n x n grid of probe rays over it that meet a front
// face farther than `near`, times the square root of the number of faces they meet.
double view_score(const Scene& scene, const Visibility& vis, const Camera& camera, double near,
                  std::vector<int>& seen_at, int mark) {
  const int n = 24;
  Camera probe = camera;
  probe.width = probe.height = n;
  const PinholeCamera pinhole(probe);
  int front = 0, faces = 0;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const Ray ray = pinhole.ray(x + 0.5, y + 0.5);
      const auto hit = vis.intersect(ray.origin, ray.dir);
      if (!hit || hit->t <= near) continue;
      const Patch& p = scene.patches[hit->patch];
      if (ray.dir.dot(p.poly.normal) >= 0) continue;  // a back face
      ++front;
      const int f = p.face >= 0 ? p.face : hit->patch;
      if (seen_at[f] != mark) {
        seen_at[f] = mark;
        ++faces;
      }
    }
  }
  return static_cast<double>(front) / (n * n) * std::sqrt(static_cast<double>(faces));
}

}  // namespace

Camera default_camera(const Scene& scene) {
  if (scene.camera) return *scene.camera;
  Camera c;
  std::vector<int> patches;
  for (size_t i = 0; i < scene.patches.size(); ++i) {
    const Polygon& p = scene.patches[i].poly;
    if (p.area > 0 && p.normal.allFinite() && p.normal.squaredNorm() > 0.5) {
      patches.push_back(static_cast<int>(i));
    }
  }
  if (patches.empty()) return c;
  std::vector<double> emitter_power(scene.patches.size(), 0.0);
  for (int i : patches) {
    emitter_power[i] = std::max(0.0, scene.patches[i].E.sum()) * scene.patches[i].poly.area;
  }

  // 1 and 2: the frame (across1, across2, up).
  const Vec3 axis = dominant_axis(scene, patches, Vec3::Zero(), emitter_power);
  const Vec3 up = up_sign(scene, patches, axis, emitter_power) * axis;
  Vec3 across1 = dominant_axis(scene, patches, up, emitter_power);
  if (across1.squaredNorm() == 0) {  // no wall: any horizontal direction
    across1 = up.unitOrthogonal();
  }
  const Vec3 across2 = up.cross(across1);
  const Eigen::Matrix3d to_frame =
      (Eigen::Matrix3d() << across1.transpose(), across2.transpose(), up.transpose()).finished();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (int i : patches) {
    const Polygon& p = scene.patches[i].poly;
    for (int k = 0; k < p.n; ++k) {
      const Vec3 q = to_frame * p.v[k];
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  const Vec3 extent = hi - lo;
  const double diagonal = extent.norm();
  // Frame coordinates (fractions of the box along across1, across2, up) to a world point.
  auto world = [&](double a, double b, double h) -> Vec3 {
    return to_frame.transpose() * (lo + Vec3(a, b, h).cwiseProduct(extent));
  };

  // 3: the candidate views, in order.
  std::vector<Camera> candidates;
  auto add = [&](const Vec3& from, const Vec3& at) {
    Camera v;
    v.from = from;
    v.at = at;
    v.up = up;
    v.fov_deg = kDefaultFov;
    if (!((v.at - v.from).norm() > 0)) return;
    if (!(v.up.cross((v.at - v.from).normalized()).norm() > 1e-6)) return;
    candidates.push_back(v);
  };
  const Vec3 target = world(0.5, 0.5, 0.3);
  const double corners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (double inset : {0.12, 0.25}) {
    for (const auto& k : corners) {
      add(world(k[0] == 0 ? inset : 1 - inset, k[1] == 0 ? inset : 1 - inset, 0.6), target);
    }
  }
  const double walls[4][2] = {{0.12, 0.5}, {0.88, 0.5}, {0.5, 0.12}, {0.5, 0.88}};
  for (const auto& w : walls) add(world(w[0], w[1], 0.6), target);
  const Vec3 centre = world(0.5, 0.5, 0.5);
  for (const auto& k : corners) {
    const Vec3 dir = to_frame.transpose() * Vec3(k[0] * 2 - 1, k[1] * 2 - 1, 1).normalized();
    add(centre + 1.1 * std::max(diagonal, 1e-9) * dir, centre);
  }
  if (candidates.empty()) {  // a point-like scene: look at it from -z
    c.at = centre;
    c.from = centre - Vec3::UnitZ();
    c.up = Vec3::UnitY();
    return c;
  }

  const Visibility vis(scene);
  std::vector<int> seen_at(std::max(scene.faces.size(), scene.patches.size()), -1);
  size_t best = 0;
  double best_score = 0;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const double s =
        view_score(scene, vis, candidates[k], 0.03 * diagonal, seen_at, static_cast<int>(k));
    if (s > best_score) {
      best_score = s;
      best = k;
    }
  }
  return candidates[best];
}

}  // namespace hrad
