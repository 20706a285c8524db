// End-to-end checks of track-video and import-openpose on the real Pose2Sim capture (issue 10):
// a few frames of a real video to BVH with every output, the report's contract keys, and bad
// input that names the file and writes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <fstream>
#include <sstream>

#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

using testing::read_json;

bool detector_installed() {
  return fs::is_directory(testing::source_dir() / "detector" / "node_modules" / "@vladmandic" / "human-models");
}

TEST(VideoCli, ImportOpenPoseBody25bWithTheCalibration) {
  PRIORTRACK_DATA_OR_SKIP(pose, "real/pose2sim-balance/pose/cam02");
  PRIORTRACK_DATA_OR_SKIP(calib, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  const fs::path dir = testing::temp_dir("video_cli");
  const auto guessed = run_cli({"import-openpose", pose.string(), "--fps", "60", "--out", (dir / "x.json").string()});
  EXPECT_NE(guessed.exit_code, 0) << "75 values imported without --model";
  EXPECT_NE(guessed.err.find("--model body25 or --model body25b"), std::string::npos) << guessed.err;
  EXPECT_FALSE(fs::exists(dir / "x.json"));
  const auto r = run_cli({"import-openpose", pose.string(), "--model", "body25b", "--camera", calib.string(), "--camera-name",
                          "cam_02", "--fps", "60", "--out", (dir / "obs.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = read_json(dir / "obs.json");
  EXPECT_EQ(j.at("joint_set"), "common");
  EXPECT_EQ(j.at("frames").size(), 100u);
  EXPECT_NEAR(j.at("camera").at("fx").get<double>(), 1673.729614265625, 1e-9) << "cam_02's intrinsics";
  EXPECT_NEAR(j.at("camera").at("camera_t_world")[2].get<double>(), 3067.5519599999994, 1e-6) << "translation in mm";
}

TEST(VideoCli, TrackTakesOneNoiseLevelPerView) {
  PRIORTRACK_DATA_OR_SKIP(calib, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  PRIORTRACK_DATA_OR_SKIP(pose1, "real/pose2sim-balance/pose/cam01");
  PRIORTRACK_DATA_OR_SKIP(skeleton, "cmu/49/49_18.amc");
  const fs::path dir = testing::temp_dir("video_cli_sigmas");
  std::vector<std::string> obs;
  for (const std::string v : {"1", "2"}) {
    obs.push_back((dir / ("cam0" + v + ".json")).string());
    const auto r = run_cli({"import-openpose", (pose1.parent_path() / ("cam0" + v)).string(), "--model", "body25b", "--camera",
                            calib.string(), "--camera-name", "cam_0" + v, "--fps", "60", "--out", obs.back()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const std::string out = (dir / "t.bvh").string(), report = (dir / "t.json").string();
  std::vector<std::string> args = {"track", "--prior", "none", "--skeleton", skeleton.string(), "--obs", obs[0], "--obs", obs[1],
                                   "--fixed-proportions", "--no-view", "--quiet", "--out", out, "--report", report};
  auto with = [&](const std::string& sigmas) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--sigma-e", sigmas});
    return run_cli(a);
  };
  const auto r = with("12,8");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = read_json(report);
  ASSERT_EQ(j.at("sigma_e_per_view").size(), 2u);
  EXPECT_DOUBLE_EQ(j.at("sigma_e_per_view")[0].get<double>(), 12.0) << "cam01's sigma_e as given";
  EXPECT_DOUBLE_EQ(j.at("sigma_e_per_view")[1].get<double>(), 8.0) << "cam02's sigma_e as given";
  EXPECT_FALSE(j.at("sigma_e_automatic").get<bool>());
  fs::remove(out);
  const auto three = with("12,8,3");
  EXPECT_NE(three.exit_code, 0) << "three values for two views";
  EXPECT_NE(three.err.find("one sigma_e_per_view entry per view (2), found 3"), std::string::npos) << three.err;
  EXPECT_FALSE(fs::exists(out));
  for (const std::string bad : {"12,,8", "12,-1", "12,x", ","}) {
    const auto e = with(bad);
    EXPECT_NE(e.exit_code, 0) << "--sigma-e " << bad;
    EXPECT_NE(e.err.find("one per --obs"), std::string::npos) << "--sigma-e " << bad << ": " << e.err;
  }
}

TEST(VideoCli, TrackVideoWritesEveryOutputOfAFewRealFrames) {
  PRIORTRACK_DATA_OR_SKIP(clip, "real/pose2sim-balance/videos/cam01.mp4");
  PRIORTRACK_DATA_OR_SKIP(calib, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  PRIORTRACK_DATA_OR_SKIP(skeleton, "cmu/07/07_01.amc");
  PRIORTRACK_SKIP_UNLESS(detector_installed()) << "MoveNet packages not installed: bash scripts/setup.sh";
  const fs::path dir = testing::temp_dir("video_cli");
  const auto r = run_cli({"track-video", "--video", clip.string(), "--frames", "10:16", "--camera", calib.string(), "--camera-name",
                          "cam_01", "--prior", "none", "--skeleton", skeleton.string(), "--out", (dir / "out.bvh").string(),
                          "--report", (dir / "report.json").string(), "--keypoints-out", (dir / "obs.json").string(),
                          "--projections-out", (dir / "proj.json").string(), "--overlay-out", (dir / "overlay.avi").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("detect: frame"), std::string::npos) << "progress lines";
  const auto rep = read_json(dir / "report.json");
  for (const char* key : {"frames", "fps", "detector_fps", "failed_frames", "mean_reprojection_px"})
    EXPECT_TRUE(rep.contains(key)) << "report lacks " << key;
  EXPECT_EQ(rep.at("frames"), 6);
  EXPECT_GT(rep.at("fps").get<double>(), 0.0);
  EXPECT_LT(rep.at("mean_reprojection_px").get<double>(), 80.0) << "tracked skeleton far from the detections";
  const auto obs = read_json(dir / "obs.json");
  EXPECT_EQ(obs.at("joint_set"), "coco17");
  EXPECT_EQ(obs.at("frames").size(), 6u);
  const auto proj = read_json(dir / "proj.json");
  EXPECT_EQ(proj.at("joint_set"), "common");
  EXPECT_EQ(proj.at("meta").at("first_frame"), 10);
  EXPECT_EQ(proj.at("frames").size(), 6u);
  EXPECT_GT(fs::file_size(dir / "overlay.avi"), 1000u);
  EXPECT_GT(fs::file_size(dir / "out.bvh"), 1000u);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << "temporary left: " << e.path();
}

TEST(VideoCli, BadInputNamesTheFileAndWritesNothing) {
  PRIORTRACK_DATA_OR_SKIP(clip, "real/pose2sim-balance/videos/cam01.mp4");
  PRIORTRACK_DATA_OR_SKIP(skeleton, "cmu/07/07_01.amc");
  const fs::path dir = testing::temp_dir("video_cli");
  const std::string out = (dir / "out.bvh").string(), report = (dir / "report.json").string();
  auto outputs_absent = [&] { return !fs::exists(out) && !fs::exists(report); };
  // A text file as the video.
  std::ofstream(dir / "notavideo.mp4") << "hello";
  auto r = run_cli({"track-video", "--video", (dir / "notavideo.mp4").string(), "--prior", "none", "--skeleton", skeleton.string(),
                    "--out", out, "--report", report});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("notavideo.mp4"), std::string::npos) << r.err;
  EXPECT_TRUE(outputs_absent());
  // A frame range past the end (the video has 100 frames).
  r = run_cli({"track-video", "--video", clip.string(), "--frames", "150:160", "--prior", "none", "--skeleton", skeleton.string(),
               "--out", out, "--report", report});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("cam01.mp4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("100 frames"), std::string::npos) << r.err;
  EXPECT_TRUE(outputs_absent());
  // A click on nobody (top-left corner) in the first frame.
  if (detector_installed()) {
    r = run_cli({"track-video", "--video", clip.string(), "--frames", "0:3", "--person", "5,5", "--prior", "none", "--skeleton",
                 skeleton.string(), "--out", out, "--report", report});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("person not found in the first frame"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("cam01.mp4"), std::string::npos) << r.err;
    EXPECT_TRUE(outputs_absent());
  }
}

TEST(VideoCli, SeveralCalibratedVideosAreTrackedTogether) {
  PRIORTRACK_DATA_OR_SKIP(clip1, "real/pose2sim-balance/videos/cam01.mp4");
  PRIORTRACK_DATA_OR_SKIP(clip3, "real/pose2sim-balance/videos/cam03.mp4");
  PRIORTRACK_DATA_OR_SKIP(calib, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  PRIORTRACK_DATA_OR_SKIP(skeleton, "cmu/49/49_18.amc");
  PRIORTRACK_SKIP_UNLESS(detector_installed()) << "MoveNet packages not installed: bash scripts/setup.sh";
  const fs::path dir = testing::temp_dir("video_cli_views");
  const std::string out = (dir / "both.bvh").string();
  // Cameras matched to the videos by name: cam01.mp4 -> cam_01, cam03.mp4 -> cam_03.
  const auto r = run_cli({"track-video", "--video", clip1.string(), "--video", clip3.string(), "--frames", "20:26", "--camera",
                          calib.string(), "--prior", "none", "--skeleton", skeleton.string(), "--out", out, "--report",
                          (dir / "report.json").string(), "--keypoints-out", (dir / "obs.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("detect 2/2: frame"), std::string::npos) << "progress per view:\n" << r.err;
  const auto rep = read_json(dir / "report.json");
  ASSERT_EQ(rep.at("views").size(), 2u);
  EXPECT_EQ(rep.at("views")[0].at("camera"), "cam_01");
  EXPECT_EQ(rep.at("views")[1].at("camera"), "cam_03");
  EXPECT_EQ(rep.at("tracker").at("views"), 2);
  for (const auto& v : rep.at("views"))
    EXPECT_LT(v.at("mean_reprojection_px").get<double>(), 80.0) << "view " << v.at("camera");
  EXPECT_TRUE(fs::exists(dir / "obs.cam_01.json") && fs::exists(dir / "obs.cam_03.json")) << "one keypoint file per view";
  EXPECT_TRUE(fs::exists(dir / "both.view.html") || r.err.find("no viewer page") != std::string::npos);

  // Bad input: no calibration, a camera name that is not in it, two videos on one camera.
  const std::string bad = (dir / "bad.bvh").string();
  auto e = run_cli({"track-video", "--video", clip1.string(), "--video", clip3.string(), "--prior", "none", "--skeleton",
                    skeleton.string(), "--out", bad});
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("--camera CALIB"), std::string::npos) << e.err;
  e = run_cli({"track-video", "--video", clip1.string(), "--video", clip3.string(), "--camera", calib.string(), "--camera-name",
               "cam_01", "--camera-name", "cam_09", "--prior", "none", "--skeleton", skeleton.string(), "--out", bad});
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("cam_09"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("cam_02"), std::string::npos) << "the calibration's names are listed: " << e.err;
  e = run_cli({"track-video", "--video", clip1.string(), "--video", clip3.string(), "--camera", calib.string(), "--camera-name",
               "cam_01", "--camera-name", "cam_01", "--prior", "none", "--skeleton", skeleton.string(), "--out", bad});
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("both map to camera 'cam_01'"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(bad));
}

// run_cli of `base` followed by `extra`.
testing::CliResult run_cli_with(std::vector<std::string> base, const std::vector<std::string>& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return run_cli(base);
}

TEST(VideoCli, TrackVideoWithSilhouetteAndFlowCues) {
  PRIORTRACK_DATA_OR_SKIP(clip, "real/pose2sim-balance/videos/cam01.mp4");
  PRIORTRACK_DATA_OR_SKIP(calib, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  PRIORTRACK_DATA_OR_SKIP(skeleton, "cmu/49/49_18.amc");
  PRIORTRACK_SKIP_UNLESS(detector_installed()) << "MoveNet packages not installed: bash scripts/setup.sh";
  const fs::path dir = testing::temp_dir("video_cli_cues");
  const std::vector<std::string> base{"track-video", "--video", clip.string(), "--frames", "10:16", "--camera", calib.string(),
                                      "--camera-name", "cam_01", "--prior", "none", "--skeleton", skeleton.string(), "--no-view"};
  auto with = [&](const std::vector<std::string>& extra) { return run_cli_with(base, extra); };
  const auto r = with({"--cues", "joints,silhouette,flow", "--out", (dir / "cues.bvh").string(), "--report", (dir / "cues.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto terms = read_json(dir / "cues.json").at("tracker").at("cost_terms_per_frame");
  EXPECT_GT(terms.at("silhouette").get<double>(), 0.0) << "the silhouette term from background subtraction of the video: " << terms;
  EXPECT_GT(terms.at("flow").get<double>(), 0.0) << "the flow term from the video's frames: " << terms;
  EXPECT_GT(terms.at("joints").get<double>(), 0.0) << terms;
  // Bad cue lists: an unknown cue, stereo with one video. Nothing is written.
  const std::string bad = (dir / "bad.bvh").string();
  auto e = with({"--cues", "joints,shading", "--out", bad});
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("unknown cue 'shading'"), std::string::npos) << e.err;
  e = with({"--cues", "joints,stereo", "--out", bad});
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("two or more --video"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(bad));
}

TEST(VideoCli, TrackVideoWithAPcaMotionModel) {
  // A pca-motion model (thesis ch. 4) through the whole pipeline, image cues included; one video only.
  PRIORTRACK_DATA_OR_SKIP(clip, "real/pose2sim-balance/videos/cam01.mp4");
  PRIORTRACK_DATA_OR_SKIP(calib, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  PRIORTRACK_DATA_OR_SKIP(walk1, "cmu/07/07_01.amc");
  PRIORTRACK_DATA_OR_SKIP(walk2, "cmu/07/07_02.amc");
  PRIORTRACK_SKIP_UNLESS(detector_installed()) << "MoveNet packages not installed: bash scripts/setup.sh";
  const fs::path dir = testing::temp_dir("video_cli_pca");
  const std::string model = (dir / "walk.pca").string();
  auto r = run_cli({"learn", "--model", "pca-motion", "--out", model, walk1.string(), walk2.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> base{"track-video", "--video", clip.string(), "--frames", "10:16", "--camera", calib.string(),
                                      "--camera-name", "cam_01", "--prior", model, "--no-view"};
  auto with = [&](const std::vector<std::string>& extra) { return run_cli_with(base, extra); };
  r = with({"--cues", "joints,silhouette,flow", "--out", (dir / "pca.bvh").string(), "--report", (dir / "pca.json").string(),
            "--projections-out", (dir / "proj.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = read_json(dir / "pca.json");
  EXPECT_EQ(report.at("frames").get<int>(), 6);
  EXPECT_EQ(report.at("tracker").at("model_type"), "pca-motion");
  const auto terms = report.at("tracker").at("cost_terms_per_frame");
  EXPECT_GT(terms.at("silhouette").get<double>(), 0.0) << terms;
  EXPECT_GT(terms.at("flow").get<double>(), 0.0) << terms;
  EXPECT_TRUE(std::isfinite(report.at("mean_reprojection_px").get<double>()));
  EXPECT_TRUE(fs::exists(dir / "pca.bvh") && fs::exists(dir / "proj.json"));
  const std::string bad = (dir / "bad.bvh").string();
  auto e = run_cli({"track-video", "--video", clip.string(), "--video", clip.string(), "--camera", calib.string(), "--prior",
                    model, "--out", bad});
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("tracks one video"), std::string::npos) << e.err;
  e = with({"--refine-focal", "--out", bad});
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("--refine-focal"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(bad));
}

// A Pose2Sim TOML calibration (Rodrigues rotation, translation in m) of the cameras of
// observation files, each named after its file's first dotted part (left.obs.json -> left).
std::string pose2sim_toml(const std::vector<fs::path>& obs_files) {
  std::ostringstream t;
  t.precision(17);
  for (const fs::path& f : obs_files) {
    const auto cam = read_json(f).at("camera");
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = cam.at("camera_R_world")[i][j].get<double>();
    const Eigen::AngleAxisd aa(R);
    const Eigen::Vector3d r = aa.angle() * aa.axis();
    const std::string name = f.filename().string().substr(0, f.filename().string().find('.'));
    t << "[" << name << "]\nname = \"" << name << "\"\nsize = [ " << cam.at("width").get<int>() << ".0, " << cam.at("height").get<int>()
      << ".0]\nmatrix = [ [ " << cam.at("fx").get<double>() << ", 0.0, " << cam.at("cx").get<double>() << "], [ 0.0, "
      << cam.at("fy").get<double>() << ", " << cam.at("cy").get<double>() << "], [ 0.0, 0.0, 1.0]]\n"
      << "distortions = [ 0.0, 0.0, 0.0, 0.0]\nrotation = [ " << r.x() << ", " << r.y() << ", " << r.z() << "]\n"
      << "translation = [ " << cam.at("camera_t_world")[0].get<double>() / 1000 << ", " << cam.at("camera_t_world")[1].get<double>() / 1000
      << ", " << cam.at("camera_t_world")[2].get<double>() / 1000 << "]\nfisheye = false\n\n";
  }
  return t.str();
}

TEST(VideoCli, TrackVideoWithStereoCueOnARenderedPair) {
  PRIORTRACK_DATA_OR_SKIP(walk, "cmu/07/07_11.amc");
  PRIORTRACK_SKIP_UNLESS(detector_installed()) << "MoveNet packages not installed: bash scripts/setup.sh";
  const fs::path dir = testing::temp_dir("video_cli_stereo");
  const auto rendered = run_cli({"render", "--mocap", walk.string() + ":0:32", "--subsample", "4", "--auto-camera", "--stereo-baseline",
                                 "500", "--no-global-motion", "--seed", "1", "--out", (dir / "pair").string()});
  ASSERT_EQ(rendered.exit_code, 0) << rendered.err;
  std::ofstream(dir / "pair.toml") << pose2sim_toml({dir / "pair" / "left.obs.json", dir / "pair" / "right.obs.json"});
  const std::vector<std::string> base{"track-video", "--video", (dir / "pair" / "left.mp4").string(), "--video",
                                      (dir / "pair" / "right.mp4").string(), "--camera", (dir / "pair.toml").string(),
                                      "--prior", "none", "--skeleton", walk.string(), "--no-view"};
  auto with = [&](const std::vector<std::string>& extra) { return run_cli_with(base, extra); };
  const auto r = with({"--frames", "2:8", "--cues", "joints,stereo", "--out", (dir / "s.bvh").string(), "--report", (dir / "s.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("stereo 1/1: frame"), std::string::npos) << "progress of the clouds:\n" << r.err;
  const auto tracker = read_json(dir / "s.json").at("tracker");
  EXPECT_GT(tracker.at("cost_terms_per_frame").at("stereo").get<double>(), 0.0) << tracker.at("cost_terms_per_frame");
  const auto points = tracker.at("per_frame").at("stereo_points");
  ASSERT_EQ(points.size(), 6u);
  for (size_t f = 0; f < points.size(); ++f) EXPECT_GT(points[f].get<int>(), 50) << "cloud points used in frame " << f;
  // The clouds are matched at the calibrated size only.
  const std::string bad = (dir / "bad.bvh").string();
  const auto e = with({"--cues", "joints,stereo", "--resize", "320x240", "--out", bad});
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("drop --resize"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(bad));
}

}  // namespace
}  // namespace priortrack
