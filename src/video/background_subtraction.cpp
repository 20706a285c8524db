#include "priortrack/video/background_subtraction.h"

#include <algorithm>
#include <cctype>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <string>

#include "priortrack/core/error.h"
#include "priortrack/video/video_source.h"

namespace priortrack::video {

std::optional<BackgroundMethod> parse_background_method(std::string_view name) noexcept {
  std::string s(name);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (s == "given") return BackgroundMethod::Given;
  if (s == "median") return BackgroundMethod::Median;
  if (s == "mog2") return BackgroundMethod::Mog2;
  if (s == "knn") return BackgroundMethod::Knn;
  return std::nullopt;
}

bool BackgroundSubtractionOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (method == BackgroundMethod::Given && background.empty()) return fail("the 'given' method needs a background image");
  if (median_frames < 3) return fail("median_frames must be >= 3");
  if (!(threshold > 0) || !(mog2_var_threshold > 0) || !(knn_dist2_threshold > 0)) return fail("thresholds must be positive");
  if (open_px < 0 || close_px < 0) return fail("morphology radii must be >= 0");
  return true;
}

namespace {
cv::Mat as_mat(const Image& im) { return cv::Mat(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.bgr.data())).clone(); }

cv::Mat difference_mask(const cv::Mat& frame, const cv::Mat& background, double threshold) {
  cv::Mat diff;
  cv::absdiff(frame, background, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat m = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  cv::Mat out;
  cv::threshold(m, out, threshold, 255, cv::THRESH_BINARY);
  return out;
}

void clean(cv::Mat* mask, int open_px, int close_px) {
  if (open_px > 0)
    cv::morphologyEx(*mask, *mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * open_px + 1, 2 * open_px + 1)));
  if (close_px > 0)
    cv::morphologyEx(*mask, *mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * close_px + 1, 2 * close_px + 1)));
}

SilhouetteMask to_mask(const cv::Mat& m, const std::string& source) {
  SilhouetteMask out;
  out.width = m.cols;
  out.height = m.rows;
  out.source = source;
  out.pixels.resize(static_cast<size_t>(m.cols) * static_cast<size_t>(m.rows));
  for (int v = 0; v < m.rows; ++v) {
    const std::uint8_t* row = m.ptr<std::uint8_t>(v);
    for (int u = 0; u < m.cols; ++u) out.pixels[static_cast<size_t>(v) * static_cast<size_t>(m.cols) + static_cast<size_t>(u)] = row[u] > 127;
  }
  return out;
}
}  // namespace

namespace {

// The masks of `frames` (BGR, all of one size). `given`: the Given method's background, already
// loaded (the frames' size).
SilhouetteSequence subtract(const std::vector<cv::Mat>& frames, const std::string& name, const BackgroundSubtractionOptions& o,
                            const cv::Mat& given) {
  SilhouetteSequence seq;
  seq.source = name + " (background subtraction)";
  auto add = [&](cv::Mat m, size_t f) {
    clean(&m, o.open_px, o.close_px);
    seq.frames.push_back(to_mask(m, name + " frame " + std::to_string(f)));
  };
  if (o.method == BackgroundMethod::Given || o.method == BackgroundMethod::Median) {
    cv::Mat background;
    if (o.method == BackgroundMethod::Given) {
      background = given;
      if (background.cols != frames[0].cols || background.rows != frames[0].rows)
        throw InvalidArgument("background subtraction: the background '" + o.background.string() + "' is " +
                              std::to_string(background.cols) + "x" + std::to_string(background.rows) + ", the video '" +
                              name + "' " + std::to_string(frames[0].cols) + "x" + std::to_string(frames[0].rows));
    } else {
      const size_t n = std::min(frames.size(), static_cast<size_t>(o.median_frames));
      std::vector<const cv::Mat*> pick;
      for (size_t i = 0; i < n; ++i) pick.push_back(&frames[(i * (frames.size() - 1)) / std::max<size_t>(1, n - 1)]);
      background.create(frames[0].rows, frames[0].cols, CV_8UC3);
      std::vector<std::uint8_t> values(pick.size());
      for (int v = 0; v < background.rows; ++v)
        for (int u = 0; u < background.cols; ++u)
          for (int c = 0; c < 3; ++c) {
            for (size_t i = 0; i < pick.size(); ++i) values[i] = pick[i]->at<cv::Vec3b>(v, u)[c];
            std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
            background.at<cv::Vec3b>(v, u)[c] = values[values.size() / 2];
          }
    }
    for (size_t f = 0; f < frames.size(); ++f) add(difference_mask(frames[f], background, o.threshold), f);
    return seq;
  }
  cv::Ptr<cv::BackgroundSubtractor> bs;
  if (o.method == BackgroundMethod::Mog2) {
    auto mog = cv::createBackgroundSubtractorMOG2(static_cast<int>(frames.size()), o.mog2_var_threshold, false);
    // A mode is background when it alone holds most of the history: a walker covers a pixel in
    // a minority of the frames (OpenCV's default 0.9 would make the person a background mode).
    mog->setBackgroundRatio(0.7);
    bs = mog;
  } else
    bs = cv::createBackgroundSubtractorKNN(static_cast<int>(frames.size()), o.knn_dist2_threshold, false);
  cv::Mat m;
  for (const cv::Mat& fr : frames) bs->apply(fr, m, -1);  // learn over the whole video
  for (size_t f = 0; f < frames.size(); ++f) {
    bs->apply(frames[f], m, 0.0);  // then label without learning
    cv::threshold(m, m, 127, 255, cv::THRESH_BINARY);
    add(m.clone(), f);
  }
  return seq;
}

cv::Mat view_of(const Image& im) { return cv::Mat(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.bgr.data())); }

void check_options(const BackgroundSubtractionOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw InvalidArgument("background subtraction: " + why);
}

}  // namespace

SilhouetteSequence silhouettes_from_video(const std::filesystem::path& path, const BackgroundSubtractionOptions& o) {
  check_options(o);
  VideoSource src(path, o.folder_fps);
  std::vector<cv::Mat> frames;
  Image im;
  while (src.read(&im)) frames.push_back(as_mat(im));
  if (frames.empty()) throw IoError("background subtraction: '" + path.string() + "' has no frame");
  const Image given = o.method == BackgroundMethod::Given ? read_background_image(o, frames[0].cols, frames[0].rows, path.string()) : Image{};
  return subtract(frames, path.string(), o, view_of(given));
}

Image read_background_image(const BackgroundSubtractionOptions& o, int width, int height, const std::string& video) {
  const std::string file = o.background.string();
  const cv::Mat b = cv::imread(file, cv::IMREAD_COLOR);
  if (b.empty()) throw IoError("background subtraction: cannot read the background image '" + file + "'");
  if (b.cols != width || b.rows != height)
    throw InvalidArgument("background subtraction: the background '" + file + "' is " + std::to_string(b.cols) + "x" +
                          std::to_string(b.rows) + ", the video '" + video + "' " + std::to_string(width) + "x" +
                          std::to_string(height));
  Image im;
  im.width = b.cols;
  im.height = b.rows;
  im.bgr.assign(b.data, b.data + static_cast<size_t>(b.cols) * b.rows * 3);
  return im;
}

SilhouetteSequence silhouettes_from_frames(std::span<const Image> images, const std::string& name,
                                           const BackgroundSubtractionOptions& o, const Image* background) {
  check_options(o);
  if (images.empty()) throw InvalidArgument("background subtraction: '" + name + "': no frame given");
  std::vector<cv::Mat> frames;
  for (const Image& im : images) {
    if (im.width != images[0].width || im.height != images[0].height)
      throw InvalidArgument("background subtraction: '" + name + "': frames of different sizes (" + std::to_string(images[0].width) +
                            "x" + std::to_string(images[0].height) + " and " + std::to_string(im.width) + "x" +
                            std::to_string(im.height) + ")");
    frames.push_back(view_of(im));  // read only
  }
  Image read;
  if (o.method == BackgroundMethod::Given && !background) read = read_background_image(o, images[0].width, images[0].height, name);
  return subtract(frames, name, o, background ? view_of(*background) : view_of(read));
}

}  // namespace priortrack::video
