#include "priortrack/video/video_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "priortrack/core/error.h"

namespace priortrack::video {

namespace fs = std::filesystem;

struct VideoSource::Impl {
  fs::path path;
  bool folder = false;
  std::vector<fs::path> images;
  cv::VideoCapture capture;
  int width = 0, height = 0, count = -1, next = 0;
  double fps = 30.0;
};

namespace {
bool is_image(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp";
}
}  // namespace

VideoSource::VideoSource(const fs::path& path, double folder_fps) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    m.folder = true;
    for (const auto& e : fs::directory_iterator(path, ec))
      if (e.is_regular_file() && is_image(e.path())) m.images.push_back(e.path());
    std::sort(m.images.begin(), m.images.end());
    if (m.images.empty()) throw IoError("'" + path.string() + "': no .png/.jpg/.bmp images in the folder");
    const cv::Mat first = cv::imread(m.images.front().string(), cv::IMREAD_COLOR);
    if (first.empty()) throw IoError("'" + m.images.front().string() + "': cannot decode the image");
    m.width = first.cols;
    m.height = first.rows;
    m.count = static_cast<int>(m.images.size());
    if (!(folder_fps > 0)) throw InvalidArgument("frame rate of an image folder must be positive");
    m.fps = folder_fps;
    return;
  }
  if (!fs::is_regular_file(path, ec)) throw IoError("'" + path.string() + "': no such video file or image folder");
  if (!m.capture.open(path.string(), cv::CAP_ANY) || !m.capture.isOpened())
    throw IoError("'" + path.string() + "': OpenCV cannot decode this video (not a video, or a codec FFmpeg lacks)");
  m.width = static_cast<int>(m.capture.get(cv::CAP_PROP_FRAME_WIDTH));
  m.height = static_cast<int>(m.capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  const double fps = m.capture.get(cv::CAP_PROP_FPS);
  m.fps = std::isfinite(fps) && fps > 0 && fps < 1000 ? fps : folder_fps;
  const double count = m.capture.get(cv::CAP_PROP_FRAME_COUNT);
  m.count = std::isfinite(count) && count > 0 ? static_cast<int>(std::lround(count)) : -1;
  if (m.width <= 0 || m.height <= 0) throw IoError("'" + path.string() + "': the video reports no frame size");
}

VideoSource::~VideoSource() = default;
int VideoSource::width() const noexcept { return impl_->width; }
int VideoSource::height() const noexcept { return impl_->height; }
double VideoSource::fps() const noexcept { return impl_->fps; }
int VideoSource::frame_count() const noexcept { return impl_->count; }
const fs::path& VideoSource::path() const noexcept { return impl_->path; }
int VideoSource::position() const noexcept { return impl_->next; }

void VideoSource::seek(int index) {
  if (index < impl_->next) throw InvalidArgument("VideoSource::seek: cannot go back to frame " + std::to_string(index));
  if (impl_->folder) {
    if (index > impl_->count)
      throw InvalidArgument("'" + impl_->path.string() + "': frame " + std::to_string(index) + " is past the last of " +
                            std::to_string(impl_->count) + " images");
    impl_->next = index;
    return;
  }
  // Decoding forward is exact for every codec (seeking by CAP_PROP_POS_FRAMES is not).
  cv::Mat skip;
  while (impl_->next < index) {
    if (!impl_->capture.grab())
      throw InvalidArgument("'" + impl_->path.string() + "': the video ends at frame " + std::to_string(impl_->next) +
                            ", before frame " + std::to_string(index));
    ++impl_->next;
  }
}

bool VideoSource::read(Image* frame) {
  cv::Mat m;
  if (impl_->folder) {
    if (impl_->next >= impl_->count) return false;
    const fs::path& p = impl_->images[static_cast<size_t>(impl_->next)];
    m = cv::imread(p.string(), cv::IMREAD_COLOR);
    if (m.empty()) throw IoError("'" + p.string() + "': cannot decode the image");
    if (m.cols != impl_->width || m.rows != impl_->height)
      throw IoError("'" + p.string() + "': " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + " image in a folder of " +
                    std::to_string(impl_->width) + "x" + std::to_string(impl_->height) + " images");
  } else {
    if (!impl_->capture.read(m) || m.empty()) return false;
    if (m.channels() != 3) throw IoError("'" + impl_->path.string() + "': frames are not 3-channel colour");
  }
  ++impl_->next;
  frame->width = m.cols;
  frame->height = m.rows;
  frame->bgr.resize(static_cast<size_t>(m.cols) * m.rows * 3);
  for (int r = 0; r < m.rows; ++r) std::copy_n(m.ptr<std::uint8_t>(r), m.cols * 3, frame->bgr.data() + static_cast<size_t>(r) * m.cols * 3);
  return true;
}

struct VideoWriter::Impl {
  cv::VideoWriter writer;
  fs::path path;
  int width = 0, height = 0;
};

VideoWriter::VideoWriter(const fs::path& path, int width, int height, double fps) : impl_(std::make_unique<Impl>()) {
  std::string e = path.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const int fourcc = e == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  impl_->path = path;
  impl_->width = width;
  impl_->height = height;
  if (!impl_->writer.open(path.string(), cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height), true) || !impl_->writer.isOpened())
    throw IoError("'" + path.string() + "': cannot open a video writer (" + std::to_string(width) + "x" + std::to_string(height) + ")");
}

VideoWriter::~VideoWriter() = default;

void VideoWriter::write(const ImageView& f) {
  if (f.width != impl_->width || f.height != impl_->height) throw InvalidArgument("VideoWriter: frame size changed");
  const cv::Mat m(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.bgr), f.stride);
  impl_->writer.write(m);
}

void VideoWriter::close() { impl_->writer.release(); }

}  // namespace priortrack::video
