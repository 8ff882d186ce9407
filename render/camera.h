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
// has the one of its data page), else one read off the geometry (camera.cpp has the rules):
// up is the axis of the largest horizontal area (floors, ceilings, table tops), signed by the
// lights (on the ceiling, shining down), then the furniture (standing on the floor), then
// the one-sided facing area; the eye stands inside the room, near a corner or a wall at 60%
// of its height, looking across it, wherever probe rays see the most front faces (not from
// inside furniture, where they meet back faces); a scene that is an object, not a room, is
// seen from outside, above. Deterministic: the same scene gives the same camera. Builds a
// Visibility of its own.
Camera default_camera(const Scene& scene);

}  // namespace hrad
