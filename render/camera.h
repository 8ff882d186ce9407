// A pinhole camera: eye point, look-at point, up vector, vertical field of view, image size.
#pragma once

#include "scene/scene.h"

namespace hrad {

struct Ray {
  Vec3 origin, dir;  // dir is unit
};

class PinholeCamera {
 public:
  // Throws InputError for a camera that cannot form an image (from == at, up parallel to the
  // view direction, field of view outside (0, 180), an empty image).
  explicit PinholeCamera(const Camera& camera);

  // The ray through image position (x, y), in pixels: x to the right in [0, width), y down in
  // [0, height); pixel (i, j) covers [i, i+1) x [j, j+1).
  Ray ray(double x, double y) const;

  int width() const { return camera_.width; }
  int height() const { return camera_.height; }
  const Camera& camera() const { return camera_; }

 private:
  Camera camera_;
  Vec3 forward_, right_, up_;
  double tan_half_ = 0;
};

// The camera a scene would be seen with when the user gives none: its own (the Cornell Box
// has the one of its data page), else one just inside the bounding box's -z side looking at
// its centre (scenes are rooms seen from inside).
Camera default_camera(const Scene& scene);

}  // namespace hrad
