// priortrack/video/grey_frames.h — a video's frames as grey images, for the tracker's
// correspondence (optical-flow) term (thesis ch. 4.3.3; track/frames.h, track/tracker.h).
//
// Any video or image folder VideoSource opens (video/video_source.h); each BGR frame becomes
// grey by OpenCV's luma weights (0.299 R + 0.587 G + 0.114 B, cv::COLOR_BGR2GRAY).
#pragma once

#include <filesystem>

#include "priortrack/track/frames.h"

namespace priortrack::video {

/// The first `max_frames` frames (all when < 0) of the video or image folder `path` (frame rate
/// of a folder: `folder_fps`). GreyFrames::source is the path. Throws IoError naming the path
/// when it cannot be opened or decoded, InvalidArgument when it holds no frame.
GreyFrames read_grey_frames(const std::filesystem::path& path, int max_frames = -1, double folder_fps = 30.0);

}  // namespace priortrack::video
