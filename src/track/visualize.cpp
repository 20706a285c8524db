#include "priortrack/track/visualize.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack {

namespace {

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", image, bytes)) throw IoError("cannot encode PNG for '" + path.string() + "'");
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// Bones to draw: joint -> parent, skipping end sites of fingers etc. is not needed at this scale.
void draw_skeleton(cv::Mat& img, const Motion& m, int frame, const PinholeCamera& cam, double scale, const cv::Scalar& colour,
                   int thickness) {
  const Kinematics fk(m.skeleton);
  const Eigen::Matrix3Xd p = fk.positions(m.frame(frame));
  for (int j = 1; j < m.skeleton.num_joints(); ++j) {
    const int parent = m.skeleton.joint(j).parent;
    if (!cam.in_front(p.col(j), 1.0) || !cam.in_front(p.col(parent), 1.0)) continue;
    const Eigen::Vector2d a = cam.project(p.col(parent)) * scale, b = cam.project(p.col(j)) * scale;
    cv::line(img, cv::Point2d(a.x(), a.y()), cv::Point2d(b.x(), b.y()), colour, thickness, cv::LINE_AA);
  }
}

}  // namespace

bool OverlayOptions::IsValid(std::string* error) const {
  if (!(panel_scale > 0) || !std::isfinite(panel_scale))
    return invalid_option(error, "panel_scale must be > 0, found " + number_text(panel_scale));
  for (int f : frames)
    if (f < 0) return invalid_option(error, "frames must be >= 0, found " + std::to_string(f));
  return true;
}

void write_overlay_png(const std::filesystem::path& path, const ObservationSequence& obs, const Motion& result,
                       const OverlayOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("overlay " + path.string() + ": " + why);
  std::vector<int> frames = options.frames;
  const int n = std::min(obs.num_frames(), result.num_frames());
  if (n <= 0) throw InvalidArgument("overlay: no frames");
  if (frames.empty())
    for (int i = 0; i < 6; ++i) frames.push_back(static_cast<int>(std::lround(i * (n - 1) / 5.0)));
  for (int f : frames)
    if (f < 0 || f >= n) throw InvalidArgument("overlay: frame " + std::to_string(f) + " outside 0.." + std::to_string(n - 1));
  const double s = options.panel_scale;
  const int w = std::max(1, static_cast<int>(obs.camera.width * s)), h = std::max(1, static_cast<int>(obs.camera.height * s));
  cv::Mat canvas(h + 24, w * static_cast<int>(frames.size()), CV_8UC3, cv::Scalar(32, 32, 32));
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat panel = canvas(cv::Rect(static_cast<int>(i) * w, 0, w, h));
    panel.setTo(cv::Scalar(255, 255, 255));
    const int f = frames[i];
    if (options.truth && f < options.truth->num_frames()) draw_skeleton(panel, *options.truth, f, obs.camera, s, cv::Scalar(60, 170, 60), 3);
    draw_skeleton(panel, result, f, obs.camera, s, cv::Scalar(40, 40, 220), 2);
    int visible = 0;
    for (int k = 0; k < obs.num_joints(); ++k) {
      if (!obs.observed(f, k)) continue;
      ++visible;
      cv::circle(panel, cv::Point2d(obs.u(f, k) * s, obs.v(f, k) * s), 3, cv::Scalar(0, 200, 255), cv::FILLED, cv::LINE_AA);
    }
    cv::rectangle(panel, cv::Rect(0, 0, w, h), cv::Scalar(120, 120, 120), 1);
    const std::string label = "frame " + std::to_string(f) + (visible == 0 ? "  (occluded)" : "");
    cv::putText(canvas, label, cv::Point(static_cast<int>(i) * w + 6, h + 17), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  }
  write_png(path, canvas);
}

void write_series_png(const std::filesystem::path& path, const std::vector<double>& values,
                      const std::vector<std::pair<int, int>>& shaded, const std::string& title, const std::string& y_label) {
  if (values.empty()) throw InvalidArgument("plot: no values");
  const int W = 800, H = 320, left = 60, right = 20, top = 30, bottom = 40;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double vmax = 0;
  for (double v : values)
    if (std::isfinite(v)) vmax = std::max(vmax, v);
  if (vmax <= 0) vmax = 1;
  const double ymax = vmax * 1.1;
  const int n = static_cast<int>(values.size());
  auto X = [&](double i) { return left + (W - left - right) * (n > 1 ? i / (n - 1) : 0.5); };
  auto Y = [&](double v) { return top + (H - top - bottom) * (1.0 - v / ymax); };
  for (const auto& [a, b] : shaded)
    cv::rectangle(img, cv::Point2d(X(a), top), cv::Point2d(X(std::max(a, b - 1)), H - bottom), cv::Scalar(225, 225, 245), cv::FILLED);
  cv::line(img, cv::Point(left, H - bottom), cv::Point(W - right, H - bottom), cv::Scalar(0, 0, 0), 1);
  cv::line(img, cv::Point(left, top), cv::Point(left, H - bottom), cv::Scalar(0, 0, 0), 1);
  for (int t = 0; t <= 4; ++t) {
    const double v = ymax * t / 4;
    cv::line(img, cv::Point2d(left - 4, Y(v)), cv::Point2d(W - right, Y(v)), cv::Scalar(225, 225, 225), 1);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    cv::putText(img, buf, cv::Point2d(8, Y(v) + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (int i = 1; i < n; ++i) {
    if (!std::isfinite(values[static_cast<size_t>(i)]) || !std::isfinite(values[static_cast<size_t>(i - 1)])) continue;
    cv::line(img, cv::Point2d(X(i - 1), Y(values[static_cast<size_t>(i - 1)])), cv::Point2d(X(i), Y(values[static_cast<size_t>(i)])),
             cv::Scalar(200, 60, 30), 2, cv::LINE_AA);
  }
  cv::putText(img, title, cv::Point(left, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, y_label, cv::Point(left + 4, top + 14), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  cv::putText(img, "frame", cv::Point(W / 2, H - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%d", n - 1);
  cv::putText(img, "0", cv::Point2d(X(0) - 4, H - bottom + 16), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  cv::putText(img, buf, cv::Point2d(X(n - 1) - 12, H - bottom + 16), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  write_png(path, img);
}

}  // namespace priortrack
