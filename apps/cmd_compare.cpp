// hrad compare: image-space error between two radiance images (A the test, B the reference).

#include "apps/commands.h"
#include "render/compare.h"
#include "render/image.h"

namespace hrad::app {

void add_compare(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "compare", "RMSE, relative MSE and largest difference between two EXR images, as JSON");
  struct Settings {
    std::string a, b, json, error_image;
  };
  auto o = std::make_shared<Settings>();
  cmd->add_option("A", o->a, "the image under test (OpenEXR, R G B)")->required();
  cmd->add_option("B", o->b, "the reference image (OpenEXR, R G B)")->required();
  cmd->add_option("--json", o->json, "write the figures here (default: standard output)");
  cmd->add_option("--error-image", o->error_image,
                  "false-colour image of the per-pixel RMS difference (.png or .exr)");
  cmd->callback([&action, o] {
    action = [o] {
      const Image a = read_exr(o->a), b = read_exr(o->b);
      const ImageDifference d = compare_images(a, b, o->a, o->b);
      nlohmann::json j = to_json(d);
      j["a"] = o->a;
      j["b"] = o->b;
      j["rel_mse_note"] = "mean of (A-B)^2 / (B^2 + 0.01) over pixels and channels";
      if (!o->error_image.empty()) {
        double scale = 0;
        write_error_image(o->error_image, a, b, &scale);
        j["error_image"] = {{"path", o->error_image}, {"scale", scale}};
      }
      emit_json(o->json, j);
      return 0;
    };
  });
}

}  // namespace hrad::app
