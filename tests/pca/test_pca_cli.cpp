// The pca-motion commands of the `priortrack` executable (learn / sample / eval-prior through
// the shared model commands, track, recognize, generate). They live here rather than in
// tests/cli because that area's CMake currently links the executable target itself; they skip
// when the executable has not been built (`cmake --build ... --target priortrack_cli`).
#include <gtest/gtest.h>

#include <filesystem>
#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pca_test_data.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/pca/motion_pca.h"
#include "priortrack/pca/motion_sources.h"

namespace priortrack::pca {
namespace {

using namespace priortrack::testing;
using json = nlohmann::json;

#define PCA_CLI_OR_SKIP() \
  PRIORTRACK_SKIP_UNLESS(std::filesystem::exists(PRIORTRACK_CLI_PATH)) << "priortrack executable not built at " << PRIORTRACK_CLI_PATH

// Whether the executable has a subcommand (learn / sample / eval-prior come with the GP
// engineer's shared model commands).
bool has_command(const std::string& name) {
  const CliResult r = run_cli({"--help"});
  return r.out.find("\n  " + name + " ") != std::string::npos;
}

// Synthetic walks of subjects A, B, C written as BVH files, and a model learned from them.
struct SyntheticFiles {
  std::filesystem::path dir, model;
  std::vector<std::string> files;
};
const SyntheticFiles& synthetic_files() {
  static const SyntheticFiles f = [] {
    SyntheticFiles s;
    s.dir = temp_dir("pca_cli_synthetic");
    std::vector<MotionSource> sources = synthetic_sources({900, 1300});
    for (MotionSource& src : sources) {
      const auto path = s.dir / (src.name + ".bvh");
      save_motion(path, src.motion);
      s.files.push_back(path.string());
    }
    // Labels from a CSV (the file names carry no CMU subject id).
    std::ofstream(s.dir / "labels.csv") << "# file,label\n";
    std::ofstream csv(s.dir / "labels.csv", std::ios::app);
    for (const MotionSource& src : sources) csv << src.name << ".bvh," << src.label << "\n";
    csv.close();
    MotionSourceOptions so;
    so.labels_csv = s.dir / "labels.csv";
    s.model = s.dir / "walk.pca";
    write_motion_pca(s.model, MotionPca::learn(build_motion_database(load_motion_sources(s.files, so), {}), {}));
    return s;
  }();
  return f;
}

TEST(PcaCli, LearnPrintsTheVarianceCurveAndEvalPriorReportsIt) {
  PCA_CLI_OR_SKIP();
  PRIORTRACK_SKIP_UNLESS(has_command("learn") && has_command("eval-prior")) << "the learn command (tools/cmd_learn.cpp) is not in this build";
  const SyntheticFiles& f = synthetic_files();
  const auto model = f.dir / "learned.pca";
  std::vector<std::string> args = {"learn", "--model", "pca-motion", "--samples", "21", "--labels", (f.dir / "labels.csv").string(),
                                   "--out", model.string()};
  args.insert(args.end(), f.files.begin(), f.files.end());
  const CliResult r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Q(d)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("<- d"), std::string::npos) << r.out;
  const MotionPca m = read_motion_pca(model);
  EXPECT_EQ(m.samples(), 21);
  EXPECT_EQ(m.training_info().front().label, "A");
  const CliResult e = run_cli({"eval-prior", "--model", model.string(), "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json j = json::parse(e.out);
  EXPECT_EQ(j["dims"], m.dims());
  EXPECT_EQ(j["q_of_d"].size(), static_cast<size_t>(m.eigenvalues().size()));
  const CliResult d = run_cli({"learn", "--model", "pca-motion", "--dims", "3", "--out", (f.dir / "d3.pca").string(), f.files[0], f.files[1],
                               f.files[2]});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_EQ(read_motion_pca(f.dir / "d3.pca").dims(), 3);
}

TEST(PcaCli, SampleWritesAPlayableMotion) {
  PCA_CLI_OR_SKIP();
  PRIORTRACK_SKIP_UNLESS(has_command("sample")) << "the sample command (tools/cmd_sample.cpp) is not in this build";
  const SyntheticFiles& f = synthetic_files();
  const auto out = f.dir / "sample.bvh";
  const CliResult r = run_cli({"sample", "--model", f.model.string(), "--out", out.string(), "--seed", "4", "--frames", "90"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Motion m = load_motion(out.string());
  EXPECT_EQ(m.num_frames(), 90);
  EXPECT_TRUE(m.frames.allFinite());
}

TEST(PcaCli, RecognizeListsPredictionsInInputOrder) {
  PCA_CLI_OR_SKIP();
  const SyntheticFiles& f = synthetic_files();
  // New walks: subject B at another speed, and a stranger.
  const auto dir = temp_dir("pca_cli_recognize");
  SyntheticSubject b = synthetic_subjects()[1], z{"Z", 0.75, 0.6, 0.9, 500, 480};
  save_motion(dir / "b_new.bvh", synthetic_walk(synthetic_spec(b, 1100, 501)));
  save_motion(dir / "stranger.bvh", synthetic_walk(synthetic_spec(z, 1100, 502)));
  const auto png = dir / "coefficients.png";
  const CliResult r = run_cli({"recognize", "--model", f.model.string(), "--json", "--plot", png.string(), (dir / "stranger.bvh").string(),
                               (dir / "b_new.bvh").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["predictions"].size(), 2u);
  EXPECT_EQ(j["predictions"][0]["file"], (dir / "stranger.bvh").string());
  EXPECT_EQ(j["predictions"][1]["label"], "B");
  EXPECT_GT(j["predictions"][0]["distance"].get<double>(), 2 * j["predictions"][1]["distance"].get<double>());
  {
    // A PNG of the coefficient plot (default panel 420 px): signature, IHDR and a size that
    // holds at least one panel.
    std::ifstream in(png, std::ios::binary);
    unsigned char b[24] = {};
    in.read(reinterpret_cast<char*>(b), 24);
    const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    ASSERT_TRUE(in && std::equal(signature, signature + 8, b) && std::equal(b + 12, b + 16, "IHDR")) << png;
    const auto be32 = [&](int o) { return (b[o] << 24) | (b[o + 1] << 16) | (b[o + 2] << 8) | b[o + 3]; };
    EXPECT_GE(be32(16), 420) << "width";
    EXPECT_GE(be32(20), 420) << "height";
  }
  const CliResult knn = run_cli({"recognize", "--model", f.model.string(), "--json", "--knn", "3", (dir / "b_new.bvh").string()});
  ASSERT_EQ(knn.exit_code, 0) << knn.err;
  EXPECT_EQ(json::parse(knn.out)["predictions"][0]["label"], "B");
  const CliResult bad = run_cli({"recognize", "--model", (dir / "missing.pca").string(), (dir / "b_new.bvh").string()});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("missing.pca"), std::string::npos) << bad.err;
}

TEST(PcaCli, RecognizeTheBundledSubjects) {
  PCA_CLI_OR_SKIP();
  PRIORTRACK_DATA_OR_SKIP(w11, "cmu/07/07_11.amc");
  PRIORTRACK_DATA_OR_SKIP(w35, "cmu/35/35_01.amc");
  const auto dir = temp_dir("pca_cli_cmu");
  std::vector<std::string> train;
  for (const char* t : {"07_01", "07_02", "07_09", "07_10"}) train.push_back(data_file(std::string("cmu/07/") + t + ".amc")->string());
  write_motion_pca(dir / "07.pca", MotionPca::learn(build_motion_database(load_motion_sources(train, {}), {}), {}));
  const CliResult r = run_cli({"recognize", "--model", (dir / "07.pca").string(), "--json", w11.string(), w35.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["predictions"][0]["label"], "07");
  EXPECT_GT(j["predictions"][1]["distance"].get<double>(), j["predictions"][0]["distance"].get<double>())
      << "35_01 is farther from subject 07 than 07's held-out walk";
}

TEST(PcaCli, GenerateAtAnotherSpeedWarnsWhenExtrapolating) {
  PCA_CLI_OR_SKIP();
  const SyntheticFiles& f = synthetic_files();
  const auto dir = temp_dir("pca_cli_generate");
  SyntheticSubject b = synthetic_subjects()[1];
  b.hip -= 0.02;
  save_motion(dir / "b_new.bvh", synthetic_walk(synthetic_spec(b, 1000, 601)));
  const auto out = dir / "b_fast.bvh";
  const CliResult r = run_cli({"generate", "--model", f.model.string(), "--example", (dir / "b_new.bvh").string(), "--speed", "1.4",
                               "--out", out.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_GT(j["weights"]["B"].get<double>(), j["weights"]["A"].get<double>());
  EXPECT_GT(j["weights"]["B"].get<double>(), j["weights"]["C"].get<double>());
  const Motion m = load_motion(out.string());
  EXPECT_TRUE(m.frames.allFinite());
  EXPECT_GT(m.num_frames(), 100);
  const CliResult far = run_cli({"generate", "--model", f.model.string(), "--example", (dir / "b_new.bvh").string(), "--speed", "9",
                                 "--out", (dir / "far.bvh").string()});
  ASSERT_EQ(far.exit_code, 0) << far.err;
  EXPECT_NE(far.err.find("extrapolating"), std::string::npos) << far.err;
}

// A fresh folder holding truth.bvh: subject B at 1100 mm/s for `periods` gait periods.
std::filesystem::path truth_walk(const std::string& name, unsigned seed, double periods) {
  const auto dir = temp_dir(name);
  SyntheticSubject b = synthetic_subjects()[1];
  WalkSpec w = synthetic_spec(b, 1100, seed);
  w.duration_s = periods * b.period;
  save_motion(dir / "truth.bvh", synthetic_walk(w));
  return dir;
}

TEST(PcaCli, TrackWithAPcaMotionModel) {
  PCA_CLI_OR_SKIP();
  const SyntheticFiles& f = synthetic_files();
  const auto dir = truth_walk("pca_cli_track", 701, 1.2);
  ASSERT_EQ(run_cli({"synth", "--mocap", (dir / "truth.bvh").string(), "--noise-px", "1", "--no-global-motion", "--out",
                     (dir / "obs.json").string()}).exit_code, 0);
  const CliResult r = run_cli({"track", "--prior", f.model.string(), "--obs", (dir / "obs.json").string(), "--skeleton",
                               (dir / "truth.bvh").string(), "--sigma-e", "1", "--window", "3", "--out", (dir / "result.bvh").string(),
                               "--report", (dir / "report.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json report = json::parse(priortrack::read_file(dir / "report.json"));
  EXPECT_EQ(report["model_type"], "pca-motion");
  ASSERT_GT(report["seconds"].get<double>(), 0.0);
  EXPECT_NEAR(report["fps"].get<double>(), report["frames"].get<double>() / report["seconds"].get<double>(),
              1e-9 * report["fps"].get<double>())
      << "frames per second of the reported tracking time";
  EXPECT_EQ(report["failed_frames"], 0);
  const CliResult e = run_cli({"eval", "--truth", (dir / "truth.bvh").string(), "--no-global-motion", "--result",
                               (dir / "result.bvh").string(), "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_LT(json::parse(e.out)["mpjpe_mm"].get<double>(), 15.0);
}

TEST(PcaCli, TrackWithImageCues) {
  // `track --prior MODEL.pca --cues joints,silhouette,flow`: a rendered synthetic walk (its true
  // masks and video), both image terms in the report; a bad sampling name is refused.
  PCA_CLI_OR_SKIP();
  const SyntheticFiles& f = synthetic_files();
  const auto dir = truth_walk("pca_cli_cues", 702, 0.6);
  const CliResult rendered =
      run_cli({"render", "--mocap", (dir / "truth.bvh").string(), "--auto-camera", "--no-global-motion", "--width", "320",
               "--height", "240", "--joints", "left_knee,right_knee,left_ankle,right_ankle,head", "--noise-px", "1", "--seed",
               "3", "--out", (dir / "walk").string()});
  ASSERT_EQ(rendered.exit_code, 0) << rendered.err;
  const std::vector<std::string> base = {"track", "--prior", f.model.string(), "--obs", (dir / "walk" / "cam.obs.json").string(),
                                         "--skeleton", (dir / "truth.bvh").string(), "--sigma-e", "1", "--no-view",
                                         "--out", (dir / "result.bvh").string(), "--report", (dir / "report.json").string(),
                                         "--cues", "joints,silhouette,flow", "--silhouettes",
                                         (dir / "walk" / "cam_silhouette").string(), "--video",
                                         (dir / "walk" / "cam.mp4").string()};
  const CliResult r = run_cli(base);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json report = json::parse(priortrack::read_file(dir / "report.json"));
  EXPECT_EQ(report["model_type"], "pca-motion");
  EXPECT_GT(report["cost_terms_per_frame"]["silhouette"].get<double>(), 0.0) << report["cost_terms_per_frame"];
  EXPECT_GT(report["cost_terms_per_frame"]["flow"].get<double>(), 0.0) << report["cost_terms_per_frame"];
  int with_points = 0;
  for (const auto& n : report["flow_points"]) with_points += n.get<int>() > 0;
  EXPECT_GE(with_points, report["frames"].get<int>() / 2) << "frames with correspondences";
  std::vector<std::string> bad = base;
  bad.insert(bad.end(), {"--silhouette-sampling", "gaussian"});
  const CliResult e = run_cli(bad);
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.err.find("--silhouette-sampling"), std::string::npos) << e.err;
}

// ---- label / parameter files -------------------------------------------------------------

TEST(MotionSources, CsvLookupAndErrorsNameFileAndLine) {
  const auto dir = temp_dir("pca_csv");
  std::ofstream(dir / "ok.csv") << "# comment\n07_11.amc, walker\n\n/some/where/35_01.amc,other\n";
  const auto table = read_two_column_csv(dir / "ok.csv");
  ASSERT_EQ(table.size(), 2u);
  EXPECT_EQ(lookup_motion(table, "/data/cmu/07/07_11.amc:10:200").value_or(""), "walker");
  EXPECT_EQ(lookup_motion(table, "/some/where/35_01.amc").value_or(""), "other");
  EXPECT_FALSE(lookup_motion(table, "07_01.amc"));
  std::ofstream(dir / "bad.csv") << "a,b\nthree,fields,here\n";
  try {
    read_two_column_csv(dir / "bad.csv");
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos);
  }
  std::ofstream(dir / "speeds.csv") << "file,speed\nx.bvh,fast\n";
  MotionSourceOptions o;
  o.parameters_csv = dir / "speeds.csv";
  EXPECT_THROW(load_motion_sources({}, o), ParseError);
}

}  // namespace
}  // namespace priortrack::pca
