// priortrack/track/viewer.h — the self-contained 3D viewer page (`priortrack view`, view.html).
//
// One HTML file that opens from file:// with no network and no server: three.js (npm `three`,
// viewer/package-lock.json) is vendored into the library at build time (cmake/
// priortrack_viewer.cmake) and inlined into the page as blob-URL ES modules (three.module.js
// imports three.core.js). The page shows
//   * every motion's skeleton (world joint positions, mm, shown in metres; the world up axis of
//     the first motion, motion/normalize.h detect_up_axis, is the page's up) in its own colour
//     on a ground grid, overlaid or side by side, with an orbiting camera;
//   * a timeline (play/pause, step, speed) in seconds: each motion plays at its own rate;
//   * with observations: the 2D points (confidence > 0) in the camera's view, with the
//     skeletons projected by the observation camera (body/camera.h) and the video frame of
//     the same time as background when a video is given (its path is stored relative to the
//     page, not embedded);
//   * with a prior's training latent positions: the latent trajectory (first two dimensions)
//     in an inset, and the tracked latent path with its current point when given;
//   * with a truth motion: each other motion's per-frame 3D error (track/evaluation.h, mm).
// The page reads `#t=F` (F in [0, 1], a fraction of the duration) to start paused at that time,
// and reports its state in document.title and the #status element ("priortrack-viewer: ok
// frame=N" or "priortrack-viewer: error: ..."), which the browser test reads.
//
//   ViewerInput in;
//   in.motions = {{"tracked", tracked}, {"truth", truth}};
//   in.truth_index = 1;
//   in.observations = read_observations("obs.json");
//   write_viewer_html("view.html", in);
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/motion/motion.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/tracker.h"

namespace priortrack {

struct ViewerMotion {
  std::string label;   ///< legend text (e.g. the file name)
  Motion motion;
  std::string color;   ///< CSS colour "#rrggbb"; empty: from the palette (truth: green)
};

struct ViewerInput {
  std::vector<ViewerMotion> motions;               ///< at least one
  int truth_index = -1;                            ///< motion the others are compared with; -1 none
  std::optional<ObservationSequence> observations; ///< 2D points and camera
  std::string video;                               ///< video file for the camera view ("" none)
  std::optional<Eigen::MatrixXd> training_latent;  ///< N x d latent positions of the prior
  std::vector<int> training_sequence_lengths;      ///< rows per training sequence (sum = N)
  std::optional<Eigen::MatrixXd> tracked_latent;   ///< frames x d, the tracked latent path
  std::string title = "priortrack";
  bool side_by_side = false;                       ///< initial layout (the page can switch)
};

/// True when three.js was vendored into this build (viewer/node_modules present at configure).
bool viewer_available();

/// The page. Throws InvalidArgument for no motions, a truth index out of range, latent sizes
/// that do not fit, and when three.js is not available (naming `npm ci` in viewer/).
std::string viewer_html(const ViewerInput& input);

/// viewer_html written atomically to `path`; the video path is made relative to its folder.
void write_viewer_html(const std::filesystem::path& path, const ViewerInput& input);

/// The page of one tracking run (what `track` and `track-video` write beside their BVH): the
/// tracked motion, the observations it was tracked from (camera view; `video` as its
/// background when given) and, for a GP prior, the prior's training latent positions with the
/// tracked latent path. `truth` (optional) adds the true motion and the per-frame error.
ViewerInput track_viewer_input(const TrackResult& result, const TrackingPrior& prior,
                               const ObservationSequence& observations, const std::string& label,
                               const std::string& video = "", const Motion* truth = nullptr);

/// Where `track` writes the page of a result `bvh`: beside it, named after it
/// (out/run.bvh -> out/run.view.html).
std::filesystem::path track_view_path(const std::filesystem::path& bvh);

}  // namespace priortrack
