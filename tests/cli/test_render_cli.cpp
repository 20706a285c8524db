// `priortrack render` and `--joints` lists (issue 11): the outputs of a small render, the
// comma lists of `synth` and `render`, and clear errors with non-zero exits and no partial
// output for bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

using testing::read_json;

std::vector<std::string> joint_names(const fs::path& obs) {
  std::vector<std::string> names;
  const nlohmann::json file = read_json(obs);
  for (const auto& j : file.at("joints")) names.push_back(j.is_string() ? j.get<std::string>() : j.at("name").get<std::string>());
  return names;
}

TEST(RenderCli, SmallWalkWithAJointList) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  const auto dir = testing::temp_dir("render_cli") / "out";
  const auto r = run_cli({"render", "--mocap", amc.string() + ":0:16", "--subsample", "8", "--auto-camera", "--width", "64",
                          "--height", "48", "--out", dir.string(), "--joints",
                          "left_knee,right_knee,left_ankle,right_ankle,head,left_wrist", "--noise-px", "1", "--seed", "4",
                          "--volume-out", (dir.parent_path() / "body.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"cam.mp4", "cam.obs.json", "truth.bvh", "cam_silhouette/000001.png", "cam_depth/000001.png"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_EQ(joint_names(dir / "cam.obs.json"),
            (std::vector<std::string>{"left_knee", "right_knee", "left_ankle", "right_ankle", "head", "left_wrist"}));
  // The written body reads back as the render's --volume.
  const auto again = dir.parent_path() / "again";
  const auto b = run_cli({"render", "--mocap", amc.string() + ":0:8", "--subsample", "8", "--width", "64", "--height", "48",
                          "--out", again.string(), "--volume", (dir.parent_path() / "body.json").string()});
  EXPECT_EQ(b.exit_code, 0) << b.err;
  EXPECT_TRUE(fs::exists(again / "cam.mp4"));
}

TEST(RenderCli, CalibrationCamerasByName) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  PRIORTRACK_DATA_OR_SKIP(calib, "real/pose2sim-balance/calibration/Calib_qualisys.toml");
  const auto dir = testing::temp_dir("render_cli_calib");
  const auto r = run_cli({"render", "--mocap", amc.string() + ":0:8", "--subsample", "8", "--cameras", calib.string(),
                          "--camera-names", "cam_01,cam_03", "--width", "64", "--out", (dir / "out").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"cam_01.mp4", "cam_03.obs.json", "cam_03_silhouette/000000.png"}) EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "out/cam_02.mp4"));
  EXPECT_EQ(read_json(dir / "out/cam_01.obs.json").at("camera").at("width").get<int>(), 64);
  // An unknown camera: its name and the calibration's names, no output.
  const auto bad = run_cli({"render", "--mocap", amc.string() + ":0:8", "--cameras", calib.string(), "--camera-names", "cam_09",
                            "--out", (dir / "bad").string()});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("cam_09"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("cam_04"), std::string::npos) << "the message lists the calibration's cameras: " << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

TEST(RenderCli, BadInputFailsCleanly) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  const auto dir = testing::temp_dir("render_cli_bad");
  struct Case {
    std::vector<std::string> args;
    std::string message;  // a part of the error
    std::string what;
  };
  std::ofstream(dir / "file") << "not a folder";
  const std::vector<Case> cases = {
      {{"--mocap", (dir / "missing.amc").string(), "--out", (dir / "o1").string()}, "missing.amc", "unreadable mocap"},
      {{"--mocap", amc.string() + ":0:8", "--camera", (dir / "nocam.json").string(), "--out", (dir / "o2").string()}, "nocam.json",
       "missing camera file"},
      {{"--mocap", amc.string() + ":0:8", "--out", ""}, "empty", "empty output folder"},
      {{"--mocap", amc.string() + ":0:8", "--out", (dir / "file").string()}, "not a folder", "output is a file"},
      {{"--mocap", amc.string() + ":0:8", "--joints", "left_knee,left_tail", "--out", (dir / "o3").string()}, "left_tail",
       "unknown keypoint"},
      {{"--mocap", amc.string() + ":0:8", "--background", (dir / "nobg.png").string(), "--out", (dir / "o4").string()},
       "nobg.png", "unreadable background"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"render"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = run_cli(args);
    EXPECT_NE(r.exit_code, 0) << c.what;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.what << ": " << r.err;
  }
  for (const char* o : {"o1", "o2", "o3", "o4"}) EXPECT_FALSE(fs::exists(dir / o)) << o << " left behind";
  EXPECT_EQ(std::ifstream(dir / "file").get(), 'n') << "the file given as --out is untouched";
}

TEST(SynthCli, JointsAcceptsACommaListOfKeypoints) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  const auto dir = testing::temp_dir("synth_joints");
  const auto ok = run_cli({"synth", "--mocap", amc.string() + ":0:10", "--joints", "LeftKnee, right_knee,head",
                           "--out", (dir / "list.json").string()});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(joint_names(dir / "list.json"), (std::vector<std::string>{"left_knee", "right_knee", "head"}));
  EXPECT_EQ(read_json(dir / "list.json").at("joint_set").get<std::string>(), "common");
  // Set names still work.
  ASSERT_EQ(run_cli({"synth", "--mocap", amc.string() + ":0:10", "--joints", "thesis9", "--out", (dir / "t9.json").string()}).exit_code, 0);
  EXPECT_EQ(joint_names(dir / "t9.json").size(), 9u);
  // An unknown name: named, with the valid ones listed; a repeated one is refused too.
  const auto bad = run_cli({"synth", "--mocap", amc.string() + ":0:10", "--joints", "left_knee,left_tail", "--out",
                            (dir / "bad.json").string()});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("left_tail"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("right_ankle"), std::string::npos) << "the valid keypoints are listed: " << bad.err;
  EXPECT_NE(bad.err.find("thesis9"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad.json"));
  const auto twice = run_cli({"synth", "--mocap", amc.string() + ":0:10", "--joints", "head,head", "--out", (dir / "t.json").string()});
  EXPECT_NE(twice.exit_code, 0);
  EXPECT_NE(twice.err.find("twice"), std::string::npos) << twice.err;
}

}  // namespace
}  // namespace priortrack
