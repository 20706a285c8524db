#include "priortrack/video/appearance.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "priortrack/core/error.h"

namespace priortrack::video {

struct PersonAppearance::Impl {
  cv::Mat model;  // CV_32F, normalised to sum 1; empty before the first update
  int refused = 0;  // candidates refused in a row
};

bool AppearanceOptions::IsValid(std::string* error) const {
  if (!(max_distance > 0 && max_distance <= 1))
    return invalid_option(error, "max_distance must be in (0, 1], found " + number_text(max_distance));
  if (relearn_after < 1) return invalid_option(error, "relearn_after must be >= 1, found " + std::to_string(relearn_after));
  if (!(adapt > 0 && adapt <= 1)) return invalid_option(error, "adapt must be in (0, 1], found " + number_text(adapt));
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return invalid_option(error, "min_confidence must be in [0, 1], found " + number_text(min_confidence));
  return true;
}

PersonAppearance::PersonAppearance(AppearanceOptions options) : o_(options), impl_(std::make_unique<Impl>()) {
  if (std::string why; !o_.IsValid(&why)) throw InvalidArgument("person appearance: " + why);
}
PersonAppearance::~PersonAppearance() = default;
PersonAppearance::PersonAppearance(PersonAppearance&&) noexcept = default;
PersonAppearance& PersonAppearance::operator=(PersonAppearance&&) noexcept = default;

namespace {

/// The torso histogram (hue x saturation), or empty when the torso is not seen.
cv::Mat torso_histogram(const ImageView& frame, const PersonKeypoints& p, double min_confidence) {
  constexpr int kTorso[4] = {5, 6, 12, 11};  // COCO-17: left/right shoulder, right/left hip
  if (p.size() < 17) return {};
  std::vector<cv::Point2d> corners;
  cv::Point2d centre(0, 0);
  for (int k : kTorso) {
    if (!(p.confidence[k] >= min_confidence) || !std::isfinite(p.u[k]) || !std::isfinite(p.v[k])) return {};
    corners.emplace_back(p.u[k], p.v[k]);
    centre += corners.back() * 0.25;
  }
  // Seen from the side the four points nearly line up: then a box of at least 0.4 x the torso's
  // height wide, centred on it.
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  for (const cv::Point2d& c : corners) u0 = std::min(u0, c.x), u1 = std::max(u1, c.x), v0 = std::min(v0, c.y), v1 = std::max(v1, c.y);
  if (u1 - u0 < 0.4 * (v1 - v0)) {
    const double half = 0.2 * (v1 - v0);
    corners = {{centre.x - half, v0}, {centre.x + half, v0}, {centre.x + half, v1}, {centre.x - half, v1}};
  }
  std::vector<cv::Point> polygon;
  for (const cv::Point2d& c : corners) polygon.emplace_back(cvRound(centre.x + 0.75 * (c.x - centre.x)), cvRound(centre.y + 0.75 * (c.y - centre.y)));
  const cv::Rect box = cv::boundingRect(polygon) & cv::Rect(0, 0, frame.width, frame.height);
  if (box.area() < 16) return {};
  const cv::Mat bgr(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.bgr), frame.stride);
  cv::Mat mask = cv::Mat::zeros(box.size(), CV_8UC1);
  for (cv::Point& q : polygon) q -= box.tl();
  cv::fillConvexPoly(mask, polygon, cv::Scalar(255));
  cv::Mat hsv;
  cv::cvtColor(bgr(box), hsv, cv::COLOR_BGR2HSV);
  cv::Mat bright;
  cv::inRange(hsv, cv::Scalar(0, 0, 40), cv::Scalar(180, 256, 256), bright);
  mask &= bright;
  if (cv::countNonZero(mask) < 16) return {};
  const int channels[] = {0, 1};
  const int bins[] = {12, 6};
  const float hue[] = {0, 180}, sat[] = {0, 256};
  const float* ranges[] = {hue, sat};
  cv::Mat hist;
  cv::calcHist(&hsv, 1, channels, mask, hist, 2, bins, ranges);
  hist /= cv::sum(hist)[0];
  return hist;
}

}  // namespace

std::optional<double> PersonAppearance::distance(const ImageView& frame, const PersonKeypoints& person) const {
  if (impl_->model.empty()) return std::nullopt;
  const cv::Mat h = torso_histogram(frame, person, o_.min_confidence);
  if (h.empty()) return std::nullopt;
  return cv::compareHist(impl_->model, h, cv::HISTCMP_BHATTACHARYYA);
}

bool PersonAppearance::update(const ImageView& frame, const PersonKeypoints& person) {
  const cv::Mat h = torso_histogram(frame, person, o_.min_confidence);
  if (h.empty()) return false;
  if (impl_->model.empty())
    impl_->model = h.clone();
  else
    impl_->model = (1.0 - o_.adapt) * impl_->model + o_.adapt * h;
  return true;
}

bool PersonAppearance::refuses(const ImageView& frame, const PersonKeypoints& person) {
  if (!o_.enabled) return false;
  const std::optional<double> d = distance(frame, person);
  if (!d || *d <= o_.max_distance) {
    impl_->refused = 0;
    return false;
  }
  // Refused for relearn_after frames in a row: the look itself changed (light, a coat taken
  // off); the model starts again from this candidate.
  if (++impl_->refused > o_.relearn_after) {
    impl_->refused = 0;
    impl_->model.release();
    return false;
  }
  return true;
}

}  // namespace priortrack::video
