// priortrack stereo --video LEFT --video RIGHT (--obs LEFT.obs.json --obs RIGHT.obs.json |
//   --camera CALIB [--camera-name L --camera-name R] [--obs LEFT.obs.json]) --out CLOUDS.ply
//   [--no-region] [--frames N] [--min-depth MM] [--max-depth MM] [--disparities N] [--block N]
//   [--stride N] — 3D point clouds of a calibrated camera pair (video/stereo.h), per frame, in
//   the calibration's world frame (mm), for `track --cues joints,stereo --stereo CLOUDS.ply`.
//   The cameras come from a calibration (--camera: lens distortion removed in the rectification;
//   cameras matched to the videos by name, or --camera-name in the videos' order), or from the
//   two observation files (their ideal pinhole cameras: for undistorted or rendered videos). The
//   left view's 2D joints (the first --obs) bound each frame's cloud unless --no-region.
#include <iomanip>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/calibration/calibration.h"
#include "priortrack/video/stereo.h"
#include "priortrack/video/track_video.h"
#include "priortrack/video/video_source.h"

namespace priortrack::cli {
namespace {

struct StereoCommandOptions {
  std::vector<std::string> video, obs, camera_names;
  std::string out, calibration;
  bool no_region = false;
  int frames = 0;
  video::StereoOptions s;
};

void run_stereo(const StereoCommandOptions& o) {
  if (o.video.size() != 2) throw InvalidArgument("stereo: expected two --video (left, then right); got " + std::to_string(o.video.size()));
  std::vector<ObservationSequence> views;
  for (const std::string& f : o.obs) views.push_back(read_observations(f));
  CalibratedCamera cams[2];
  if (!o.calibration.empty()) {
    if (views.size() > 2) throw InvalidArgument("stereo: at most two --obs (the left view's joints bound the clouds)");
    if (!o.camera_names.empty() && o.camera_names.size() != 2)
      throw InvalidArgument("stereo: give --camera-name twice (left, right) or not at all");
    const std::vector<CalibratedCamera> all = read_calibration(o.calibration);
    for (int i = 0; i < 2; ++i) {
      CalibratedCamera c;
      if (o.camera_names.empty()) {
        c = video::camera_for_video(all, o.video[static_cast<size_t>(i)], o.calibration);
      } else {
        c = read_calibrated_camera(o.calibration, o.camera_names[static_cast<size_t>(i)]);
      }
      const video::VideoSource probe(o.video[static_cast<size_t>(i)]);
      cams[i] = video::camera_for_frame_size(c, probe.width(), probe.height(), o.video[static_cast<size_t>(i)]);
    }
  } else {
    if (views.size() != 2)
      throw InvalidArgument("stereo: without --camera CALIB, expected two --obs (left, then right; their cameras); got " +
                            std::to_string(views.size()));
    cams[0] = CalibratedCamera{"left", views[0].camera, {}};
    cams[1] = CalibratedCamera{"right", views[1].camera, {}};
  }
  const ObservationSequence* region = (!o.no_region && !views.empty()) ? &views[0] : nullptr;
  if (!o.no_region && views.empty())
    throw InvalidArgument("stereo: the region needs the left view's joints (--obs LEFT.obs.json), or give --no-region");
  const int frames = o.frames > 0 ? o.frames : (region ? region->num_frames() : 0);
  const StereoSequence clouds = video::stereo_clouds_from_videos(
      o.video[0], o.video[1], cams[0], cams[1], o.s, region, frames, [](int f, int n) {
        if (f % 25 == 0 || f == n) progress("stereo: frame " + std::to_string(f) + " of " + std::to_string(n));
      });
  write_stereo_clouds(o.out, clouds);
  std::ostringstream s;
  s << std::setprecision(4) << "wrote " << o.out << ": " << clouds.num_frames() << " frames, "
    << static_cast<double>(clouds.num_points()) / std::max(1, clouds.num_frames()) << " points per frame";
  progress(s.str());
}

void add_stereo(CLI::App& app) {
  auto o = std::make_shared<StereoCommandOptions>();
  auto* sub = app.add_subcommand("stereo", "3D point clouds per frame from a calibrated camera pair (StereoSGBM)");
  sub->add_option("--video", o->video, "video of the left, then of the right camera (twice)")->required();
  sub->add_option("--obs", o->obs,
                  "observation JSON of the left, then of the right camera (their pinhole cameras; twice), or with --camera "
                  "the left view's only (the region)");
  sub->add_option("--camera", o->calibration,
                  "calibration (Pose2Sim TOML, OpenCV YAML): the cameras with their lens distortion, matched to the videos "
                  "by name");
  sub->add_option("--camera-name", o->camera_names, "with --camera: the calibration's camera of each video, in order (twice)");
  sub->add_option("--out", o->out, "clouds, one ASCII PLY with a per-point frame index (track/stereo_clouds.h)")
      ->required();
  sub->add_flag("--no-region", o->no_region, "keep the whole image, not only the left view's joints' box");
  sub->add_option("--frames", o->frames, "frames to match (default: the observations')")->check(CLI::NonNegativeNumber);
  sub->add_option("--min-depth", o->s.min_depth_mm, "nearest depth kept, mm (default 1000; sets the disparities)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-depth", o->s.max_depth_mm, "farthest depth kept, mm (default 20000)")->check(CLI::PositiveNumber);
  sub->add_option("--disparities", o->s.num_disparities, "SGBM disparities, a multiple of 16 (default: from --min-depth)");
  sub->add_option("--block", o->s.block_size, "SGBM block size, odd (default 5)");
  sub->add_option("--stride", o->s.stride, "keep every N-th pixel along each axis (default 2)")->check(CLI::PositiveNumber);
  sub->add_option("--region-margin", o->s.roi_margin, "growth of the joints' box, relative (default 0.2)")
      ->check(CLI::NonNegativeNumber);
  sub->callback([o] { run_stereo(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("stereo", 69, add_stereo);
}  // namespace priortrack::cli
