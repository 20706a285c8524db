// `priortrack track --cues joints,flow --video V.mp4` (issue 11, thesis 4.3.3): a small rendered
// walk tracked with the correspondence term (its per-frame cost and point count in REPORT.json),
// and clear errors naming the file, with a non-zero exit and no output, for a video of the wrong
// size, a video with fewer frames than the observations, a missing --video and a --video
// without the cue.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

TEST(FlowCli, FlowTermAndItsErrors) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  PRIORTRACK_DATA_OR_SKIP(skel, "cmu/07/07_01.amc");
  const auto dir = testing::temp_dir("flow_cli");
  const auto walk = dir / "walk";
  const std::string joints = "left_knee,right_knee,left_ankle,right_ankle,head,left_wrist";
  auto r = run_cli({"render", "--mocap", amc.string() + ":0:40", "--subsample", "4", "--auto-camera", "--width", "320",
                    "--height", "240", "--out", walk.string(), "--joints", joints, "--noise-px", "1", "--seed", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string obs = (walk / "cam.obs.json").string(), video = (walk / "cam.mp4").string();
  const std::vector<std::string> base = {"track", "--prior", "none", "--skeleton", skel.string(), "--obs", obs, "--no-view",
                                         "--init-motion", (walk / "truth.bvh").string(), "--sigma-e", "1", "--fixed-proportions"};
  auto with = [&](std::vector<std::string> extra, const fs::path& out) {
    std::vector<std::string> a = base;
    a.insert(a.end(), {"--out", out.string(), "--report", (out.string() + ".json")});
    a.insert(a.end(), extra.begin(), extra.end());
    return run_cli(a);
  };
  r = with({"--cues", "joints,flow", "--video", video}, dir / "ok.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "ok.bvh.json");
  const nlohmann::json rep = nlohmann::json::parse(in);
  const auto& fc = rep.at("per_frame").at("flow_cost");
  const auto& fp = rep.at("per_frame").at("flow_points");
  ASSERT_EQ(fc.size(), rep.at("per_frame").at("joint_cost").size());
  double cost = 0;
  int points = 0;
  for (size_t f = 0; f < fc.size(); ++f) cost += fc[f].get<double>(), points += fp[f].get<int>();
  EXPECT_GT(points, 0) << "Lucas-Kanade found correspondences on the rendered body";
  EXPECT_GT(cost, 0.0) << "the flow term reports its share";
  EXPECT_EQ(fp[0].get<int>(), 0) << "frame 0 has no frame before it";
  EXPECT_GE(rep.at("cost_terms_per_frame").at("flow").get<double>(), 0.0);

  // Errors: no output, the video named.
  const auto small = dir / "small", short_clip = dir / "short";
  ASSERT_EQ(run_cli({"render", "--mocap", amc.string() + ":0:40", "--subsample", "4", "--auto-camera", "--width", "80",
                     "--height", "60", "--out", small.string()})
                .exit_code,
            0);
  ASSERT_EQ(run_cli({"render", "--mocap", amc.string() + ":0:20", "--subsample", "4", "--auto-camera", "--width", "320",
                     "--height", "240", "--out", short_clip.string()})
                .exit_code,
            0);
  struct Case {
    std::vector<std::string> extra;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--cues", "joints,flow", "--video", (small / "cam.mp4").string()}, (small / "cam.mp4").string()},
      {{"--cues", "joints,flow", "--video", (short_clip / "cam.mp4").string()}, (short_clip / "cam.mp4").string()},
      {{"--cues", "joints,flow"}, "--video"},
      {{"--video", video}, "--cues"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const auto out = dir / ("bad" + std::to_string(k++) + ".bvh");
    const auto b = with(c.extra, out);
    EXPECT_NE(b.exit_code, 0) << c.message;
    EXPECT_NE(b.err.find(c.message), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(out)) << c.message;
  }
}

}  // namespace
}  // namespace priortrack
