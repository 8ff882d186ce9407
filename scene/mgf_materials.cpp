// Colours and materials in MGF import (scene/mgf_import.h, conventions in scene/colour.h): the
// colour entities, a material's parameters, and the scene material a face gets, with
// RenderPark's rules for colours outside the gamut and for Rd + Rs reaching 1.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "scene/colour.h"
#include "scene/mgf_reader.h"

namespace hrad {
namespace mgf {

void Reader::colour_entity(const Site& at, const std::vector<std::string>& t) {
  const std::string& e = t[0];
  if (e == "c") {
    context(at, t, colours_, colour_name_, unnamed_colour_, Chromaticity());
  } else if (e == "cxy") {
    expect(at, t, 2, 2, "two numbers (CIE x y)");
    const double x = number(at, t[1]), y = number(at, t[2]);
    if (!(x >= 0 && y > 0 && x + y <= 1)) {
      throw b_.error(at, "chromaticity (" + t[1] + ", " + t[2] +
                             ") is not a colour: it needs "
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
      throw b_.error(at,
                     "the spectrum has no luminance in the visible range (380-780 nm), so "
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
  }
}

void Reader::material_entity(const Site& at, const std::vector<std::string>& t) {
  const std::string& e = t[0];
  if (e == "m") {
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
      throw b_.error(at, "'" + e + "' " + t[1] +
                             " is above 1: a surface cannot return more "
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
  }
}

int Reader::scene_material() {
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
    s << "material '" << out.name << "': a colour is outside the RGB gamut (rd " << m.rd << " is ("
      << rd[0] << ", " << rd[1] << ", " << rd[2] << ")); negative channels are "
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

void Reader::report_dropped() {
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

}  // namespace mgf
}  // namespace hrad
