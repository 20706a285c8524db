// priortrack stereo --video LEFT --video RIGHT --obs LEFT.obs.json --obs RIGHT.obs.json --out CLOUDS.ply
//   [--no-region] [--frames N] [--min-depth MM] [--max-depth MM] [--disparities N] [--block N]
//   [--stride N] — 3D point clouds of a calibrated camera pair (video/stereo.h), per frame, in
//   the calibration's world frame (mm), for `track --cues joints,stereo --stereo CLOUDS.ply`.
//   The cameras come from the two observation files (each holds its calibrated camera); the left
//   one's 2D joints bound each frame's cloud unless --no-region.
#include <iomanip>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/video/stereo.h"

namespace priortrack::cli {
namespace {

struct StereoCommandOptions {
  std::vector<std::string> video, obs;
  std::string out;
  bool no_region = false;
  int frames = 0;
  video::StereoOptions s;
};

void run_stereo(const StereoCommandOptions& o) {
  if (o.video.size() != 2 || o.obs.size() != 2)
    throw InvalidArgument("stereo: expected two --video and two --obs (left, then right); got " +
                          std::to_string(o.video.size()) + " and " + std::to_string(o.obs.size()));
  const ObservationSequence left = read_observations(o.obs[0]);
  const ObservationSequence right = read_observations(o.obs[1]);
  const int frames = o.frames > 0 ? o.frames : left.num_frames();
  const StereoSequence clouds = video::stereo_clouds_from_videos(
      o.video[0], o.video[1], left.camera, right.camera, o.s, o.no_region ? nullptr : &left, frames,
      [](int f, int n) {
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
  sub->add_option("--obs", o->obs, "observation JSON of the left, then of the right camera (their cameras; twice)")
      ->required();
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
