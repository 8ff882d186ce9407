// Image-space error between two radiance images: the figures `hrad compare` reports and a
// false-colour picture of where they differ.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/image.h"

namespace hrad {

// Over all pixels and the three channels, with a the test image and b the reference:
//   rmse     = sqrt(mean (a - b)^2)
//   rel_mse  = mean (a - b)^2 / (b^2 + 0.01)   (the 0.01 keeps black pixels from dominating;
//                                              Rousselle et al. 2011's relative MSE)
//   max_abs_diff = max |a - b|
struct ImageDifference {
  int width = 0, height = 0;
  double rmse = 0, rel_mse = 0, max_abs_diff = 0;
  double mean_a = 0, mean_b = 0;  // mean radiance over pixels and channels
};

// Throws InputError (naming both) if the sizes differ.
ImageDifference compare_images(const Image& a, const Image& b, const std::string& name_a = "A",
                               const std::string& name_b = "B");
nlohmann::json to_json(const ImageDifference& d);

// Per pixel: e = sqrt(mean over channels (a - b)^2), mapped from [0, scale] onto a dark-to-
// bright ramp (black, violet, red, orange, pale yellow). scale <= 0 uses the largest e.
// Returns 8-bit sRGB; the scale used is stored in *used_scale if given.
std::vector<uint8_t> error_colours(const Image& a, const Image& b, double scale = 0,
                                   double* used_scale = nullptr);

// Writes the false-colour image: PNG (sRGB as returned) or EXR (the same colours, linear),
// chosen by the extension; anything else is an InputError.
void write_error_image(const std::string& path, const Image& a, const Image& b,
                       double* used_scale = nullptr);

}  // namespace hrad
