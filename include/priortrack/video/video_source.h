// priortrack/video/video_source.h — frames of a video file or of a folder of images.
//
// Any container/codec OpenCV's videoio decodes (H.264 / VP9 / MJPEG in MP4, MKV, WebM, AVI
// through FFmpeg), or a folder of .png / .jpg / .jpeg / .bmp images taken in name order.
// Frames come out in order as 8-bit BGR images (ImageView: no OpenCV type in the interface).
// Errors name the file: an unreadable video, an empty folder, a frame that fails to decode.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace priortrack::video {

/// A borrowed 8-bit BGR image, rows top to bottom.
struct ImageView {
  const std::uint8_t* bgr = nullptr;
  int width = 0;
  int height = 0;
  std::size_t stride = 0;  ///< bytes per row
};

/// An owned BGR image.
struct Image {
  std::vector<std::uint8_t> bgr;
  int width = 0;
  int height = 0;
  ImageView view() const noexcept { return {bgr.data(), width, height, static_cast<std::size_t>(width) * 3}; }
};

class VideoSource {
 public:
  /// Opens a video file or an image folder; `folder_fps` is the frame rate of a folder.
  /// Throws IoError naming the path when it cannot be opened or holds no frame.
  explicit VideoSource(const std::filesystem::path& path, double folder_fps = 30.0);
  ~VideoSource();
  VideoSource(const VideoSource&) = delete;
  VideoSource& operator=(const VideoSource&) = delete;

  int width() const noexcept;
  int height() const noexcept;
  double fps() const noexcept;
  /// Number of frames (for videos the container's count, which some files lack: then -1).
  int frame_count() const noexcept;
  const std::filesystem::path& path() const noexcept;

  /// Skips to frame `index` (decoding the frames before it when the container cannot seek
  /// exactly). Throws InvalidArgument naming the file when the video ends before.
  void seek(int index);
  /// The next frame; false at the end of the video.
  bool read(Image* frame);
  /// Index of the frame the next read() returns.
  int position() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a video (MJPEG in .avi, MPEG-4 part 2 in .mp4 and anything else) of BGR frames.
class VideoWriter {
 public:
  VideoWriter(const std::filesystem::path& path, int width, int height, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  void write(const ImageView& frame);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace priortrack::video
