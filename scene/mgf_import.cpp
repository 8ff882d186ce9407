// MGF import (scene/mgf_import.h): a file's entities as statements, the files and includes,
// the transforms and their arrays, and the entities' dispatch to the reader's parts
// (scene/mgf_reader.h: colours and materials in mgf_materials.cpp, vertices, faces and
// primitives in mgf_geometry.cpp).
#include "scene/mgf_import.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "scene/face_builder.h"
#include "scene/mgf_reader.h"
#include "util/check.h"

namespace hrad {
namespace mgf {

namespace {

// A file that includes itself, directly or not, would never end.
constexpr int kMaxIncludeDepth = 32;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

}  // namespace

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

Reader::Reader(Scene& scene, const IncludeLookup& find, const ImportOptions& options)
    : scene_(scene), b_(scene, options), find_(find), options_(options) {
  if (options.tessellation < kMinTessellation || options.tessellation > kMaxTessellation) {
    throw InputError("--tessellation " + std::to_string(options.tessellation) +
                     ": segments of a circle must be in " + std::to_string(kMinTessellation) +
                     ".." + std::to_string(kMaxTessellation));
  }
  xf_.push_back(Affine::Identity());
  if (options.max_faces > 0) entity_budget_ = 100 * options.max_faces;
}

void Reader::read(const NamedText& top) {
  read_file(top, 0);
  if (b_.input_faces() == 0) {
    throw input_error(top.name, 0,
                      "the file has no faces (f, fh or a primitive); a scene "
                      "needs surfaces");
  }
  report_dropped();
  report_unknown();
  report_skipped();
  scene_.mgf = report_;
  b_.finish();
}

void Reader::read_file(const NamedText& text, int depth) {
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

template <typename Body>
void Reader::for_each_instance(const Site& at, const XfSpec& spec, const Body& body) {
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

void Reader::run(const MgfFile& f, std::size_t begin, std::size_t end) {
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

void Reader::include(const MgfFile& f, const Site& at, const std::vector<std::string>& t) {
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

double Reader::number(const Site& at, const std::string& token) const {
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

long Reader::count(const Site& at, const std::string& token, const char* what, long most) const {
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(token.c_str(), &end, 10);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE || n < 1 || n > most) {
    throw b_.error(at, std::string(what) + " needs a whole number from 1 to " +
                           std::to_string(most) + ", got '" + token + "'");
  }
  return n;
}

void Reader::expect(const Site& at, const std::vector<std::string>& t, std::size_t lo,
                    std::size_t hi, const std::string& needs) const {
  const std::size_t n = t.size() - 1;
  if (n < lo || n > hi) {
    throw b_.error(at, "'" + t[0] + "' needs " + needs + ", got " + std::to_string(n) +
                           (n == 1 ? " argument" : " arguments"));
  }
}

XfSpec Reader::parse_xf(const Site& at, const std::vector<std::string>& t, std::size_t from) const {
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
      apply(Affine(
          Eigen::Translation3d(number(at, t[i + 1]), number(at, t[i + 2]), number(at, t[i + 3]))));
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

void Reader::entity(const MgfFile& f, const Site& at, const std::vector<std::string>& t) {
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
  } else if (e == "c" || e == "cxy" || e == "cspec" || e == "cct" || e == "cmix") {
    colour_entity(at, t);
  } else if (e == "m" || e == "sides" || e == "rd" || e == "td" || e == "ed" || e == "rs" ||
             e == "ts" || e == "ir") {
    material_entity(at, t);
  } else if (e == "v" || e == "p" || e == "n") {
    vertex_entity(at, t);
  } else if (e == "f") {
    face(at, t);
  } else if (e == "fh") {
    face_with_holes(at, t);
  } else if (e == "sph" || e == "cyl" || e == "cone" || e == "ring" || e == "torus" ||
             e == "prism") {
    primitive(at, t);
  } else if (e == "ies") {
    throw b_.error(at,
                   "IES luminaires ('ies') are not supported; model the luminaire with "
                   "emitting faces");
  } else {
    // As MGF's parser and RenderPark do: an entity not known is skipped, and reported.
    unknown(at, e);
  }
}

void Reader::unknown(const Site& at, const std::string& entity) {
  ++report_.unknown_entities;
  for (auto& u : report_.unknown) {
    if (u.entity == entity) {
      ++u.count;
      return;
    }
  }
  report_.unknown.push_back({entity, 1, at.file, at.line});
}

void Reader::report_unknown() {
  if (report_.unknown.empty()) return;
  const auto& first = report_.unknown.front();
  std::ostringstream s;
  s << report_.unknown_entities << " entities of " << report_.unknown.size()
    << " kind(s) hrad does not know were skipped, as MGF's parser does; the first, '"
    << first.entity << "'" << (report_.unknown.size() > 1 ? " (hrad info lists them all)" : "");
  b_.warn({first.file, first.line}, s.str());
}

}  // namespace mgf

Scene import_mgf(const NamedText& mgf, const IncludeLookup& find_include,
                 const ImportOptions& options) {
  Scene scene;
  scene.name = mgf.name;
  mgf::Reader reader(scene, find_include, options);
  reader.read(mgf);
  return scene;
}

Scene import_mgf_file(const std::string& path, const ImportOptions& options) {
  std::string why;
  const auto text = read_text_file(path, &why);
  if (!text) throw input_error(path, 0, "cannot read the scene file: " + why + "; check the path");
  return import_mgf(
      {path, *text},
      [](const std::string& p, std::string* reason) -> std::optional<NamedText> {
        auto t = read_text_file(p, reason);
        if (!t) return std::nullopt;
        return NamedText{p, *t};
      },
      options);
}

}  // namespace hrad
