// track/batch.h: manifests, the thread pool, failure isolation and the summary.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/motion/resample.h"
#include "priortrack/track/batch.h"
#include "priortrack/track/synth.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;

struct BatchFixture {
  fs::path dir;
  bool ok = false;
};

// A small B-GPDM (two subject-07 walks at 15 Hz) and observations of two more walks, written
// to a temporary folder once.
const BatchFixture& fixture() {
  static const BatchFixture f = [] {
    BatchFixture f;
    const auto a = testing::data_file("cmu/07/07_01.amc"), b = testing::data_file("cmu/07/07_02.amc"),
               c = testing::data_file("cmu/07/07_09.amc"), d = testing::data_file("cmu/07/07_10.amc");
    if (!a || !b || !c || !d) return f;
    // One folder per process: ctest -j runs this file's tests side by side, each in its own process.
    f.dir = fs::temp_directory_path() / ("priortrack_test_batch_" + std::to_string(::getpid()));
    fs::remove_all(f.dir);
    fs::create_directories(f.dir);
    std::vector<Motion> train = {subsample_motion(load_motion(a->string()), 8), subsample_motion(load_motion(b->string()), 8)};
    const TrainingPoses training = encode_training_motions(train, Parameterization::ExpMap);
    gp::GpdmOptions go;
    go.balanced = true;
    go.optimizer.max_iterations = 40;
    const gp::Gpdm model = gp::Gpdm::learn(training.poses, training.context.sequence_lengths, go);
    gp::ModelMetadata meta{model_context_layout_json(training.context), model_context_skeleton_json(training.context)};
    model.save(f.dir / "walk.model", meta);
    int k = 0;
    for (const auto& src : {c, d}) {
      Motion m = subsample_motion(load_motion(src->string()), 8);
      m.frames.conservativeResize(std::min<Eigen::Index>(m.frames.rows(), 20), Eigen::NoChange);
      SynthOptions so;
      so.joints = "thesis9";
      so.noise_px = 1.0;
      so.no_global_motion = true;
      so.seed = 3 + k;
      write_observations(f.dir / ("obs" + std::to_string(k++) + ".json"), synthesize_observations(m, so, nullptr));
    }
    f.ok = true;
    return f;
  }();
  return f;
}

fs::path write_manifest(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir / name;
  write_file_atomic(p, text);
  return p;
}

TEST(Batch, FailedSequenceDoesNotStopTheOthers) {
  const BatchFixture& F = fixture();
  PRIORTRACK_SKIP_UNLESS(F.ok) << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA";
  const fs::path manifest = write_manifest(F.dir, "jobs.json", R"({
    "sigma_e": 1.0,
    "sequences": [
      {"name": "a", "obs": "obs0.json", "prior": "walk.model", "out": "out1/a.bvh"},
      {"name": "missing", "obs": "no_such_obs.json", "prior": "walk.model", "out": "out1/missing.bvh"},
      {"name": "b", "obs": "obs1.json", "prior": "walk.model", "out": "out1/b.bvh", "report": "out1/b_report.json"},
      {"name": "bad prior", "obs": "obs1.json", "prior": "no_such.model", "out": "out1/c.bvh"}
    ]})");
  const BatchManifest m = read_batch_manifest(manifest);
  ASSERT_EQ(m.sequences.size(), 4u);
  EXPECT_EQ(m.sequences[0].report, F.dir / "out1" / "a.report.json");
  EXPECT_EQ(m.sequences[2].sigma_e, 1.0);
  BatchOptions o;
  o.threads = 2;
  const BatchSummary s = track_many(m, o);
  ASSERT_EQ(s.results.size(), 4u);
  EXPECT_EQ(s.succeeded(), 2);
  EXPECT_EQ(s.failed(), 2);
  EXPECT_TRUE(s.results[0].ok) << s.results[0].error;
  EXPECT_TRUE(s.results[2].ok) << s.results[2].error;
  EXPECT_FALSE(s.results[1].ok);
  EXPECT_NE(s.results[1].error.find("no_such_obs.json"), std::string::npos) << s.results[1].error;
  EXPECT_FALSE(s.results[3].ok);
  EXPECT_NE(s.results[3].error.find("no_such.model"), std::string::npos) << s.results[3].error;
  EXPECT_EQ(s.results[0].frames, 20);
  EXPECT_EQ(s.frames(), 40);
  EXPECT_TRUE(fs::exists(F.dir / "out1" / "a.bvh"));
  EXPECT_TRUE(fs::exists(F.dir / "out1" / "b_report.json"));
  EXPECT_FALSE(fs::exists(F.dir / "out1" / "missing.bvh"));
  const std::string json = batch_summary_json(s);
  EXPECT_NE(json.find("\"failures\""), std::string::npos);
  EXPECT_NE(json.find("missing"), std::string::npos);
}

TEST(Batch, OneAndTwoThreadsWriteTheSameResults) {
  const BatchFixture& F = fixture();
  PRIORTRACK_SKIP_UNLESS(F.ok) << "bundled mocap cmu/07 not found: set PRIORTRACK_DATA";
  // The tracker is not bit-reproducible between runs (rounding of ~1e-8 relative that depends
  // on where its buffers lie), so the outputs are compared as motions.
  Motion outputs[2][2];
  for (int threads : {1, 2}) {
    const std::string d = "t" + std::to_string(threads);
    const fs::path manifest = write_manifest(F.dir, d + ".json", R"({"threads": )" + std::to_string(threads) + R"(,
      "sequences": [
        {"obs": "obs0.json", "prior": "walk.model", "out": ")" + d + R"(/a.bvh", "sigma_e": 1},
        {"obs": "obs1.json", "prior": "walk.model", "out": ")" + d + R"(/b.bvh", "sigma_e": 1}]})");
    const BatchSummary s = track_many(read_batch_manifest(manifest));
    EXPECT_EQ(s.threads, threads);
    ASSERT_EQ(s.succeeded(), 2) << batch_summary_json(s);
    outputs[threads - 1][0] = load_motion((F.dir / d / "a.bvh").string());
    outputs[threads - 1][1] = load_motion((F.dir / d / "b.bvh").string());
  }
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(outputs[0][k].frames.rows(), outputs[1][k].frames.rows()) << "sequence " << k;
    // mm and rad: far below any tracking error, far above the run-to-run rounding.
    EXPECT_LT((outputs[0][k].frames - outputs[1][k].frames).cwiseAbs().maxCoeff(), 1e-4) << "sequence " << k;
  }
}

TEST(Batch, MalformedManifestsNameTheFileAndTheEntry) {
  const fs::path dir = fs::temp_directory_path() / ("priortrack_test_batch_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct Case {
    const char* text;
    const char* expected;
  };
  for (const Case& c : {Case{"{\"sequences\": [", "a JSON manifest"}, Case{"[1, 2]", "a JSON object"},
                        Case{"{\"sequences\": []}", "\"sequences\": a non-empty array"},
                        Case{R"({"sequences": [{"prior": "p", "out": "o.bvh"}]})", "sequences[0].obs"},
                        Case{R"({"sequences": [{"obs": "a", "prior": "p", "out": "o.bvh"},
                                               {"obs": "b", "prior": "p", "out": "o.bvh"}]})", "sequences[1]: output"},
                        Case{R"({"threads": 0, "sequences": [{"obs": "a", "prior": "p", "out": "o.bvh"}]})", "\"threads\""},
                        Case{R"({"sequences": [{"obs": "a", "prior": "p", "out": "o.bvh", "sigma_e": -1}]})", "sigma_e"}}) {
    const fs::path p = write_manifest(dir, "m.json", c.text);
    try {
      read_batch_manifest(p);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("m.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << "expected '" << c.expected << "' in " << e.what();
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace priortrack
