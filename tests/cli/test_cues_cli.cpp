// `priortrack track --cues joints,silhouette --silhouettes DIR` (issue 11): a small rendered walk
// tracked with the silhouette term (per-term costs in REPORT.json), and clear errors naming the
// file, with a non-zero exit and no output, for an empty folder, masks of the wrong size, a
// frame count mismatch and a missing --silhouettes.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "priortrack/track/silhouettes.h"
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
  // sigma_s automatic (the default): the first pass at 20 mm, the final pass at the RMS of its
  // residuals; the true masks of the rendered body are explained to well under 20 mm.
  EXPECT_TRUE(rep.at("silhouette_sigma_automatic").get<bool>());
  EXPECT_DOUBLE_EQ(rep.at("silhouette_sigma_first_pass_mm").get<double>(), 20.0);
  const double clean_sigma = rep.at("silhouette_sigma_mm").get<double>();
  EXPECT_GT(clean_sigma, 1.0) << "mm, the estimate's lower bound";
  EXPECT_LT(clean_sigma, 15.0) << "mm: the true masks";
  EXPECT_GT(rep.at("silhouette_rms_mm").get<double>(), 0.0);
  // Masks that are each a box around the person (a background subtraction gone wrong): a
  // larger sigma_s, so a weaker term.
  const SilhouetteSequence clean = read_silhouette_folder(sil);
  fs::create_directories(dir / "boxes");
  for (size_t f = 0; f < clean.frames.size(); ++f) {
    SilhouetteMask m = clean.frames[f];
    int u0 = m.width, u1 = -1, v0 = m.height, v1 = -1;
    for (int v = 0; v < m.height; ++v)
      for (int u = 0; u < m.width; ++u)
        if (m.pixels[static_cast<size_t>(v * m.width + u)]) u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    for (int v = std::max(0, v0 - 4); v <= std::min(m.height - 1, v1 + 4); ++v)
      for (int u = std::max(0, u0 - 6); u <= std::min(m.width - 1, u1 + 6); ++u) m.pixels[static_cast<size_t>(v * m.width + u)] = 255;
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.png", f);
    write_silhouette_mask(dir / "boxes" / name, m);
  }
  r = with({"--cues", "joints,silhouette", "--silhouettes", (dir / "boxes").string()}, dir / "boxes.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json boxes = nlohmann::json::parse(std::ifstream(dir / "boxes.bvh.json"));
  std::cout << "sigma_s: true masks " << clean_sigma << " mm, box masks " << boxes.at("silhouette_sigma_mm").get<double>() << " mm\n";
  EXPECT_GT(boxes.at("silhouette_sigma_mm").get<double>(), 2.0 * clean_sigma) << "mm: box masks against the true ones";
  // A given sigma_s is used as given (one pass here: sigma_e and the proportions are fixed too).
  r = with({"--cues", "joints,silhouette", "--silhouettes", sil, "--silhouette-sigma", "15"}, dir / "given.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json given = nlohmann::json::parse(std::ifstream(dir / "given.bvh.json"));
  EXPECT_FALSE(given.at("silhouette_sigma_automatic").get<bool>());
  EXPECT_DOUBLE_EQ(given.at("silhouette_sigma_mm").get<double>(), 15.0);
  EXPECT_EQ(given.at("passes").get<int>(), 1);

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
