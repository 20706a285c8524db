// Pinhole camera, camera JSON files, up-axis / facing estimation and the synthetic camera of
// thesis ch. 7.2.1 (body/camera.h).
#include <gtest/gtest.h>

#include <fstream>
#include <numbers>
#include <random>

#include "body/test_kinematics_skeletons.h"
#include "priortrack/body/camera.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::kPi;

PinholeCamera random_camera(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PinholeCamera c;
  c.fx = 700 + 100 * u(rng);
  c.fy = 690 + 100 * u(rng);
  c.cx = 320 + 10 * u(rng);
  c.cy = 240 + 10 * u(rng);
  c.camera_R_world = so3_exp(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 2.0);
  c.camera_t_world = Eigen::Vector3d(100 * u(rng), 100 * u(rng), 3000 + 500 * u(rng));
  return c;
}

TEST(Camera, ProjectsByPinholeModel) {
  PinholeCamera c;
  c.fx = 800;
  c.fy = 780;
  c.cx = 321;
  c.cy = 239;
  c.camera_R_world = axis_rotation(1, 0.3) * axis_rotation(0, -0.2);
  c.camera_t_world = Eigen::Vector3d(10, -20, 5000);
  const Eigen::Vector3d xw(100, 200, 300);
  const Eigen::Vector3d xc = c.camera_R_world * xw + c.camera_t_world;
  EXPECT_LT((c.to_camera(xw) - xc).norm(), 1e-12);
  const Eigen::Vector2d px = c.project(xw);
  EXPECT_NEAR(px.x(), 800 * xc.x() / xc.z() + 321, 1e-9);
  EXPECT_NEAR(px.y(), 780 * xc.y() / xc.z() + 239, 1e-9);
  // The optical centre maps to the camera origin, the viewing direction to +Z.
  EXPECT_LT(c.to_camera(c.center_world()).norm(), 1e-9);
  EXPECT_LT((c.camera_R_world * c.view_direction_world() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // K [x/z; y/z; 1] reproduces the pixel.
  EXPECT_LT(((c.intrinsics() * xc / xc.z()).head<2>() - px).norm(), 1e-9);
  // A point straight ahead lands on the principal point; +Y of the camera is image down.
  const Eigen::Vector3d ahead = c.center_world() + 1000 * c.view_direction_world();
  EXPECT_LT((c.project(ahead) - Eigen::Vector2d(321, 239)).norm(), 1e-9);
  const Eigen::Vector3d down = ahead + 100 * c.camera_R_world.row(1).transpose();
  EXPECT_GT(c.project(down).y(), 239);
  const Eigen::Matrix2Xd all = c.project_all((Eigen::Matrix3Xd(3, 2) << xw, ahead).finished());
  EXPECT_LT((all.col(0) - px).norm(), 1e-12);
}

TEST(Camera, ProjectionJacobianMatchesCentralDifferences) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const PinholeCamera c = random_camera(rng);
    const Eigen::Vector3d xw = c.center_world() + c.camera_R_world.transpose() *
                                                      Eigen::Vector3d(800 * u(rng), 600 * u(rng), 2500 + 1500 * u(rng));
    Eigen::Matrix<double, 2, 3> J;
    c.project(xw, &J);
    const Eigen::MatrixXd N =
        testing::numeric_jacobian([&](const Eigen::VectorXd& x) { return Eigen::VectorXd(c.project(x)); }, xw);
    EXPECT_TRUE(testing::jacobians_match(J, N, 1e-7, "d pixel / d world, trial " + std::to_string(trial)));
    Eigen::Matrix<double, 2, 3> Jc;
    const Eigen::Vector3d xc = c.to_camera(xw);
    c.project_camera(xc, &Jc);
    const Eigen::MatrixXd Nc =
        testing::numeric_jacobian([&](const Eigen::VectorXd& x) { return Eigen::VectorXd(c.project_camera(x)); }, xc);
    EXPECT_TRUE(testing::jacobians_match(Jc, Nc, 1e-7, "d pixel / d camera point, trial " + std::to_string(trial)));
  }
}

TEST(Camera, InFrontAndInImage) {
  PinholeCamera c;  // identity pose: camera at the origin looking down world +Z
  EXPECT_TRUE(c.in_front(Eigen::Vector3d(0, 0, 1)));
  EXPECT_FALSE(c.in_front(Eigen::Vector3d(0, 0, -1)));
  EXPECT_FALSE(c.in_front(Eigen::Vector3d(0, 0, 0)));
  EXPECT_FALSE(c.in_front(Eigen::Vector3d(0, 0, 5), 10.0));
  EXPECT_TRUE(c.in_image(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(c.in_image(Eigen::Vector2d(640, 480)));
  EXPECT_FALSE(c.in_image(Eigen::Vector2d(640.001, 10)));
  EXPECT_FALSE(c.in_image(Eigen::Vector2d(10, -0.001)));
  EXPECT_FALSE(c.in_image(Eigen::Vector2d(5, 100), 10.0));
  EXPECT_TRUE(c.in_image(Eigen::Vector2d(10, 470), 10.0));
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
}

TEST(Camera, JsonRoundTripIsExact) {
  std::mt19937 rng(22);
  const PinholeCamera c = random_camera(rng);
  const auto dir = testing::temp_dir("camera");
  const auto path = dir / "cam.json";
  write_camera(path, c);
  const PinholeCamera d = read_camera(path);
  EXPECT_EQ(d.fx, c.fx);
  EXPECT_EQ(d.fy, c.fy);
  EXPECT_EQ(d.cx, c.cx);
  EXPECT_EQ(d.cy, c.cy);
  EXPECT_EQ(d.width, c.width);
  EXPECT_EQ(d.height, c.height);
  EXPECT_EQ(d.camera_R_world, c.camera_R_world);
  EXPECT_EQ(d.camera_t_world, c.camera_t_world);
  EXPECT_EQ(format_camera_json(d), format_camera_json(c));
  std::filesystem::remove_all(dir);
}

TEST(Camera, ParsesMinimalDocumentedExample) {
  // The example of docs/camera_format.md (format/version keys are optional).
  const std::string text = R"({
  "width": 640, "height": 480,
  "fx": 1000, "fy": 1000, "cx": 320, "cy": 240,
  "camera_R_world": [[1, 0, 0], [0, -1, 0], [0, 0, -1]],
  "camera_t_world": [0, 900, 5000]
})";
  const PinholeCamera c = parse_camera_json(text, "example.json");
  // Y-up world, camera 5 m away on +Z looking back at the origin: world (0, 900, 0) is the centre.
  EXPECT_LT((c.project(Eigen::Vector3d(0, 900, 0)) - Eigen::Vector2d(320, 240)).norm(), 1e-12);
  EXPECT_LT(c.project(Eigen::Vector3d(0, 1900, 0)).y(), 240);  // higher in the world = higher in the image
}

struct BadCamera {
  const char* name;
  std::string text;
  std::string key;  // must appear in the message
  int line;         // expected line (0: any)
};

std::string camera_text(const std::string& replace_from = "", const std::string& replace_to = "") {
  std::string text = R"({
  "format": "priortrack.camera",
  "version": 1,
  "width": 640,
  "height": 480,
  "fx": 812.5,
  "fy": 812.5,
  "cx": 320,
  "cy": 240,
  "camera_R_world": [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1]
  ],
  "camera_t_world": [0, 0, 4000]
}
)";
  if (!replace_from.empty()) {
    const auto pos = text.find(replace_from);
    if (pos == std::string::npos) throw std::logic_error("test fixture: '" + replace_from + "' not in camera text");
    text.replace(pos, replace_from.size(), replace_to);
  }
  return text;
}

TEST(Camera, MalformedJsonNamesFileAndKey) {
  ASSERT_NO_THROW(parse_camera_json(camera_text(), "good.json"));
  const std::vector<BadCamera> cases = {
      {"missing fx", camera_text("\"fx\": 812.5,\n", ""), "fx", 0},
      {"fy is a string", camera_text("\"fy\": 812.5", "\"fy\": \"812.5\""), "fy", 7},
      {"negative fx", camera_text("\"fx\": 812.5", "\"fx\": -3"), "fx", 6},
      {"zero width", camera_text("\"width\": 640", "\"width\": 0"), "width", 4},
      {"fractional height", camera_text("\"height\": 480", "\"height\": 480.5"), "height", 5},
      {"rotation not orthonormal", camera_text("[0, 1, 0]", "[0, 1.1, 0]"), "camera_R_world", 10},
      {"rotation is a reflection", camera_text("[0, 0, 1]", "[0, 0, -1]"), "camera_R_world", 10},
      {"rotation with 2 rows", camera_text("    [0, 1, 0],\n", ""), "camera_R_world", 10},
      {"translation with 2 entries", camera_text("[0, 0, 4000]", "[0, 4000]"), "camera_t_world", 15},
      {"unknown key", camera_text("\"cy\": 240,", "\"cy\": 240, \"skew\": 0,"), "skew", 9},
      {"wrong format", camera_text("priortrack.camera", "something.else"), "format", 2},
      {"wrong version", camera_text("\"version\": 1", "\"version\": 2"), "version", 3},
      {"syntax error", camera_text("\"cx\": 320,", "\"cx\": 320,,"), "JSON", 8},
      {"not an object", "[1, 2, 3]", "camera", 0},
  };
  for (const auto& c : cases) {
    try {
      parse_camera_json(c.text, "cams/bad.json");
      ADD_FAILURE() << c.name << ": no ParseError";
    } catch (const ParseError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("cams/bad.json"), std::string::npos) << c.name << ": " << msg;
      EXPECT_NE(msg.find(c.key), std::string::npos) << c.name << ": " << msg;
      if (c.line > 0) EXPECT_EQ(e.line(), c.line) << c.name << ": " << msg;
    }
  }
}

TEST(Camera, ReadMissingFileAndWriteInvalidCamera) {
  EXPECT_THROW(read_camera(testing::temp_dir("camera_missing") / "none.json"), IoError);
  PinholeCamera bad;
  bad.fx = 0;
  const auto dir = testing::temp_dir("camera_bad");
  EXPECT_THROW(write_camera(dir / "bad.json", bad), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.json"));
  std::filesystem::remove_all(dir);
}

// ---- up axis and facing -------------------------------------------------------------------

TEST(UpAxis, FromHeadAndFeet) {
  const Skeleton asf = testing::asf_like_skeleton();
  EXPECT_EQ(estimate_up_axis(asf), Eigen::Vector3d::UnitY());
  // The same body lying along +Z (Z-up world) after a +90 deg root rotation about X.
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(asf.num_dofs());
  pose[asf.find_dof("root.Xrotation")] = kPi / 2;
  EXPECT_EQ(estimate_up_axis(asf, &pose), Eigen::Vector3d::UnitZ());
  pose[asf.find_dof("root.Xrotation")] = kPi;  // upside down
  EXPECT_EQ(estimate_up_axis(asf, &pose), -Eigen::Vector3d::UnitY());
  EXPECT_EQ(estimate_up_axis(testing::bvh_like_skeleton()), Eigen::Vector3d::UnitY());

  Skeleton headless;
  headless.name = "headless";
  headless.add_joint(testing::make_joint("root", -1, Eigen::Vector3d::Zero(), {Channel::Xrotation}));
  headless.add_joint(testing::make_joint("lfoot", 0, Eigen::Vector3d(0, -900, 0), {}));
  try {
    estimate_up_axis(headless);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("headless"), std::string::npos) << e.what();
  }
}

Skeleton symmetric_figure() {
  using C = Channel;
  Skeleton s;
  s.name = "figure";
  s.add_joint(testing::make_joint("Hips", -1, Eigen::Vector3d(0, 950, 0),
                                  {C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(testing::make_joint("LeftUpLeg", 0, Eigen::Vector3d(90, -10, 0), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(testing::make_joint("LeftLeg", 1, Eigen::Vector3d(0, -430, 0), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(testing::make_joint("LeftFoot", 2, Eigen::Vector3d(0, -430, 0), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(testing::make_joint("RightUpLeg", 0, Eigen::Vector3d(-90, -10, 0), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(testing::make_joint("RightLeg", 4, Eigen::Vector3d(0, -430, 0), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(testing::make_joint("RightFoot", 5, Eigen::Vector3d(0, -430, 0), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(testing::make_joint("Spine", 0, Eigen::Vector3d(0, 120, 0), {C::Zrotation, C::Xrotation, C::Yrotation}));
  s.add_joint(testing::make_joint("Head", 7, Eigen::Vector3d(0, 450, 0), {C::Zrotation, C::Xrotation, C::Yrotation}));
  return s;
}

TEST(Facing, FromLeftAndRightHips) {
  const Skeleton s = symmetric_figure();
  const Kinematics fk(s);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(s.num_dofs());
  // Left hip at +X with Y up: the figure faces +Z (left x up).
  auto facing = estimate_facing(s, fk.positions(q), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(facing.has_value());
  EXPECT_LT((*facing - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // Pitched forward by 20 deg about the left-right axis: the facing does not change.
  q[s.find_dof("Hips.Xrotation")] = 0.35;
  facing = estimate_facing(s, fk.positions(q), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(facing.has_value());
  EXPECT_LT((*facing - Eigen::Vector3d::UnitZ()).norm(), 1e-12) << facing->transpose();
  // Turned by 30 deg about Y: the facing turns with it.
  q[s.find_dof("Hips.Xrotation")] = 0;
  q[s.find_dof("Hips.Yrotation")] = kPi / 6;
  facing = estimate_facing(s, fk.positions(q), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(facing.has_value());
  EXPECT_LT((*facing - Eigen::Vector3d(std::sin(kPi / 6), 0, std::cos(kPi / 6))).norm(), 1e-12) << facing->transpose();
  EXPECT_FALSE(estimate_facing(testing::bvh_like_skeleton(), Kinematics(testing::bvh_like_skeleton()).positions(
                                   Eigen::VectorXd::Zero(testing::bvh_like_skeleton().num_dofs())),
                               Eigen::Vector3d::UnitY())
                   .has_value());  // one leg, one arm: no left/right pair
}

// ---- synthetic camera ---------------------------------------------------------------------

// A walking-like point cloud: `joints` points spread around a centroid that travels `travel`
// mm along `direction` over `frames` frames, with legs swinging along `swing`.
Eigen::Matrix3Xd moving_cloud(int frames, int joints, const Eigen::Vector3d& up, const Eigen::Vector3d& direction,
                              double travel, const Eigen::Vector3d& swing, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3Xd body(3, joints);
  for (int j = 0; j < joints; ++j)
    body.col(j) = up * (900 * u(rng)) + up.cross(swing).normalized() * (150 * u(rng)) + swing * (100 * u(rng));
  Eigen::Matrix3Xd out(3, frames * joints);
  for (int t = 0; t < frames; ++t) {
    const double phase = 2 * kPi * t / 40.0;
    for (int j = 0; j < joints; ++j)
      out.col(t * joints + j) = Eigen::Vector3d(100, 950, -30).cwiseProduct(up.cwiseAbs()) +
                                direction * (travel * t / (frames - 1)) + body.col(j) +
                                swing * (j % 2 ? 350 : -350) * std::sin(phase) * (body.col(j).dot(up) < 0 ? 1 : 0);
  }
  return out;
}

void expect_synthetic_properties(const PinholeCamera& cam, const SyntheticCameraSummary& s, const Eigen::Matrix3Xd& pts,
                                 int joints, const Eigen::Vector3d& root0, const SyntheticCameraOptions& o,
                                 const std::string& what) {
  EXPECT_EQ(cam.width, 640) << what;
  EXPECT_EQ(cam.height, 480) << what;
  EXPECT_EQ(cam.fx, cam.fy) << what;
  const Eigen::Vector2d centre = cam.project(root0);
  EXPECT_NEAR(centre.x(), 320.0, 1e-9) << what;
  EXPECT_NEAR(centre.y(), 240.0, 1e-9) << what;
  double tightest = 1e300;
  for (Eigen::Index i = 0; i < pts.cols(); ++i) {
    ASSERT_TRUE(cam.in_front(pts.col(i), 1000.0)) << what << " point " << i;
    const Eigen::Vector2d px = cam.project(pts.col(i));
    ASSERT_TRUE(cam.in_image(px, o.margin_px - 1e-6)) << what << " point " << i << " at " << px.transpose();
    tightest = std::min({tightest, px.x(), 640 - px.x(), px.y(), 480 - px.y()});
  }
  EXPECT_NEAR(tightest, o.margin_px, 1e-6) << what << ": the focal length is not the largest that fits";
  EXPECT_NEAR(s.min_margin_px, tightest, 1e-9) << what;
  const Eigen::Vector3d view = cam.view_direction_world();
  EXPECT_NEAR(view.dot(o.up.normalized()), 0.0, 1e-12) << what << ": viewing direction not horizontal";
  EXPECT_LT((view - s.view_direction).norm(), 1e-12) << what;
  EXPECT_NEAR(view.dot(s.side_direction), 0.0, 1e-12) << what;
  // World up is image up.
  EXPECT_LT(cam.project(root0 + 100 * o.up.normalized()).y(), 240.0) << what;
  std::string why;
  EXPECT_TRUE(cam.IsValid(&why)) << what << ": " << why;
  (void)joints;
}

TEST(SyntheticCamera, TravellingMotionIsViewedFromTheSide) {
  std::mt19937 rng(31);
  for (const Eigen::Vector3d& up : {Eigen::Vector3d::UnitY().eval(), Eigen::Vector3d::UnitZ().eval()}) {
    const Eigen::Vector3d horiz = up.y() != 0 ? Eigen::Vector3d(std::cos(0.4), 0, std::sin(0.4))
                                              : Eigen::Vector3d(std::cos(0.4), std::sin(0.4), 0);
    const int frames = 90, joints = 15;
    const Eigen::Matrix3Xd pts = moving_cloud(frames, joints, up, horiz, 3000.0, horiz, rng);
    const Eigen::Vector3d root0 = pts.leftCols(joints).rowwise().mean() + 20 * up;
    SyntheticCameraOptions o;
    o.up = up;
    SyntheticCameraSummary s;
    const PinholeCamera cam = synthetic_camera(pts, joints, root0, o, &s);
    const std::string what = "travel, up " + std::string(up.y() != 0 ? "Y" : "Z");
    expect_synthetic_properties(cam, s, pts, joints, root0, o, what);
    EXPECT_EQ(s.basis, SyntheticCameraSummary::Basis::Travel) << what;
    EXPECT_GT(s.travel_mm, 2900.0) << what;
    EXPECT_NEAR(std::abs(s.side_direction.dot(horiz)), 1.0, 1e-3) << what;
    EXPECT_NEAR(cam.view_direction_world().dot(horiz), 0.0, 1e-3) << what;
    // The subject walks towards image right.
    EXPECT_GT(cam.project(pts.rightCols(joints).rowwise().mean()).x(), cam.project(pts.leftCols(joints).rowwise().mean()).x())
        << what;
    // Automatic distance: at least min_distance_mm.
    EXPECT_LT(std::abs((cam.center_world() - root0).dot(cam.view_direction_world()) + s.distance_mm), 1e-6) << what;
    EXPECT_GE(s.distance_mm, o.min_distance_mm) << what;
  }
}

TEST(SyntheticCamera, InPlaceMotionUsesFacingOrSpread) {
  std::mt19937 rng(32);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d facing(std::sin(1.0), 0, std::cos(1.0));
  const int frames = 80, joints = 12;
  const Eigen::Matrix3Xd pts = moving_cloud(frames, joints, up, facing, 50.0, facing, rng);  // treadmill
  const Eigen::Vector3d root0 = pts.leftCols(joints).rowwise().mean();
  SyntheticCameraOptions o;
  o.facing = facing + 0.3 * up;  // the vertical part is ignored
  o.margin_px = 30;
  o.distance_mm = 6000;
  SyntheticCameraSummary s;
  PinholeCamera cam = synthetic_camera(pts, joints, root0, o, &s);
  expect_synthetic_properties(cam, s, pts, joints, root0, o, "facing");
  EXPECT_EQ(s.basis, SyntheticCameraSummary::Basis::Facing);
  EXPECT_LT((s.side_direction - facing).norm(), 1e-12);
  EXPECT_NEAR(s.distance_mm, 6000.0, 1e-12);
  EXPECT_NEAR((cam.center_world() - root0).norm(), 6000.0, 1e-6);

  o.facing.reset();
  cam = synthetic_camera(pts, joints, root0, o, &s);
  expect_synthetic_properties(cam, s, pts, joints, root0, o, "spread");
  EXPECT_EQ(s.basis, SyntheticCameraSummary::Basis::JointSpread);
  EXPECT_NEAR(std::abs(s.side_direction.dot(facing)), 1.0, 0.05) << "leg swing defines the side";
}

TEST(SyntheticCamera, RejectsBadInput) {
  const Eigen::Matrix3Xd pts = Eigen::Matrix3Xd::Random(3, 10) * 500;
  const Eigen::Vector3d root0 = Eigen::Vector3d::Zero();
  EXPECT_THROW(synthetic_camera(pts, 3, root0), InvalidArgument);  // 10 is not a multiple of 3
  EXPECT_THROW(synthetic_camera(Eigen::Matrix3Xd(3, 0), 1, root0), InvalidArgument);
  SyntheticCameraOptions o;
  o.margin_px = 300;
  EXPECT_THROW(synthetic_camera(pts, 5, root0, o), InvalidArgument);
  o = {};
  o.up = Eigen::Vector3d::Zero();
  EXPECT_THROW(synthetic_camera(pts, 5, root0, o), InvalidArgument);
  o = {};
  o.distance_mm = 100;  // joints 500 mm away end up behind the camera
  EXPECT_THROW(synthetic_camera(pts, 5, root0, o), InvalidArgument);
  o = {};
  o.facing = Eigen::Vector3d::UnitY();  // vertical facing
  o.min_travel_mm = 1e9;
  EXPECT_THROW(synthetic_camera(pts, 5, root0, o), InvalidArgument);
}

}  // namespace
}  // namespace priortrack
