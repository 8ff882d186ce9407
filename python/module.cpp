// The `hrad` Python module: thin, like apps/. Scenes, solves with the options of the library's
// table as keyword arguments, numpy arrays of what a solve built, references, error metrics and
// rendering. hrad.InputError (a ValueError) carries the library's "file:line: what" text;
// progress goes to a callback, by default the `hrad` logger; the GIL is released while the
// library works.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>

#include "kernels/conditioning.h"
#include "reference/error_metrics.h"
#include "reference/reference.h"
#include "render/camera.h"
#include "render/reconstruction.h"
#include "render/renderer.h"
#include "render/view_gather.h"
#include "solvers/hierarchical.h"
#include "solvers/options.h"
#include "solvers/solution.h"
#include "solvers/stats.h"
#include "util/check.h"

namespace py = pybind11;

namespace {

using hrad::RGB;

py::object from_json(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

py::object namespace_of(py::dict fields) {
  return py::module_::import("types").attr("SimpleNamespace")(**fields);
}

py::array_t<double> rgb_array(const std::vector<RGB>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i) {
    for (int k = 0; k < 3; ++k) m(i, k) = v[i][k];
  }
  return a;
}

template <class T, class U, class Alloc>
py::array_t<T> array_of(const std::vector<U, Alloc>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  auto m = a.template mutable_unchecked<1>();
  for (size_t i = 0; i < v.size(); ++i) m(i) = static_cast<T>(v[i]);
  return a;
}

// Polygons as (n, 4, 3) vertices, a triangle's fourth NaN, and the vertex counts.
py::dict polygons(const std::vector<hrad::Polygon>& polys) {
  py::array_t<double> v({static_cast<py::ssize_t>(polys.size()), py::ssize_t(4), py::ssize_t(3)});
  py::array_t<int32_t> n(static_cast<py::ssize_t>(polys.size()));
  auto mv = v.mutable_unchecked<3>();
  auto mn = n.mutable_unchecked<1>();
  for (size_t i = 0; i < polys.size(); ++i) {
    mn(i) = polys[i].n;
    for (int c = 0; c < 4; ++c) {
      for (int k = 0; k < 3; ++k) mv(i, c, k) = c < polys[i].n ? polys[i].v[c][k] : NAN;
    }
  }
  py::dict d;
  d["polygon"] = v;
  d["vertices"] = n;
  return d;
}

struct Result {
  std::shared_ptr<const hrad::Scene> scene;
  hrad::Solution solution;
  // The hierarchical method's solver, kept for the view gather (hrad.render); null for flat.
  std::shared_ptr<const hrad::HierarchicalSolver> solver;
  py::object patches, leaves, links, tree;
};

// hrad.solve(..., strict=True) on an answer that cannot be trusted (solvers/trust.h).
struct UntrustedError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct PyScene {
  std::shared_ptr<const hrad::Scene> scene;
};

// The solve's progress for Python: the callback (with the GIL held), else the `hrad` logger.
hrad::ProgressCallback python_progress(py::object callback) {
  if (callback.is_none()) {
    callback = py::module_::import("logging").attr("getLogger")("hrad").attr("info");
  }
  auto held = std::make_shared<py::object>(std::move(callback));
  return [held](const std::string& message) {
    py::gil_scoped_acquire gil;
    (*held)(message);
  };
}

hrad::OptionValue option_value(const std::string& name, const py::handle& v) {
  // bool before int: Python's True is an int too.
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) return v.cast<int64_t>();
  if (py::isinstance<py::float_>(v)) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  throw hrad::input_error(name, 0,
                          "takes a bool, int, float or str, not " +
                              std::string(py::str(v.get_type().attr("__name__"))));
}

Result solve(const PyScene& s, py::object progress, const py::kwargs& kwargs) {
  hrad::SolveOptions o;
  std::optional<hrad::SurfacePoints> points;
  bool strict = false;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    if (name == "strict") {
      // An answer that cannot be trusted raises hrad.UntrustedError instead of returning.
      if (!py::isinstance<py::bool_>(value)) throw hrad::input_error("strict", 0, "takes a bool");
      strict = value.cast<bool>();
      continue;
    }
    if (name == "reference") {
      // B at its points by the method's own evaluation (the final gather), as --reference.
      if (!py::isinstance<hrad::Reference>(value)) {
        throw hrad::input_error("reference", 0,
                                "must be a reference (hrad.reference or hrad.read_reference)");
      }
      const auto& reference = value.cast<const hrad::Reference&>();
      hrad::check_reference_scene(reference, *s.scene, "reference");
      points = hrad::surface_points(reference.points);
      continue;
    }
    hrad::set_option(o, name, option_value(name, value));
  }
  Result r;
  r.scene = s.scene;
  const hrad::ProgressCallback report = python_progress(progress);
  std::unique_ptr<hrad::HierarchicalSolver> solver;  // the links and the tree, below
  {
    py::gil_scoped_release release;
    r.solution = hrad::solve(*s.scene, o, report, points ? &*points : nullptr, &solver);
  }
  if (strict && !r.solution.trusted()) {
    std::string what = "the answer cannot be trusted: ";
    for (size_t k = 0; k < r.solution.untrusted_reasons.size(); ++k) {
      what += (k ? "; " : "") + r.solution.untrusted_reasons[k];
    }
    throw UntrustedError(what);
  }
  const hrad::Scene& scene = *s.scene;
  std::vector<RGB> E, rho;
  std::vector<double> area;
  for (const auto& f : scene.faces) {
    // From the material: a face conditioning left out whole has no patch.
    const hrad::Material& m = scene.materials[static_cast<size_t>(f.material)];
    E.push_back(hrad::kPi * m.Ke);
    rho.push_back(m.rho);
    area.push_back(f.area);
  }
  py::dict patches;
  patches["B"] = rgb_array(r.solution.face_B);
  patches["E"] = rgb_array(E);
  patches["rho"] = rgb_array(rho);
  patches["area"] = array_of<double>(area);
  r.patches = namespace_of(patches);
  const hrad::LeafMesh& l = r.solution.leaves;
  py::dict leaves = polygons(l.poly);
  leaves["patch"] = array_of<int32_t>(l.patch);
  std::vector<int32_t> leaf_face;
  for (const int32_t p : l.patch) leaf_face.push_back(scene.patches[static_cast<size_t>(p)].face);
  leaves["face"] = array_of<int32_t>(leaf_face);
  leaves["level"] = array_of<int32_t>(l.level);
  leaves["B"] = rgb_array(l.B);
  leaves["id"] = array_of<int64_t>(l.id);
  r.leaves = namespace_of(leaves);
  r.links = py::none();
  r.tree = py::none();
  if (solver) {
    const hrad::Links& k = solver->hierarchy().links();
    py::dict links;
    links["receiver"] = array_of<uint32_t>(k.receiver);
    links["source"] = array_of<uint32_t>(k.source);
    links["F"] = array_of<float>(k.F);
    links["V"] = array_of<float>(k.V);
    r.links = namespace_of(links);
    const hrad::Elements& el = solver->hierarchy().elements();
    std::vector<int64_t> parent(el.size()), first_child(el.size());
    for (size_t e = 0; e < el.size(); ++e) {
      parent[e] = el.parent[e] == hrad::kNoElement ? -1 : int64_t(el.parent[e]);
      first_child[e] = el.first_child[e] == hrad::kNoElement ? -1 : int64_t(el.first_child[e]);
    }
    py::dict tree = polygons(el.poly);
    tree["parent"] = array_of<int64_t>(parent);
    tree["first_child"] = array_of<int64_t>(first_child);
    std::vector<int64_t> node_patch(el.size());
    std::vector<uint8_t> is_cluster(el.size());
    for (size_t e = 0; e < el.size(); ++e) {
      is_cluster[e] = el.is_cluster(static_cast<uint32_t>(e)) ? 1 : 0;
      node_patch[e] = is_cluster[e] ? -1 : int64_t(el.patch[e]);
    }
    tree["patch"] = array_of<int64_t>(node_patch);
    tree["is_cluster"] = array_of<bool>(is_cluster);
    tree["level"] = array_of<int32_t>(el.level);
    tree["B"] = rgb_array(solver->hierarchy().B);
    std::vector<double> node_area(el.size());
    std::vector<int64_t> cluster_children(2 * el.num_clusters());
    for (size_t e = 0; e < el.size(); ++e) node_area[e] = el.poly[e].area;
    for (size_t c = 0; c < el.num_clusters(); ++c) {
      cluster_children[2 * c] = el.cluster[c].child[0];
      cluster_children[2 * c + 1] = el.cluster[c].child[1];
    }
    tree["area"] = array_of<double>(node_area);
    tree["clusters"] = py::int_(el.num_clusters());
    tree["cluster_children"] = array_of<int64_t>(cluster_children);
    r.tree = namespace_of(tree);
  }
  r.solver = std::move(solver);
  return r;
}

py::array_t<float> render(const Result& r, std::optional<std::pair<int, int>> size, int spp,
                          const std::string& shading, std::optional<std::vector<double>> from,
                          std::optional<std::vector<double>> at,
                          std::optional<std::vector<double>> up, std::optional<double> fov,
                          uint64_t seed, std::optional<std::string> view_gather) {
  hrad::Camera c = hrad::default_camera(*r.scene);
  const auto vec = [](const char* name, const std::vector<double>& v) {
    if (v.size() != 3) throw hrad::input_error(name, 0, "takes three numbers x, y, z");
    return hrad::Vec3(v[0], v[1], v[2]);
  };
  if (from) c.from = vec("camera_from", *from);
  if (at) c.at = vec("camera_at", *at);
  if (up) c.up = vec("camera_up", *up);
  if (fov) c.fov_deg = *fov;
  if (size) {
    c.width = size->first;
    c.height = size->second;
  }
  if (spp < 1 || spp > 4096) throw hrad::input_error("spp", 0, "must be in 1..4096");
  hrad::RenderOptions options;
  options.spp = spp;
  options.shading = hrad::parse_shading(shading);
  options.seed = seed;
  std::optional<hrad::ViewGather> requested;
  if (view_gather) requested = hrad::parse_name<hrad::ViewGather>(*view_gather, "view_gather");
  const hrad::PinholeCamera camera(c);
  hrad::Image image;
  {
    py::gil_scoped_release release;
    // A copy: the view gather's stats go into it, not into the result.
    hrad::Solution solution = r.solution;
    const hrad::SolutionView view =
        hrad::view_solution(*r.scene, solution, r.solver.get(), hrad::ViewUse::render, requested,
                            /*reconstruct=*/true, "view_gather");
    if (view.mode == hrad::ViewGather::pixels) options.gather = view.gather.get();
    const hrad::Visibility visibility(*r.scene);
    image = hrad::render(visibility, *view.reconstruction, camera, options);
  }
  py::array_t<float> a({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(3)});
  std::copy(image.rgb.begin(), image.rgb.end(), a.mutable_data());
  return a;
}

}  // namespace

PYBIND11_MODULE(hrad, m) {
  m.doc() = "hrad: hierarchical radiosity with flat and analytic references";
  py::register_exception<hrad::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<UntrustedError>(m, "UntrustedError", PyExc_RuntimeError);

  py::class_<PyScene>(m, "Scene")
      .def_property_readonly("name", [](const PyScene& s) { return s.scene->name; })
      .def_property_readonly("hash", [](const PyScene& s) { return s.scene->content_hash; })
      .def_property_readonly("faces", [](const PyScene& s) { return s.scene->faces.size(); })
      .def_property_readonly("patches", [](const PyScene& s) { return s.scene->patches.size(); })
      .def_property_readonly("warnings", [](const PyScene& s) { return s.scene->warnings; })
      .def_property_readonly(
          "conform",
          [](const PyScene& s) -> py::object {
            if (!s.scene->conform) return py::none();
            return from_json(hrad::to_json(*s.scene->conform));
          },
          "what conditioning cut and left out (as stats.conform of `hrad solve`), or None")
      .def("__repr__", [](const PyScene& s) {
        return "<hrad.Scene " + s.scene->name + ": " + std::to_string(s.scene->faces.size()) +
               " faces>";
      });

  // Stats: read-only attributes named as in C++ (solvers/stats.h), to_dict() the "stats" of
  // `hrad solve`'s JSON. Two names differ from their JSON keys: kernel_evaluations is
  // "ff_point_evaluations" for the hierarchical method, and the flat method's warnings list is
  // its "warning" text.
  py::class_<hrad::FactorSumSummary>(m, "FactorSumSummary")
      .def_readonly("min", &hrad::FactorSumSummary::min)
      .def_readonly("max", &hrad::FactorSumSummary::max)
      .def_readonly("area_mean", &hrad::FactorSumSummary::area_mean);
  py::class_<hrad::LeafFactorSums>(m, "LeafFactorSums")
      .def_readonly("gather", &hrad::LeafFactorSums::gather)
      .def_readonly("shoot", &hrad::LeafFactorSums::shoot)
      .def_readonly("leaves_above", &hrad::LeafFactorSums::leaves_above)
      .def_readonly("area_above_fraction", &hrad::LeafFactorSums::area_above_fraction)
      .def_property_readonly("above",
                             [](const hrad::LeafFactorSums& s) {
                               return from_json(hrad::to_json(s)["above"]);
                             })
      .def("to_dict", [](const hrad::LeafFactorSums& s) { return from_json(hrad::to_json(s)); });
  py::class_<hrad::FactorSumCheck>(m, "FactorSumCheck")
      .def_readonly("passes", &hrad::FactorSumCheck::passes)
      .def_readonly("leaves_flagged", &hrad::FactorSumCheck::leaves_flagged)
      .def_readonly("links_refined", &hrad::FactorSumCheck::links_refined)
      .def_readonly("leaves_reintegrated", &hrad::FactorSumCheck::leaves_reintegrated)
      .def_readonly("links_reintegrated", &hrad::FactorSumCheck::links_reintegrated)
      .def_readonly("guarded_leaves", &hrad::FactorSumCheck::guarded_leaves)
      .def_readonly("guarded_area_fraction", &hrad::FactorSumCheck::guarded_area_fraction)
      .def_readonly("smallest_scale", &hrad::FactorSumCheck::smallest_scale)
      .def("to_dict", [](const hrad::FactorSumCheck& c) { return from_json(hrad::to_json(c)); });
  py::class_<hrad::EnergyBalanceStats>(m, "EnergyBalanceStats")
      .def_readonly("geometric_escape_fraction",
                    &hrad::EnergyBalanceStats::geometric_escape_fraction)
      .def_readonly("back_face_fraction", &hrad::EnergyBalanceStats::back_face_fraction)
      .def_readonly("solution_escape_fraction", &hrad::EnergyBalanceStats::solution_escape_fraction)
      .def_readonly("departure", &hrad::EnergyBalanceStats::departure)
      .def_readonly("departure_standard_error", &hrad::EnergyBalanceStats::departure_standard_error)
      .def_readonly("rays", &hrad::EnergyBalanceStats::rays)
      .def_readonly("seconds", &hrad::EnergyBalanceStats::seconds)
      .def("to_dict",
           [](const hrad::EnergyBalanceStats& b) { return from_json(hrad::to_json(b)); });
  py::class_<hrad::LeafShareStats>(m, "LeafShareStats")
      .def_readonly("entries", &hrad::LeafShareStats::entries)
      .def_readonly("bytes", &hrad::LeafShareStats::bytes)
      .def_readonly("point_evaluations", &hrad::LeafShareStats::point_evaluations)
      .def("to_dict", [](const hrad::LeafShareStats& s) { return from_json(hrad::to_json(s)); });
  py::class_<hrad::BudgetStats>(m, "BudgetStats")
      .def_readonly("max_links", &hrad::BudgetStats::max_links)
      .def_readonly("max_elements", &hrad::BudgetStats::max_elements)
      .def_readonly("max_memory", &hrad::BudgetStats::max_memory)
      .def_readonly("time_limit", &hrad::BudgetStats::time_limit)
      .def_readonly("estimated_memory_bytes", &hrad::BudgetStats::estimated_memory_bytes)
      .def_readonly("peak_estimated_memory_bytes", &hrad::BudgetStats::peak_estimated_memory_bytes)
      .def_readonly("stopped_by", &hrad::BudgetStats::stopped_by)
      .def("to_dict", [](const hrad::BudgetStats& b) { return from_json(hrad::to_json(b)); });
  py::class_<hrad::CoreStats>(m, "CoreStats")
      .def_readonly("elements", &hrad::CoreStats::elements)
      .def_readonly("leaves", &hrad::CoreStats::leaves)
      .def_readonly("form_factors", &hrad::CoreStats::form_factors)
      .def_readonly("kernel_evaluations", &hrad::CoreStats::kernel_evaluations)
      .def_readonly("rays", &hrad::CoreStats::rays)
      .def_readonly("iterations", &hrad::CoreStats::iterations)
      .def_readonly("residual", &hrad::CoreStats::residual)
      .def_readonly("converged", &hrad::CoreStats::converged)
      .def_readonly("seconds", &hrad::CoreStats::seconds)
      .def_readonly("peak_memory_bytes", &hrad::CoreStats::peak_memory_bytes)
      .def_readonly("warnings", &hrad::CoreStats::warnings)
      .def_readonly("energy_balance", &hrad::CoreStats::energy_balance)
      .def_property_readonly("conform", [](const hrad::CoreStats& s) -> py::object {
        if (!s.conform) return py::none();
        return from_json(hrad::to_json(*s.conform));
      });
  py::class_<hrad::FlatStats, hrad::CoreStats>(m, "FlatStats")
      .def_readonly("element_pairs", &hrad::FlatStats::element_pairs)
      .def_readonly("ff_rule", &hrad::FlatStats::ff_rule)
      .def_readonly("partly_occluded_pairs", &hrad::FlatStats::partly_occluded_pairs)
      .def_readonly("solver", &hrad::FlatStats::solver)
      .def_readonly("shots", &hrad::FlatStats::shots)
      .def_readonly("factorizations", &hrad::FlatStats::factorizations)
      .def_readonly("matrix_bytes", &hrad::FlatStats::matrix_bytes)
      .def("to_dict", [](const hrad::FlatStats& s) { return from_json(hrad::to_json(s)); });
  py::class_<hrad::HierarchicalStats, hrad::CoreStats>(m, "HierarchicalStats")
      .def_readonly("links", &hrad::HierarchicalStats::links)
      .def_readonly("max_depth", &hrad::HierarchicalStats::max_depth)
      .def_readonly("clusters", &hrad::HierarchicalStats::clusters)
      .def_readonly("cluster_links", &hrad::HierarchicalStats::cluster_links)
      .def_readonly("unresolved_cluster_links", &hrad::HierarchicalStats::unresolved_cluster_links)
      .def_readonly("dark_patches", &hrad::HierarchicalStats::dark_patches)
      .def_readonly("leaf_shares", &hrad::HierarchicalStats::leaf_shares)
      .def_readonly("dark_area_fraction", &hrad::HierarchicalStats::dark_area_fraction)
      .def_readonly("reciprocal_factors", &hrad::HierarchicalStats::reciprocal_factors)
      .def_readonly("oracle_estimates", &hrad::HierarchicalStats::oracle_estimates)
      .def_readonly("occluded_pairs_dropped", &hrad::HierarchicalStats::occluded_pairs_dropped)
      .def_readonly("hidden_links_revisited", &hrad::HierarchicalStats::hidden_links_revisited)
      .def_readonly("hidden_links_split", &hrad::HierarchicalStats::hidden_links_split)
      .def_readonly("bytes_per_link", &hrad::HierarchicalStats::bytes_per_link)
      .def_readonly("link_bytes", &hrad::HierarchicalStats::link_bytes)
      .def_readonly("residual_history", &hrad::HierarchicalStats::residual_history)
      .def_readonly("stopped_by", &hrad::HierarchicalStats::stopped_by)
      .def_readonly("refinement_rounds", &hrad::HierarchicalStats::refinement_rounds)
      .def_readonly("refinement_stopped_by", &hrad::HierarchicalStats::refinement_stopped_by)
      .def_readonly("budget", &hrad::HierarchicalStats::budget)
      .def_readonly("power_imbalance", &hrad::HierarchicalStats::power_imbalance)
      .def_readonly("leaf_factor_sums", &hrad::HierarchicalStats::leaf_factor_sums)
      .def_readonly("factor_sum_check", &hrad::HierarchicalStats::factor_sum_check)
      .def_property_readonly("error_estimate",
                             [](const hrad::HierarchicalStats& s) -> py::object {
                               // JSON null where unbounded, as "stats" has it.
                               if (!std::isfinite(s.error_estimate)) return py::none();
                               return py::float_(s.error_estimate);
                             })
      .def("to_dict", [](const hrad::HierarchicalStats& s) { return from_json(hrad::to_json(s)); });

  py::class_<Result>(m, "Result")
      .def_property_readonly(
          "method", [](const Result& r) { return std::string(hrad::name_of(r.solution.method)); })
      .def_property_readonly("trusted", [](const Result& r) { return r.solution.trusted(); })
      .def_property_readonly("untrusted_reasons",
                             [](const Result& r) { return r.solution.untrusted_reasons; })
      .def_readonly("patches", &Result::patches)
      .def_readonly("leaves", &Result::leaves)
      .def_readonly("links", &Result::links)
      .def_readonly("tree", &Result::tree)
      .def_property_readonly("stats",
                             [](py::object self) {
                               // The method's stats class, kept alive by the result.
                               return std::visit(
                                   [&](const auto& s) {
                                     return py::cast(
                                         &s, py::return_value_policy::reference_internal, self);
                                   },
                                   self.cast<const Result&>().solution.stats);
                             })
      .def_property_readonly("power",
                             [](const Result& r) {
                               return from_json(
                                   {{"emitted", hrad::to_json(r.solution.power.emitted)},
                                    {"absorbed", hrad::to_json(r.solution.power.absorbed)},
                                    {"escaped", hrad::to_json(r.solution.power.escaped)}});
                             })
      .def(
          "to_json",
          [](const Result& r) { return from_json(hrad::solution_json(*r.scene, r.solution)); },
          "the JSON of `hrad solve`, as a dict");

  py::class_<hrad::Reference>(m, "Reference")
      .def_readonly("kind", &hrad::Reference::kind)
      .def_property_readonly("B", [](const hrad::Reference& r) { return rgb_array(r.B); })
      .def_property_readonly("patch",
                             [](const hrad::Reference& r) {
                               return array_of<int32_t>(r.points.patch);
                             })
      .def("to_dict", [](const hrad::Reference& r) { return from_json(hrad::reference_json(r)); });

  m.def(
      "load",
      [](const std::string& scene, bool conform, bool two_sided, bool one_sided,
         bool keep_duplicates, int tessellation) {
        hrad::ImportOptions import;
        import.two_sided = two_sided;
        import.one_sided = one_sided;
        import.keep_duplicates = keep_duplicates;
        import.tessellation = tessellation;
        py::gil_scoped_release release;
        hrad::Scene loaded = hrad::load_scene(scene, import);
        if (conform) hrad::conform_scene(loaded);
        return PyScene{std::make_shared<const hrad::Scene>(std::move(loaded))};
      },
      py::arg("scene"), py::kw_only(), py::arg("conform") = true, py::arg("two_sided") = false,
      py::arg("one_sided") = false, py::arg("keep_duplicates") = false,
      py::arg("tessellation") = hrad::ImportOptions{}.tessellation,
      "an OBJ or MGF file, or a built-in scene: cornell, cube, furnace[:RHO]; conditioned (cut "
      "along contacts, hidden pieces left out) unless conform=False, as `hrad solve` unless "
      "--no-conform; two_sided, one_sided, keep_duplicates and tessellation as --two-sided, "
      "--one-sided, --keep-duplicates and --tessellation");
  m.def("solve", &solve, py::arg("scene"), py::kw_only(), py::arg("progress") = py::none(),
        "solve; keyword arguments are the options of hrad.options() (min_area for --min-area), "
        "and reference=R: B at R's points by the final gather, which error(result, R) then "
        "measures, as `hrad solve --reference`; strict=True raises hrad.UntrustedError where "
        "the answer cannot be trusted (result.trusted, result.untrusted_reasons)");
  m.def("options", [] { return from_json(hrad::options_json()); },
        "the options table: name, type, range, default, methods, help");
  m.def(
      "reference",
      [](const PyScene& s, const py::kwargs& kwargs) {
        hrad::ReferenceOptions o;
        for (const auto& [key, value] : kwargs) {
          const std::string name = py::str(key);
          hrad::set_reference_option(o, name, option_value(name, value));
        }
        py::gil_scoped_release release;
        return hrad::make_reference(*s.scene, o);
      },
      py::arg("scene"),
      "a reference B at evaluation points, as `hrad reference`; keyword arguments are the "
      "options of hrad.reference_options() (kind=\"montecarlo\" for --kind montecarlo)");
  m.def(
      "reference_options", [] { return from_json(hrad::reference_option_table().json()); },
      "the reference options table: name, type, range, default, kinds, help");
  m.def("read_reference", &hrad::read_reference_file, py::arg("path"));
  m.def(
      "error",
      [](const Result& r, const hrad::Reference& reference) {
        hrad::check_reference_scene(reference, *r.scene, "reference");
        return from_json(hrad::error_json(
            hrad::solution_error(*r.scene, r.solution, reference), reference));
      },
      py::arg("result"), py::arg("reference"),
      "L1, L2 and Linf of B against the reference, as the \"error\" of `hrad solve`");
  m.def("render", &render, py::arg("result"), py::kw_only(), py::arg("size") = py::none(),
        py::arg("spp") = 16, py::arg("shading") = "smooth", py::arg("camera_from") = py::none(),
        py::arg("camera_at") = py::none(), py::arg("camera_up") = py::none(),
        py::arg("fov") = py::none(), py::arg("seed") = 1, py::arg("view_gather") = py::none(),
        "radiance B/pi as a (height, width, 3) float32 image; view_gather as `hrad render "
        "--view-gather` (\"none\", \"vertices\" or \"pixels\"; default vertices where the "
        "solve has a final gather, else none)");
}
