#include "priortrack/video/point_tracker.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "priortrack/body/joint_sets.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"

namespace priortrack::video {

PointClicks read_point_clicks(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string text = read_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw json_parse_error(text, source, e, "clicks JSON");
  }
  if (!j.is_object() || !j.contains("points") || !j["points"].is_object())
    throw ParseError(source, 1, "an object with \"points\": {name: [u, v], ...}", priortrack::quoted(j.dump().substr(0, 40)));
  PointClicks c;
  if (j.contains("joint_set")) {
    if (!j["joint_set"].is_string()) throw ParseError(source, 1, "a string for joint_set", j["joint_set"].dump());
    c.joint_set = j["joint_set"].get<std::string>();
  }
  const JointSet& set = joint_set_by_name(c.joint_set);
  c.joint_set = set.name;
  if (j.contains("frame")) {
    if (!j["frame"].is_number_integer() || j["frame"].get<int>() < 0) throw ParseError(source, 1, "a frame index >= 0", j["frame"].dump());
    c.frame = j["frame"].get<int>();
  }
  for (const auto& [name, uv] : j["points"].items()) {
    const int k = set.find(name);
    if (k < 0) throw ParseError(source, 1, "a point name of joint set " + set.name, priortrack::quoted(name));
    if (!uv.is_array() || uv.size() != 2 || !uv[0].is_number() || !uv[1].is_number())
      throw ParseError(source, 1, "[u, v] pixels for point " + name, uv.dump());
    c.names.push_back(set.keypoint_names[static_cast<size_t>(k)]);
    c.u.push_back(uv[0].get<double>());
    c.v.push_back(uv[1].get<double>());
  }
  if (c.names.empty()) throw ParseError(source, 1, "at least one clicked point", "none");
  return c;
}

struct PointTracker::Impl {
  PointTrackerOptions o;
  cv::Mat previous_gray;
  std::vector<cv::Point2f> position;   // last known (valid when alive)
  std::vector<bool> alive;
  std::vector<cv::Mat> templates;      // from the click frame
  std::vector<cv::Ptr<cv::Tracker>> csrt;  // Csrt: one per point (null when lost)
  bool started = false;
};

bool PointTrackerOptions::IsValid(std::string* error) const {
  if (window_px < 3) return invalid_option(error, "window_px must be >= 3, found " + std::to_string(window_px));
  if (pyramid_levels < 0) return invalid_option(error, "pyramid_levels must be >= 0, found " + std::to_string(pyramid_levels));
  if (!(max_forward_backward_px > 0) || !std::isfinite(max_forward_backward_px))
    return invalid_option(error, "max_forward_backward_px must be > 0, found " + number_text(max_forward_backward_px));
  if (!(redetect_correlation >= -1 && redetect_correlation <= 1))
    return invalid_option(error, "redetect_correlation must be in [-1, 1], found " + number_text(redetect_correlation));
  if (!(min_template_correlation >= -1 && min_template_correlation <= 1))
    return invalid_option(error, "min_template_correlation must be in [-1, 1], found " + number_text(min_template_correlation));
  if (template_px < 3) return invalid_option(error, "template_px must be >= 3, found " + std::to_string(template_px));
  if (csrt_box_px < 8) return invalid_option(error, "csrt_box_px must be >= 8, found " + std::to_string(csrt_box_px));
  if (search_px < template_px)
    return invalid_option(error, "search_px must be >= template_px (" + std::to_string(template_px) + "), found " +
                                     std::to_string(search_px));
  return true;
}

PointTracker::PointTracker(PointClicks clicks, PointTrackerOptions options) : clicks_(std::move(clicks)), impl_(std::make_unique<Impl>()) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("point tracker: " + why);
  impl_->o = options;
}
PointTracker::~PointTracker() = default;

namespace {
cv::Mat gray_of(const ImageView& f) {
  const cv::Mat bgr(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.bgr), f.stride);
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}
cv::Rect clamp_rect(cv::Rect r, const cv::Mat& m) { return r & cv::Rect(0, 0, m.cols, m.rows); }

/// The patch at `at` still resembles the click-frame template (normalised cross-correlation):
/// LK locks onto the background when the point is occluded, consistently forward and back.
bool looks_like_template(const cv::Mat& gray, cv::Point2f at, const cv::Mat& templ, const PointTrackerOptions& o) {
  if (templ.empty()) return true;
  const cv::Rect r(cvRound(at.x) - templ.cols / 2, cvRound(at.y) - templ.rows / 2, templ.cols, templ.rows);
  if (clamp_rect(r, gray) != r) return false;
  cv::Mat score;
  cv::matchTemplate(gray(r), templ, score, cv::TM_CCOEFF_NORMED);
  return score.at<float>(0, 0) >= o.min_template_correlation;
}
cv::Mat bgr_of(const ImageView& f) { return cv::Mat(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.bgr), f.stride); }

/// A CSRT tracker on the box of side o.csrt_box_px centred on `at` (null when the box leaves the image).
cv::Ptr<cv::Tracker> start_csrt(const cv::Mat& bgr, cv::Point2f at, const PointTrackerOptions& o) {
  const int s = o.csrt_box_px;
  const cv::Rect box(cvRound(at.x) - s / 2, cvRound(at.y) - s / 2, s, s);
  if (clamp_rect(box, bgr) != box) return nullptr;
  cv::Ptr<cv::TrackerCSRT> t = cv::TrackerCSRT::create();
  t->init(bgr, box);
  return t;
}

/// CSRT per live point (method Csrt); a failure or a patch unlike its template loses it. Two
/// points that land within template_px of each other (CSRT's window holds a similar-looking
/// neighbour: two hands, two knees) do not both stay: the one that moved more is lost.
void track_csrt(PointTracker::Impl& m, const ImageView& frame, const cv::Mat& gray) {
  const size_t n = m.position.size();
  const cv::Mat bgr = bgr_of(frame);
  std::vector<cv::Point2f> next = m.position;
  for (size_t i = 0; i < n; ++i) {
    if (!m.alive[i]) continue;
    cv::Rect box;
    const bool ok = m.csrt[i] && m.csrt[i]->update(bgr, box);
    const cv::Point2f at(box.x + box.width * 0.5f, box.y + box.height * 0.5f);
    const bool inside = at.x >= 0 && at.y >= 0 && at.x < gray.cols && at.y < gray.rows;
    if (ok && inside && looks_like_template(gray, at, m.templates[i], m.o)) {
      next[i] = at;
    } else {
      m.alive[i] = false;
      m.csrt[i] = nullptr;
    }
  }
  for (size_t i = 0; i < n; ++i)
    for (size_t k = i + 1; k < n; ++k) {
      if (!m.alive[i] || !m.alive[k] || cv::norm(next[i] - next[k]) >= m.o.template_px) continue;
      const size_t lost = cv::norm(next[i] - m.position[i]) > cv::norm(next[k] - m.position[k]) ? i : k;
      m.alive[lost] = false;
      m.csrt[lost] = nullptr;
    }
  for (size_t i = 0; i < n; ++i)
    if (m.alive[i]) m.position[i] = next[i];
}

/// Pyramidal Lucas-Kanade of the live points with the forward-backward check.
void track_lucas_kanade(PointTracker::Impl& m, const cv::Mat& gray) {
  const size_t n = m.position.size();
  std::vector<cv::Point2f> from, to, back;
  std::vector<size_t> which;
  for (size_t i = 0; i < n; ++i)
    if (m.alive[i]) {
      from.push_back(m.position[i]);
      which.push_back(i);
    }
  if (!from.empty()) {
    std::vector<unsigned char> st1, st2;
    std::vector<float> e1, e2;
    const cv::Size win(m.o.window_px, m.o.window_px);
    const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
    cv::calcOpticalFlowPyrLK(m.previous_gray, gray, from, to, st1, e1, win, m.o.pyramid_levels, term);
    cv::calcOpticalFlowPyrLK(gray, m.previous_gray, to, back, st2, e2, win, m.o.pyramid_levels, term);
    for (size_t k = 0; k < from.size(); ++k) {
      const size_t i = which[k];
      const double fb = cv::norm(back[k] - from[k]);
      const bool inside = to[k].x >= 0 && to[k].y >= 0 && to[k].x < gray.cols && to[k].y < gray.rows;
      if (st1[k] && st2[k] && inside && fb <= m.o.max_forward_backward_px && looks_like_template(gray, to[k], m.templates[i], m.o))
        m.position[i] = to[k];
      else
        m.alive[i] = false;
    }
  }
}

}  // namespace

PersonKeypoints PointTracker::track(const ImageView& frame) {
  Impl& m = *impl_;
  const size_t n = clicks_.names.size();
  const cv::Mat gray = gray_of(frame);
  PersonKeypoints out;
  out.u.setZero(static_cast<Eigen::Index>(n));
  out.v.setZero(static_cast<Eigen::Index>(n));
  out.confidence.setZero(static_cast<Eigen::Index>(n));
  if (!m.started) {
    m.started = true;
    m.alive.assign(n, true);
    const int h = m.o.template_px / 2;
    for (size_t i = 0; i < n; ++i) {
      m.position.emplace_back(static_cast<float>(clicks_.u[i]), static_cast<float>(clicks_.v[i]));
      const cv::Rect r = clamp_rect(cv::Rect(cvRound(clicks_.u[i]) - h, cvRound(clicks_.v[i]) - h, 2 * h + 1, 2 * h + 1), gray);
      m.templates.push_back(r.width == 2 * h + 1 && r.height == 2 * h + 1 ? gray(r).clone() : cv::Mat());
      if (m.o.method == PointTrackerOptions::Method::Csrt) m.csrt.push_back(start_csrt(bgr_of(frame), m.position.back(), m.o));
    }
  } else {
    if (m.o.method == PointTrackerOptions::Method::Csrt)
      track_csrt(m, frame, gray);
    else
      track_lucas_kanade(m, gray);
    // Re-detection of lost points by their click-frame template near the last position.
    for (size_t i = 0; i < n; ++i) {
      if (m.alive[i] || m.templates[i].empty()) continue;
      const int s = m.o.search_px / 2;
      const cv::Rect area = clamp_rect(cv::Rect(cvRound(m.position[i].x) - s, cvRound(m.position[i].y) - s, 2 * s, 2 * s), gray);
      if (area.width <= m.templates[i].cols || area.height <= m.templates[i].rows) continue;
      cv::Mat score;
      cv::matchTemplate(gray(area), m.templates[i], score, cv::TM_CCOEFF_NORMED);
      // Not where another tracked point is: similar-looking points (two hands, two knees)
      // must not swap.
      for (size_t k = 0; k < n; ++k) {
        if (k == i || !m.alive[k]) continue;
        const cv::Point c(cvRound(m.position[k].x) - area.x - m.templates[i].cols / 2, cvRound(m.position[k].y) - area.y - m.templates[i].rows / 2);
        cv::rectangle(score, cv::Rect(c.x - m.o.template_px, c.y - m.o.template_px, 2 * m.o.template_px + 1, 2 * m.o.template_px + 1),
                      cv::Scalar(-1), cv::FILLED);
      }
      double best = 0;
      cv::Point at;
      cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
      if (best >= m.o.redetect_correlation) {
        m.position[i] = cv::Point2f(static_cast<float>(area.x + at.x + m.templates[i].cols / 2),
                                    static_cast<float>(area.y + at.y + m.templates[i].rows / 2));
        m.alive[i] = true;
        if (m.o.method == PointTrackerOptions::Method::Csrt) {
          m.csrt[i] = start_csrt(bgr_of(frame), m.position[i], m.o);
          m.alive[i] = m.csrt[i] != nullptr;
        }
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (!m.alive[i]) continue;
    out.u[static_cast<Eigen::Index>(i)] = m.position[i].x;
    out.v[static_cast<Eigen::Index>(i)] = m.position[i].y;
    out.confidence[static_cast<Eigen::Index>(i)] = 1.0;
  }
  out.score = out.confidence.sum();
  m.previous_gray = gray;
  return out;
}

}  // namespace priortrack::video
