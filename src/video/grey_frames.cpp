#include "priortrack/video/grey_frames.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "priortrack/core/error.h"
#include "priortrack/video/video_source.h"

namespace priortrack::video {

GreyFrames read_grey_frames(const std::filesystem::path& path, int max_frames, double folder_fps) {
  VideoSource source(path, folder_fps);
  GreyFrames out;
  out.source = path.string();
  Image frame;
  while ((max_frames < 0 || out.num_frames() < max_frames) && source.read(&frame)) {
    const cv::Mat bgr(frame.height, frame.width, CV_8UC3, frame.bgr.data());
    GreyImage g;
    g.width = frame.width;
    g.height = frame.height;
    g.pixels.resize(static_cast<size_t>(g.width) * static_cast<size_t>(g.height));
    cv::Mat grey(g.height, g.width, CV_8UC1, g.pixels.data());
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    out.frames.push_back(std::move(g));
  }
  if (out.frames.empty()) throw InvalidArgument("flow: the video '" + path.string() + "' holds no frame");
  return out;
}

}  // namespace priortrack::video
