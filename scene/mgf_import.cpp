#include "scene/mgf_import.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "util/check.h"
#include "scene/colour.h"
#include "scene/face_builder.h"

namespace hrad {
namespace {

// A file that includes itself, directly or not, would never end.
constexpr int kMaxIncludeDepth = 32;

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

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Entities, one a line; a backslash before the newline continues the entity on the next line.
std::vector<Statement> statements_of(const FaceBuilder& b, int file, const std::string& text) {
  std::vector<Statement> out;
  std::size_t start = 0;
  int line = 0;
  Statement pending;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++line;
    std::string l = text.substr(start, end - start);
    if (l.find('\0') != std::string::npos) {
      throw b.error({file, line}, "the line holds a NUL byte: this is not a text file");
    }
    bool continued = false;
    std::size_t last = l.find_last_not_of(" \t\r");
    if (last != std::string::npos && l[last] == '\\') {
      continued = true;
      l.erase(last);
    }
    if (pending.t.empty()) pending.line = line;
    std::size_t i = 0;
    while (i < l.size()) {
      while (i < l.size() && is_space(l[i])) ++i;
      std::size_t j = i;
      while (j < l.size() && !is_space(l[j])) ++j;
      if (j > i) pending.t.push_back(l.substr(i, j - i));
      i = j;
    }
    if (!continued) {
      if (!pending.t.empty() && pending.t[0][0] != '#') out.push_back(std::move(pending));
      pending = Statement();
    }
    if (end == text.size()) break;
    start = end + 1;
  }
  if (!pending.t.empty() && pending.t[0][0] != '#') out.push_back(std::move(pending));
  return out;
}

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
  int sides = 2;  // MGF's default
  int scene_index = -1;  // its Scene::materials entry while unchanged
};

class Reader {
 public:
  Reader(Scene& scene, const IncludeLookup& find, const ImportOptions& options)
      : scene_(scene), b_(scene, options), find_(find), options_(options) {
    if (options.tessellation < 3) {
      throw InputError("--tessellation " + std::to_string(options.tessellation) +
                       ": a circle needs at least 3 segments");
    }
    xf_.push_back(Affine::Identity());
    if (options.max_faces > 0) entity_budget_ = 100 * options.max_faces;
  }

  void read(const NamedText& top) {
    read_file(top, 0);
    if (b_.input_faces() == 0) {
      throw input_error(top.name, 0, "the file has no faces (f, fh or a primitive); a scene "
                                     "needs surfaces");
    }
    report_dropped();
    report_unknown();
    report_skipped();
    scene_.mgf = report_;
    b_.finish();
  }

 private:
  // ---- files ----
  void read_file(const NamedText& text, int depth) {
    MgfFile f;
    f.file = b_.file_index(text.name);
    const std::size_t slash = text.name.find_last_of('/');
    f.folder = slash == std::string::npos ? std::string() : text.name.substr(0, slash + 1);
    f.st = statements_of(b_, f.file, text.text);
    // Each `xf` with arguments opens a context that the next unmatched bare `xf` closes.
    f.xf_end.assign(f.st.size(), f.st.size());
    std::vector<std::size_t> open;
    for (std::size_t i = 0; i < f.st.size(); ++i) {
      if (f.st[i].t[0] != "xf") continue;
      if (f.st[i].t.size() > 1) {
        open.push_back(i);
      } else if (open.empty()) {
        throw b_.error({f.file, f.st[i].line},
                       "'xf' ends a transform context, but none is open in this file");
      } else {
        f.xf_end[open.back()] = i;
        open.pop_back();
      }
    }
    if (!open.empty()) {
      b_.warn({f.file, f.st[open.front()].line},
              "this transform context is not closed by an 'xf' in its file; it ends with the file");
    }
    const std::size_t groups = groups_.size();
    depth_ = depth;
    run(f, 0, f.st.size());
    if (groups_.size() > groups) {
      b_.warn({f.file, 0}, std::to_string(groups_.size() - groups) +
                               " object context(s) not closed by 'o' in the file; they end with it");
      groups_.resize(groups);
    }
  }

  void run(const MgfFile& f, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Statement& s = f.st[i];
      const Site at{f.file, s.line};
      if (++executed_ > entity_budget_) {
        throw b_.error(at, "the file's arrays and includes expand to more than " +
                               std::to_string(entity_budget_) + " entities; hrad stops here");
      }
      if (s.t[0] == "xf") {
        // A bare xf here was matched when the file was read, so it is the end of a context
        // opened before `begin`: impossible, since ranges end at their closing xf.
        HRAD_CHECK_GT(s.t.size(), 1u);
        const XfSpec spec = parse_xf(at, s.t, 1);
        const std::size_t close = std::min(f.xf_end[i], end);
        for_each_instance(at, spec, [&] { run(f, i + 1, close); });
        i = close;
        continue;
      }
      entity(f, at, s.t);
    }
  }

  // Runs body once per array instance, with that instance's transform on the stack.
  template <typename Body>
  void for_each_instance(const Site& at, const XfSpec& spec, const Body& body) {
    std::vector<long> index(spec.arrays.size(), 0);
    while (true) {
      Affine local = spec.prefix;
      for (std::size_t k = 0; k < spec.arrays.size(); ++k) {
        for (long r = 0; r < index[k]; ++r) local = spec.arrays[k].second * local;
      }
      xf_.push_back(xf_.back() * local);
      body();
      xf_.pop_back();
      std::size_t k = 0;
      while (k < index.size() && ++index[k] == spec.arrays[k].first) index[k++] = 0;
      if (k == index.size()) break;
    }
  }

  // ---- numbers and names ----
  double number(const Site& at, const std::string& token) const {
    errno = 0;
    char* end = nullptr;
    const double x = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') {
      throw b_.error(at, "cannot read '" + token + "' as a number");
    }
    if (!std::isfinite(x)) {
      throw b_.error(at, "'" + token + "' is not a finite number; every value must be finite");
    }
    return x;
  }

  long count(const Site& at, const std::string& token, const char* what, long most) const {
    char* end = nullptr;
    errno = 0;
    const long n = std::strtol(token.c_str(), &end, 10);
    if (end == token.c_str() || *end != '\0' || errno == ERANGE || n < 1 || n > most) {
      throw b_.error(at, std::string(what) + " needs a whole number from 1 to " +
                             std::to_string(most) + ", got '" + token + "'");
    }
    return n;
  }

  void expect(const Site& at, const std::vector<std::string>& t, std::size_t lo, std::size_t hi,
              const std::string& needs) const {
    const std::size_t n = t.size() - 1;
    if (n < lo || n > hi) {
      throw b_.error(at, "'" + t[0] + "' needs " + needs + ", got " + std::to_string(n) +
                             (n == 1 ? " argument" : " arguments"));
    }
  }

  // ---- transforms ----
  XfSpec parse_xf(const Site& at, const std::vector<std::string>& t, std::size_t from) const {
    XfSpec spec;
    Affine* target = &spec.prefix;
    // -i N repeats what follows it, up to the next -i or -a, N times.
    Affine group = Affine::Identity();
    long repeat = 1;
    long instances = 1;
    auto close_group = [&] {
      for (long r = 0; r < repeat; ++r) *target = group * *target;
      group = Affine::Identity();
      repeat = 1;
    };
    auto args = [&](std::size_t i, std::size_t n) {
      if (i + n >= t.size()) {
        throw b_.error(at, "transform option '" + t[i] + "' needs " + std::to_string(n) +
                               (n == 1 ? " value" : " values"));
      }
    };
    auto apply = [&](const Affine& a) { group = a * group; };
    for (std::size_t i = from; i < t.size(); ++i) {
      const std::string& o = t[i];
      if (o == "-t") {
        args(i, 3);
        apply(Affine(Eigen::Translation3d(number(at, t[i + 1]), number(at, t[i + 2]),
                                          number(at, t[i + 3]))));
        i += 3;
      } else if (o == "-rx" || o == "-ry" || o == "-rz") {
        args(i, 1);
        const Vec3 axis = o == "-rx" ? Vec3::UnitX() : o == "-ry" ? Vec3::UnitY() : Vec3::UnitZ();
        apply(Affine(Eigen::AngleAxisd(number(at, t[i + 1]) * kPi / 180, axis)));
        i += 1;
      } else if (o == "-s") {
        args(i, 1);
        const double s = number(at, t[i + 1]);
        if (s == 0) throw b_.error(at, "scale factor 0 collapses the geometry to a point");
        apply(Affine(Eigen::Scaling(s)));
        i += 1;
      } else if (o == "-mx" || o == "-my" || o == "-mz") {
        Vec3 d = Vec3::Ones();
        d[o == "-mx" ? 0 : o == "-my" ? 1 : 2] = -1;
        apply(Affine(d.asDiagonal()));
      } else if (o == "-i") {
        args(i, 1);
        close_group();
        repeat = count(at, t[i + 1], "-i", 1000000);
        i += 1;
      } else if (o == "-a") {
        args(i, 1);
        close_group();
        const long n = count(at, t[i + 1], "-a", 1000000);
        instances *= n;
        if (instances > 1000000) {
          throw b_.error(at, "the transform's arrays make more than 10^6 instances");
        }
        spec.arrays.push_back({n, Affine::Identity()});
        target = &spec.arrays.back().second;
        i += 1;
      } else {
        throw b_.error(at, "unknown transform option '" + o +
                               "'; MGF has -t, -rx, -ry, -rz, -s, -mx, -my, -mz, -i and -a");
      }
    }
    close_group();
    return spec;
  }

  // ---- entities ----
  void entity(const MgfFile& f, const Site& at, const std::vector<std::string>& t) {
    const std::string& e = t[0];
    if (e == "o") {
      if (t.size() == 1) {
        if (groups_.empty()) throw b_.error(at, "'o' ends an object, but none is open");
        groups_.pop_back();
      } else {
        expect(at, t, 1, 1, "one object name");
        scene_.groups.push_back({t[1], groups_.empty() ? -1 : groups_.back()});
        groups_.push_back(static_cast<int>(scene_.groups.size()) - 1);
      }
    } else if (e == "i") {
      include(f, at, t);
    } else if (e == "c") {
      context(at, t, colours_, colour_name_, unnamed_colour_, Chromaticity());
    } else if (e == "cxy") {
      expect(at, t, 2, 2, "two numbers (CIE x y)");
      const double x = number(at, t[1]), y = number(at, t[2]);
      if (!(x >= 0 && y > 0 && x + y <= 1)) {
        throw b_.error(at, "chromaticity (" + t[1] + ", " + t[2] + ") is not a colour: it needs "
                           "x >= 0, y > 0 and x + y <= 1");
      }
      colour() = {x, y};
    } else if (e == "cspec") {
      if (t.size() < 4) throw b_.error(at, "'cspec' needs l_min l_max and at least one value");
      const double lo = number(at, t[1]), hi = number(at, t[2]);
      // Negative samples are allowed (MGF's illums.mgf has the CIE daylight basis spectra, made
      // to be mixed by cmix): only a colour a material ends up with must be in the gamut.
      std::vector<double> v;
      for (std::size_t k = 3; k < t.size(); ++k) v.push_back(number(at, t[k]));
      if (v.size() == 1) v.push_back(v[0]);
      if (!(lo > 0 && hi > lo)) {
        throw b_.error(at, "'cspec' needs 0 < l_min < l_max (nm), got " + t[1] + " " + t[2]);
      }
      try {
        colour() = spectrum_chromaticity(lo, hi, v);
      } catch (const std::invalid_argument&) {
        throw b_.error(at, "the spectrum has no luminance in the visible range (380-780 nm), so "
                           "it has no colour");
      }
    } else if (e == "cct") {
      expect(at, t, 1, 1, "one temperature (K)");
      const double T = number(at, t[1]);
      if (!(T >= 500 && T <= 100000)) {
        throw b_.error(at, "colour temperature " + t[1] + " K is outside 500-100000 K");
      }
      colour() = blackbody_chromaticity(T);
    } else if (e == "cmix") {
      if (t.size() < 3 || t.size() % 2 == 0) {
        throw b_.error(at, "'cmix' needs pairs of a weight and a colour name");
      }
      std::vector<double> w;
      std::vector<Chromaticity> c;
      double sum = 0;
      for (std::size_t k = 1; k < t.size(); k += 2) {
        // Negative weights too (daylight as S0 + M1 S1 + M2 S2): the mix is checked where used.
        w.push_back(number(at, t[k]));
        sum += w.back();
        const auto it = colours_.find(t[k + 1]);
        if (it == colours_.end()) throw b_.error(at, "unknown colour '" + t[k + 1] + "'");
        c.push_back(it->second);
      }
      if (sum == 0) throw b_.error(at, "the mixing weights add up to zero");
      try {
        colour() = mix_chromaticities(w, c);
      } catch (const std::invalid_argument&) {
        throw b_.error(at, "the mixed colour has no luminance, so it has no chromaticity");
      }
    } else if (e == "m") {
      context(at, t, materials_, material_name_, unnamed_material_, MgfMaterial());
    } else if (e == "sides") {
      expect(at, t, 1, 1, "1 or 2");
      if (t[1] != "1" && t[1] != "2") throw b_.error(at, "'sides' is 1 or 2, got '" + t[1] + "'");
      change().sides = t[1] == "1" ? 1 : 2;
    } else if (e == "rd" || e == "td" || e == "ed") {
      expect(at, t, 1, 1, "one number");
      const double x = number(at, t[1]);
      if (x < 0) throw b_.error(at, "'" + e + "' " + t[1] + " is negative");
      if (e != "ed" && x > 1) {
        throw b_.error(at, "'" + e + "' " + t[1] + " is above 1: a surface cannot return more "
                           "light than it receives");
      }
      MgfMaterial& m = change();
      if (e == "rd") {
        m.rd = x;
        m.rd_c = colour();
      } else if (e == "td") {
        m.td = x;
      } else {
        if (!std::isfinite(x / kWhiteEfficacy * 4)) throw b_.error(at, "'ed' is too large");
        m.ed = x;
        m.ed_c = colour();
      }
    } else if (e == "rs" || e == "ts") {
      expect(at, t, 2, 2, "two numbers (reflectance and roughness)");
      const double x = number(at, t[1]);
      number(at, t[2]);
      if (x < 0 || x > 1) throw b_.error(at, "'" + e + "' " + t[1] + " is outside [0, 1]");
      MgfMaterial& m = change();
      if (e == "rs") {
        m.rs = x;
        m.rs_c = colour();
      } else {
        m.ts = x;
      }
    } else if (e == "ir") {
      expect(at, t, 2, 2, "two numbers (real and imaginary index of refraction)");
      number(at, t[1]);
      number(at, t[2]);
    } else if (e == "v") {
      if (t.size() == 1) throw b_.error(at, "'v' needs a vertex name");
      context(at, t, vertices_, vertex_name_, unnamed_vertex_, Vertex());
      if (vertex_name_.empty()) throw b_.error(at, "'v' needs a vertex name");
    } else if (e == "p" || e == "n") {
      expect(at, t, 3, 3, "three numbers");
      if (vertex_name_.empty()) throw b_.error(at, "'" + e + "' before any vertex ('v NAME =')");
      Vertex& v = vertices_.at(vertex_name_);
      const Vec3 x(number(at, t[1]), number(at, t[2]), number(at, t[3]));
      if (e == "p") {
        v.p = x;
        v.has_p = true;
      } else {
        v.n = x;
      }
    } else if (e == "f") {
      if (t.size() < 4) {
        skip_face(at, b_.error(at, "a face needs at least three vertices").what());
        return;
      }
      std::vector<Vec3> p;
      for (std::size_t k = 1; k < t.size(); ++k) p.push_back(point(at, t[k]));
      emit(at, p, /*seams=*/true);
    } else if (e == "fh") {
      face_with_holes(at, t);
    } else if (e == "sph" || e == "cyl" || e == "cone" || e == "ring" || e == "torus" ||
               e == "prism") {
      primitive(at, t);
    } else if (e == "ies") {
      throw b_.error(at, "IES luminaires ('ies') are not supported; model the luminaire with "
                         "emitting faces");
    } else {
      // As MGF's parser and RenderPark do: an entity not known is skipped, and reported.
      unknown(at, e);
    }
  }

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
        throw b_.error(at, "'" + t[1] + "' is not defined; define it with '" + t[0] + " " + t[1] +
                               " ='");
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

  Chromaticity& colour() { return colour_name_.empty() ? unnamed_colour_ : colours_.at(colour_name_); }
  MgfMaterial& material() {
    return material_name_.empty() ? unnamed_material_ : materials_.at(material_name_);
  }
  // The current material, about to change: faces made so far keep what it was.
  MgfMaterial& change() {
    MgfMaterial& m = material();
    m.scene_index = -1;
    return m;
  }

  const Vertex& vertex(const Site& at, const std::string& name) const {
    const auto it = vertices_.find(name);
    if (it == vertices_.end()) throw b_.error(at, "unknown vertex '" + name + "'");
    if (!it->second.has_p) throw b_.error(at, "vertex '" + name + "' has no position ('p')");
    return it->second;
  }
  Vec3 point(const Site& at, const std::string& name) const { return vertex(at, name).p; }
  Vec3 normal(const Site& at, const std::string& name) const {
    const Vec3 n = vertex(at, name).n;
    if (!(n.norm() > 0)) {
      throw b_.error(at, "vertex '" + name + "' needs a normal ('n') to orient the primitive");
    }
    return n.normalized();
  }
  double length(const Site& at, const std::string& token) const { return number(at, token); }

  int scene_material() {
    MgfMaterial& m = material();
    if (m.scene_index >= 0) return m.scene_index;
    Material out;
    out.name = material_name_.empty() ? "(unnamed)" : material_name_;
    const Site at = current_site_;
    // Colours are clipped to the gamut first, then Rd + Rs is kept below 1 (RenderPark's order).
    const RGB rd = chromaticity_to_rgb(m.rd_c, m.rd), rs = chromaticity_to_rgb(m.rs_c, m.rs);
    const RGB E = chromaticity_to_rgb(m.ed_c, m.ed / kWhiteEfficacy);
    RGB rho = rd.max(0.0), spec = rs.max(0.0);
    const bool clipped = (rd - rho).abs().maxCoeff() > 1e-9 || (rs - spec).abs().maxCoeff() > 1e-9 ||
                         (E - E.max(0.0)).abs().maxCoeff() > 1e-9 * std::max(1.0, E.abs().maxCoeff());
    if (clipped) {
      ++report_.colours_clipped;
      std::ostringstream s;
      s << "material '" << out.name << "': a colour is outside the RGB gamut (rd " << m.rd
        << " is (" << rd[0] << ", " << rd[1] << ", " << rd[2] << ")); negative channels are "
        << "clipped to 0";
      b_.warn(at, s.str());
    }
    const double most = (rho + spec).maxCoeff();
    double scale = 1;
    if (most >= 1) {
      scale = kMostReflectance / most;
      rho *= scale;
      ++report_.materials_scaled;
      std::ostringstream s;
      s << "material '" << out.name << "': rd + rs reaches " << most << " in a channel; rd and "
        << "rs are scaled by " << scale << " so that it is " << kMostReflectance
        << " (RenderPark's rule: a surface never reflects all it receives)";
      b_.warn(at, s.str());
    }
    out.rho = rho.min(1.0);
    out.Ke = E.max(0.0) / kPi;
    const int index = static_cast<int>(scene_.materials.size());
    scene_.materials.push_back(out);
    dropped_.push_back(m.rs * scale + m.ts + m.td);
    m.scene_index = index;
    if (out.rho.maxCoeff() > kHighReflectance) {
      std::ostringstream s;
      s << "reflectance " << out.rho.maxCoeff() << " of material '" << out.name << "' is above "
        << kHighReflectance << ": solvers converge slowly and errors grow as 1/(1 - rho)";
      b_.warn(at, s.str());
    }
    if (material_name_.empty() && !warned_unnamed_ && m.rd == 0 && m.ed == 0) {
      warned_unnamed_ = true;
      b_.warn(at, "faces with MGF's default material (no 'm' before them): black, two-sided");
    }
    return index;
  }

  // One polygon in the current coordinates: transformed, reversed under a mirror, added.
  void emit(const Site& at, std::vector<Vec3> p, bool seams = false) {
    const Affine& x = xf_.back();
    for (auto& v : p) {
      v = x * v;
      if (!v.allFinite()) throw b_.error(at, "a transformed vertex is not finite");
    }
    if (x.linear().determinant() < 0) std::reverse(p.begin(), p.end());
    current_site_ = at;
    const int m = scene_material();
    if (options_.max_faces > 0 && static_cast<long>(scene_.faces.size()) >= options_.max_faces) {
      throw b_.error(at, "the scene has more than " + std::to_string(options_.max_faces) +
                             " faces; hrad stops reading here");
    }
    // A polygon the builder cannot make (zero area, fewer than three distinct vertices, an
    // outline crossing itself) is skipped, as RenderPark skips a degenerate face and reads on;
    // it throws before keeping anything of the face.
    try {
      b_.add(at, p, m, groups_.empty() ? -1 : groups_.back(), material().sides == 2, seams);
    } catch (const InputError& error) {
      skip_face(at, error.what());
    }
  }

  void skip_face(const Site& at, const std::string& why) {
    if (report_.faces_skipped++ == 0) {
      report_.skipped_file = at.file;
      report_.skipped_line = at.line;
      report_.skipped_why = why;
    }
  }

  void face_with_holes(const Site& at, const std::vector<std::string>& t) {
    std::vector<std::vector<Vec3>> contours(1);
    for (std::size_t k = 1; k < t.size(); ++k) {
      if (t[k] == "-") {
        contours.emplace_back();
        continue;
      }
      contours.back().push_back(point(at, t[k]));
    }
    for (std::size_t c = 0; c < contours.size(); ++c) {
      if (contours[c].size() < 3) {
        throw b_.error(at, c == 0 ? "the outline of 'fh' needs at least three vertices"
                                  : "hole " + std::to_string(c) + " of 'fh' needs at least three "
                                    "vertices (contours are separated by '-')");
      }
    }
    const Affine& x = xf_.back();
    const bool mirror = x.linear().determinant() < 0;
    for (auto& c : contours) {
      for (auto& v : c) v = x * v;
      if (mirror) std::reverse(c.begin(), c.end());
    }
    current_site_ = at;
    const int m = scene_material();
    b_.add_with_holes(at, contours[0], {contours.begin() + 1, contours.end()}, m,
                      groups_.empty() ? -1 : groups_.back(), material().sides == 2);
  }

  // ---- primitives (vertices on the exact surface; N segments a full circle) ----
  struct Frame {
    Vec3 u, w, a;
    Vec3 at(double r, double phi) const { return r * (std::cos(phi) * u + std::sin(phi) * w); }
  };
  static Frame frame(const Vec3& axis) {
    const Vec3 a = axis.normalized();
    const Vec3 u = a.unitOrthogonal();
    return {u, a.cross(u), a};
  }

  void emit_oriented(const Site& at, std::vector<Vec3> p, bool inward) {
    if (inward) std::reverse(p.begin(), p.end());
    emit(at, std::move(p));
  }

  void primitive(const Site& at, const std::vector<std::string>& t) {
    const std::string& e = t[0];
    const int N = options_.tessellation;
    const double step = 2 * kPi / N;
    if (e == "sph") {
      expect(at, t, 2, 2, "a centre vertex and a radius");
      const Vec3 c = point(at, t[1]);
      const double r = length(at, t[2]);
      if (r == 0) throw b_.error(at, "a sphere of radius 0 has no surface");
      const Frame F = frame(Vec3::UnitZ());
      const int bands = std::max(2, N / 2);
      auto S = [&](int k, int i) {
        const double th = kPi * k / bands, ph = step * i;
        return Vec3(c + F.at(std::abs(r) * std::sin(th), ph) + std::abs(r) * std::cos(th) * F.a);
      };
      for (int k = 0; k < bands; ++k) {
        for (int i = 0; i < N; ++i) {
          if (k == 0) {
            emit_oriented(at, {S(0, 0), S(1, i), S(1, i + 1)}, r < 0);
          } else if (k == bands - 1) {
            emit_oriented(at, {S(k, i), S(k + 1, 0), S(k, i + 1)}, r < 0);
          } else {
            emit_oriented(at, {S(k, i), S(k + 1, i), S(k + 1, i + 1), S(k, i + 1)}, r < 0);
          }
        }
      }
    } else if (e == "cyl" || e == "cone") {
      const bool cyl = e == "cyl";
      if (cyl) {
        expect(at, t, 3, 3, "a vertex, a radius and a vertex");
      } else {
        expect(at, t, 4, 4, "a vertex, a radius, a vertex and a radius");
      }
      const Vec3 p1 = point(at, t[1]);
      const double r1 = length(at, t[2]);
      const Vec3 p2 = point(at, t[3]);
      const double r2 = cyl ? r1 : length(at, t[4]);
      if (r1 * r2 < 0 || (r1 == 0 && r2 == 0)) {
        throw b_.error(at, "the radii must not both be 0 and must have the same sign (negative: "
                           "the surface faces inward)");
      }
      if (!((p2 - p1).norm() > 0)) throw b_.error(at, "the two end vertices coincide");
      const bool inward = r1 < 0 || r2 < 0;
      const Frame F = frame(p2 - p1);
      const double a1 = std::abs(r1), a2 = std::abs(r2);
      for (int i = 0; i < N; ++i) {
        const Vec3 q1 = p1 + F.at(a1, step * i), q1n = p1 + F.at(a1, step * (i + 1));
        const Vec3 q2 = p2 + F.at(a2, step * i), q2n = p2 + F.at(a2, step * (i + 1));
        if (a1 == 0) {
          emit_oriented(at, {p1, q2n, q2}, inward);
        } else if (a2 == 0) {
          emit_oriented(at, {q1, q1n, p2}, inward);
        } else {
          emit_oriented(at, {q1, q1n, q2n, q2}, inward);
        }
      }
    } else if (e == "ring") {
      expect(at, t, 3, 3, "a centre vertex with a normal and two radii");
      const Vec3 c = point(at, t[1]);
      const Frame F = frame(normal(at, t[1]));
      const double r0 = length(at, t[2]), r1 = length(at, t[3]);
      if (!(r0 >= 0 && r1 > r0)) throw b_.error(at, "a ring needs 0 <= r0 < r1");
      for (int i = 0; i < N; ++i) {
        const Vec3 o = c + F.at(r1, step * i), on = c + F.at(r1, step * (i + 1));
        if (r0 == 0) {
          emit(at, {c, o, on});
        } else {
          emit(at, {c + F.at(r0, step * i), o, on, c + F.at(r0, step * (i + 1))});
        }
      }
    } else if (e == "torus") {
      expect(at, t, 3, 3, "a centre vertex with a normal and two radii");
      const Vec3 c = point(at, t[1]);
      const Frame F = frame(normal(at, t[1]));
      const double r0 = length(at, t[2]), r1 = length(at, t[3]);
      if (r0 * r1 < 0 || !(std::abs(r1) > std::abs(r0))) {
        throw b_.error(at, "a torus needs |rmin| < |rmax|, both of the same sign (negative: "
                           "the surface faces inward)");
      }
      const double R = 0.5 * (std::abs(r0) + std::abs(r1)), a = 0.5 * (std::abs(r1) - std::abs(r0));
      auto T = [&](int i, int j) {
        const double ps = step * j;
        return Vec3(c + F.at(R + a * std::cos(ps), step * i) + a * std::sin(ps) * F.a);
      };
      for (int i = 0; i < N; ++i) {
        for (int j = 0; j < N; ++j) {
          emit_oriented(at, {T(i, j), T(i + 1, j), T(i + 1, j + 1), T(i, j + 1)}, r1 < 0);
        }
      }
    } else {  // prism
      if (t.size() < 5) throw b_.error(at, "'prism' needs at least three vertices and a length");
      std::vector<Vec3> base;
      for (std::size_t k = 1; k + 1 < t.size(); ++k) base.push_back(point(at, t[k]));
      const double L = length(at, t.back());
      if (L == 0) throw b_.error(at, "a prism of length 0 has no volume");
      Vec3 area_vec = Vec3::Zero();
      for (std::size_t i = 0; i < base.size(); ++i) area_vec += base[i].cross(base[(i + 1) % base.size()]);
      if (!(area_vec.norm() > 0)) throw b_.error(at, "the prism's base has zero area");
      const Vec3 n = area_vec.normalized();
      // Extruded against the base's normal, so a positive length has every face outward.
      std::vector<Vec3> top;
      for (const auto& x : base) top.push_back(x - L * n);
      emit(at, base);
      emit(at, {top.rbegin(), top.rend()});
      const std::size_t k = base.size();
      for (std::size_t i = 0; i < k; ++i) {
        emit(at, {base[i], top[i], top[(i + 1) % k], base[(i + 1) % k]});
      }
    }
  }

  void include(const MgfFile& f, const Site& at, const std::vector<std::string>& t) {
    if (t.size() < 2) throw b_.error(at, "'i' needs a file name");
    if (depth_ + 1 > kMaxIncludeDepth) {
      throw b_.error(at, "includes nest deeper than " + std::to_string(kMaxIncludeDepth) +
                             " files (does a file include itself?)");
    }
    const std::string path = (!t[1].empty() && t[1][0] == '/') ? t[1] : f.folder + t[1];
    std::string why;
    const auto text = find_(path, &why);
    if (!text) {
      throw b_.error(at, "cannot read the included file '" + path + "': " + why +
                             "; check the name (it is relative to the including file's folder)");
    }
    const XfSpec spec = parse_xf(at, t, 2);
    const int depth = depth_;
    for_each_instance(at, spec, [&] { read_file(*text, depth + 1); });
    depth_ = depth;
  }

  void unknown(const Site& at, const std::string& entity) {
    ++report_.unknown_entities;
    for (auto& u : report_.unknown) {
      if (u.entity == entity) {
        ++u.count;
        return;
      }
    }
    report_.unknown.push_back({entity, 1, at.file, at.line});
  }

  void report_skipped() {
    if (report_.faces_skipped == 0) return;
    std::ostringstream s;
    s << report_.faces_skipped << " face(s) make no polygon and were skipped, as RenderPark skips "
      << "them; the first: " << report_.skipped_why;
    // The builder's message already names the file and line.
    scene_.warnings.push_back(s.str());
  }

  void report_unknown() {
    if (report_.unknown.empty()) return;
    const auto& first = report_.unknown.front();
    std::ostringstream s;
    s << report_.unknown_entities << " entities of " << report_.unknown.size()
      << " kind(s) hrad does not know were skipped, as MGF's parser does; the first, '"
      << first.entity << "'" << (report_.unknown.size() > 1 ? " (hrad info lists them all)" : "");
    b_.warn({first.file, first.line}, s.str());
  }

  void report_dropped() {
    double area = 0, lost = 0, most = 0;
    long faces = 0;
    // Face areas are set by finish_scene, later; sum them here from the patches.
    std::vector<double> face_area(scene_.faces.size(), 0.0);
    for (const Patch& p : scene_.patches) face_area[p.face] += p.poly.area;
    for (std::size_t i = 0; i < scene_.faces.size(); ++i) {
      const double d = dropped_[scene_.faces[i].material];
      area += face_area[i];
      lost += face_area[i] * d;
      if (d > 0) {
        ++faces;
        most = std::max(most, d);
      }
    }
    if (faces == 0) return;
    std::ostringstream s;
    s << scene_.files.at(0) << ": the non-diffuse parts of the materials (rs, ts, td) are left "
      << "out on " << faces << " faces, hrad being diffuse only: at most " << most
      << " of the light reaching a face, " << lost / area << " on average over the scene's area";
    scene_.warnings.push_back(s.str());
  }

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

}  // namespace

Scene import_mgf(const NamedText& mgf, const IncludeLookup& find_include,
                 const ImportOptions& options) {
  Scene scene;
  scene.name = mgf.name;
  Reader reader(scene, find_include, options);
  reader.read(mgf);
  return scene;
}

Scene import_mgf_file(const std::string& path, const ImportOptions& options) {
  std::string why;
  const auto text = read_text_file(path, &why);
  if (!text) throw input_error(path, 0, "cannot read the scene file: " + why + "; check the path");
  return import_mgf({path, *text},
                    [](const std::string& p, std::string* reason) -> std::optional<NamedText> {
                      auto t = read_text_file(p, reason);
                      if (!t) return std::nullopt;
                      return NamedText{p, *t};
                    },
                    options);
}

}  // namespace hrad
