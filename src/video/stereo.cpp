#include "priortrack/video/stereo.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "priortrack/core/error.h"

namespace priortrack::video {

bool StereoOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (num_disparities < 0 || num_disparities % 16 != 0) return fail("num_disparities must be 0 or a positive multiple of 16");
  if (block_size < 1 || block_size > 15 || block_size % 2 == 0) return fail("block_size must be odd, 1 to 15");
  if (uniqueness_ratio < 0 || uniqueness_ratio > 100) return fail("uniqueness_ratio must be in [0, 100]");
  if (speckle_window < 0 || speckle_range < 0) return fail("speckle_window and speckle_range must be >= 0");
  if (!(min_depth_mm > 0) || !(max_depth_mm > min_depth_mm) || !std::isfinite(max_depth_mm))
    return fail("depths must satisfy 0 < min_depth_mm < max_depth_mm < infinity");
  if (stride < 1) return fail("stride must be >= 1");
  if (!(roi_margin >= 0) || !std::isfinite(roi_margin)) return fail("roi_margin must be >= 0");
  return true;
}

namespace {
cv::Mat to_cv(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}
Eigen::Matrix3d to_eigen(const cv::Mat& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}
}  // namespace

struct StereoMatcher::Impl {
  PinholeCamera left, right;
  StereoOptions opt;
  cv::Mat map1x, map1y, map2x, map2y, Q;
  Eigen::Matrix3d left_R_rect;  ///< R1^T: rectified-left -> left camera
  double baseline = 0, focal = 0;
  int disparities = 16;
  cv::Ptr<cv::StereoSGBM> sgbm;
};

StereoMatcher::StereoMatcher(const PinholeCamera& left, const PinholeCamera& right, const StereoOptions& options)
    : StereoMatcher(CalibratedCamera{"left", left, {}}, CalibratedCamera{"right", right, {}}, options) {}

StereoMatcher::StereoMatcher(const CalibratedCamera& left_calibrated, const CalibratedCamera& right_calibrated,
                             const StereoOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const PinholeCamera& left = left_calibrated.camera;
  const PinholeCamera& right = right_calibrated.camera;
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("stereo: " + why);
  if (!left.IsValid(&why)) throw InvalidArgument("stereo: left camera: " + why);
  if (!right.IsValid(&why)) throw InvalidArgument("stereo: right camera: " + why);
  if (left.width != right.width || left.height != right.height)
    throw InvalidArgument("stereo: the cameras' image sizes differ (" + std::to_string(left.width) + "x" +
                          std::to_string(left.height) + " and " + std::to_string(right.width) + "x" +
                          std::to_string(right.height) + ")");
  Impl& m = *impl_;
  m.left = left;
  m.right = right;
  m.opt = options;
  // x_r = R x_l + T
  const Eigen::Matrix3d R = right.camera_R_world * left.camera_R_world.transpose();
  const Eigen::Vector3d T = right.camera_t_world - R * left.camera_t_world;
  m.baseline = T.norm();
  if (!(m.baseline > 1e-3)) throw InvalidArgument("stereo: the two cameras have the same optical centre (no baseline)");
  const cv::Size size(left.width, left.height);
  cv::Mat R1, R2, P1, P2;
  const cv::Mat Tm = (cv::Mat_<double>(3, 1) << T.x(), T.y(), T.z());
  auto coefficients = [](const LensDistortion& d) -> cv::Mat {
    cv::Mat c(1, 5, CV_64F);
    c.at<double>(0) = d.k1, c.at<double>(1) = d.k2, c.at<double>(2) = d.p1, c.at<double>(3) = d.p2, c.at<double>(4) = d.k3;
    return c;
  };
  const cv::Mat dl = coefficients(left_calibrated.distortion), dr = coefficients(right_calibrated.distortion);
  cv::stereoRectify(to_cv(left.intrinsics()), dl, to_cv(right.intrinsics()), dr, size, to_cv(R), Tm, R1, R2, P1, P2, m.Q,
                    cv::CALIB_ZERO_DISPARITY, 0.0, size);
  cv::initUndistortRectifyMap(to_cv(left.intrinsics()), dl, R1, P1, size, CV_32FC1, m.map1x, m.map1y);
  cv::initUndistortRectifyMap(to_cv(right.intrinsics()), dr, R2, P2, size, CV_32FC1, m.map2x, m.map2y);
  m.left_R_rect = to_eigen(R1).transpose();
  m.focal = P1.at<double>(0, 0);
  int nd = options.num_disparities;
  if (nd == 0) {
    nd = static_cast<int>(std::ceil(m.focal * m.baseline / options.min_depth_mm / 16.0)) * 16;
    nd = std::clamp(nd, 16, 256);
  }
  m.disparities = nd;
  const int b = options.block_size;
  m.sgbm = cv::StereoSGBM::create(0, nd, b, 8 * b * b, 32 * b * b, 1, 0, options.uniqueness_ratio,
                                  options.speckle_window, options.speckle_range, cv::StereoSGBM::MODE_SGBM_3WAY);
}

StereoMatcher::~StereoMatcher() = default;
double StereoMatcher::baseline_mm() const noexcept { return impl_->baseline; }
int StereoMatcher::num_disparities() const noexcept { return impl_->disparities; }

StereoCloud StereoMatcher::match(const ImageView& left, const ImageView& right, const SilhouetteMask* region) const {
  const Impl& m = *impl_;
  auto check = [&](const ImageView& v, const char* which) {
    if (v.width != m.left.width || v.height != m.left.height || !v.bgr)
      throw InvalidArgument(std::string("stereo: the ") + which + " image is " + std::to_string(v.width) + "x" +
                            std::to_string(v.height) + ", expected the camera's " + std::to_string(m.left.width) +
                            "x" + std::to_string(m.left.height));
  };
  check(left, "left");
  check(right, "right");
  if (region && (region->width != m.left.width || region->height != m.left.height))
    throw InvalidArgument("stereo: the region mask '" + region->source + "' is not of the camera's size");
  auto grey = [](const ImageView& v) {
    const cv::Mat bgr(v.height, v.width, CV_8UC3, const_cast<std::uint8_t*>(v.bgr), v.stride);
    cv::Mat g;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    return g;
  };
  cv::Mat l, r, disparity, xyz;
  cv::remap(grey(left), l, m.map1x, m.map1y, cv::INTER_LINEAR);
  cv::remap(grey(right), r, m.map2x, m.map2y, cv::INTER_LINEAR);
  // SGBM leaves the first numDisparities columns of the left image without a match: pad both
  // images on the left by that much (black) and crop the result, so a person near the left
  // edge keeps their points.
  const int pad = m.disparities;
  cv::Mat lp, rp;
  cv::copyMakeBorder(l, lp, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::copyMakeBorder(r, rp, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
  m.sgbm->compute(lp, rp, disparity);  // CV_16S, 16 x disparity
  cv::Mat disparity_f;
  disparity(cv::Rect(pad, 0, l.cols, l.rows)).convertTo(disparity_f, CV_32F, 1.0 / 16.0);
  cv::reprojectImageTo3D(disparity_f, xyz, m.Q, false, CV_32F);
  StereoCloud cloud;
  const Eigen::Matrix3d world_R_left = m.left.camera_R_world.transpose();
  const int s = m.opt.stride;
  for (int v = 0; v < xyz.rows; v += s)
    for (int u = 0; u < xyz.cols; u += s) {
      if (!(disparity_f.at<float>(v, u) > 0.0f)) continue;
      const cv::Vec3f p = xyz.at<cv::Vec3f>(v, u);
      const Eigen::Vector3d x_cam = m.left_R_rect * Eigen::Vector3d(p[0], p[1], p[2]);
      if (!x_cam.allFinite() || x_cam.z() < m.opt.min_depth_mm || x_cam.z() > m.opt.max_depth_mm) continue;
      if (region) {
        const Eigen::Vector2d px = m.left.project_camera(x_cam);
        const int iu = static_cast<int>(std::floor(px.x())), iv = static_cast<int>(std::floor(px.y()));
        if (iu < 0 || iv < 0 || iu >= region->width || iv >= region->height || !region->foreground(iu, iv)) continue;
      }
      cloud.points.push_back(world_R_left * (x_cam - m.left.camera_t_world));
    }
  return cloud;
}

SilhouetteMask joint_box_region(const ObservationSequence& view, int frame, double margin) {
  SilhouetteMask mask;
  mask.width = view.camera.width;
  mask.height = view.camera.height;
  mask.pixels.assign(static_cast<size_t>(mask.width) * static_cast<size_t>(mask.height), 0);
  mask.source = view.source + " (joints' box, frame " + std::to_string(frame) + ")";
  double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  for (Eigen::Index k = 0; k < view.u.cols(); ++k) {
    if (!(view.confidence(frame, k) > 0)) continue;
    u0 = std::min(u0, view.u(frame, k)), u1 = std::max(u1, view.u(frame, k));
    v0 = std::min(v0, view.v(frame, k)), v1 = std::max(v1, view.v(frame, k));
  }
  if (u1 < u0) return mask;
  const double gu = margin * (u1 - u0), gv = margin * (v1 - v0);
  const int a0 = std::max(0, static_cast<int>(std::floor(u0 - gu))), a1 = std::min(mask.width - 1, static_cast<int>(std::ceil(u1 + gu)));
  const int b0 = std::max(0, static_cast<int>(std::floor(v0 - gv))), b1 = std::min(mask.height - 1, static_cast<int>(std::ceil(v1 + gv)));
  for (int v = b0; v <= b1; ++v)
    for (int u = a0; u <= a1; ++u) mask.pixels[static_cast<size_t>(v) * static_cast<size_t>(mask.width) + static_cast<size_t>(u)] = 255;
  return mask;
}

StereoSequence stereo_clouds_from_videos(const std::filesystem::path& left_video,
                                         const std::filesystem::path& right_video, const PinholeCamera& left,
                                         const PinholeCamera& right, const StereoOptions& options,
                                         const ObservationSequence* region_view, int frames,
                                         const std::function<void(int, int)>& progress, int first_frame) {
  return stereo_clouds_from_videos(left_video, right_video, CalibratedCamera{"left", left, {}},
                                   CalibratedCamera{"right", right, {}}, options, region_view, frames, progress, first_frame);
}

StereoSequence stereo_clouds_from_videos(const std::filesystem::path& left_video,
                                         const std::filesystem::path& right_video, const CalibratedCamera& left_calibrated,
                                         const CalibratedCamera& right_calibrated, const StereoOptions& options,
                                         const ObservationSequence* region_view, int frames,
                                         const std::function<void(int, int)>& progress, int first_frame) {
  const PinholeCamera& left = left_calibrated.camera;
  const PinholeCamera& right = right_calibrated.camera;
  StereoMatcher matcher(left_calibrated, right_calibrated, options);
  VideoSource a(left_video), b(right_video);
  auto check = [](const VideoSource& v, const PinholeCamera& c) {
    if (v.width() != c.width || v.height() != c.height)
      throw InvalidArgument("stereo: the video '" + v.path().string() + "' is " + std::to_string(v.width()) + "x" +
                            std::to_string(v.height()) + ", but its camera is " + std::to_string(c.width) + "x" +
                            std::to_string(c.height));
  };
  check(a, left);
  check(b, right);
  if (first_frame < 0) throw InvalidArgument("stereo: the first frame must be >= 0, found " + std::to_string(first_frame));
  if (first_frame > 0) {
    a.seek(first_frame);
    b.seek(first_frame);
  }
  int total = frames;
  if (total <= 0 && a.frame_count() > 0 && b.frame_count() > 0)
    total = std::min(a.frame_count(), b.frame_count()) - first_frame;
  if (region_view && total > 0) total = std::min(total, region_view->num_frames());
  StereoSequence seq;
  seq.source = left_video.string() + " + " + right_video.string();
  Image fa, fb;
  for (int f = 0; total <= 0 || f < total; ++f) {
    if (!a.read(&fa) || !b.read(&fb)) break;
    if (region_view && f >= region_view->num_frames()) break;
    if (region_view) {
      const SilhouetteMask roi = joint_box_region(*region_view, f, options.roi_margin);
      seq.frames.push_back(roi.area() > 0 ? matcher.match(fa.view(), fb.view(), &roi) : StereoCloud{});
    } else {
      seq.frames.push_back(matcher.match(fa.view(), fb.view()));
    }
    if (progress) progress(f + 1, total);
  }
  if (frames > 0 && seq.num_frames() < frames)
    throw InvalidArgument("stereo: the videos '" + left_video.string() + "' and '" + right_video.string() + "' end after " +
                          std::to_string(seq.num_frames()) + " frames, " + std::to_string(frames) + " were asked for");
  return seq;
}

}  // namespace priortrack::video
