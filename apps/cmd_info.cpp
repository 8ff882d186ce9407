// hrad info: what the importer made of a scene file, without solving.
#include <cstdio>

#include "apps/commands.h"
#include "apps/scene_option.h"
#include "apps/solve_options.h"
#include "util/timer.h"

namespace hrad::app {

namespace {

nlohmann::json rgb(const RGB& c) { return nlohmann::json::array({c[0], c[1], c[2]}); }

nlohmann::json scene_info(const Scene& scene, double seconds) {
  RGB power = RGB::Zero(), reflectance = RGB::Zero();
  double area = 0, emitting = 0, surface = 0;
  long triangles = 0, two_sided = 0, inputs = 0;
  for (const Patch& p : scene.patches) {
    area += p.poly.area;
    power += p.poly.area * p.E;
    reflectance += p.poly.area * p.rho;
    if (p.E.maxCoeff() > 0) emitting += p.poly.area;
    triangles += p.poly.n == 3;
  }
  for (const Face& f : scene.faces) {
    if (f.side == 0) surface += f.area;
    two_sided += f.side == 1;
    inputs = std::max<long>(inputs, f.input_face + 1);
  }
  if (inputs == 0) inputs = static_cast<long>(scene.faces.size());  // built-in scenes
  // What the MGF import skipped and repaired (zero for other formats).
  const MgfReport mgf = scene.mgf.value_or(MgfReport());
  nlohmann::json unknown = nlohmann::json::array();
  for (const auto& u : mgf.unknown) {
    unknown.push_back({{"entity", u.entity},
                       {"count", u.count},
                       {"file", scene.files.at(u.file)},
                       {"line", u.line}});
  }
  return {{"scene", scene.name},
          {"scene_hash", scene.content_hash},
          {"faces", scene.faces.size()},
          {"input_faces", inputs},
          {"two_sided_faces", two_sided},
          {"patches", scene.patches.size()},
          {"triangles", triangles},
          {"groups", scene.groups.size()},
          {"materials", scene.materials.size()},
          {"area", area},
          {"surface_area", surface},
          {"emitting_area", emitting},
          {"emitted_power", rgb(power)},
          {"reflectance_area", rgb(reflectance)},
          {"seconds", seconds},
          {"unknown_entities", mgf.unknown_entities},
          {"unknown", unknown},
          {"colours_clipped", mgf.colours_clipped},
          {"materials_scaled", mgf.materials_scaled},
          {"faces_skipped", mgf.faces_skipped},
          {"conform", scene.conform ? to_json(*scene.conform) : nlohmann::json(nullptr)},
          {"warnings", scene.warnings}};
}

void print_table(const nlohmann::json& j) {
  auto triple = [](const nlohmann::json& a) {
    char s[96];
    std::snprintf(s, sizeof s, "%.6g, %.6g, %.6g", a[0].get<double>(), a[1].get<double>(),
                  a[2].get<double>());
    return std::string(s);
  };
  std::printf("scene             %s\n", j["scene"].get<std::string>().c_str());
  std::printf("faces             %ld (%ld input faces, %ld of them two-sided)\n",
              j["faces"].get<long>(), j["input_faces"].get<long>(), j["two_sided_faces"].get<long>());
  std::printf("patches           %ld (%ld triangles)\n", j["patches"].get<long>(),
              j["triangles"].get<long>());
  std::printf("groups            %ld\n", j["groups"].get<long>());
  std::printf("materials         %ld\n", j["materials"].get<long>());
  std::printf("area              %.6g (one side of each surface: %.6g)\n", j["area"].get<double>(),
              j["surface_area"].get<double>());
  std::printf("emitting area     %.6g\n", j["emitting_area"].get<double>());
  std::printf("emitted power     %s (sum of A E, R G B)\n", triple(j["emitted_power"]).c_str());
  std::printf("reflectance area  %s (sum of A rho)\n", triple(j["reflectance_area"]).c_str());
  if (j["unknown_entities"].get<long>() + j["colours_clipped"].get<long>() +
          j["materials_scaled"].get<long>() + j["faces_skipped"].get<long>() > 0) {
    std::printf("MGF repairs       %ld unknown entities skipped, %ld colours clipped, %ld materials "
                "scaled below rd + rs = 1, %ld faces that make no polygon skipped\n",
                j["unknown_entities"].get<long>(), j["colours_clipped"].get<long>(),
                j["materials_scaled"].get<long>(), j["faces_skipped"].get<long>());
    for (const auto& u : j["unknown"]) {
      std::printf("  unknown '%s'    %ld, the first at %s:%d\n",
                  u["entity"].get<std::string>().c_str(), u["count"].get<long>(),
                  u["file"].get<std::string>().c_str(), u["line"].get<int>());
    }
  }
  if (!j["conform"].is_null()) {
    const nlohmann::json& c = j["conform"];
    std::printf("conditioning      %ld segments cut %ld patches of %ld faces into %ld patches; "
                "%ld hidden pieces left out (%ld whole faces), area %.6g of %.6g\n",
                c["segments"].get<long>(), c["patches_cut"].get<long>(), c["faces_cut"].get<long>(),
                c["patches_after"].get<long>(), c["pieces_dropped"].get<long>(),
                c["faces_dropped"].get<long>(), c["area_dropped"].get<double>(),
                c["area_before"].get<double>());
  }
  std::printf("warnings          %zu\n", j["warnings"].size());
  std::printf("import time       %.3f s (with conditioning)\n", j["seconds"].get<double>());
}

}  // namespace

void add_info(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("info", "what the importer made of a scene, without solving");
  struct Settings {
    std::string scene, json;
    ImportOptions import;
    bool no_conform = false;
  };
  auto s = std::make_shared<Settings>();
  add_scene_argument(cmd, s->scene, s->import, &s->no_conform);
  cmd->add_option("--json", s->json, "write the summary as JSON here (default: a table on stdout)");
  cmd->callback([&action, s] {
    action = [s] {
      Stopwatch watch;
      const Scene scene = load_input_scene(s->scene, s->import, s->no_conform);
      const nlohmann::json j = scene_info(scene, watch.seconds());
      print_warnings(scene);
      if (s->json.empty()) {
        print_table(j);
      } else {
        emit_json(s->json, j);
      }
      return 0;
    };
  });
}

}  // namespace hrad::app
