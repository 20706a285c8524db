// priortrack/track/frames.h — the grey video frames of one view: the image evidence of the
// correspondence (optical-flow) term O^corr of the tracker (thesis ch. 4.3.3, track/tracker.h).
//
// A frame is width x height bytes, row-major (pixel (u, v) at column u, row v, top-left origin
// as body/camera.h: its centre is at (u + 0.5, v + 0.5) in the camera's pixel coordinates),
// 0 = black, 255 = white.
//
// The track area reads no video (it must not depend on the video area): the frames come from
// video/grey_frames.h (a video file or an image folder through video::VideoSource), or are
// filled in memory.
//
// Checks (check_grey_frames): the frame size is the view's camera size and there are at least as
// many frames as observation frames (frame f of the video is observation frame f; frames past
// the observations are not used); errors name the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "priortrack/track/observations.h"

namespace priortrack {

struct GreyImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< height * width, row-major
  std::uint8_t at(int u, int v) const {
    return pixels[static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u)];
  }
};

/// The frames of one view, frame f = observation frame f.
struct GreyFrames {
  std::vector<GreyImage> frames;
  std::string source;  ///< the video or folder it was read from (empty: in memory)
  int num_frames() const noexcept { return static_cast<int>(frames.size()); }
};

/// Checks `frames` against the view it belongs to: at least one frame per observation frame,
/// every frame of the camera's image size. Throws InvalidArgument naming the video (or "(in
/// memory)") and the view's file, with the expected and found size or count.
void check_grey_frames(const GreyFrames& frames, const ObservationSequence& view);

}  // namespace priortrack
