// Stereo clouds (video/stereo.h): a textured box in front of a textured wall, seen by a
// rectified pair and by a verged (non-rectified) pair, must come back at its depth; the joints'
// region keeps the box only; bad cameras and images are refused with a clear error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "priortrack/video/stereo.h"

namespace priortrack {
namespace {

/// Smooth value noise on a lattice of `cell` mm (bilinear), values 0..255, hashed from the cell.
double texture(double x, double y, double cell, unsigned seed) {
  auto h = [&](long i, long j) {
    std::uint64_t k = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4Full ^ seed;
    k ^= k >> 31;
    k *= 0xBF58476D1CE4E5B9ull;
    k ^= k >> 29;
    return static_cast<double>(k % 256);
  };
  const double fx = x / cell, fy = y / cell;
  const long i = static_cast<long>(std::floor(fx)), j = static_cast<long>(std::floor(fy));
  const double a = fx - i, b = fy - j;
  return (1 - a) * (1 - b) * h(i, j) + a * (1 - b) * h(i + 1, j) + (1 - a) * b * h(i, j + 1) + a * b * h(i + 1, j + 1);
}

// The scene in world = left camera coordinates (mm): a box face at Z = 3000 over
// |X| < 400, |Y| < 600, in front of a wall at Z = 6000.
constexpr double kBoxZ = 3000, kWallZ = 6000;

video::Image render(const PinholeCamera& cam) {
  video::Image im;
  im.width = cam.width;
  im.height = cam.height;
  im.bgr.resize(static_cast<size_t>(im.width) * static_cast<size_t>(im.height) * 3);
  const Eigen::Vector3d o = cam.center_world();
  for (int v = 0; v < im.height; ++v)
    for (int u = 0; u < im.width; ++u) {
      const Eigen::Vector3d d =
          cam.camera_R_world.transpose() * Eigen::Vector3d((u + 0.5 - cam.cx) / cam.fx, (v + 0.5 - cam.cy) / cam.fy, 1.0);
      double value;
      const Eigen::Vector3d p = o + (kBoxZ - o.z()) / d.z() * d;
      if (std::abs(p.x()) < 400 && std::abs(p.y()) < 600) {
        value = texture(p.x(), p.y(), 9.0, 1);
      } else {
        const Eigen::Vector3d w = o + (kWallZ - o.z()) / d.z() * d;
        value = texture(w.x(), w.y(), 18.0, 2);
      }
      std::uint8_t* px = im.bgr.data() + (static_cast<size_t>(v) * static_cast<size_t>(im.width) + static_cast<size_t>(u)) * 3;
      px[0] = px[1] = px[2] = static_cast<std::uint8_t>(std::clamp(value, 0.0, 255.0));
    }
  return im;
}

PinholeCamera camera_at(const Eigen::Vector3d& centre, const Eigen::Matrix3d& world_R_camera) {
  PinholeCamera c;
  c.fx = c.fy = 500;
  c.cx = 320;
  c.cy = 240;
  c.camera_R_world = world_R_camera.transpose();
  c.camera_t_world = -c.camera_R_world * centre;
  return c;
}

/// Fraction of the cloud's points on the box face (|Z - 3000| < tol) and the median |Z - 3000|
/// of the points inside the box's outline.
struct BoxFit {
  double on_box = 0, median_error = 0;
  size_t inside = 0;
};
BoxFit fit(const StereoCloud& cloud, double tol) {
  BoxFit b;
  std::vector<double> err;
  size_t on = 0;
  for (const auto& p : cloud.points) {
    if (std::abs(p.z() - kBoxZ) < tol) ++on;
    if (std::abs(p.x()) < 350 && std::abs(p.y()) < 550 && p.z() < 4500) err.push_back(std::abs(p.z() - kBoxZ));
  }
  b.on_box = cloud.points.empty() ? 0 : static_cast<double>(on) / static_cast<double>(cloud.points.size());
  b.inside = err.size();
  if (!err.empty()) {
    std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
    b.median_error = err[err.size() / 2];
  }
  return b;
}

TEST(Stereo, RectifiedAndVergedPairsRecoverTheDepth) {
  struct Case {
    const char* name;
    Eigen::Matrix3d right_R;
  };
  const Case cases[] = {{"rectified", Eigen::Matrix3d::Identity()},
                        {"verged 4 degrees", so3_exp(Eigen::Vector3d(0.01, -4.0 * M_PI / 180.0, 0.02))}};
  const PinholeCamera left = camera_at(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  for (const Case& c : cases) {
    const PinholeCamera right = camera_at(Eigen::Vector3d(300, 0, 0), c.right_R);
    video::StereoOptions o;
    o.min_depth_mm = 2000;
    o.max_depth_mm = 8000;
    video::StereoMatcher m(left, right, o);
    EXPECT_NEAR(m.baseline_mm(), 300.0, 1e-6) << c.name;
    EXPECT_GE(m.num_disparities(), 80) << c.name << ": f B / min depth = 75 px";
    const video::Image a = render(left), b = render(right);
    const StereoCloud cloud = m.match(a.view(), b.view());
    ASSERT_GT(cloud.points.size(), 5000u) << c.name;
    const BoxFit f = fit(cloud, 60.0);
    // Depth resolution at 3 m: Z^2 / (f B) = 60 mm per pixel of disparity; sub-pixel SGBM does better.
    ASSERT_GT(f.inside, 2000u) << c.name;
    EXPECT_LT(f.median_error, 20.0) << c.name << ": median depth error of the box face (mm)";
    size_t wall = 0;
    for (const auto& p : cloud.points) wall += std::abs(p.z() - kWallZ) < 300;
    EXPECT_GT(wall, 1000u) << c.name << ": the wall is matched too";
  }
}

/// The image of `ideal` through a lens with `d`: each distorted pixel samples the ideal image at
/// its undistorted position (nearest pixel).
video::Image distorted(const video::Image& ideal, const PinholeCamera& cam, const LensDistortion& d) {
  video::Image out = ideal;
  for (int v = 0; v < ideal.height; ++v)
    for (int u = 0; u < ideal.width; ++u) {
      const Eigen::Vector2d n = d.undistort(Eigen::Vector2d((u + 0.5 - cam.cx) / cam.fx, (v + 0.5 - cam.cy) / cam.fy));
      const int iu = static_cast<int>(std::floor(n.x() * cam.fx + cam.cx)), iv = static_cast<int>(std::floor(n.y() * cam.fy + cam.cy));
      std::uint8_t* px = out.bgr.data() + (static_cast<size_t>(v) * static_cast<size_t>(out.width) + static_cast<size_t>(u)) * 3;
      if (iu < 0 || iv < 0 || iu >= ideal.width || iv >= ideal.height) {
        px[0] = px[1] = px[2] = 0;
        continue;
      }
      const std::uint8_t* q = ideal.bgr.data() + (static_cast<size_t>(iv) * static_cast<size_t>(ideal.width) + static_cast<size_t>(iu)) * 3;
      px[0] = q[0], px[1] = q[1], px[2] = q[2];
    }
  return out;
}

TEST(Stereo, CalibratedCamerasRemoveTheLensDistortion) {
  CalibratedCamera left{"left", camera_at(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()), {}};
  CalibratedCamera right{"right", camera_at(Eigen::Vector3d(300, 0, 0), Eigen::Matrix3d::Identity()), {}};
  left.distortion.k1 = right.distortion.k1 = -0.15;  // barrel, as a wide phone lens
  left.distortion.k2 = right.distortion.k2 = 0.03;
  const video::Image a = distorted(render(left.camera), left.camera, left.distortion);
  const video::Image b = distorted(render(right.camera), right.camera, right.distortion);
  video::StereoOptions o;
  o.min_depth_mm = 2000;
  o.max_depth_mm = 8000;
  const BoxFit with = fit(video::StereoMatcher(left, right, o).match(a.view(), b.view()), 60.0);
  const BoxFit without = fit(video::StereoMatcher(left.camera, right.camera, o).match(a.view(), b.view()), 60.0);
  ASSERT_GT(with.inside, 2000u);
  EXPECT_LT(with.median_error, 20.0) << "median depth error of the box face with the distortion removed (mm)";
  EXPECT_GT(with.on_box, without.on_box) << "ignoring the lens puts fewer points on the box face";
}

TEST(Stereo, TheJointsRegionKeepsTheBoxOnly) {
  const PinholeCamera left = camera_at(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  const PinholeCamera right = camera_at(Eigen::Vector3d(300, 0, 0), Eigen::Matrix3d::Identity());
  ObservationSequence view;
  view.camera = left;
  view.source = "left.json";
  // Two "joints" at the box's corners (inset), so that the 20% margin stays on the box.
  const Eigen::Vector2d a = left.project(Eigen::Vector3d(-280, -420, kBoxZ)), b = left.project(Eigen::Vector3d(280, 420, kBoxZ));
  view.u = Eigen::MatrixXd(1, 2);
  view.v = Eigen::MatrixXd(1, 2);
  view.confidence = Eigen::MatrixXd::Ones(1, 2);
  view.u << a.x(), b.x();
  view.v << a.y(), b.y();
  const SilhouetteMask region = video::joint_box_region(view, 0, 0.2);
  ASSERT_GT(region.area(), 0);
  video::StereoOptions o;
  o.min_depth_mm = 2000;
  video::StereoMatcher m(left, right, o);
  const video::Image l = render(left), r = render(right);
  const StereoCloud cloud = m.match(l.view(), r.view(), &region);
  ASSERT_GT(cloud.points.size(), 1000u);
  EXPECT_GT(fit(cloud, 100.0).on_box, 0.95) << "points of the region on the box face";
  // No joint seen: an empty region.
  view.confidence.setZero();
  EXPECT_EQ(video::joint_box_region(view, 0, 0.2).area(), 0);
}

TEST(Stereo, BadCamerasAndImagesAreRefused) {
  const PinholeCamera left = camera_at(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  EXPECT_THROW(video::StereoMatcher(left, left), InvalidArgument) << "no baseline";
  PinholeCamera small = camera_at(Eigen::Vector3d(300, 0, 0), Eigen::Matrix3d::Identity());
  small.width = 320;
  EXPECT_THROW(video::StereoMatcher(left, small), InvalidArgument) << "image sizes differ";
  video::StereoOptions o;
  o.num_disparities = 20;
  EXPECT_THROW(video::StereoMatcher(left, camera_at(Eigen::Vector3d(300, 0, 0), Eigen::Matrix3d::Identity()), o),
               InvalidArgument)
      << "disparities not a multiple of 16";
  video::StereoMatcher m(left, camera_at(Eigen::Vector3d(300, 0, 0), Eigen::Matrix3d::Identity()));
  video::Image wrong;
  wrong.width = 100;
  wrong.height = 100;
  wrong.bgr.assign(100 * 100 * 3, 0);
  try {
    m.match(wrong.view(), wrong.view());
    ADD_FAILURE() << "wrong image size accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("640x480"), std::string::npos) << e.what();
  }
  EXPECT_THROW(video::stereo_clouds_from_videos("/nonexistent/l.mp4", "/nonexistent/r.mp4", left,
                                                camera_at(Eigen::Vector3d(300, 0, 0), Eigen::Matrix3d::Identity()), {}),
               IoError);
}

}  // namespace
}  // namespace priortrack
