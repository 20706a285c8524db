#include "priortrack/track/frames.h"

#include "priortrack/core/error.h"

namespace priortrack {

void check_grey_frames(const GreyFrames& frames, const ObservationSequence& view) {
  const std::string vname = view.source.empty() ? std::string("(in memory)") : "'" + view.source + "'";
  const std::string fname = frames.source.empty() ? std::string("(in memory)") : "'" + frames.source + "'";
  if (frames.num_frames() < view.num_frames())
    throw InvalidArgument("flow: the video " + fname + " has " + std::to_string(frames.num_frames()) +
                          " frames, the observations " + vname + " " + std::to_string(view.num_frames()) +
                          " (at least one video frame per observation frame expected)");
  for (int f = 0; f < frames.num_frames(); ++f) {
    const GreyImage& g = frames.frames[static_cast<size_t>(f)];
    if (g.width != view.camera.width || g.height != view.camera.height)
      throw InvalidArgument("flow: the video " + fname + " is " + std::to_string(g.width) + "x" + std::to_string(g.height) +
                            " (frame " + std::to_string(f) + "), the camera of " + vname + " " +
                            std::to_string(view.camera.width) + "x" + std::to_string(view.camera.height));
    if (g.pixels.size() != static_cast<size_t>(g.width) * static_cast<size_t>(g.height))
      throw InvalidArgument("flow: frame " + std::to_string(f) + " of " + fname + " has the wrong pixel count");
  }
}

}  // namespace priortrack
