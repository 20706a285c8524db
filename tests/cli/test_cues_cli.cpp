// `priortrack track --cues joints,silhouette --silhouettes DIR` (issue 11): a small rendered walk
// tracked with the silhouette term (per-term costs in REPORT.json), and clear errors naming the
// file, with a non-zero exit and no output, for an empty folder, masks of the wrong size, a
// frame count mismatch and a missing --silhouettes.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

TEST(CuesCli, SilhouetteTermAndItsErrors) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_11.amc");
  PRIORTRACK_DATA_OR_SKIP(skel, "cmu/07/07_01.amc");
  const auto dir = testing::temp_dir("cues_cli");
  const auto walk = dir / "walk";
  auto r = run_cli({"render", "--mocap", amc.string() + ":0:40", "--subsample", "4", "--auto-camera", "--width", "160",
                    "--height", "120", "--out", walk.string(), "--joints", "left_knee,right_knee,left_ankle,right_ankle,head,left_wrist",
                    "--noise-px", "1", "--seed", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string obs = (walk / "cam.obs.json").string(), sil = (walk / "cam_silhouette").string();
  const std::vector<std::string> base = {"track", "--prior", "none", "--skeleton", skel.string(), "--obs", obs, "--no-view",
                                         "--init-motion", (walk / "truth.bvh").string(), "--sigma-e", "1", "--fixed-proportions"};
  auto with = [&](std::vector<std::string> extra, const fs::path& out) {
    std::vector<std::string> a = base;
    a.insert(a.end(), {"--out", out.string(), "--report", (out.string() + ".json")});
    a.insert(a.end(), extra.begin(), extra.end());
    return run_cli(a);
  };
  r = with({"--cues", "joints,silhouette", "--silhouettes", sil}, dir / "ok.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "ok.bvh.json");
  const nlohmann::json rep = nlohmann::json::parse(in);
  const auto& sc = rep.at("per_frame").at("silhouette_cost");
  double sum = 0;
  for (const auto& c : sc) sum += c.get<double>();
  EXPECT_GT(sum, 0.0) << "the silhouette term reports its share";
  EXPECT_EQ(rep.at("per_frame").at("joint_cost").size(), sc.size());

  // Errors: no output, the file or folder named.
  fs::create_directories(dir / "empty");
  fs::create_directories(dir / "short");
  for (const auto& e : fs::directory_iterator(walk / "cam_silhouette"))
    if (e.path().filename() != "000000.png") fs::copy_file(e.path(), dir / "short" / e.path().filename());
  const auto small = dir / "small";
  ASSERT_EQ(run_cli({"render", "--mocap", amc.string() + ":0:40", "--subsample", "4", "--auto-camera", "--width", "80",
                     "--height", "60", "--out", small.string()})
                .exit_code,
            0);
  struct Case {
    std::vector<std::string> extra;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--cues", "joints,silhouette", "--silhouettes", (dir / "empty").string()}, "empty"},
      {{"--cues", "joints,silhouette", "--silhouettes", (small / "cam_silhouette").string()}, "000000.png"},
      {{"--cues", "joints,silhouette", "--silhouettes", (dir / "short").string()}, "short"},
      {{"--cues", "joints,silhouette"}, "--silhouettes"},
      {{"--cues", "joints,flowers"}, "flowers"},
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
