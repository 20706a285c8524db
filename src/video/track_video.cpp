#include "priortrack/video/track_video.h"

#include <cctype>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/track/openpose.h"
#include "priortrack/track/synth.h"

namespace priortrack::video {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The centred region of the target aspect ratio and the scale to the target size.
struct Resize {
  bool active = false;
  int width = 0, height = 0;
  double x0 = 0, y0 = 0, scale = 1;
};

Resize plan_resize(int src_w, int src_h, int w, int h) {
  Resize r;
  if (w <= 0 || h <= 0 || (w == src_w && h == src_h)) return r;
  r.active = true;
  r.width = w;
  r.height = h;
  r.scale = std::min(static_cast<double>(src_w) / w, static_cast<double>(src_h) / h);  // source px per target px
  r.x0 = (src_w - w * r.scale) / 2;
  r.y0 = (src_h - h * r.scale) / 2;
  return r;
}

void apply_resize(const Resize& z, Image* image) {
  if (!z.active) return;
  const cv::Mat src(image->height, image->width, CV_8UC3, image->bgr.data());
  const cv::Matx23d A(1 / z.scale, 0, -z.x0 / z.scale, 0, 1 / z.scale, -z.y0 / z.scale);
  cv::Mat out;
  cv::warpAffine(src, out, A, cv::Size(z.width, z.height), cv::INTER_AREA, cv::BORDER_REPLICATE);
  image->width = z.width;
  image->height = z.height;
  image->bgr.assign(out.data, out.data + static_cast<size_t>(z.width) * z.height * 3);
}

/// Remaps images of the distorted lens onto the ideal pinhole camera (the tracker's model, as
/// the keypoints are undistorted): identity when the camera has no distortion.
class Undistorter {
 public:
  explicit Undistorter(const CalibratedCamera& c) {
    if (c.distortion.is_zero()) return;
    const PinholeCamera& k = c.camera;
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    const cv::Matx<double, 1, 5> d(c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2, c.distortion.k3);
    cv::initUndistortRectifyMap(K, d, cv::Matx33d::eye(), K, cv::Size(k.width, k.height), CV_32FC1, map_x_, map_y_);
  }
  bool identity() const noexcept { return map_x_.empty(); }
  void apply(Image* image) const {
    if (map_x_.empty()) return;
    const cv::Mat src(image->height, image->width, CV_8UC3, image->bgr.data());
    cv::Mat out;
    cv::remap(src, out, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    image->bgr.assign(out.data, out.data + static_cast<size_t>(image->width) * image->height * 3);
  }

 private:
  cv::Mat map_x_, map_y_;
};

GreyImage to_grey(const Image& image) {
  const cv::Mat bgr(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.bgr.data()));
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  GreyImage g;
  g.width = image.width;
  g.height = image.height;
  g.pixels.assign(grey.data, grey.data + static_cast<size_t>(image.width) * image.height);
  return g;
}

void apply_resize(const Resize& z, PinholeCamera* k) {
  if (!z.active) return;
  k->fx /= z.scale;
  k->fy /= z.scale;
  k->cx = (k->cx - z.x0) / z.scale;
  k->cy = (k->cy - z.y0) / z.scale;
  k->width = z.width;
  k->height = z.height;
}
}  // namespace

bool VideoTrackOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (video.empty()) return fail("no video given");
  if (first_frame < 0) return fail("first frame must be >= 0, found " + std::to_string(first_frame));
  if (end_frame >= 0 && end_frame <= first_frame)
    return fail("frame range " + std::to_string(first_frame) + ":" + std::to_string(end_frame) + " is empty");
  if (detector != "movenet" && detector != "points") return fail("detector must be movenet or points, found '" + detector + "'");
  if (detector == "points" && points.empty()) return fail("--detector points needs --points CLICKS.json");
  if (!(min_confidence >= 0 && min_confidence <= 1)) return fail("min_confidence must lie in [0, 1]");
  if (!(folder_fps > 0)) return fail("folder frame rate must be positive");
  if (std::string why; !appearance.IsValid(&why)) return fail("appearance: " + why);
  if (silhouette_cue && !background.IsValid(error)) return false;
  return person.IsValid(error);
}

VideoTrackResult detect_video(const VideoTrackOptions& o, const VideoProgress& progress) {
  std::string error;
  if (!o.IsValid(&error)) throw InvalidArgument("track-video: " + error);
  const auto t_start = Clock::now();
  VideoSource source(o.video, o.folder_fps);
  const std::string name = o.video.string();
  const int count = source.frame_count();
  if (count >= 0 && o.first_frame >= count)
    throw InvalidArgument("'" + name + "': frame range starts at frame " + std::to_string(o.first_frame) + " but the video has " +
                          std::to_string(count) + " frames (0.." + std::to_string(count - 1) + ")");
  if (count >= 0 && o.end_frame > count)
    throw InvalidArgument("'" + name + "': frame range ends at " + std::to_string(o.end_frame) + " but the video has " +
                          std::to_string(count) + " frames");
  VideoTrackResult r;
  if (o.camera) {
    r.camera = camera_for_frame_size(*o.camera, source.width(), source.height(), name);
  } else {
    r.camera.name = "guessed from the image size";
    r.camera.camera = guess_camera_from_image_size(source.width(), source.height());
  }
  if ((o.resize_width > 0) != (o.resize_height > 0)) throw InvalidArgument("resize: give both width and height");
  const Resize resize = plan_resize(source.width(), source.height(), o.resize_width, o.resize_height);
  apply_resize(resize, &r.camera.camera);

  // ---- 2D keypoints ----
  std::unique_ptr<PoseDetector> detector;
  std::unique_ptr<PointTracker> points;
  if (o.detector == "movenet") {
    detector = make_movenet_detector(o.movenet);
  } else {
    PointClicks clicks = read_point_clicks(o.points);
    if (clicks.frame != o.first_frame)
      throw InvalidArgument("'" + o.points.string() + "': points clicked in frame " + std::to_string(clicks.frame) +
                            " but tracking starts at frame " + std::to_string(o.first_frame) + " (--frames)");
    points = std::make_unique<PointTracker>(std::move(clicks));
  }
  source.seek(o.first_frame);
  const int planned = (o.end_frame >= 0 ? o.end_frame : (count >= 0 ? count : -1));
  const int total = planned >= 0 ? planned - o.first_frame : -1;
  KeypointFrames frames;
  frames.model = KeypointModel::Coco17;
  frames.source = name;
  std::vector<int> chosen;
  PersonSelection selection = o.person;
  selection.require_in_first_frame = true;
  PersonFollower follower(selection, name);
  PersonAppearance appearance(o.appearance);
  ObservationSequence point_obs;
  Image image;
  std::vector<Image> kept;  // silhouette_cue: the processed frames, for background subtraction
  r.grey.source = name;
  const bool image_cues = o.silhouette_cue || o.flow_cue;
  const std::optional<Undistorter> undistorter = image_cues ? std::optional<Undistorter>(std::in_place, r.camera) : std::nullopt;
  Image ideal;
  while (o.end_frame < 0 || source.position() < o.end_frame) {
    const auto t0 = Clock::now();
    if (!source.read(&image)) break;
    apply_resize(resize, &image);
    r.decode_seconds += seconds_since(t0);
    if (image_cues) {
      const Image* cue_frame = &image;  // copied only when the lens must be undistorted
      if (!undistorter->identity()) {
        ideal = image;
        undistorter->apply(&ideal);
        cue_frame = &ideal;
      }
      if (o.silhouette_cue) kept.push_back(*cue_frame);
      if (o.flow_cue) r.grey.frames.push_back(to_grey(*cue_frame));
    }
    const int f = source.position() - 1;
    const auto t1 = Clock::now();
    if (detector) {
      const PersonKeypoints* hint = follower.started() && follower.frames_since_seen() == 0 ? &follower.last() : nullptr;
      std::vector<PersonKeypoints> people = detector->detect(image.view(), hint);
      int c = follower.next(people);
      // The person's look: a candidate unlike it is a passer-by in the person's place.
      if (c >= 0) {
        const PersonKeypoints& p = people[static_cast<size_t>(c)];
        if (appearance.refuses(image.view(), p)) {
          follower.reject_last();
          c = -1;
        } else {
          appearance.update(image.view(), p);
        }
      }
      chosen.push_back(c);
      frames.frames.push_back(std::move(people));
      frames.frame_sources.push_back(name + " frame " + std::to_string(f));
    } else {
      frames.frames.push_back({points->track(image.view())});
      chosen.push_back(0);
    }
    r.detect_seconds += seconds_since(t1);
    if (progress) progress("detect", static_cast<int>(chosen.size()), total);
  }
  if (chosen.empty()) throw InvalidArgument("'" + name + "': no frame could be read from frame " + std::to_string(o.first_frame));
  if (o.end_frame >= 0 && source.position() < o.end_frame)
    throw InvalidArgument("'" + name + "': the video ends at frame " + std::to_string(source.position()) +
                          ", before the end of the range " + std::to_string(o.end_frame));
  r.frames = static_cast<int>(chosen.size());
  for (int c : chosen) r.person_missing_frames += c < 0;
  const double fps = source.fps();
  if (detector) {
    r.keypoints = to_observations(frames, chosen, r.camera.camera, fps, o.min_confidence);
  } else {
    const PointClicks& c = points->clicks();
    r.keypoints.camera = r.camera.camera;
    r.keypoints.fps = fps;
    r.keypoints.joint_set = c.joint_set;
    r.keypoints.joint_names = c.names;
    const auto nf = static_cast<Eigen::Index>(r.frames), nj = static_cast<Eigen::Index>(c.names.size());
    r.keypoints.u.setZero(nf, nj);
    r.keypoints.v.setZero(nf, nj);
    r.keypoints.confidence.setZero(nf, nj);
    for (Eigen::Index f = 0; f < nf; ++f) {
      const PersonKeypoints& p = frames.frames[static_cast<size_t>(f)][0];
      r.keypoints.u.row(f) = p.u.matrix().transpose();
      r.keypoints.v.row(f) = p.v.matrix().transpose();
      r.keypoints.confidence.row(f) = p.confidence.matrix().transpose();
    }
    r.keypoints.validate();
  }
  undistort_observations(r.keypoints, r.camera);
  r.keypoints.source = name;
  r.keypoints.meta_json = nlohmann::json{{"generator", "priortrack track-video"},
                                         {"detector", detector ? detector->name() : std::string("points (Lucas-Kanade)")},
                                         {"video", name},
                                         {"first_frame", o.first_frame},
                                         {"camera", r.camera.name},
                                         {"person_missing_frames", r.person_missing_frames}}
                              .dump();
  const double detect_total = r.decode_seconds + r.detect_seconds;
  r.detector_fps = detect_total > 0 ? r.frames / detect_total : 0.0;
  if (o.silhouette_cue) {
    // The Given background is an image of the source's size and lens: it is cut, scaled and
    // undistorted as the frames were.
    Image given;
    if (o.background.method == BackgroundMethod::Given) {
      given = read_background_image(o.background, source.width(), source.height(), name);
      apply_resize(resize, &given);
      undistorter->apply(&given);
    }
    r.silhouettes = silhouettes_from_frames(kept, name, o.background, o.background.method == BackgroundMethod::Given ? &given : nullptr);
  }
  r.total_seconds = seconds_since(t_start);
  return r;
}

namespace {

/// The tracked joints projected into the view and their distance from its detections; the
/// view's camera first takes the tracker's refined focal length (TrackerOptions::refine_focal).
void finish_view(VideoTrackResult& r, const VideoTrackOptions& o, size_t view) {
  if (view < r.track.focal_scale.size()) {
    r.camera.camera.fx *= r.track.focal_scale[view];
    r.camera.camera.fy *= r.track.focal_scale[view];
  }
  const std::string name = o.video.string();
  const double fps = r.keypoints.fps;
  SynthOptions so;
  so.joints = "all";
  so.camera = r.camera.camera;
  r.projections = synthesize_observations(r.track.motion, so);
  r.projections.clean_u.reset();
  r.projections.clean_v.reset();
  r.projections.fps = fps;
  r.projections.source = name;
  r.projections.meta_json =
      nlohmann::json{{"generator", "priortrack track-video (projections of the tracked joints)"}, {"first_frame", o.first_frame}, {"video", name}}
          .dump();
  // Reprojection error against the detections, on the common keypoints both hold.
  const auto det_kp = r.keypoints.keypoints();
  const auto proj_kp = r.projections.keypoints();
  double sum = 0;
  long n = 0;
  for (int j = 0; j < r.keypoints.num_joints(); ++j) {
    if (!det_kp[static_cast<size_t>(j)]) continue;
    int pj = -1;
    for (int k = 0; k < r.projections.num_joints(); ++k)
      if (proj_kp[static_cast<size_t>(k)] == det_kp[static_cast<size_t>(j)]) pj = k;
    if (pj < 0) continue;
    for (int f = 0; f < r.frames && f < r.projections.num_frames(); ++f) {
      if (!r.keypoints.observed(f, j) || !r.projections.observed(f, pj)) continue;
      sum += std::hypot(r.keypoints.u(f, j) - r.projections.u(f, pj), r.keypoints.v(f, j) - r.projections.v(f, pj));
      ++n;
    }
  }
  r.mean_reprojection_px = n ? sum / n : 0.0;
  r.fps = r.total_seconds > 0 ? r.frames / r.total_seconds : 0.0;
}

std::string normalised_name(const std::string& s) {
  std::string out;
  for (unsigned char c : s)
    if (std::isalnum(c)) out += static_cast<char>(std::tolower(c));
  return out;
}

}  // namespace

VideoTrackResult track_video_with(const VideoTrackOptions& o, const VideoTracker& tracker, const VideoProgress& progress) {
  VideoTrackResult r = detect_video(o, progress);
  const auto t2 = Clock::now();
  ImageCues cues;
  if (o.silhouette_cue) cues.silhouettes = std::span<const SilhouetteSequence>(&r.silhouettes, 1);
  if (o.flow_cue) cues.frames = std::span<const GreyFrames>(&r.grey, 1);
  r.track = tracker(r.keypoints, cues, progress);
  r.track_seconds = seconds_since(t2);
  r.total_seconds += r.track_seconds;
  finish_view(r, o, 0);
  return r;
}

VideoTrackResult track_video(const TrackingPrior& prior, const VideoTrackOptions& o, const TrackerOptions& tracker_options,
                             const VideoProgress& progress) {
  return track_video_with(
      o,
      [&](const ObservationSequence& keypoints, const ImageCues& cues, const VideoProgress& report) {
        return track(prior, std::span<const ObservationSequence>(&keypoints, 1), cues, tracker_options,
                     [&](int f, int n, const FrameReport&) {
                       if (report) report("track", f + 1, n);
                     });
      },
      progress);
}

std::vector<VideoTrackResult> track_videos(const TrackingPrior& prior, const std::vector<VideoTrackOptions>& views,
                                           const TrackerOptions& tracker_options, const VideoProgress& progress,
                                           const StereoOptions* stereo) {
  if (views.empty()) throw InvalidArgument("track-video: expected at least one video, found none");
  if (stereo) {
    if (views.size() < 2)
      throw InvalidArgument("track-video: the stereo cue needs two or more videos (camera pairs), found " + std::to_string(views.size()));
    for (const VideoTrackOptions& o : views)
      if (o.resize_width > 0 || o.resize_height > 0)
        throw InvalidArgument("track-video: the stereo cue rectifies the videos at their calibrated size; '" + o.video.string() +
                              "' is resized (drop --resize)");
    std::string why;
    if (!stereo->IsValid(&why)) throw InvalidArgument("track-video: stereo options: " + why);
  }
  for (const VideoTrackOptions& o : views)
    if (!o.camera && views.size() > 1)
      throw InvalidArgument("track-video: '" + o.video.string() + "' has no camera; several videos need their calibration (--camera CALIB)");
  std::vector<VideoTrackResult> out;
  for (size_t i = 0; i < views.size(); ++i) {
    const std::string tag = views.size() > 1 ? "detect " + std::to_string(i + 1) + "/" + std::to_string(views.size()) : "detect";
    out.push_back(detect_video(views[i], [&](const std::string&, int done, int total) {
      if (progress) progress(tag, done, total);
    }));
  }
  std::vector<ObservationSequence> keypoints;
  std::vector<SilhouetteSequence> silhouettes;
  std::vector<GreyFrames> grey;
  for (size_t i = 0; i < out.size(); ++i) {
    keypoints.push_back(out[i].keypoints);
    if (views[i].silhouette_cue != views.front().silhouette_cue || views[i].flow_cue != views.front().flow_cue)
      throw InvalidArgument("track-video: '" + views[i].video.string() + "' asks for other image cues than '" +
                            views.front().video.string() + "' (every view takes the same cues)");
    if (views[i].silhouette_cue) silhouettes.push_back(out[i].silhouettes);
    if (views[i].flow_cue) grey.push_back(out[i].grey);
  }
  std::vector<StereoSequence> clouds;
  if (stereo) {
    const size_t pairs = out.size() / 2;
    for (size_t p = 0; p < pairs; ++p) {
      const size_t l = 2 * p, rgt = 2 * p + 1;
      const std::string tag = "stereo " + std::to_string(p + 1) + "/" + std::to_string(pairs);
      clouds.push_back(stereo_clouds_from_videos(
          views[l].video, views[rgt].video, out[l].camera, out[rgt].camera, *stereo, &out[l].keypoints, out[l].frames,
          [&](int done, int total) {
            if (progress) progress(tag, done, total);
          },
          views[l].first_frame));
    }
  }
  ImageCues cues;
  cues.silhouettes = silhouettes;
  cues.frames = grey;
  cues.stereo = clouds;
  const auto t2 = Clock::now();
  TrackResult track_result = track(prior, keypoints, cues, tracker_options, [&](int f, int n, const FrameReport&) {
    if (progress) progress("track", f + 1, n);
  });
  const double track_seconds = seconds_since(t2);
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].track = track_result;
    out[i].track_seconds = track_seconds;
    out[i].total_seconds += track_seconds;
    finish_view(out[i], views[i], i);
  }
  return out;
}

CalibratedCamera camera_for_frame_size(const CalibratedCamera& camera, int width, int height, const std::string& video) {
  CalibratedCamera out = camera;
  PinholeCamera& k = out.camera;
  const int dw = width - k.width, dh = height - k.height;
  const double sx = static_cast<double>(width) / k.width, sy = static_cast<double>(height) / k.height;
  if (std::abs(dw) <= 16 && std::abs(dh) <= 16) {
    // Codec padding to whole 16-pixel macroblocks (1088 coded, 1080 shown): same pixels.
    k.width = width;
    k.height = height;
  } else if (std::abs(sx / sy - 1) < 0.01) {
    // The same view at another resolution: intrinsics scale with the image.
    k.fx *= sx, k.cx *= sx, k.fy *= sy, k.cy *= sy;
    k.width = width;
    k.height = height;
  } else {
    throw InvalidArgument("'" + video + "' is " + std::to_string(width) + "x" + std::to_string(height) + " but camera '" +
                          camera.name + "' is calibrated for " + std::to_string(camera.camera.width) + "x" +
                          std::to_string(camera.camera.height));
  }
  return out;
}

CalibratedCamera camera_for_video(const std::vector<CalibratedCamera>& cameras, const std::filesystem::path& video,
                                  const std::string& calibration_file) {
  const std::string want = normalised_name(video.stem().string());
  std::string names;
  for (const CalibratedCamera& c : cameras) {
    if (normalised_name(c.name) == want) return c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw InvalidArgument("'" + calibration_file + "' has no camera named like video '" + video.string() + "' (cameras: " + names +
                        "; name each with --camera-name, in the order of the videos)");
}

std::string video_report_json(const VideoTrackResult& r, const TrackingPrior& prior, const TrackerOptions& t, const VideoTrackOptions& o) {
  return video_report_json(r, track_report_json(r.track, prior, t), o);
}

std::string video_report_json(const VideoTrackResult& r, const std::string& tracker_report, const VideoTrackOptions& o) {
  nlohmann::json j;
  j["video"] = o.video.string();
  j["first_frame"] = o.first_frame;
  j["frames"] = r.frames;
  j["video_fps"] = r.keypoints.fps;
  j["fps"] = r.fps;
  j["detector_fps"] = r.detector_fps;
  j["detector"] = o.detector;
  j["detector_share"] = r.total_seconds > 0 ? (r.decode_seconds + r.detect_seconds) / r.total_seconds : 0.0;
  j["seconds"] = {{"total", r.total_seconds}, {"decode", r.decode_seconds}, {"detect", r.detect_seconds}, {"track", r.track_seconds}};
  j["failed_frames"] = r.track.failed_frames;
  j["person_missing_frames"] = r.person_missing_frames;
  j["mean_reprojection_px"] = r.mean_reprojection_px;
  j["camera"] = r.camera.name;
  j["focal_px"] = {r.camera.camera.fx, r.camera.camera.fy};
  j["tracker"] = nlohmann::json::parse(tracker_report);
  return j.dump(2) + "\n";
}

void write_overlay_video(const std::filesystem::path& path, const VideoTrackResult& r, const VideoTrackOptions& o,
                         const std::filesystem::path& still_png) {
  if (path.empty() && still_png.empty()) return;
  VideoSource source(o.video, o.folder_fps);
  source.seek(o.first_frame);
  const Resize resize = plan_resize(source.width(), source.height(), o.resize_width, o.resize_height);
  const int out_w = resize.active ? resize.width : source.width(), out_h = resize.active ? resize.height : source.height();
  // cv::VideoWriter picks the container from the extension: the temporary keeps it.
  const std::filesystem::path tmp =
      path.empty() ? std::filesystem::path() : path.parent_path() / ("." + path.stem().string() + ".partial" + path.extension().string());
  {
    std::unique_ptr<VideoWriter> writer;
    if (!path.empty()) writer = std::make_unique<VideoWriter>(tmp, out_w, out_h, r.keypoints.fps);
    // Skeleton edges between common keypoints.
    const std::vector<std::pair<Keypoint, Keypoint>> bones = {
        {Keypoint::LeftHip, Keypoint::LeftKnee},         {Keypoint::LeftKnee, Keypoint::LeftAnkle},
        {Keypoint::LeftAnkle, Keypoint::LeftToe},        {Keypoint::RightHip, Keypoint::RightKnee},
        {Keypoint::RightKnee, Keypoint::RightAnkle},     {Keypoint::RightAnkle, Keypoint::RightToe},
        {Keypoint::LeftHip, Keypoint::RightHip},         {Keypoint::Pelvis, Keypoint::Chest},
        {Keypoint::Chest, Keypoint::Neck},               {Keypoint::Neck, Keypoint::Head},
        {Keypoint::Neck, Keypoint::LeftShoulder},        {Keypoint::Neck, Keypoint::RightShoulder},
        {Keypoint::LeftShoulder, Keypoint::LeftElbow},   {Keypoint::LeftElbow, Keypoint::LeftWrist},
        {Keypoint::RightShoulder, Keypoint::RightElbow}, {Keypoint::RightElbow, Keypoint::RightWrist},
        {Keypoint::LeftShoulder, Keypoint::LeftHip},     {Keypoint::RightShoulder, Keypoint::RightHip}};
    const auto proj_kp = r.projections.keypoints();
    auto column = [&](Keypoint k) {
      for (size_t c = 0; c < proj_kp.size(); ++c)
        if (proj_kp[c] == k) return static_cast<int>(c);
      return -1;
    };
    const double scale = std::max(1.0, std::min(out_w, out_h) / 480.0);
    const int thick = static_cast<int>(std::lround(2 * scale));
    // Drawn in the distorted image the video shows.
    auto to_image = [&](double u, double v) {
      const Eigen::Vector2d p = r.camera.distort_pixel({u, v});
      return cv::Point(cvRound(p.x()), cvRound(p.y()));
    };
    Image image;
    for (int f = 0; f < r.frames && source.read(&image); ++f) {
      apply_resize(resize, &image);
      cv::Mat m(image.height, image.width, CV_8UC3, image.bgr.data());
      for (int j = 0; j < r.keypoints.num_joints(); ++j)
        if (r.keypoints.observed(f, j))
          cv::circle(m, to_image(r.keypoints.u(f, j), r.keypoints.v(f, j)), static_cast<int>(4 * scale), cv::Scalar(0, 255, 255), thick);
      if (f < r.projections.num_frames())
        for (const auto& [a, b] : bones) {
          const int ca = column(a), cb = column(b);
          if (ca < 0 || cb < 0 || !r.projections.observed(f, ca) || !r.projections.observed(f, cb)) continue;
          cv::line(m, to_image(r.projections.u(f, ca), r.projections.v(f, ca)), to_image(r.projections.u(f, cb), r.projections.v(f, cb)),
                   cv::Scalar(0, 0, 255), thick, cv::LINE_AA);
        }
      cv::putText(m, "frame " + std::to_string(o.first_frame + f), cv::Point(10, static_cast<int>(30 * scale)), cv::FONT_HERSHEY_SIMPLEX,
                  0.8 * scale, cv::Scalar(255, 255, 255), thick);
      if (writer) writer->write(image.view());
      if (!still_png.empty() && f == r.frames / 2) {
        std::vector<std::uint8_t> png;
        if (!cv::imencode(".png", m, png)) throw IoError("'" + still_png.string() + "': cannot encode the overlay frame");
        write_file_atomic(still_png, std::string(png.begin(), png.end()));
      }
    }
    if (writer) writer->close();
  }
  if (path.empty()) return;
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError("'" + path.string() + "': cannot write the overlay video");
  }
}

}  // namespace priortrack::video
