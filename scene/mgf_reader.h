// Internal to MGF import (scene/mgf_import.h), not part of its interface: the entities of a
// file as statements, and the reader that runs them, whose parts live in three files:
// mgf_import.cpp (statements, files, includes, transforms and the entities' dispatch),
// mgf_materials.cpp (colours and materials) and mgf_geometry.cpp (vertices, faces and the
// tessellated primitives).
#pragma once

#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "scene/colour.h"
#include "scene/face_builder.h"
#include "scene/mgf_import.h"

namespace hrad {
namespace mgf {

struct Statement {
  int line = 0;
  std::vector<std::string> t;
};

struct MgfFile {
  int file = 0;        // index into Scene::files
  std::string folder;  // of the file, with a trailing slash, for relative includes
  std::vector<Statement> st;
  std::vector<std::size_t> xf_end;  // per statement: for an `xf` with arguments, its closing xf
};

// Entities, one a line; a backslash before the newline continues the entity on the next line.
std::vector<Statement> statements_of(const FaceBuilder& b, int file, const std::string& text);

using Affine = Eigen::Affine3d;

// An `xf` argument list: the transform before the first -a, and for each -a its count and step.
struct XfSpec {
  Affine prefix = Affine::Identity();
  std::vector<std::pair<long, Affine>> arrays;
};

struct Vertex {
  Vec3 p = Vec3::Zero();
  Vec3 n = Vec3::Zero();
  bool has_p = false;
};

// RenderPark's rule for a material that would reflect all it receives: when the largest channel
// of Rd + Rs reaches 1, both are scaled so that it is 1 - 1e-6.
constexpr double kMostReflectance = 1 - 1e-6;

struct MgfMaterial {
  Chromaticity rd_c, ed_c, rs_c;
  double rd = 0, td = 0, rs = 0, ts = 0, ed = 0;
  int sides = 2;         // MGF's default
  int scene_index = -1;  // its Scene::materials entry while unchanged
};

// Runs the statements of a file and of the files it includes into a scene, through one face
// builder (scene/face_builder.h).
class Reader {
 public:
  Reader(Scene& scene, const IncludeLookup& find, const ImportOptions& options);
  void read(const NamedText& top);

 private:
  // ---- files (mgf_import.cpp) ----
  void read_file(const NamedText& text, int depth);
  void run(const MgfFile& f, std::size_t begin, std::size_t end);
  // Runs body once per array instance, with that instance's transform on the stack.
  template <typename Body>
  void for_each_instance(const Site& at, const XfSpec& spec, const Body& body);
  void include(const MgfFile& f, const Site& at, const std::vector<std::string>& t);

  // ---- numbers and transforms (mgf_import.cpp) ----
  double number(const Site& at, const std::string& token) const;
  long count(const Site& at, const std::string& token, const char* what, long most) const;
  void expect(const Site& at, const std::vector<std::string>& t, std::size_t lo, std::size_t hi,
              const std::string& needs) const;
  XfSpec parse_xf(const Site& at, const std::vector<std::string>& t, std::size_t from) const;

  // ---- entities (mgf_import.cpp dispatches them) ----
  void entity(const MgfFile& f, const Site& at, const std::vector<std::string>& t);
  // `c`, `m`, `v`: [name [= [template]]].
  template <typename T>
  void context(const Site& at, const std::vector<std::string>& t, std::map<std::string, T>& table,
               std::string& current, T& unnamed, const T& fresh) {
    if (t.size() == 1) {
      unnamed = fresh;
      current.clear();
      return;
    }
    if (t.size() == 2) {
      if (!table.count(t[1])) {
        throw b_.error(
            at, "'" + t[1] + "' is not defined; define it with '" + t[0] + " " + t[1] + " ='");
      }
      current = t[1];
      return;
    }
    if (t[2] != "=" || t.size() > 4) {
      throw b_.error(at, "'" + t[0] + "' takes NAME, NAME =, or NAME = TEMPLATE");
    }
    T value = fresh;
    if (t.size() == 4) {
      const auto it = table.find(t[3]);
      if (it == table.end()) throw b_.error(at, "template '" + t[3] + "' is not defined");
      value = it->second;
    }
    table[t[1]] = value;
    current = t[1];
    if constexpr (std::is_same_v<T, MgfMaterial>) table[t[1]].scene_index = -1;
  }
  void unknown(const Site& at, const std::string& entity);
  void report_unknown();

  // ---- colours and materials (mgf_materials.cpp) ----
  // `c`, `cxy`, `cspec`, `cct`, `cmix`.
  void colour_entity(const Site& at, const std::vector<std::string>& t);
  // `m`, `sides`, `rd`, `td`, `ed`, `rs`, `ts`, `ir`.
  void material_entity(const Site& at, const std::vector<std::string>& t);
  Chromaticity& colour() {
    return colour_name_.empty() ? unnamed_colour_ : colours_.at(colour_name_);
  }
  MgfMaterial& material() {
    return material_name_.empty() ? unnamed_material_ : materials_.at(material_name_);
  }
  // The current material, about to change: faces made so far keep what it was.
  MgfMaterial& change() {
    MgfMaterial& m = material();
    m.scene_index = -1;
    return m;
  }
  // The current material's Scene::materials index, added to the scene when it has none.
  int scene_material();
  void report_dropped();

  // ---- vertices, faces and primitives (mgf_geometry.cpp) ----
  // `v`, `p`, `n`.
  void vertex_entity(const Site& at, const std::vector<std::string>& t);
  const Vertex& vertex(const Site& at, const std::string& name) const;
  Vec3 point(const Site& at, const std::string& name) const { return vertex(at, name).p; }
  Vec3 normal(const Site& at, const std::string& name) const;
  double length(const Site& at, const std::string& token) const { return number(at, token); }
  // `f`.
  void face(const Site& at, const std::vector<std::string>& t);
  // One polygon in the current coordinates: transformed, reversed under a mirror, added.
  void emit(const Site& at, std::vector<Vec3> p, bool seams = false);
  void skip_face(const Site& at, const std::string& why);
  void face_with_holes(const Site& at, const std::vector<std::string>& t);
  // Vertices on the exact surface; N segments a full circle.
  struct Frame {
    Vec3 u, w, a;
    Vec3 at(double r, double phi) const { return r * (std::cos(phi) * u + std::sin(phi) * w); }
  };
  static Frame frame(const Vec3& axis);
  void emit_oriented(const Site& at, std::vector<Vec3> p, bool inward);
  // `sph`, `cyl`, `cone`, `ring`, `torus`, `prism`.
  void primitive(const Site& at, const std::vector<std::string>& t);
  void report_skipped();

  Scene& scene_;
  FaceBuilder b_;
  IncludeLookup find_;
  ImportOptions options_;
  int depth_ = 0;
  long executed_ = 0;
  // Arrays of arrays and includes in arrays multiply: a bound, so such a file ends in an error,
  // not in hours of work (real scenes of 10^5 faces have about 10^6 entities).
  long entity_budget_ = 100000000;
  std::vector<Affine, Eigen::aligned_allocator<Affine>> xf_;
  std::vector<int> groups_;
  std::map<std::string, Vertex> vertices_;
  std::string vertex_name_;
  Vertex unnamed_vertex_;
  std::map<std::string, Chromaticity> colours_;
  std::string colour_name_;
  Chromaticity unnamed_colour_;
  std::map<std::string, MgfMaterial> materials_;
  std::string material_name_;
  MgfMaterial unnamed_material_;
  std::vector<double> dropped_;  // per Scene material: rs + ts + td
  MgfReport report_;
  Site current_site_;
  bool warned_unnamed_ = false;
};

}  // namespace mgf
}  // namespace hrad
