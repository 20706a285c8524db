// priortrack track-video --video V.mp4|FRAMES/ [--frames S:E] [--person X,Y | --person-box X,Y,W,H]
//   [--camera CAM.json|CALIB.toml|CALIB.yml [--camera-name NAME]] [--refine-focal] [--detector movenet|points --points CLICKS.json [--point-tracker lk|csrt]]
//   --prior MODEL|none [--skeleton SKEL] (GP priors, or a pca-motion model for one video) --out OUT.bvh [--report REPORT.json] [--keypoints-out OBS.json]
//   [--projections-out PROJ.json] [--overlay-out OVERLAY.mp4] [--view VIEW.html | --no-view]
//   [--cues joints,silhouette,flow,stereo [--background median|mog2|knn|IMAGE] [weights]] — a video
//   in, a 3D motion out (video/track_video.h), and a 3D viewer page beside it (OUT.view.html).
#include <cctype>
#include <csignal>
#include <nlohmann/json.hpp>
#include <iomanip>
#include <sstream>

#include "cli_common.h"
#include "cue_options.h"
#include "command_registry.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/track/prior_file.h"
#include "priortrack/video/track_video.h"
#include "model_commands.h"

namespace priortrack::cli {
namespace {

struct TrackVideoCli {
  std::vector<std::string> videos, camera_names;
  std::string frames, person, person_box, camera, detector = "movenet", points, movenet_model = "thunder", point_tracker = "lk";
  std::string prior, skeleton, asf, out, report, keypoints_out, projections_out, overlay_out, overlay_png, resize;
  double sigma_e = 0.0, folder_fps = 30.0, min_confidence = 0.3;
  int window = 0;
  bool quiet = false, refine_focal = false;
  TrackArgs view;  ///< --view / --no-view (only these fields are used)
  std::string cues = "joints", background = "median";
  CueWeightOptions weights;
  video::StereoOptions stereo;
};

/// `path` with the camera's name before the extension: out.json -> out.cam_01.json.
std::string per_view_path(const std::string& path, const std::string& camera) {
  if (path.empty()) return path;
  std::filesystem::path p(path);
  std::string tag;
  for (char ch : camera) tag += std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' ? ch : '_';
  return (p.parent_path() / (p.stem().string() + "." + tag + p.extension().string())).string();
}

/// Several calibrated videos tracked together: one BVH; the per-view outputs carry the camera's
/// name (OUT.CAMERA.json); the report holds every view's figures.
void run_several_videos(const TrackVideoCli& c, const video::VideoTrackOptions& common, const TrackingPrior& prior,
                        const TrackerOptions& t, const video::VideoProgress& report_progress) {
  const std::vector<CalibratedCamera> cameras = read_calibration(c.camera);
  std::vector<video::VideoTrackOptions> views;
  for (size_t i = 0; i < c.videos.size(); ++i) {
    video::VideoTrackOptions o = common;
    o.video = c.videos[i];
    o.camera = c.camera_names.empty() ? video::camera_for_video(cameras, o.video, c.camera)
                                      : read_calibrated_camera(c.camera, c.camera_names[i]);
    for (size_t j = 0; j < i; ++j)
      if (views[j].camera->name == o.camera->name)
        throw InvalidArgument("'" + c.videos[i] + "' and '" + c.videos[j] + "' both map to camera '" + o.camera->name + "' of '" +
                              c.camera + "'");
    views.push_back(std::move(o));
  }
  const bool stereo = parse_cues(c.cues, "track-video").stereo;
  const std::vector<video::VideoTrackResult> rs =
      video::track_videos(prior, views, t, report_progress, stereo ? &c.stereo : nullptr);
  nlohmann::json report;
  report["views"] = nlohmann::json::array();
  for (size_t i = 0; i < rs.size(); ++i) {
    const std::string cam = rs[i].camera.name;
    if (!c.overlay_out.empty() || !c.overlay_png.empty())
      video::write_overlay_video(per_view_path(c.overlay_out, cam), rs[i], views[i], per_view_path(c.overlay_png, cam));
    if (!c.keypoints_out.empty()) write_observations(per_view_path(c.keypoints_out, cam), rs[i].keypoints);
    if (!c.projections_out.empty()) write_observations(per_view_path(c.projections_out, cam), rs[i].projections);
    report["views"].push_back(nlohmann::json::parse(video::video_report_json(rs[i], prior, t, views[i])));
  }
  report["tracker"] = nlohmann::json::parse(track_report_json(rs.front().track, prior, t));
  if (!c.report.empty()) write_file_atomic(c.report, report.dump(2) + "\n");
  save_motion(c.out, rs.front().track.motion);
  TrackArgs view_args = c.view;
  view_args.out = c.out;
  const std::string view = write_track_view(view_args, track_viewer_input(rs.front().track, prior, rs.front().keypoints,
                                                                          std::filesystem::path(c.out).filename().string()));
  std::ostringstream sum;
  sum << std::setprecision(3) << "tracked " << rs.front().frames << " frames of " << rs.size() << " videos together;";
  for (const video::VideoTrackResult& r : rs) sum << " " << r.camera.name << ": reprojection " << r.mean_reprojection_px << " px;";
  sum << " wrote " << c.out << (view.empty() ? "" : " and " + view);
  if (!c.quiet) progress(sum.str());
}

/// The video for the viewer's camera view when its frames are the tracked ones (a file, from
/// frame 0, not resized); otherwise "" (the page shows the detections alone).
std::string viewer_video(const TrackVideoCli& c) {
  const bool matches = std::filesystem::is_regular_file(c.videos.front()) && c.resize.empty() &&
                       (c.frames.empty() || c.frames.rfind("0:", 0) == 0);
  return matches ? c.videos.front() : std::string();
}

/// The outputs of one tracked video: overlay, detections, projections, REPORT.json (the tracker's
/// own report inside), the BVH, the viewer page (`view`, its video set here) and the summary line.
void write_single_video(const TrackVideoCli& c, const video::VideoTrackOptions& o, const video::VideoTrackResult& r,
                        const std::string& tracker_report, ViewerInput view, const std::string& with) {
  video::write_overlay_video(c.overlay_out, r, o, c.overlay_png);
  if (!c.keypoints_out.empty()) write_observations(c.keypoints_out, r.keypoints);
  if (!c.projections_out.empty()) write_observations(c.projections_out, r.projections);
  if (!c.report.empty()) write_file_atomic(c.report, video::video_report_json(r, tracker_report, o));
  save_motion(c.out, r.track.motion);
  TrackArgs view_args = c.view;
  view_args.out = c.out;
  view.video = viewer_video(c);
  const std::string page = write_track_view(view_args, view);
  std::ostringstream sum;
  sum << std::setprecision(3) << "tracked " << r.frames << " frames of " << c.videos.front() << with << " at " << r.fps
      << " frames/s end to end (detector " << r.detector_fps << " frames/s), person missing in " << r.person_missing_frames
      << " frames, " << r.track.failed_frames << " failed, reprojection " << r.mean_reprojection_px << " px";
  if (!r.track.focal_scale.empty()) sum << ", focal refined to " << r.camera.camera.fx << " px";
  sum << "; wrote " << c.out << (page.empty() ? "" : " and " + page);
  if (!c.quiet) progress(sum.str());
}

/// One video tracked with a pca-motion model (thesis ch. 4): detection, then the PCA tracker with
/// the image cues asked for; the same outputs as a GP prior's.
void run_pca_video(const TrackVideoCli& c, const video::VideoTrackOptions& o, const video::VideoProgress& report_progress) {
  if (c.videos.size() > 1) throw InvalidArgument("'" + c.prior + "': a pca-motion prior tracks one video; give one --video");
  if (c.refine_focal) throw InvalidArgument("'" + c.prior + "': --refine-focal is for the GP priors and none, not pca-motion");
  pca::MotionPca model = pca::read_motion_pca(c.prior);
  if (!c.skeleton.empty())
    model = pca::model_on_skeleton(
        model, canonicalize_root(load_motion(c.skeleton, c.asf.empty() ? std::nullopt : std::optional<std::filesystem::path>(c.asf)))
                   .skeleton);
  pca::PcaTrackerOptions t;
  if (c.sigma_e > 0) t.sigma_e = c.sigma_e;
  if (c.window > 0) t.window = c.window;
  c.weights.apply(&t);
  pca::PcaTrackResult pr;
  const video::VideoTrackResult r = video::track_video_with(
      o,
      [&](const ObservationSequence& keypoints, const ImageCues& cues, const video::VideoProgress& report) {
        pr = pca::track_pca(model, keypoints, cues, t, [&](int f, int n, const pca::PcaFrameReport&) {
          if (report) report("track", f + 1, n);
        });
        TrackResult out;
        out.motion = pr.motion;
        out.failed_frames = pr.failed_frames;
        out.sigma_e = pr.sigma_e;
        out.seconds = pr.seconds;
        return out;
      },
      report_progress);
  ViewerInput view;
  view.motions.push_back({std::filesystem::path(c.out).filename().string(), r.track.motion, ""});
  view.observations = r.keypoints;
  view.title = "priortrack: " + view.motions.front().label + " (pca-motion prior)";
  write_single_video(c, o, r, pca::pca_track_report_json(pr, t), std::move(view), " with pca-motion");
}

void run_track_video(const TrackVideoCli& c) {
  // A crashed detector process must surface as an error, not kill us by SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  video::VideoTrackOptions o;
  o.video = c.videos.front();
  o.folder_fps = c.folder_fps;
  const bool several = c.videos.size() > 1;
  if (!c.frames.empty()) {
    int s = 0, e = 0;
    char tail = 0;
    if (std::sscanf(c.frames.c_str(), "%d:%d%c", &s, &e, &tail) != 2 || s < 0 || e <= s)
      throw InvalidArgument("--frames: expected START:END with 0 <= START < END (END exclusive), found '" + c.frames + "'");
    o.first_frame = s;
    o.end_frame = e;
  }
  if (!c.person.empty() && !c.person_box.empty()) throw InvalidArgument("give --person or --person-box, not both");
  if (!c.person.empty()) o.person = parse_person_point(c.person, "--person");
  if (!c.person_box.empty()) o.person = parse_person_box(c.person_box, "--person-box");
  if (c.camera.empty() && !c.camera_names.empty()) throw InvalidArgument("--camera-name needs --camera CALIB");
  if (several && c.camera.empty())
    throw InvalidArgument("several --video need their calibration: --camera CALIB.toml (cameras matched by name)");
  if (!c.camera_names.empty() && c.camera_names.size() != c.videos.size())
    throw InvalidArgument("--camera-name: give one per --video (" + std::to_string(c.videos.size()) + "), found " +
                          std::to_string(c.camera_names.size()));
  if (!c.camera.empty() && !several) o.camera = read_calibrated_camera(c.camera, c.camera_names.empty() ? "" : c.camera_names[0]);
  const CueSelection cues = parse_cues(c.cues, "track-video");
  if (cues.stereo && !several)
    throw InvalidArgument("track-video: --cues ...,stereo needs two or more --video (calibrated camera pairs: 1+2, 3+4, ...)");
  o.silhouette_cue = cues.silhouette;
  o.flow_cue = cues.flow;
  o.background = background_options(c.background);
  o.detector = c.detector;
  o.points = c.points;
  o.point_tracker.method = c.point_tracker == "csrt" ? video::PointTrackerOptions::Method::Csrt
                                                     : video::PointTrackerOptions::Method::LucasKanade;
  o.movenet.model = c.movenet_model;
  o.min_confidence = c.min_confidence;
  if (!c.resize.empty()) {
    char tail = 0;
    if (std::sscanf(c.resize.c_str(), "%dx%d%c", &o.resize_width, &o.resize_height, &tail) != 2 || o.resize_width <= 0 || o.resize_height <= 0)
      throw InvalidArgument("--resize: expected WIDTHxHEIGHT, found '" + c.resize + "'");
  }
  // The outputs' folders must exist before the (long) run, not after it.
  for (const std::string& path : {c.out, c.report, c.keypoints_out, c.projections_out, c.overlay_out, c.overlay_png}) {
    if (path.empty()) continue;
    const auto dir = std::filesystem::absolute(path).parent_path();
    if (!std::filesystem::is_directory(dir)) throw IoError("'" + path + "': folder '" + dir.string() + "' does not exist");
  }

  int last_percent = -1;
  const video::VideoProgress report_progress = [&](const std::string& stage, int done, int total) {
    if (c.quiet) return;
    const int percent = total > 0 ? 100 * done / total : -1;
    if ((stage.rfind("detect", 0) == 0 || stage.rfind("stereo", 0) == 0) &&
        (done == 1 || (total > 0 && percent / 10 != last_percent / 10) || (total <= 0 && done % 50 == 0))) {
      progress("  " + stage + ": frame " + std::to_string(done) + (total > 0 ? "/" + std::to_string(total) : std::string()));
      last_percent = percent;
    }
    if (stage == "track" && total > 0 && (done == total || done % std::max(1, total / 5) == 0))
      progress("  track: frame " + std::to_string(done) + "/" + std::to_string(total));
  };
  if (c.prior != "none" && gp::model_file_type(c.prior) == "pca-motion") {
    run_pca_video(c, o, report_progress);
    return;
  }
  TrackingPrior prior;
  if (c.prior == "none") {
    if (c.skeleton.empty()) throw InvalidArgument("--prior none needs --skeleton SKEL (.asf, .bvh or a motion file)");
    Motion m = canonicalize_root(load_motion(c.skeleton, c.asf.empty() ? std::nullopt : std::optional<std::filesystem::path>(c.asf)));
    prior = make_none_prior(m.skeleton, m.frame(0));
  } else {
    prior = load_tracking_prior(c.prior);
  }
  TrackerOptions t;
  if (c.sigma_e > 0) t.sigma_e = c.sigma_e;
  if (c.window > 0) t.window = c.window;
  t.refine_focal = c.refine_focal;
  c.weights.apply(&t);

  if (several) {
    run_several_videos(c, o, prior, t, report_progress);
    return;
  }
  const video::VideoTrackResult r = video::track_video(prior, o, t, report_progress);
  write_single_video(c, o, r, track_report_json(r.track, prior, t),
                     track_viewer_input(r.track, prior, r.keypoints, std::filesystem::path(c.out).filename().string()), "");
}

void add_track_video(CLI::App& app) {
  auto c = std::make_shared<TrackVideoCli>();
  auto* sub = app.add_subcommand("track-video", "Track 3D motion from a video: 2D pose detection (MoveNet) or clicked points, then the prior-based tracker");
  sub->add_option("--video", c->videos,
                  "video file (anything OpenCV decodes) or a folder of images; repeat it for several synchronised "
                  "calibrated views tracked together (cameras of --camera matched by name, e.g. cam01.mp4 <-> cam_01)")
      ->required();
  sub->add_option("--frames", c->frames, "START:END frames of the video to process (END exclusive; default all)");
  sub->add_option("--person", c->person, "X,Y: the person under this pixel of the first processed frame");
  sub->add_option("--person-box", c->person_box, "X,Y,W,H: the person in this box of the first processed frame (default: the largest)");
  sub->add_option("--camera", c->camera, "camera JSON, Pose2Sim/AniPose TOML or OpenCV YAML (default: guessed from the image size, 65 deg diagonal)");
  sub->add_flag("--refine-focal", c->refine_focal,
                "refine the camera's focal length from the body's perspective in a calibration batch (for a camera guessed from the image "
                "size; reported as focal_px)");
  sub->add_option("--camera-name", c->camera_names,
                  "camera of a multi-camera calibration (default: the first; several videos: matched by name); repeat "
                  "it, one per --video in order");
  sub->add_option("--detector", c->detector, "movenet (default) or points (clicked points followed by Lucas-Kanade)")
      ->check(CLI::IsMember({"movenet", "points"}));
  sub->add_option("--movenet-model", c->movenet_model, "thunder (default, accurate) or lightning (faster)")
      ->check(CLI::IsMember({"thunder", "lightning"}));
  sub->add_option("--points", c->points, "clicks JSON for --detector points (video/point_tracker.h)");
  sub->add_option("--point-tracker", c->point_tracker,
                  "for --detector points: lk (default: pyramidal Lucas-Kanade, forward-backward check) or csrt "
                  "(OpenCV's CSRT per point, slower, steadier on plain limbs)")
      ->check(CLI::IsMember({"lk", "csrt"}));
  sub->add_option("--min-confidence", c->min_confidence, "detected points below are missing")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--resize", c->resize, "WIDTHxHEIGHT: process the frames at this size (centred crop to its aspect ratio, camera follows)");
  sub->add_option("--fps", c->folder_fps, "frame rate of an image folder")->check(CLI::PositiveNumber);
  sub->add_option("--prior", c->prior, "model file (sgplvm, gpdm, bgpdm, pca-motion: one video) or 'none'")->required();
  sub->add_option("--skeleton", c->skeleton, "body for --prior none (.asf, .bvh, or a motion whose first frame starts it)");
  sub->add_option("--asf", c->asf, "ASF for an AMC --skeleton");
  sub->add_option("--sigma-e", c->sigma_e, "image noise, px (default: the tracker's)")->check(CLI::NonNegativeNumber);
  sub->add_option("--window", c->window, "frames optimised together (default: the tracker's)")->check(CLI::Range(0, 50));
  sub->add_option("--cues", c->cues,
                  "image terms: joints (default; the detections), and any of silhouette (background subtraction of the "
                  "video, --background), flow (optical flow on the body), stereo (two or more videos: StereoSGBM clouds "
                  "of the camera pairs 1+2, 3+4, ..., at the calibrated size), e.g. joints,silhouette,flow");
  sub->add_option("--background", c->background,
                  "for --cues ...,silhouette: background subtraction by median (default), mog2, knn, or an IMAGE of the "
                  "empty scene (the video's size)");
  c->weights.add_to(sub);
  sub->add_option("--out", c->out, "tracked motion (.bvh), at the video's frame rate")->required();
  sub->add_option("--report", c->report, "REPORT.json: frames, fps, detector_fps, failed_frames, mean reprojection px");
  sub->add_option("--keypoints-out", c->keypoints_out, "the 2D detections (observation JSON)");
  sub->add_option("--projections-out", c->projections_out, "the tracked joints projected (observation JSON, joint set common)");
  sub->add_option("--overlay-out", c->overlay_out, "video of the frames with detections (yellow) and tracked skeleton (red)");
  sub->add_option("--overlay-png", c->overlay_png, "PNG of the overlay's middle frame");
  sub->add_option("--view", c->view.view, "3D viewer page of the result (default: beside the BVH, OUT.view.html)");
  sub->add_flag("--no-view", c->view.no_view, "write no viewer page");
  sub->add_flag("--quiet", c->quiet, "no progress output");
  sub->callback([c] { run_track_video(*c); });
}

}  // namespace
PRIORTRACK_COMMAND("track-video", 72, add_track_video);
}  // namespace priortrack::cli
