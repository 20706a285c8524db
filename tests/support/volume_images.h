// tests/support/volume_images.h — images of the volumetric body for the image terms' tests: the
// true silhouette (a mask) and a grey image with a texture fixed on the body's surface, over a
// flat background (what `priortrack render` does, in a few lines).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "priortrack/body/camera.h"
#include "priortrack/body/volume.h"
#include "priortrack/track/frames.h"
#include "priortrack/track/silhouettes.h"

namespace priortrack::testing {

/// A grey image of the body with a texture fixed on its surface: each pixel's surface point in
/// its metaball joint's frame gives the grey value (smooth, several scales), over a flat grey
/// background.
inline GreyImage textured_image(const PosedVolume& posed, const PinholeCamera& cam) {
  const VolumeImage im = project_volume(posed, cam);
  GreyImage g;
  g.width = im.width;
  g.height = im.height;
  g.pixels.assign(static_cast<size_t>(g.width) * static_cast<size_t>(g.height), 90);
  const Eigen::Matrix3d world_R_camera = cam.camera_R_world.transpose();
  for (int v = 0; v < im.height; ++v)
    for (int u = 0; u < im.width; ++u) {
      const int mb = im.metaball(v, u);
      if (mb < 0) continue;
      const double depth = im.depth(v, u);
      const Eigen::Vector3d c((u + 0.5 - cam.cx) / cam.fx * depth, (v + 0.5 - cam.cy) / cam.fy * depth, depth);
      const Eigen::Vector3d w = world_R_camera * (c - cam.camera_t_world);
      const int joint = posed.metaballs[static_cast<size_t>(mb)].joint;
      const Eigen::Vector3d x = posed.world_T_joint[static_cast<size_t>(joint)].inverse() * w;
      const double t = std::sin(x.x() / 9.0 + 1.3 * joint) * std::cos(x.y() / 7.0) + 0.6 * std::sin(x.z() / 5.0 + x.x() / 13.0) +
                       0.4 * std::cos((x.y() + x.z()) / 4.0);
      g.pixels[static_cast<size_t>(v) * static_cast<size_t>(g.width) + static_cast<size_t>(u)] =
          static_cast<std::uint8_t>(std::clamp(140.0 + 45.0 * t, 0.0, 255.0));
    }
  return g;
}

/// The body's silhouette in `cam` (255 = foreground).
inline SilhouetteMask silhouette_mask(const PosedVolume& posed, const PinholeCamera& cam) {
  const VolumeImage im = project_volume(posed, cam);
  SilhouetteMask m;
  m.width = im.width;
  m.height = im.height;
  m.pixels.resize(static_cast<size_t>(im.width) * static_cast<size_t>(im.height));
  for (int v = 0; v < im.height; ++v)
    for (int u = 0; u < im.width; ++u)
      m.pixels[static_cast<size_t>(v) * static_cast<size_t>(im.width) + static_cast<size_t>(u)] = im.foreground(u, v) ? 255 : 0;
  return m;
}

}  // namespace priortrack::testing
