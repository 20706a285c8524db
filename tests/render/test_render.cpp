// The renderer (render/renderer.h) on a bundled CMU walk: the silhouettes contain the
// projected joints of the observation file, the depth maps hold the body's distance, the
// video reads back with the right frame count and size, outputs are deterministic, and bad
// input leaves no partial output.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "priortrack/core/error.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/render/renderer.h"
#include "priortrack/track/observations.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RenderOptions small_options(int w, int h) {
  RenderOptions o;
  o.synth.camera_options.width = w;
  o.synth.camera_options.height = h;
  o.synth.camera_options.margin_px = 4;
  o.synth.subsample = 8;
  o.synth.seed = 3;
  return o;
}

// Largest distance (px) from an observed joint to the nearest silhouette pixel, over the frames.
double worst_joint_outside(const fs::path& dir, const std::string& name, const ObservationSequence& obs) {
  double worst = 0;
  for (int f = 0; f < obs.num_frames(); ++f) {
    char file[32];
    std::snprintf(file, sizeof file, "%06d.png", f);
    const cv::Mat sil = cv::imread((dir / (name + "_silhouette") / file).string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(sil.type(), CV_8UC1) << file;
    if (sil.empty()) return 1e9;
    // Distance of every background pixel to the body.
    cv::Mat inverted = sil == 0, distance;
    cv::distanceTransform(inverted, distance, cv::DIST_L2, 3);
    for (int k = 0; k < obs.num_joints(); ++k) {
      if (obs.confidence(f, k) <= 0) continue;
      const int u = static_cast<int>(std::floor(obs.u(f, k))), v = static_cast<int>(std::floor(obs.v(f, k)));
      if (u < 0 || v < 0 || u >= sil.cols || v >= sil.rows) continue;
      worst = std::max(worst, static_cast<double>(distance.at<float>(v, u)));
    }
  }
  return worst;
}

TEST(Render, CmuWalkSilhouettesDepthVideoAndJoints) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  const Motion m = load_motion(amc.string() + ":0:48");
  const auto dir = testing::temp_dir("render_walk") / "out";
  RenderOptions o = small_options(160, 120);
  const auto start = std::chrono::steady_clock::now();
  const RenderSummary s = render_motion(m, o, dir);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(s.frames, 6) << "48 frames, every 8th";
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.cameras[0].name, "cam");
  std::cout << "[ render ] 6 frames 160x120: " << seconds << " s in all, " << 1e3 * s.seconds_per_frame
            << " ms per frame for projection + shading\n";
  for (const char* f : {"cam.mp4", "cam.obs.json", "truth.bvh", "cam_silhouette/000005.png", "cam_depth/000000.png"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "cam_silhouette/000006.png"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().filename().string().rfind(".render-tmp", 0), 0u) << "temporary folder left: " << e.path();

  // The observation file: the synth format, the rendered camera, every joint inside (or within
  // 2 px of) its frame's silhouette.
  const ObservationSequence obs = read_observations(dir / "cam.obs.json");
  EXPECT_EQ(obs.num_frames(), 6);
  EXPECT_EQ(obs.camera.width, 160);
  EXPECT_EQ(obs.camera.height, 120);
  EXPECT_EQ(obs.joint_set, "common");
  EXPECT_GT(obs.num_joints(), 15);
  EXPECT_LE(worst_joint_outside(dir, "cam", obs), 2.0) << "a projected joint lies outside the silhouette";

  // Depth: 16-bit mm, non-zero exactly on the silhouette, near the camera-to-body distance.
  const cv::Mat depth = cv::imread((dir / "cam_depth/000002.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat sil = cv::imread((dir / "cam_silhouette/000002.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  const double distance = obs.camera.to_camera(Kinematics(m.skeleton).positions(m.frame(16)).col(0)).z();
  int foreground = 0;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const int d = depth.at<std::uint16_t>(v, u);
      ASSERT_EQ(d > 0, sil.at<std::uint8_t>(v, u) == 255) << "pixel " << u << "," << v;
      if (d == 0) continue;
      ++foreground;
      EXPECT_NEAR(d, distance, 600.0) << "pixel " << u << "," << v << ": depth far from the body";
    }
  EXPECT_GT(foreground, 300) << "the body covers a fair part of the small image";

  // The video: 6 frames of 160x120; the body's pixels differ from the background, the rest
  // is the static clutter (mp4v is lossy: mean absolute differences).
  cv::VideoCapture cap((dir / "cam.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  cv::Mat frame, first;
  while (cap.read(frame)) {
    EXPECT_EQ(frame.cols, 160);
    EXPECT_EQ(frame.rows, 120);
    if (frames == 2) first = frame.clone();
    ++frames;
  }
  EXPECT_EQ(frames, 6);
  ASSERT_FALSE(first.empty());
  const RgbImage background = clutter_background(160, 120, o.synth.seed);
  const cv::Mat bg(120, 160, CV_8UC3, const_cast<std::uint8_t*>(background.bgr.data()));
  cv::Mat diff;
  cv::absdiff(first, bg, diff);
  cv::Mat grey;
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  const double outside = cv::mean(grey, sil == 0)[0], inside = cv::mean(grey, sil == 255)[0];
  EXPECT_LT(outside, 12.0) << "the background is not the clutter";
  EXPECT_GT(inside, 2.0 * outside + 10.0) << "the body is not drawn";

  // truth.bvh is the rendered (subsampled) motion.
  const Motion truth = load_motion((dir / "truth.bvh").string());
  EXPECT_EQ(truth.num_frames(), 6);

  // Deterministic: a second run writes the same joints and masks.
  const auto again = testing::temp_dir("render_walk_again") / "out";
  render_motion(m, o, again);
  EXPECT_EQ(slurp(dir / "cam.obs.json"), slurp(again / "cam.obs.json"));
  EXPECT_EQ(slurp(dir / "cam_silhouette/000003.png"), slurp(again / "cam_silhouette/000003.png"));
  // And re-rendering into the same folder replaces the outputs.
  EXPECT_NO_THROW(render_motion(m, o, dir));
  EXPECT_TRUE(fs::exists(dir / "cam.mp4"));
}

TEST(Render, SeveralNamedCamerasAndAnIClonBody) {
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/07/007_01.bvh");
  const Motion m = load_motion(bvh.string() + ":1:13");
  // Two cameras from the automatic one: the second turned about the vertical.
  RenderOptions o = small_options(96, 72);
  o.synth.subsample = 4;
  const ObservationSequence auto_obs = synthesize_observations(m, o.synth);
  PinholeCamera left = auto_obs.camera, right = auto_obs.camera;
  right.cx -= 10;
  o.cameras = {{"left", left}, {"right", right}};
  const auto dir = testing::temp_dir("render_two") / "out";
  const RenderSummary s = render_motion(m, o, dir);
  EXPECT_EQ(s.frames, 3);
  for (const std::string name : {"left", "right"}) {
    EXPECT_TRUE(fs::exists(dir / (name + ".mp4"))) << name;
    const ObservationSequence obs = read_observations(dir / (name + ".obs.json"));
    EXPECT_EQ(obs.camera.cx, (name == "left" ? left : right).cx);
    EXPECT_LE(worst_joint_outside(dir, name, obs), 2.5) << name << ": iClone joints outside the silhouette";
  }
}

TEST(Render, StereoPairHasTheDisparityOfItsBaseline) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  const Motion m = load_motion(amc.string() + ":0:8");
  RenderOptions o = small_options(160, 120);
  o.stereo_baseline_mm = 150;
  const auto dir = testing::temp_dir("render_stereo") / "out";
  const RenderSummary s = render_motion(m, o, dir);
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[0].name, "left");
  EXPECT_EQ(s.cameras[1].name, "right");
  const PinholeCamera& left = s.cameras[0].camera;
  EXPECT_NEAR((s.cameras[1].camera.center_world() - left.center_world()).norm(), 150.0, 1e-9);
  EXPECT_NEAR((s.cameras[1].camera.center_world() - left.center_world()).dot(left.camera_R_world.row(0).transpose()), 150.0, 1e-9)
      << "the right camera sits along the left one's +x";
  // Row by row, the body's pixels shift left in the right image by fx B / Z (mean over the mask).
  const cv::Mat l = cv::imread((dir / "left_silhouette/000000.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat r = cv::imread((dir / "right_silhouette/000000.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat d = cv::imread((dir / "left_depth/000000.png").string(), cv::IMREAD_UNCHANGED);
  double shift = 0, expected = 0;
  int rows = 0;
  for (int v = 0; v < l.rows; ++v) {
    double sl = 0, sr = 0, z = 0;
    int nl = 0, nr = 0;
    for (int u = 0; u < l.cols; ++u) {
      if (l.at<std::uint8_t>(v, u)) sl += u, ++nl, z += d.at<std::uint16_t>(v, u);
      if (r.at<std::uint8_t>(v, u)) sr += u, ++nr;
    }
    if (nl < 3 || nr < 3) continue;
    shift += sl / nl - sr / nr;
    expected += left.fx * 150.0 / (z / nl);
    ++rows;
  }
  ASSERT_GT(rows, 20);
  std::cout << "[ render ] stereo: mean silhouette shift " << shift / rows << " px, fx B / Z " << expected / rows << " px\n";
  EXPECT_NEAR(shift / rows, expected / rows, 0.25 * expected / rows + 0.5) << "disparity of the rendered pair";
  RenderOptions bad = o;
  bad.cameras = {{"c", left}};
  EXPECT_THROW(render_motion(m, bad, dir), InvalidArgument) << "a baseline with explicit cameras";
}

TEST(Render, AnotherPersonEntersInFrontAndHidesTheMainOne) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  PRIORTRACK_DATA_OR_SKIP(other_amc, "cmu/07/07_01.amc");
  const Motion m = load_motion(amc.string() + ":0:48");
  const auto base = testing::temp_dir("render_others");
  RenderOptions alone = small_options(160, 120);
  const RenderSummary s1 = render_motion(m, alone, base / "alone");
  // A second walker enters at frame 2, 1.2 m nearer the camera than the main one.
  RenderOptions crowd = alone;
  crowd.cameras = s1.cameras;  // the same camera (the automatic one frames the main person)
  ScenePerson p;
  p.motion = load_motion(other_amc.string() + ":0:48");
  p.first_frame = 2;
  p.offset_mm = -1200.0 * s1.cameras[0].camera.view_direction_world();
  crowd.others.push_back(p);
  const RenderSummary s2 = render_motion(m, crowd, base / "crowd");
  ASSERT_EQ(s2.frames, s1.frames);
  // The outputs of the main person: the same 2D joints and truth.
  EXPECT_EQ(slurp(base / "alone/cam.obs.json"), slurp(base / "crowd/cam.obs.json"));
  EXPECT_EQ(slurp(base / "alone/truth.bvh"), slurp(base / "crowd/truth.bvh"));
  int hidden = 0, other_pixels = 0;
  for (int f = 0; f < s1.frames; ++f) {
    char file[32];
    std::snprintf(file, sizeof file, "%06d.png", f);
    const cv::Mat sa = cv::imread((base / "alone/cam_silhouette" / file).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat sc = cv::imread((base / "crowd/cam_silhouette" / file).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat da = cv::imread((base / "alone/cam_depth" / file).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat dc = cv::imread((base / "crowd/cam_depth" / file).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(sa.empty() || sc.empty() || da.empty() || dc.empty()) << file;
    if (f < 2) {  // before the other person enters: the same images
      EXPECT_EQ(cv::countNonZero(sa != sc), 0) << "silhouette of frame " << f << " before the other person enters";
      EXPECT_EQ(cv::countNonZero(da != dc), 0) << "depth of frame " << f << " before the other person enters";
      continue;
    }
    // The main person's silhouette is its visible part: never more than alone; where the
    // other person covers it, the depth is the nearer one.
    EXPECT_EQ(cv::countNonZero(sc & ~sa), 0) << "frame " << f << ": the silhouette grew";
    for (int v = 0; v < sa.rows; ++v)
      for (int u = 0; u < sa.cols; ++u) {
        const int a = da.at<std::uint16_t>(v, u), c = dc.at<std::uint16_t>(v, u);
        if (sa.at<std::uint8_t>(v, u) && !sc.at<std::uint8_t>(v, u)) {
          ++hidden;
          EXPECT_GT(c, 0) << "frame " << f << " pixel " << u << "," << v << ": hidden but no depth";
          EXPECT_LT(c, a) << "frame " << f << " pixel " << u << "," << v << ": hidden by something farther";
        }
        if (!sa.at<std::uint8_t>(v, u) && c > 0) ++other_pixels;
      }
  }
  EXPECT_GT(other_pixels, 500) << "the other person is not drawn";
  EXPECT_GT(hidden, 20) << "the nearer person never hides the main one";
  // Bad other people are refused before anything is written.
  RenderOptions bad = crowd;
  bad.others[0].first_frame = -1;
  EXPECT_THROW(render_motion(m, bad, base / "bad"), InvalidArgument);
  bad = crowd;
  bad.others[0].offset_mm.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(render_motion(m, bad, base / "bad"), InvalidArgument);
  EXPECT_FALSE(fs::exists(base / "bad"));
}

TEST(Render, BadInputLeavesNothing) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  const Motion m = load_motion(amc.string() + ":0:8");
  const auto base = testing::temp_dir("render_bad");
  RenderOptions o = small_options(64, 48);
  EXPECT_THROW(render_motion(m, o, ""), InvalidArgument);
  RenderOptions bad_name = o;
  bad_name.cameras = {{"../up", PinholeCamera{}}};
  EXPECT_THROW(render_motion(m, bad_name, base / "a"), InvalidArgument);
  RenderOptions twice = o;
  twice.cameras = {{"c", PinholeCamera{}}, {"c", PinholeCamera{}}};
  EXPECT_THROW(render_motion(m, twice, base / "a"), InvalidArgument);
  RenderOptions missing_bg = o;
  missing_bg.background = base / "no_such.png";
  EXPECT_THROW(render_motion(m, missing_bg, base / "b"), IoError);
  EXPECT_FALSE(fs::exists(base / "b")) << "a failed run left its folder";
  RenderOptions bad_joints = o;
  bad_joints.synth.joints = "left_knee,left_tail";
  EXPECT_THROW(render_motion(m, bad_joints, base / "c"), InvalidArgument);
  EXPECT_FALSE(fs::exists(base / "c"));
  std::ofstream(base / "file") << "x";
  EXPECT_THROW(render_motion(m, o, base / "file"), IoError);
}

TEST(Render, BackgroundImageAndSpeedAt640x480) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  const Motion m = load_motion(amc.string() + ":0:3");
  const auto base = testing::temp_dir("render_vga");
  // A background image of another size is resized to the camera's.
  cv::Mat img(50, 70, CV_8UC3, cv::Scalar(10, 200, 30));
  ASSERT_TRUE(cv::imwrite((base / "bg.png").string(), img));
  RenderOptions o = small_options(640, 480);
  o.synth.subsample = 1;
  o.background = base / "bg.png";
  const RenderSummary s = render_motion(m, o, base / "out");
  EXPECT_EQ(s.frames, 3);
  std::cout << "[ render ] 640x480: " << 1e3 * s.seconds_per_frame << " ms per frame for projection + shading, "
            << 1e3 * s.seconds_total / s.frames << " ms per frame with the files\n";
  EXPECT_LT(s.seconds_per_frame, 1.0) << "rendering a VGA frame must stay well under a second";
  cv::VideoCapture cap((base / "out/cam.mp4").string(), cv::CAP_FFMPEG);
  cv::Mat frame;
  ASSERT_TRUE(cap.read(frame));
  EXPECT_EQ(frame.cols, 640);
  EXPECT_NEAR(frame.at<cv::Vec3b>(2, 2)[1], 200, 12) << "the corner shows the (green) background image";
}

}  // namespace
}  // namespace priortrack
