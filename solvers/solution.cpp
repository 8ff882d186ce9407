#include "solvers/solution.h"

#include "util/check.h"

namespace hrad {

nlohmann::json to_json(const RGB& c) { return nlohmann::json::array({c[0], c[1], c[2]}); }

std::vector<RGB> face_averages(const Scene& scene, const LeafMesh& leaves) {
  std::vector<RGB> sum(scene.faces.size(), RGB::Zero());
  std::vector<double> area(scene.faces.size(), 0.0);
  for (size_t k = 0; k < leaves.size(); ++k) {
    const int f = scene.patches[leaves.patch[k]].face;
    sum[f] += leaves.B[k] * leaves.poly[k].area;
    area[f] += leaves.poly[k].area;
  }
  for (size_t f = 0; f < sum.size(); ++f) {
    if (area[f] > 0) sum[f] /= area[f];
  }
  return sum;
}

const FlatStats& Solution::flat_stats() const {
  const FlatStats* s = std::get_if<FlatStats>(&stats);
  if (s == nullptr)
    check_failed(__FILE__, __LINE__,
                 std::string("flat stats of a ") + name_of(method) + " solution");
  return *s;
}

const HierarchicalStats& Solution::hierarchical_stats() const {
  const HierarchicalStats* s = std::get_if<HierarchicalStats>(&stats);
  if (s == nullptr) {
    check_failed(__FILE__, __LINE__,
                 std::string("hierarchical stats of a ") + name_of(method) + " solution");
  }
  return *s;
}

nlohmann::json stats_json(const Solution& s) { return to_json(s.stats); }

nlohmann::json solution_json(const Scene& scene, const Solution& s) {
  nlohmann::json patches = nlohmann::json::array();
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    const Face& face = scene.faces[f];
    HRAD_CHECK(face.material >= 0 && face.material < int(scene.materials.size()));
    const Material& m = scene.materials[face.material];
    // A two-sided surface is two faces: "side" says which, "input_face" which surface.
    patches.push_back({{"index", f},
                       {"input_face", face.input_face >= 0 ? face.input_face : int(f)},
                       {"side", face.side == 0 ? "front" : "back"},
                       {"material", m.name},
                       {"area", face.area},
                       {"reflectance", to_json(m.rho)},
                       {"emission", to_json(kPi * m.Ke)},
                       {"radiosity", to_json(s.face_B[f])}});
    // Conditioned: area is the visible pieces'; what was left out of the face, beside it.
    if (scene.conform) patches.back()["area_left_out"] = scene.conform->face_area_dropped[f];
    if (!s.face_B_gathered.empty()) {
      patches.back()["radiosity_gathered"] = to_json(s.face_B_gathered[f]);
    }
  }
  nlohmann::json j = {
      {"scene", scene.name},
      {"scene_hash", scene.content_hash},
      {"method", name_of(s.method)},
      {"trusted", s.trusted()},
      {"untrusted_reasons", s.untrusted_reasons},
      {"patches", patches},
      {"power",
       {{"emitted", to_json(s.power.emitted)},
        {"absorbed", to_json(s.power.absorbed)},
        {"escaped", to_json(s.power.escaped)}}},
      {"stats", stats_json(s)},
      {"warnings", scene.warnings},
  };
  for (auto it = s.extra.begin(); it != s.extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

}  // namespace hrad
