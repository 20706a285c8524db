// The video front end (video/): reading videos and image folders, the Lucas-Kanade point
// tracker from clicks, the MoveNet detector on real frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <array>
#include <random>

#include "priortrack/core/error.h"
#include "priortrack/track/openpose.h"
#include "priortrack/video/appearance.h"
#include "priortrack/video/pose_detector.h"
#include "priortrack/video/point_tracker.h"
#include "priortrack/video/video_source.h"
#include "support/test_support.h"

namespace priortrack::video {
namespace {

namespace fs = std::filesystem;

/// A textured frame (fixed-seed noise, smoothed by 2x2 blocks) with bright 13x13 squares at the
/// given points, each marked differently (square 0: a dark centre; the others: a dark bar, as
/// two joints look different); `hide` blanks square k with the background.
Image synthetic_frame(int w, int h, const std::vector<Eigen::Vector2d>& squares, int hide = -1) {
  Image im;
  im.width = w;
  im.height = h;
  im.bgr.resize(static_cast<size_t>(w) * h * 3);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> noise(40, 120);
  for (int y = 0; y < h; y += 2)
    for (int x = 0; x < w; x += 2) {
      const auto value = static_cast<std::uint8_t>(noise(rng));
      for (int dy = 0; dy < 2 && y + dy < h; ++dy)
        for (int dx = 0; dx < 2 && x + dx < w; ++dx)
          for (int c = 0; c < 3; ++c) im.bgr[(static_cast<size_t>(y + dy) * w + x + dx) * 3 + c] = value;
    }
  for (size_t k = 0; k < squares.size(); ++k) {
    if (static_cast<int>(k) == hide) continue;
    const int cx = static_cast<int>(std::lround(squares[k].x())), cy = static_cast<int>(std::lround(squares[k].y()));
    for (int y = cy - 6; y <= cy + 6; ++y)
      for (int x = cx - 6; x <= cx + 6; ++x) {
        if (x < 0 || y < 0 || x >= w || y >= h) continue;
        const bool centre = k == 0 ? std::abs(x - cx) <= 2 && std::abs(y - cy) <= 2 : std::abs(y - cy) <= 1 && std::abs(x - cx) <= 5;
        const std::uint8_t v = centre ? 20 : 250;
        for (int c = 0; c < 3; ++c) im.bgr[(static_cast<size_t>(y) * w + x) * 3 + c] = v;
      }
  }
  return im;
}

TEST(PointTracker, FollowsClickedPointsAndLostPointsBecomeMissing) {
  // Two squares move 2 px/frame; square 1 is hidden in frames 8..11 and comes back. Both
  // trackers: Lucas-Kanade with the forward-backward check, and CSRT.
  PointClicks clicks;
  clicks.joint_set = "thesis9";
  clicks.names = {"head", "left_knee"};
  auto where = [](int f) { return std::vector<Eigen::Vector2d>{{60.0 + 2 * f, 50.0 + f}, {120.0 - 2 * f, 90.0}}; };
  clicks.u = {where(0)[0].x(), where(0)[1].x()};
  clicks.v = {where(0)[0].y(), where(0)[1].y()};
  for (const auto method : {PointTrackerOptions::Method::LucasKanade, PointTrackerOptions::Method::Csrt}) {
    const std::string name = method == PointTrackerOptions::Method::Csrt ? "csrt" : "lk";
    PointTrackerOptions o;
    o.method = method;
    PointTracker tracker(clicks, o);
    // px: LK is sub-pixel; CSRT reports an integer box that also adapts its scale.
    const double tol = method == PointTrackerOptions::Method::Csrt ? 3.0 : 1.0;
    int redetected = 0;
    for (int f = 0; f < 20; ++f) {
      const bool hidden = f >= 8 && f < 12;
      const Image im = synthetic_frame(200, 150, where(f), hidden ? 1 : -1);
      const PersonKeypoints p = tracker.track(im.view());
      ASSERT_EQ(p.size(), 2) << name;
      EXPECT_EQ(p.confidence[0], 1.0) << name << " frame " << f << ": the visible square 0 was lost";
      EXPECT_NEAR(p.u[0], where(f)[0].x(), tol) << name << " frame " << f;
      EXPECT_NEAR(p.v[0], where(f)[0].y(), tol) << name << " frame " << f;
      if (hidden) {
        EXPECT_EQ(p.confidence[1], 0.0) << name << " frame " << f << ": a hidden point must be missing, not guessed";
      } else if (p.confidence[1] > 0) {
        EXPECT_NEAR(p.u[1], where(f)[1].x(), 1.5 * tol) << name << " frame " << f << ": a tracked point must be right";
        redetected += f >= 12;
      }
    }
    EXPECT_GE(redetected, 6) << name << ": square 1 must be re-detected after it reappears (frames 12..19)";
  }
  PointTrackerOptions bad;
  bad.csrt_box_px = 4;
  EXPECT_FALSE(bad.IsValid());
}

/// A 320x240 grey frame with a person-sized torso rectangle of the given colour (BGR) at
/// x = 100..140, y = 60..140, lit by `light` (a multiplier), with fixed-seed noise.
Image torso_frame(const std::array<int, 3>& colour, double light, int seed) {
  Image im;
  im.width = 320;
  im.height = 240;
  im.bgr.assign(static_cast<size_t>(320) * 240 * 3, 128);
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_int_distribution<int> noise(-12, 12);
  for (int y = 60; y < 140; ++y)
    for (int x = 100; x < 140; ++x)
      for (int c = 0; c < 3; ++c)
        im.bgr[(static_cast<size_t>(y) * 320 + x) * 3 + c] =
            static_cast<std::uint8_t>(std::clamp(static_cast<int>(light * colour[static_cast<size_t>(c)]) + noise(rng), 0, 255));
  return im;
}

/// COCO-17 keypoints whose shoulders and hips frame that torso.
PersonKeypoints torso_person() {
  PersonKeypoints p;
  p.u.setConstant(17, 120);
  p.v.setConstant(17, 100);
  p.confidence.setConstant(17, 0.9);
  p.u[5] = 100, p.v[5] = 60, p.u[6] = 140, p.v[6] = 60;    // shoulders
  p.u[11] = 100, p.v[11] = 140, p.u[12] = 140, p.v[12] = 140;  // hips
  return p;
}

TEST(PersonAppearance, RefusesSomeoneDressedOtherwiseAndRelearnsAChangedLook) {
  const PersonKeypoints p = torso_person();
  const std::array<int, 3> red{40, 40, 200}, blue{200, 80, 30};
  PersonAppearance a;
  EXPECT_FALSE(a.distance(torso_frame(red, 1.0, 1).view(), p)) << "no model before the first update";
  ASSERT_TRUE(a.update(torso_frame(red, 1.0, 1).view(), p));
  // The same person under other light and noise: close, accepted.
  for (int f = 2; f < 8; ++f) {
    const Image im = torso_frame(red, 0.8 + 0.05 * f, f);
    const auto d = a.distance(im.view(), p);
    ASSERT_TRUE(d) << "frame " << f;
    EXPECT_LT(*d, 0.4) << "frame " << f << ": the same red torso";
    EXPECT_FALSE(a.refuses(im.view(), p)) << "frame " << f;
    a.update(im.view(), p);
  }
  // Someone in blue where the person was: refused, until relearn_after refusals in a row.
  const Image other = torso_frame(blue, 1.0, 9);
  EXPECT_GT(*a.distance(other.view(), p), 0.8);
  for (int k = 0; k < a.options().relearn_after; ++k) EXPECT_TRUE(a.refuses(other.view(), p)) << "refusal " << k;
  EXPECT_FALSE(a.refuses(other.view(), p)) << "after relearn_after refusals the model restarts";
  // A torso not seen (a hip missing) is not judged.
  PersonKeypoints half = p;
  half.confidence[11] = 0;
  EXPECT_FALSE(a.distance(other.view(), half));
  AppearanceOptions bad;
  bad.max_distance = 0;
  EXPECT_FALSE(bad.IsValid());
  EXPECT_THROW(PersonAppearance{bad}, InvalidArgument);
}

TEST(PointTracker, ClicksFileErrorsNameTheFile) {
  const fs::path dir = testing::temp_dir("video");
  std::ofstream(dir / "clicks.json") << R"({"joint_set": "thesis9", "frame": 0, "points": {"left_ankle": [10, 20], "nose": [1, 2]}})";
  try {
    read_point_clicks(dir / "clicks.json");
    FAIL() << "a point name outside thesis9 was accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("clicks.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'nose'"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "ok.json") << R"({"points": {"left_ankle": [10, 20], "head": [30.5, 2]}})";
  const PointClicks c = read_point_clicks(dir / "ok.json");
  EXPECT_EQ(c.joint_set, "thesis9");
  ASSERT_EQ(c.names.size(), 2u);
  const size_t head = std::find(c.names.begin(), c.names.end(), "head") - c.names.begin();
  ASSERT_LT(head, 2u);
  EXPECT_DOUBLE_EQ(c.u[head], 30.5);
}

TEST(VideoSource, WrittenVideoAndImageFolderReadBack) {
  const fs::path dir = testing::temp_dir("video");
  {
    VideoWriter w(dir / "clip.avi", 96, 64, 25);
    for (int f = 0; f < 5; ++f) w.write(synthetic_frame(96, 64, {{20.0 + 5 * f, 30.0}}).view());
    w.close();
  }
  VideoSource v(dir / "clip.avi");
  EXPECT_EQ(v.width(), 96);
  EXPECT_EQ(v.height(), 64);
  EXPECT_NEAR(v.fps(), 25, 1e-6);
  EXPECT_EQ(v.frame_count(), 5);
  v.seek(3);
  Image im;
  ASSERT_TRUE(v.read(&im));
  // The bright square of frame 3 is at x = 35 (MJPEG is lossy: compare brightness only).
  EXPECT_GT(im.bgr[(30 * 96 + 35 + 5) * 3], 180) << "frame 3 is not the fourth frame written";
  ASSERT_TRUE(v.read(&im));
  EXPECT_FALSE(v.read(&im)) << "5 frames written";
  EXPECT_THROW(VideoSource(dir / "missing.mp4"), IoError);
  std::ofstream(dir / "text.mp4") << "not a video";
  try {
    VideoSource bad(dir / "text.mp4");
    FAIL() << "a text file was opened as a video";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("text.mp4"), std::string::npos) << e.what();
  }
  fs::create_directories(dir / "empty");
  EXPECT_THROW(VideoSource(dir / "empty"), IoError);
}

// MoveNet on real frames of the Pose2Sim capture agrees with the shipped OpenPose detections.
TEST(MoveNetDetector, AgreesWithOpenPoseOnRealFrames) {
  PRIORTRACK_DATA_OR_SKIP(clip, "real/pose2sim-balance/videos/cam01.mp4");
  PRIORTRACK_DATA_OR_SKIP(pose, "real/pose2sim-balance/pose/cam01");
  const fs::path dir = default_detector_dir();
  PRIORTRACK_SKIP_UNLESS(fs::is_directory(dir / "node_modules" / "@vladmandic" / "human-models"))
      << "detector packages not installed in " << dir << ": bash scripts/setup.sh";
  std::unique_ptr<PoseDetector> detector = make_movenet_detector();
  OpenPoseImportOptions io;
  io.model = OpenPoseModel::Body25B;
  io.camera.camera = guess_camera_from_image_size(1088, 1920);
  const ObservationSequence op = import_openpose(openpose_frame_files(pose), io);
  VideoSource v(clip);
  Image im;
  std::optional<PersonKeypoints> previous;
  const std::vector<std::pair<int, std::string>> pairs{{5, "left_shoulder"}, {6, "right_shoulder"}, {11, "left_hip"},
                                                       {12, "right_hip"},    {13, "left_knee"},      {14, "right_knee"},
                                                       {15, "left_ankle"},   {16, "right_ankle"}};
  for (int f = 0; f < 3; ++f) {
    ASSERT_TRUE(v.read(&im));
    const std::vector<PersonKeypoints> people = detector->detect(im.view(), previous ? &*previous : nullptr);
    ASSERT_FALSE(people.empty()) << "frame " << f << ": nobody found";
    const PersonKeypoints& p = people.front();
    double sum = 0;
    int n = 0;
    for (const auto& [k, name] : pairs) {
      const int j = static_cast<int>(std::find(op.joint_names.begin(), op.joint_names.end(), name) - op.joint_names.begin());
      if (p.confidence[k] < 0.3 || !op.observed(f, j)) continue;
      sum += std::hypot(p.u[k] - op.u(f, j), p.v[k] - op.v(f, j));
      ++n;
    }
    ASSERT_GE(n, 6) << "frame " << f << ": confident points";
    EXPECT_LT(sum / n, 40.0) << "frame " << f << ": mean px from OpenPose (a person 800 px tall; a wrong person or flipped axes give > 100)";
    previous = p;
  }
}

}  // namespace
}  // namespace priortrack::video
