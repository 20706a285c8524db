// End-to-end checks of the foundation commands (issue 2): info, convert, fk, cycles, frame
// ranges, skeleton discovery, and clear errors with non-zero exits for bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::run_cli;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(FoundationCli, InfoJsonHasTheContractKeys) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_01.amc");
  const auto r = run_cli({"info", amc.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("frames").get<int>(), 316);
  EXPECT_NEAR(j.at("fps").get<double>(), 120.0, 1e-9);
  EXPECT_EQ(j.at("dofs").get<int>(), 62);
  EXPECT_EQ(j.at("bones").get<int>(), 31);
}

TEST(FoundationCli, FrameRangeAndBvh) {
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/05/005_01.bvh");
  const auto r = run_cli({"info", bvh.string() + ":1:", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("frames").get<int>(), 298);
  const auto bad = run_cli({"info", bvh.string() + ":400:500"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("frame range"), std::string::npos) << bad.err;
}

TEST(FoundationCli, ConvertRoundTripAndFk) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_02.amc");
  PRIORTRACK_DATA_OR_SKIP(asf, "cmu/07/07.asf");
  const auto dir = testing::temp_dir("convert");
  const auto bvh = dir / "w.bvh", back = dir / "w.amc";
  ASSERT_EQ(run_cli({"convert", amc.string() + ":0:20", bvh.string()}).exit_code, 0);
  const auto r = run_cli({"convert", bvh.string(), back.string(), "--asf", asf.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "w.asf"));
  const auto a = dir / "a.csv", b = dir / "b.csv";
  ASSERT_EQ(run_cli({"fk", amc.string() + ":0:20", "--out", a.string(), "--joints", "all"}).exit_code, 0);
  ASSERT_EQ(run_cli({"fk", back.string(), "--asf", asf.string(), "--out", b.string(), "--joints", "all"}).exit_code, 0);
  // Same joints, same positions to the printed precision (1e-3 mm asked; 1e-5 mm delivered).
  std::ifstream fa(a), fb(b);
  std::string la, lb;
  std::getline(fa, la);
  std::getline(fb, lb);
  EXPECT_EQ(la, lb);
  int rows = 0;
  while (std::getline(fa, la) && std::getline(fb, lb)) {
    std::stringstream sa(la), sb(lb);
    std::string ta, tb;
    int col = 0;
    while (std::getline(sa, ta, ',') && std::getline(sb, tb, ',')) {
      if (col++ >= 2) EXPECT_NEAR(std::stod(ta), std::stod(tb), 1e-3) << "row " << rows << " column " << col;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 20);
}

TEST(FoundationCli, FkCommonJointNames) {
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/07/007_01.bvh");
  const auto out = testing::temp_dir("fk") / "j.csv";
  ASSERT_EQ(run_cli({"fk", bvh.string(), "--out", out.string(), "--joints", "thesis9"}).exit_code, 0);
  const std::string text = slurp(out);
  EXPECT_NE(text.find("left_knee_x"), std::string::npos);
  EXPECT_NE(text.find("head_z"), std::string::npos);
}

TEST(FoundationCli, CyclesJson) {
  PRIORTRACK_DATA_OR_SKIP(amc, "cmu/07/07_09.amc");
  const auto r = run_cli({"cycles", amc.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.at("cycles").size(), 2u);
  EXPECT_NEAR(j["cycles"][0]["length"].get<int>(), 127, 5);
  const auto keys = run_cli({"cycles", amc.string(), "--json", "--key-frames", "10,100,200"});
  ASSERT_EQ(keys.exit_code, 0) << keys.err;
  EXPECT_EQ(nlohmann::json::parse(keys.out).at("cycles").size(), 2u);
}

TEST(FoundationCli, MalformedFilesFailWithFileAndLine) {
  const auto dir = testing::temp_dir("bad");
  const auto bvh = dir / "broken.bvh";
  std::ofstream(bvh) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\n"
                        "Frames: 2\nFrame Time: 0.1\n0 0 0\n0 zero 0\n";
  const auto r = run_cli({"info", bvh.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("broken.bvh:11"), std::string::npos) << r.err;
  const auto missing = run_cli({"info", (dir / "nope.amc").string()});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("nope.amc"), std::string::npos) << missing.err;
  // An AMC without a skeleton next to it.
  const auto lonely = dir / "77_01.amc";
  std::ofstream(lonely) << ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\n";
  const auto noskel = run_cli({"info", lonely.string()});
  EXPECT_NE(noskel.exit_code, 0);
  EXPECT_NE(noskel.err.find("--asf"), std::string::npos) << noskel.err;
}

TEST(FoundationCli, ConvertRefusesBvhToAmcWithoutSkeleton) {
  PRIORTRACK_DATA_OR_SKIP(bvh, "cmu-bvh-iclone/07/007_01.bvh");
  const auto out = testing::temp_dir("conv") / "x.amc";
  const auto r = run_cli({"convert", bvh.string(), out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--asf"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace priortrack
