// Images of radiance: linear RGB float in OpenEXR, tone-mapped sRGB previews in PNG.
//
// EXR channels (scanline, ZIP compression, data window = display window = the image):
//   R, G, B          FLOAT  radiance L = B / pi of the surface seen, averaged over the samples
//   element.id       UINT   with layers: id of the leaf element seen at the pixel centre
//   element.level    UINT   with layers: its quadtree level (0 = the input patch)
//   patch.id         UINT   with layers: the input patch seen at the pixel centre
// A layer pixel holds 4294967295 (Image::kNone) where the pixel centre sees no front face.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "scene/geometry.h"

namespace hrad {

struct Image {
  static constexpr uint32_t kNone = 0xffffffffu;
  int width = 0, height = 0;
  std::vector<float> rgb;  // 3 floats a pixel, rows top to bottom
  bool has_layers = false;
  std::vector<uint32_t> element_id, element_level, patch_id;

  Image() = default;
  Image(int w, int h, bool layers);
  size_t pixels() const { return static_cast<size_t>(width) * height; }
  float* at(int x, int y) { return &rgb[3 * (static_cast<size_t>(y) * width + x)]; }
  const float* at(int x, int y) const { return &rgb[3 * (static_cast<size_t>(y) * width + x)]; }
};

// Writes through an OutputFile: a failed write leaves nothing at path. Throws InputError.
void write_exr(const std::string& path, const Image& image);
// Reads R, G, B (any pixel type, converted to float) and the layers when all three are
// present. Throws InputError naming the file if it cannot be read or lacks R, G or B.
Image read_exr(const std::string& path);

// The preview's tone map: scale by 2^exposure, clamp to [0, 1], sRGB encode, 8 bits.
std::array<uint8_t, 3> tone_map(const float* rgb, double exposure);
double srgb_encode(double linear);
double srgb_decode(double encoded);

// Writes an 8-bit RGB PNG (stb_image_write) through an OutputFile.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb8);
// The tone-mapped preview of a radiance image.
void write_png_preview(const std::string& path, const Image& image, double exposure);

// True if path ends in the extension (case-insensitive), e.g. ".png".
bool has_extension(const std::string& path, const std::string& ext);

}  // namespace hrad
