#include "priortrack/track/flow_matching.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "priortrack/core/error.h"

namespace priortrack::detail {

namespace {

cv::Mat wrap(const GreyImage& image) {
  // OpenCV reads only; the const_cast does not write.
  return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
}

}  // namespace

int flow_window_px(const PosedVolume& posed, const PinholeCamera& camera, const FlowMatchOptions& o) {
  if (o.lk_window_px > 0) return o.lk_window_px;
  std::vector<double> widths, depths;
  for (const PosedMetaball& m : posed.metaballs) {
    const double z = camera.to_camera(m.center).z();
    if (!(z > 0)) continue;
    widths.push_back(m.radii.minCoeff());
    depths.push_back(z);
  }
  if (widths.empty()) return kMinAutoWindowPx;
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double px = 0.5 * (camera.fx + camera.fy) * median(widths) / median(depths);
  int w = static_cast<int>(std::lround(px));
  if (w % 2 == 0) w += (px >= w) ? 1 : -1;
  return std::clamp(w, kMinAutoWindowPx, kMaxAutoWindowPx);
}

FlowMatches match_flow_points(const PosedVolume& posed, const PinholeCamera& camera, const GreyImage& from,
                              const GreyImage& to, const FlowMatchOptions& o) {
  ensure(from.width == camera.width && from.height == camera.height && to.width == camera.width &&
             to.height == camera.height,
         "match_flow_points: the frames are not of the camera's size");
  ensure(from.pixels.size() == static_cast<size_t>(from.width) * static_cast<size_t>(from.height) &&
             to.pixels.size() == static_cast<size_t>(to.width) * static_cast<size_t>(to.height),
         "match_flow_points: a frame has the wrong pixel count");
  FlowMatches out;
  if (o.max_points <= 0 || posed.metaballs.empty()) return out;
  const VolumeImage image = project_volume(posed, camera);
  const int W = image.width, H = image.height;
  // Pixels inside one part: the pixel and its 4 neighbours show the same part.
  cv::Mat mask(H, W, CV_8UC1, cv::Scalar(0));
  bool any = false;
  for (int v = 1; v + 1 < H; ++v)
    for (int u = 1; u + 1 < W; ++u) {
      const auto part = image.part(v, u);
      if (part < 0) continue;
      if (image.part(v, u - 1) != part || image.part(v, u + 1) != part || image.part(v - 1, u) != part ||
          image.part(v + 1, u) != part)
        continue;
      mask.at<std::uint8_t>(v, u) = 255;
      any = true;
    }
  if (!any) return out;
  const cv::Mat a = wrap(from), b = wrap(to);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(a, corners, o.max_points, o.corner_quality, o.min_distance_px, mask, 3);
  out.sampled = static_cast<int>(corners.size());
  if (corners.empty()) return out;
  std::vector<cv::Point2f> next, back;
  std::vector<unsigned char> status, status_back;
  std::vector<float> error;
  const int window_px = flow_window_px(posed, camera, o);
  const cv::Size window(window_px, window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  const int max_level = std::max(0, o.lk_levels - 1);
  cv::calcOpticalFlowPyrLK(a, b, corners, next, status, error, window, max_level, criteria);
  cv::calcOpticalFlowPyrLK(b, a, next, back, status_back, error, window, max_level, criteria);
  const Eigen::Matrix3d world_R_camera = camera.camera_R_world.transpose();
  for (size_t i = 0; i < corners.size(); ++i) {
    if (!status[i] || !status_back[i]) continue;
    const cv::Point2f d = back[i] - corners[i];
    if (!(std::hypot(d.x, d.y) <= o.max_forward_backward_px)) continue;
    const Eigen::Vector2d m(next[i].x + 0.5, next[i].y + 0.5);
    if (!(m.allFinite() && camera.in_image(m))) continue;
    const int u = static_cast<int>(std::lround(corners[i].x)), v = static_cast<int>(std::lround(corners[i].y));
    if (u < 0 || v < 0 || u >= W || v >= H) continue;
    const int metaball = image.metaball(v, u);
    const double depth = image.depth(v, u);
    if (metaball < 0 || !(depth > 0)) continue;
    const Eigen::Vector2d px(u + 0.5, v + 0.5);
    const Eigen::Vector3d camera_p((px.x() - camera.cx) / camera.fx * depth, (px.y() - camera.cy) / camera.fy * depth, depth);
    const Eigen::Vector3d world_p = world_R_camera * (camera_p - camera.camera_t_world);
    costs::FlowPoint fp;
    fp.joint = posed.metaballs[static_cast<size_t>(metaball)].joint;
    fp.joint_p_point = posed.world_T_joint[static_cast<size_t>(fp.joint)].inverse() * world_p;
    fp.measurement = m;
    out.points.push_back(fp);
    out.from_px.push_back(px);
  }
  return out;
}

}  // namespace priortrack::detail
