// Keypoint formats (track/keypoint_formats.h), OpenPose import with explicit models, person
// selection (track/person_selection.h).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "priortrack/core/error.h"
#include "priortrack/track/openpose.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

/// A person of n points at (base + 10 i, base + 5 i), confidence 0.9.
nlohmann::json triples(int n, double base) {
  nlohmann::json k = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    k.push_back(base + 10 * i);
    k.push_back(base + 5 * i);
    k.push_back(0.9);
  }
  return k;
}

fs::path openpose_folder(const std::string& name, int values_per_person, int frames) {
  const fs::path dir = testing::temp_dir("video") / name;
  fs::create_directories(dir);
  for (int f = 0; f < frames; ++f) {
    nlohmann::json j{{"version", 1.3}, {"people", nlohmann::json::array({{{"pose_keypoints_2d", triples(values_per_person / 3, 100 + f)}}})}};
    char file[64];
    std::snprintf(file, sizeof file, "v_%012d_keypoints.json", f);
    write_text(dir / file, j.dump());
  }
  return dir;
}

TEST(OpenPoseImport, SeventyFiveValuesWithoutModelAskForIt) {
  const fs::path dir = openpose_folder("op75", 75, 2);
  OpenPoseImportOptions o;
  try {
    import_openpose(openpose_frame_files(dir), o);
    FAIL() << "75 values without --model were accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("--model body25 or --model body25b"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("v_000000000000_keypoints.json"), std::string::npos) << e.what();
  }
}

TEST(OpenPoseImport, Body25bAndBody25MapPointsByTheirOwnOrder) {
  const fs::path dir = openpose_folder("op75b", 75, 3);
  OpenPoseImportOptions o;
  o.camera.camera = guess_camera_from_image_size(1088, 1920);
  o.model = OpenPoseModel::Body25B;
  const ObservationSequence b = import_openpose(openpose_frame_files(dir), o);
  EXPECT_EQ(b.joint_set, "common");
  ASSERT_EQ(b.num_frames(), 3);
  auto col = [](const ObservationSequence& s, const std::string& n) {
    for (int j = 0; j < s.num_joints(); ++j)
      if (s.joint_names[j] == n) return j;
    return -1;
  };
  // BODY_25B: 18 = Head (top), 19 = LBigToe, 5 = LShoulder, 17 = Neck.
  for (auto [name, index] : std::vector<std::pair<std::string, int>>{{"head", 18}, {"left_toe", 19}, {"left_shoulder", 5}, {"neck", 17}}) {
    const int j = col(b, name);
    ASSERT_GE(j, 0) << name;
    EXPECT_DOUBLE_EQ(b.u(1, j), 101 + 10 * index) << name;
    EXPECT_DOUBLE_EQ(b.v(1, j), 101 + 5 * index) << name;
  }
  o.model = OpenPoseModel::Body25;
  const ObservationSequence a = import_openpose(openpose_frame_files(dir), o);
  EXPECT_EQ(a.joint_set, "body25");
  // BODY_25: 5 = LShoulder too, but 8 = MidHip and 17 = REar (no common keypoint).
  EXPECT_DOUBLE_EQ(a.u(0, col(a, "LShoulder")), 100 + 50);
  EXPECT_DOUBLE_EQ(a.u(0, col(a, "MidHip")), 100 + 80);
  EXPECT_DOUBLE_EQ(a.u(0, col(a, "RHeel")), 100 + 240);
}

TEST(OpenPoseImport, FiftyFourValuesAreCocoWithoutAModel) {
  const fs::path dir = openpose_folder("op54", 54, 2);
  OpenPoseImportOptions o;
  const ObservationSequence s = import_openpose(openpose_frame_files(dir), o);
  EXPECT_EQ(s.num_joints(), 18);
  EXPECT_EQ(s.joint_names[1], "Neck");
  o.model = OpenPoseModel::Body25B;
  EXPECT_THROW(import_openpose(openpose_frame_files(dir), o), ParseError) << "54 values read as BODY_25B";
}

TEST(CocoKeypoints, ResultsListFramesByImageIdAndLargestPerson) {
  const fs::path p = testing::temp_dir("video") / "coco.json";
  nlohmann::json list = nlohmann::json::array();
  // image 7 first in the file but after image 3 in time; in image 3 a small and a large person.
  list.push_back({{"image_id", 7}, {"category_id", 1}, {"keypoints", triples(17, 300)}, {"score", 0.8}});
  nlohmann::json small = triples(17, 10);
  for (size_t i = 0; i < small.size(); i += 3) small[i] = 10.0 + 0.1 * static_cast<double>(i), small[i + 1] = 10.0;
  list.push_back({{"image_id", 3}, {"category_id", 1}, {"keypoints", small}, {"score", 0.95}});
  list.push_back({{"image_id", 3}, {"category_id", 1}, {"keypoints", triples(17, 295)}, {"score", 0.7}});
  write_text(p, list.dump());
  const KeypointFrames k = read_coco_keypoints(p);
  ASSERT_EQ(k.num_frames(), 2);
  EXPECT_EQ(k.frames[0].size(), 2u) << "image 3 holds two people";
  const std::vector<int> who = select_person(k.frames, PersonSelection{}, p.string());
  ASSERT_EQ(who[0], 1) << "the largest person of the first frame";
  ASSERT_EQ(who[1], 0);
  const ObservationSequence s = to_observations(k, who, guess_camera_from_image_size(640, 480), 25, 0.05);
  EXPECT_EQ(s.joint_set, "coco17");
  EXPECT_DOUBLE_EQ(s.u(0, 0), 295);
  EXPECT_DOUBLE_EQ(s.u(1, 16), 300 + 160);
}

TEST(CocoKeypoints, PoseTrackLayoutAndErrorsNameTheFile) {
  const fs::path p = testing::temp_dir("video") / "posetrack.json";
  nlohmann::json j{{"images", {{{"id", 11}, {"frame_id", 1}}, {{"id", 10}, {"frame_id", 0}}}},
                   {"annotations", {{{"image_id", 11}, {"keypoints", triples(17, 50)}, {"track_id", 4}}}}};
  write_text(p, j.dump());
  const KeypointFrames k = read_coco_keypoints(p);
  ASSERT_EQ(k.num_frames(), 2);
  EXPECT_TRUE(k.frames[0].empty()) << "image 10 (frame 0) has nobody";
  EXPECT_EQ(k.frames[1].at(0).track_id, 4);
  j["annotations"][0]["keypoints"] = triples(16, 50);
  write_text(p, j.dump());
  try {
    read_coco_keypoints(p);
    FAIL() << "16 keypoints accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("posetrack.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("51 values"), std::string::npos) << e.what();
  }
}

TEST(MediaPipeLandmarks, NormalisedCoordinatesScaleToPixels) {
  const fs::path p = testing::temp_dir("video") / "mp.json";
  nlohmann::json marks = nlohmann::json::array();
  for (int i = 0; i < 33; ++i) marks.push_back({{"x", 0.5}, {"y", 0.25}, {"z", 0.0}, {"visibility", i == 3 ? 0.0 : 0.8}});
  write_text(p, nlohmann::json::array({{{"landmarks", marks}}, nlohmann::json::array()}).dump());
  const KeypointFrames k = read_mediapipe_landmarks(p, 640, 480);
  ASSERT_EQ(k.num_frames(), 2);
  ASSERT_EQ(k.frames[0].size(), 1u);
  EXPECT_TRUE(k.frames[1].empty());
  const ObservationSequence s = to_observations(k, select_person(k.frames, {}, p.string()), guess_camera_from_image_size(640, 480), 30, 0.05);
  EXPECT_EQ(s.joint_set, "mediapipe33");
  EXPECT_DOUBLE_EQ(s.u(0, 0), 320);
  EXPECT_DOUBLE_EQ(s.v(0, 0), 120);
  EXPECT_EQ(s.confidence(0, 3), 0.0) << "visibility 0 is missing";
  EXPECT_DOUBLE_EQ(s.confidence(0, 4), 0.8);
}

PersonKeypoints person_at(double x, double y, double height = 200) {
  PersonKeypoints p;
  p.u.setZero(17);
  p.v.setZero(17);
  p.confidence.setConstant(17, 0.9);
  for (int i = 0; i < 17; ++i) {
    p.u[i] = x + (i % 2 ? 20 : -20);
    p.v[i] = y - height / 2 + height * i / 16.0;
  }
  return p;
}

TEST(PersonSelection, FollowsThePickedPersonWhenAnotherCrossesOrIsLarger) {
  // Person A (picked by a click) walks right 8 px/frame; B, larger, walks left and crosses A.
  std::vector<std::vector<PersonKeypoints>> frames;
  for (int f = 0; f < 40; ++f) {
    std::vector<PersonKeypoints> people{person_at(600 - 8 * f, 300, 260), person_at(200 + 8 * f, 300)};
    if (f % 2) std::swap(people[0], people[1]);    // detectors report people in any order
    if (f >= 30 && f < 33) people.erase(people.begin() + (f % 2 ? 0 : 1));  // A undetected for 3 frames
    frames.push_back(people);
  }
  PersonSelection sel = parse_person_point("200,300", "--person");
  const std::vector<int> who = select_person(frames, sel, "test");
  for (int f = 0; f < 40; ++f) {
    if (f >= 30 && f < 33) {
      EXPECT_EQ(who[f], -1) << "frame " << f << ": A is absent, B must not be taken";
      continue;
    }
    ASSERT_GE(who[f], 0) << "frame " << f;
    EXPECT_NEAR(frames[f][who[f]].u.mean(), 200 + 8 * f, 2.0) << "frame " << f << ": followed the wrong person";
  }
  // The default picks the larger person B.
  const std::vector<int> largest = select_person(frames, PersonSelection{}, "test");
  EXPECT_NEAR(frames[0][largest[0]].u.mean(), 600, 2.0);
  EXPECT_NEAR(frames[39][largest[39]].u.mean(), 600 - 8 * 39, 2.0);
}

TEST(PersonSelection, ARejectedCandidateIsMissingAndTheFollowerGoesBack) {
  // A is followed; in frame 2 the follower takes B (who stands where A was), the caller rejects
  // it (appearance): the frame is missing, and in frame 3 A is found again from frame 1's place.
  PersonFollower follower(PersonSelection{}, "test");
  EXPECT_EQ(follower.next({person_at(200, 300)}), 0);
  EXPECT_EQ(follower.next({person_at(204, 300)}), 0);
  EXPECT_EQ(follower.next({person_at(230, 300)}), 0);
  follower.reject_last();
  EXPECT_EQ(follower.frames_since_seen(), 1);
  EXPECT_NEAR(follower.last().u.mean(), person_at(204, 300).u.mean(), 1e-9) << "the follower must go back to A's last keypoints";
  // B (now far right) and A (near its old place): A.
  const int who = follower.next({person_at(330, 300), person_at(210, 300)});
  EXPECT_EQ(who, 1) << "A must be found again";
  // Rejecting that too makes it the second missing frame; a second reject without a new
  // acceptance does nothing more.
  follower.reject_last();
  follower.reject_last();
  EXPECT_EQ(follower.frames_since_seen(), 2);
}

TEST(PersonSelection, ClickOnNobodyIsAClearError) {
  std::vector<std::vector<PersonKeypoints>> frames{{person_at(100, 300)}};
  try {
    select_person(frames, parse_person_point("900,50", "--person"), "clip.mp4");
    FAIL() << "a click on nobody was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("clip.mp4: person not found in the first frame at pixel (900, 50)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_person_box("1,2,3", "--person-box"), InvalidArgument);
  EXPECT_THROW(parse_person_box("1,2,0,4", "--person-box"), InvalidArgument);
  const std::vector<int> by_box = select_person(frames, parse_person_box("60,150,80,300", "--person-box"), "clip.mp4");
  EXPECT_EQ(by_box[0], 0);
  // A large person near the box who only reaches into it is not "the person in the box": the
  // small one inside is (rendered walker in front of a real person, docs/results/video_rendered.md).
  std::vector<std::vector<PersonKeypoints>> two{{person_at(350, 300, 500), person_at(390, 420, 120)}};
  EXPECT_EQ(select_person(two, parse_person_box("340,340,100,160", "--person-box"), "clip.mp4")[0], 1);
  std::vector<std::vector<PersonKeypoints>> big_only{{person_at(350, 300, 500)}};  // IoU 0.15, a quarter inside
  try {
    select_person(big_only, parse_person_box("340,340,100,160", "--person-box"), "clip.mp4");
    ADD_FAILURE() << "a person mostly outside the box was taken for the one in it";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("person not found in the first frame"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
