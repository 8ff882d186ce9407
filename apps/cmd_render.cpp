// hrad render: solve a scene, then render the reconstructed radiosity to OpenEXR (and a PNG
// preview) from a pinhole camera.
#include <unistd.h>

#include <cstdio>
#include <sstream>

#include "apps/commands.h"
#include "apps/solve_options.h"
#include "kernels/visibility.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/reconstruction.h"
#include "render/renderer.h"
#include "render/view_gather.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad::app {

namespace {

struct RenderSettings {
  std::string from, at, up, size, exr, png, shading = "smooth";
  double fov = -1;
  int spp = 16;
  bool layers = false;
  double exposure = 0;
};

Vec3 parse_vec3(const std::string& option, const std::string& text) {
  std::istringstream in(text);
  Vec3 v;
  char comma = 0;
  if (!(in >> v.x() >> comma) || comma != ',' || !(in >> v.y() >> comma) || comma != ',' ||
      !(in >> v.z()) || !(in >> std::ws).eof() || !v.allFinite()) {
    throw input_error(option, 0, "'" + text + "' is not a point: give x,y,z (three numbers)");
  }
  return v;
}

void parse_size(const std::string& text, Camera& c) {
  std::istringstream in(text);
  char x = 0;
  if (!(in >> c.width >> x) || (x != 'x' && x != 'X') || !(in >> c.height) ||
      !(in >> std::ws).eof() || c.width <= 0 || c.height <= 0 || c.width > 16384 ||
      c.height > 16384) {
    throw input_error("--size", 0, "'" + text + "' is not an image size: give WxH, e.g. 512x512");
  }
}

int run_render(SolveSettings& s, const RenderSettings& r) {
  RenderOptions options;
  options.shading = parse_shading(r.shading);  // before the solve: a typo fails at once
  options.spp = r.spp;
  options.layers = r.layers;
  apply_solve_options(s);
  options.seed = s.options.seed();
  // Camera flags are checked before the solve too, but the default needs the scene.
  std::optional<Vec3> from, at, up;
  if (!r.from.empty()) from = parse_vec3("--camera-from", r.from);
  if (!r.at.empty()) at = parse_vec3("--camera-at", r.at);
  if (!r.up.empty()) up = parse_vec3("--camera-up", r.up);
  Camera size_only;
  if (!r.size.empty()) parse_size(r.size, size_only);

  const std::unique_ptr<SolveRun> owned = run_solve(s);
  SolveRun& run = *owned;
  Camera c = default_camera(run.scene);
  if (from) c.from = *from;
  if (at) c.at = *at;
  if (up) c.up = *up;
  if (r.fov > 0) c.fov_deg = r.fov;
  if (!r.size.empty()) {
    c.width = size_only.width;
    c.height = size_only.height;
  }
  const PinholeCamera camera(c);

  const Visibility visibility(run.scene);
  Stopwatch watch;
  if (!run.view.reconstruction) {
    run.view.reconstruction = std::make_unique<Reconstruction>(run.scene, run.solution.leaves);
    run.view.reconstruction_seconds = watch.seconds();
  }
  const Reconstruction& reconstruction = *run.view.reconstruction;
  const double reconstruct_s = run.view.reconstruction_seconds;
  watch = Stopwatch();
  if (run.view.mode == ViewGather::pixels) options.gather = run.view.gather.get();
  Image image;
  FinalGatherStats pixels;
  {
    TerminalProgress progress;
    options.progress = progress.callback();
    image = render(visibility, reconstruction, camera, options, &pixels);
  }
  const double render_s = watch.seconds();
  if (options.gather) {
    add_pixel_gather(pixels, run.solution);
    run.json["stats"] = stats_json(run.solution);
  }
  // After the image: the pixels' gather is in the JSON's stats.
  write_solve_outputs(s, run, /*to_stdout=*/false);
  write_exr(r.exr, image);
  if (!r.png.empty()) write_png_preview(r.png, image, r.exposure);
  std::string gathered = "leaves' nodal averages";
  if (run.view.mode != ViewGather::none) {
    const ViewGatherStats& g = *run.solution.hierarchical_stats().view_gather;
    char text[256];
    std::snprintf(text, sizeof text, "vertices gathered: %llu points, %llu rays, %.2f s",
                  static_cast<unsigned long long>(g.vertices.points),
                  static_cast<unsigned long long>(g.vertices.rays), g.vertices.seconds);
    gathered = text;
    if (g.pixels) {
      std::snprintf(text, sizeof text, "; samples gathered: %llu points, %llu rays, %.2f s",
                    static_cast<unsigned long long>(g.pixels->points),
                    static_cast<unsigned long long>(g.pixels->rays), g.pixels->seconds);
      gathered += text;
    }
  }
  std::printf(
      "hrad: %s, %s method: %zu leaves, %zu vertices (%zu T-vertices; %s); rendered %dx%d at "
      "%d spp in %.2f s (reconstruction %.2f s); wrote %s%s%s\n",
      run.scene.name.c_str(), name_of(run.solution.method), run.solution.leaves.size(),
      reconstruction.num_vertices(), reconstruction.num_t_vertices(), gathered.c_str(), c.width,
      c.height, options.spp, render_s, reconstruct_s, r.exr.c_str(), r.png.empty() ? "" : " and ",
      r.png.c_str());
  return solve_exit_status(run);
}

}  // namespace

void add_render(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "render", "solve a scene and render it: radiance B/pi to OpenEXR, a PNG preview");
  auto s = std::make_shared<SolveSettings>();
  auto r = std::make_shared<RenderSettings>();
  s->renders = true;
  add_solve_options(cmd, *s);
  cmd->add_option("--camera-from", r->from,
                  "eye point x,y,z (default: the scene's camera, or a view across the room found "
                  "from its geometry)");
  cmd->add_option("--camera-at", r->at, "point looked at x,y,z");
  cmd->add_option("--camera-up", r->up, "up direction x,y,z");
  cmd->add_option("--fov", r->fov, "vertical field of view in degrees")
      ->check(CLI::Range(1e-3, 179.0));
  cmd->add_option("--size", r->size, "image size WxH (default 512x512)");
  cmd->add_option("--spp", r->spp, "jittered samples a pixel (default 16)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--exr", r->exr, "OpenEXR image of radiance (R, G, B float)")->required();
  cmd->add_option("--png", r->png, "tone-mapped sRGB preview");
  cmd->add_flag("--layers", r->layers,
                "also write element.id, element.level and patch.id (UINT) channels");
  cmd->add_option("--shading", r->shading,
                  "smooth (default: interpolated vertex radiosity) or flat")
      ->check(CLI::IsMember({"flat", "smooth"}));
  cmd->add_option("--exposure", r->exposure,
                  "preview exposure in stops: the PNG shows 2^E L (default 0)");
  cmd->callback([&action, s, r] { action = [s, r] { return run_render(*s, *r); }; });
}

}  // namespace hrad::app
