// Camera calibrations (calibration/calibration.h): Pose2Sim TOML, OpenCV YAML, lens undistortion,
// the guessed camera; the real Pose2Sim capture reprojected through its calibration.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>
#include <sstream>

#include "priortrack/calibration/calibration.h"
#include "priortrack/core/error.h"
#include "priortrack/track/openpose.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;

const char* kToml = R"([cam_a]
name = "cam_a"
size = [ 1088.0, 1920.0]
matrix = [ [ 1600.0, 0.0, 540.0], [ 0.0, 1610.0, 950.0], [ 0.0, 0.0, 1.0]]
distortions = [ -0.01, 0.002, 1e-4, -2e-4]
rotation = [ 0.0, 0.0, 1.5707963267948966]
translation = [ 0.1, -0.2, 3.0]
fisheye = false

[cam_b]   # second camera
name = "cam_b"
size = [ 640, 480]
matrix = [ [ 500.0, 0.0, 320.0],
           [ 0.0, 500.0, 240.0],
           [ 0.0, 0.0, 1.0]]
distortions = [ 0.0, 0.0, 0.0, 0.0]
rotation = [ 0.0, 0.0, 0.0]
translation = [ 0.0, 0.0, 0.0]
fisheye = false

[metadata]
adjusted = false
error = 0.0
)";

TEST(Pose2SimToml, CamerasInFileOrderWithUnitsConverted) {
  const auto cams = parse_pose2sim_toml(kToml, "calib.toml");
  ASSERT_EQ(cams.size(), 2u) << "[metadata] is not a camera";
  const CalibratedCamera& a = cams[0];
  EXPECT_EQ(a.name, "cam_a");
  EXPECT_EQ(a.camera.width, 1088);
  EXPECT_EQ(a.camera.height, 1920);
  EXPECT_DOUBLE_EQ(a.camera.fy, 1610.0);
  EXPECT_TRUE(a.camera.camera_t_world.isApprox(Eigen::Vector3d(100, -200, 3000))) << "metres -> mm";
  // Rodrigues (0, 0, pi/2): world +X goes to camera +Y.
  EXPECT_TRUE((a.camera.camera_R_world * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_DOUBLE_EQ(a.distortion.p2, -2e-4);
  EXPECT_EQ(cams[1].camera.width, 640) << "multi-line matrix";
}

TEST(Pose2SimToml, ErrorsNameFileLineAndKey) {
  std::string bad = kToml;
  bad.replace(bad.find("[ 0.1, -0.2, 3.0]"), 17, "[ 0.1, -0.2]");
  try {
    parse_pose2sim_toml(bad, "calib.toml");
    FAIL() << "two-value translation accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 7) << e.what();
    EXPECT_NE(std::string(e.what()).find("translation (m) of [cam_a]"), std::string::npos) << e.what();
  }
  std::string fisheye = kToml;
  fisheye.replace(fisheye.find("fisheye = false"), 15, "fisheye = true");
  EXPECT_THROW(parse_pose2sim_toml(fisheye, "calib.toml"), InvalidArgument);
  try {
    parse_pose2sim_toml("[cam]\nmatrix = [1, 2\nsize = 3\n", "broken.toml");
    FAIL() << "unterminated array accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), "broken.toml");
  }
}

TEST(Calibration, CameraByNameAndOpenCvYaml) {
  const fs::path dir = testing::temp_dir("video");
  std::ofstream(dir / "c.toml") << kToml;
  EXPECT_EQ(read_calibrated_camera(dir / "c.toml").name, "cam_a") << "default: the first camera";
  EXPECT_EQ(read_calibrated_camera(dir / "c.toml", "cam_b").camera.fx, 500.0);
  try {
    read_calibrated_camera(dir / "c.toml", "cam_c");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("it holds cam_a, cam_b"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "c.yml") << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                                  "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                  "   data: [ 520., 0., 322., 0., 521., 238., 0., 0., 1. ]\n"
                                  "distortion_coefficients: !!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n"
                                  "   data: [ 0.1, -0.05, 0.001, 0.002, 0.01 ]\n"
                                  "tvec: [ 0.5, 0.0, 2.0 ]\ntranslation_unit: \"m\"\n";
  const CalibratedCamera y = read_calibrated_camera(dir / "c.yml");
  EXPECT_DOUBLE_EQ(y.camera.fx, 520.0);
  EXPECT_DOUBLE_EQ(y.camera.cy, 238.0);
  EXPECT_DOUBLE_EQ(y.distortion.k3, 0.01);
  EXPECT_TRUE(y.camera.camera_t_world.isApprox(Eigen::Vector3d(500, 0, 2000)));
  std::ofstream(dir / "bad.yml") << "%YAML:1.0\n---\nimage_width: 640\n";
  EXPECT_THROW(read_calibrated_camera(dir / "bad.yml"), ParseError);
  EXPECT_THROW(read_calibrated_camera(dir / "missing.toml"), IoError);
}

TEST(LensDistortion, UndistortInvertsDistortAcrossTheImage) {
  CalibratedCamera c;
  c.camera = guess_camera_from_image_size(1088, 1920);
  c.distortion = {-0.28, 0.09, 1e-3, -5e-4, -0.01};  // a strong wide-angle lens
  double worst = 0;
  for (double u = 0; u <= 1088; u += 136)
    for (double v = 0; v <= 1920; v += 240) {
      const Eigen::Vector2d ideal(u, v);
      worst = std::max(worst, (c.undistort_pixel(c.distort_pixel(ideal)) - ideal).norm());
    }
  EXPECT_LT(worst, 1e-6) << "px";
  // The Pose2Sim phones' lens moves the corners by a fraction of a pixel only.
  const auto cams = parse_pose2sim_toml(kToml, "calib.toml");
  EXPECT_GT((cams[0].undistort_pixel({0, 0}) - Eigen::Vector2d(0, 0)).norm(), 1.0) << "distortion must do something";
}

TEST(GuessedCamera, FocalFromTheDiagonalFieldOfView) {
  const PinholeCamera c = guess_camera_from_image_size(640, 480);
  EXPECT_DOUBLE_EQ(c.cx, 320);
  EXPECT_DOUBLE_EQ(c.cy, 240);
  EXPECT_NEAR(2 * std::atan(400.0 / c.fx) * 180 / M_PI, 65.0, 1e-9);
  EXPECT_THROW(guess_camera_from_image_size(0, 480), InvalidArgument);
}

// The real capture: the reference triangulation, projected through the TOML calibration,
// lands on the undistorted OpenPose BODY_25B detections (README of the data: 14.8 px).
TEST(Pose2SimReal, ReferenceReprojectsOntoTheDetectionsOfEveryView) {
  PRIORTRACK_DATA_OR_SKIP(calib, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  PRIORTRACK_DATA_OR_SKIP(trc, "real/pose2sim-balance/reference/Balancing_for_IK.trc");
  std::ifstream in(trc);
  std::string line;
  std::vector<std::string> names;
  std::vector<double> frame49;
  for (int l = 0; std::getline(in, line); ++l) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, '\t')) cells.push_back(cell);
    if (l == 3)
      for (size_t i = 2; i < cells.size(); ++i)
        if (!cells[i].empty() && cells[i] != "\r") names.push_back(cells[i]);
    if (l == 5 + 49)
      for (size_t i = 2; i < cells.size(); ++i) frame49.push_back(std::stod(cells[i]));
  }
  ASSERT_EQ(names.size(), 21u);
  ASSERT_GE(frame49.size(), 63u);
  const std::vector<std::pair<std::string, std::string>> pairs{{"LShoulder", "left_shoulder"}, {"RKnee", "right_knee"},
                                                               {"LAnkle", "left_ankle"},     {"Head", "head"},
                                                               {"RWrist", "right_wrist"},    {"Neck", "neck"}};
  for (const char* cam : {"cam_01", "cam_02", "cam_03", "cam_04"}) {
    const std::string view = std::string("cam0") + cam[5];
    PRIORTRACK_DATA_OR_SKIP(pose, "real/pose2sim-balance/pose/" + view);
    OpenPoseImportOptions o;
    o.model = OpenPoseModel::Body25B;
    o.camera = read_calibrated_camera(calib, cam);
    o.fps = 60;
    const ObservationSequence obs = import_openpose(openpose_frame_files(pose), o);
    ASSERT_EQ(obs.num_frames(), 100) << cam;
    double sum = 0;
    int n = 0;
    for (const auto& [trc_name, name] : pairs) {
      const size_t k = std::find(names.begin(), names.end(), trc_name) - names.begin();
      const Eigen::Vector3d lab(frame49[3 * k + 2], frame49[3 * k], frame49[3 * k + 1]);  // README: TRC (x,y,z) = lab (z,x,y)
      const Eigen::Vector2d px = obs.camera.project(lab * 1000.0);
      const int j = static_cast<int>(std::find(obs.joint_names.begin(), obs.joint_names.end(), name) - obs.joint_names.begin());
      if (!obs.observed(49, j)) continue;
      sum += (px - Eigen::Vector2d(obs.u(49, j), obs.v(49, j))).norm();
      ++n;
    }
    ASSERT_GE(n, 4) << cam;
    EXPECT_LT(sum / n, 40.0) << cam << ": mean reprojection px of the reference; wrong axes, units or model give > 100";
  }
}

}  // namespace
}  // namespace priortrack
