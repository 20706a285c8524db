// The GP-prior commands of the `priortrack` executable: learn -> plot -> sample -> eval-prior
// round trips on the bundled CMU walks (subsampled, few iterations: these check the plumbing,
// docs/results/gp.md the quality), --matrix learning, and the errors for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/motion/root_statistics.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using namespace priortrack::testing;
using json = nlohmann::json;
namespace fs = std::filesystem;

using testing::read_json;

std::string describe(const CliResult& r) { return "exit " + std::to_string(r.exit_code) + "\nstdout:\n" + r.out + "\nstderr:\n" + r.err; }

bool is_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::string(magic + 1, 3) == "PNG";
}

ModelContext context_of(const fs::path& model) {
  gp::ModelMetadata meta;
  (void)gp::Gpdm::load(model, &meta);
  return decode_model_context(meta.layout, meta.skeleton, model.string());
}

// One Balanced GPDM learned from 07_01 at 15 Hz with few iterations, shared by the tests.
struct LearnedWalk {
  fs::path dir, model, report;
  CliResult learn;
};
const LearnedWalk& learned_walk(const fs::path& walk) {
  static const LearnedWalk w = [&] {
    LearnedWalk l;
    l.dir = temp_dir("gp_cli_walk");
    l.model = l.dir / "walk.bgpdm";
    l.report = l.dir / "learn.json";
    l.learn = run_cli({"learn", "--model", "bgpdm", "--latent-dim", "3", "--subsample", "8", "--iters", "40", "--optimizer", "scg",
                       "--progress", "--report", l.report.string(), "--out", l.model.string(), walk.string()});
    return l;
  }();
  return w;
}

TEST(GpCli, LearnReportAndModelContext) {
  PRIORTRACK_DATA_OR_SKIP(walk, "cmu/07/07_01.amc");
  const LearnedWalk& w = learned_walk(walk);
  ASSERT_EQ(w.learn.exit_code, 0) << describe(w.learn);
  EXPECT_NE(w.learn.err.find("iteration"), std::string::npos) << "progress lines on stderr:\n" << w.learn.err;
  EXPECT_NE(w.learn.err.find("objective"), std::string::npos);
  EXPECT_NE(w.learn.out.find("wrote"), std::string::npos) << "final summary";
  const json r = read_json(w.report);
  for (const char* key : {"seconds", "iterations", "objective", "converged", "N", "D", "jumps", "removed_entries", "sequence_lengths"})
    EXPECT_TRUE(r.contains(key)) << "LEARN.json lacks '" << key << "':\n" << r.dump(2);
  EXPECT_GT(r["seconds"].get<double>(), 0.0);
  EXPECT_EQ(r["iterations"].get<int>(), 40) << "GPDM learning runs to the iteration limit (eq. 6.12 has no minimum)";
  EXPECT_FALSE(r["converged"].get<bool>());
  EXPECT_TRUE(std::isfinite(r["objective"].get<double>()));
  EXPECT_LT(r["objective"].get<double>(), r["initial_objective"].get<double>());
  EXPECT_GT(r["removed_entries"].get<int>(), 0) << "CMU ASF 1-DOF joints give constant exp-map components";

  const Motion source = canonicalize_root(load_motion(walk.string()));
  const int expected_rows = (source.num_frames() + 7) / 8;
  EXPECT_EQ(r["N"].get<int>(), expected_rows);
  EXPECT_EQ(gp::model_file_type(w.model), "bgpdm");
  const ModelContext c = context_of(w.model);
  ASSERT_TRUE(c.layout.has_value());
  EXPECT_EQ(c.layout->parameterization(), Parameterization::ExpMap);
  EXPECT_EQ(c.layout->size(), r["D"].get<int>());
  EXPECT_NEAR(c.fps, source.fps() / 8.0, 1e-9) << "model rate = source rate / subsample";
  ASSERT_EQ(c.template_dofs.size(), source.skeleton.num_dofs());
  EXPECT_LT((c.template_dofs - source.frame(0)).cwiseAbs().maxCoeff(), 1e-12) << "template = first training frame";
  EXPECT_EQ(c.sequence_lengths, std::vector<int>{expected_rows});
  ASSERT_EQ(c.training_files.size(), 1u);
  EXPECT_NEAR(c.learn_seconds, r["seconds"].get<double>(), 1e-9);
  // The root's velocity in its own frame (the tracker's root-velocity term): 07_01 walks.
  const auto rv = parse_root_statistics(c.extra_json, "root_velocity", w.model.string());
  ASSERT_TRUE(rv) << "the model's extra lacks root_velocity: " << c.extra_json;
  EXPECT_EQ(rv->samples, expected_rows - 1);
  EXPECT_GT(rv->mean.norm(), 5.0 * 8) << "about 1.4 m/s: 12 mm per 120 Hz frame, 8 frames per model frame";
  EXPECT_TRUE(rv->directed()) << "a walk has a direction of travel";
  const auto up = parse_root_statistics(c.extra_json, "root_up", w.model.string());
  ASSERT_TRUE(up) << "the model's extra lacks root_up: " << c.extra_json;
  EXPECT_EQ(up->samples, expected_rows);
  EXPECT_NEAR(up->mean.norm(), 1.0, 0.05) << "a walker's pelvis stays near upright";
  const auto turn = parse_root_statistics(c.extra_json, "root_turn", w.model.string());
  ASSERT_TRUE(turn) << "the model's extra lacks root_turn: " << c.extra_json;
  EXPECT_EQ(turn->samples, expected_rows - 1);
  EXPECT_LT(turn->mean.norm(), 0.1) << "a straight walk barely turns (rad per model frame)";
  const auto sway = parse_root_up_given_pose(c.extra_json, c.layout->size(), w.model.string());
  ASSERT_TRUE(sway) << "the model's extra lacks root_up_given_pose";
  EXPECT_EQ(sway->samples, expected_rows);
  EXPECT_LT(sway->residual_covariance.trace(), up->covariance.trace()) << "the pose explains part of the pelvis's sway";
}

TEST(GpCli, PlotSampleEvalRoundTrip) {
  PRIORTRACK_DATA_OR_SKIP(walk, "cmu/07/07_01.amc");
  PRIORTRACK_DATA_OR_SKIP(held_out, "cmu/07/07_11.amc");
  const LearnedWalk& w = learned_walk(walk);
  ASSERT_EQ(w.learn.exit_code, 0) << describe(w.learn);

  const fs::path png = w.dir / "latent.png";
  const CliResult plot = run_cli({"plot", "--model", w.model.string(), "--out", png.string(), "--size", "120"});
  ASSERT_EQ(plot.exit_code, 0) << describe(plot);
  EXPECT_TRUE(is_png(png));

  const fs::path bvh = w.dir / "sample.bvh", sample_json = w.dir / "sample.json";
  const CliResult sample = run_cli({"sample", "--model", w.model.string(), "--frames", "40", "--seed", "7", "--out", bvh.string(),
                                    "--report", sample_json.string()});
  ASSERT_EQ(sample.exit_code, 0) << describe(sample);
  const Motion sampled = load_motion(bvh.string());
  EXPECT_EQ(sampled.num_frames(), 40);
  EXPECT_NEAR(sampled.fps(), 15.0, 1e-3) << "written at the model's rate";
  const ModelContext c = context_of(w.model);
  EXPECT_EQ(sampled.skeleton.num_joints(), c.skeleton.num_joints()) << "on the training skeleton";
  const json s = read_json(sample_json);
  EXPECT_EQ(s["frames"].get<int>(), 40);
  const double mean_steps = s["nearest_training_distance_steps"]["mean"].get<double>();
  EXPECT_TRUE(std::isfinite(mean_steps) && mean_steps >= 0.0) << s.dump(2);
  // The sampled walk advances: the root moves by the training walk's mean velocity.
  const Eigen::Vector3d v(s["root_velocity_mm_per_frame"][0].get<double>(), s["root_velocity_mm_per_frame"][1].get<double>(),
                          s["root_velocity_mm_per_frame"][2].get<double>());
  EXPECT_GT(v.norm(), 5.0) << "07_01 is a walk across the capture volume";
  // Same seed, same motion (deterministic sampling).
  const fs::path bvh2 = w.dir / "sample2.bvh";
  ASSERT_EQ(run_cli({"sample", "--model", w.model.string(), "--frames", "40", "--seed", "7", "--out", bvh2.string()}).exit_code, 0);
  EXPECT_EQ(load_motion(bvh2.string()).frames, sampled.frames);

  const CliResult eval = run_cli({"eval-prior", "--model", w.model.string(), "--json", "--training", "--subsample", "8",
                                  walk.string(), held_out.string() + ":0:200"});
  ASSERT_EQ(eval.exit_code, 0) << describe(eval);
  const json e = json::parse(eval.out);
  for (const char* key : {"mean_error", "median_error", "max_error", "poses", "jumps", "learn_seconds", "mean_joint_error_mm", "files",
                          "training"})
    EXPECT_TRUE(e.contains(key)) << "eval-prior JSON lacks '" << key << "'";
  const Motion source = load_motion(walk.string());
  EXPECT_EQ(e["poses"].get<int>(), (source.num_frames() + 7) / 8 + 25);
  EXPECT_NEAR(e["learn_seconds"].get<double>(), c.learn_seconds, 1e-9);
  EXPECT_EQ(e["jumps"].get<int>(), read_json(w.report)["jumps"].get<int>());
  EXPECT_LE(e["median_error"].get<double>(), e["max_error"].get<double>());
  EXPECT_GT(e["mean_joint_error_mm"].get<double>(), 0.0);
  // The training file at the training frames holds exactly the training poses: same errors as
  // the training group (the nearest training pose is the pose itself), and the mm figure does
  // not depend on the root, which differs (the file's own vs. the template's).
  const json& f0 = e["files"][0];
  // Both come out of arg min_x L(x, y) from the same start with inputs equal to rounding (the
  // file's poses are re-encoded), so they agree to the optimiser's tolerance, not to 1e-15.
  EXPECT_NEAR(f0["mean_error"].get<double>(), e["training"]["mean_error"].get<double>(), 1e-7);
  EXPECT_NEAR(f0["mean_joint_error_mm"].get<double>(), e["training"]["mean_joint_error_mm"].get<double>(), 1e-6);
  // A held-out walk is reconstructed less well than the training poses.
  EXPECT_GT(e["files"][1]["mean_error"].get<double>(), f0["mean_error"].get<double>());
}

TEST(GpCli, SgplvmLearnsButHasNoDynamicsToSample) {
  PRIORTRACK_DATA_OR_SKIP(walk, "cmu/07/07_02.amc");
  const fs::path dir = temp_dir("gp_cli_sgplvm");
  const fs::path model = dir / "walk.sgplvm", report = dir / "learn.json";
  const CliResult learn = run_cli({"learn", "--model", "sgplvm", "--latent-dim", "2", "--subsample", "8", "--iters", "30",
                                   "--active-set", "20", "--report", report.string(), "--out", model.string(), walk.string()});
  ASSERT_EQ(learn.exit_code, 0) << describe(learn);
  EXPECT_EQ(read_json(report)["model"]["active_set"].get<int>(), 20);
  EXPECT_EQ(gp::model_file_type(model), "sgplvm");
  ASSERT_EQ(run_cli({"plot", "--model", model.string(), "--out", (dir / "l.png").string(), "--size", "100"}).exit_code, 0);
  EXPECT_TRUE(is_png(dir / "l.png"));
  const CliResult sample = run_cli({"sample", "--model", model.string(), "--out", (dir / "s.bvh").string()});
  EXPECT_NE(sample.exit_code, 0);
  EXPECT_NE(sample.err.find("no dynamics"), std::string::npos) << describe(sample);
  EXPECT_FALSE(fs::exists(dir / "s.bvh"));
  const CliResult eval = run_cli({"eval-prior", "--model", model.string(), "--json"});
  ASSERT_EQ(eval.exit_code, 0) << describe(eval);
  EXPECT_GT(json::parse(eval.out)["training"]["poses"].get<int>(), 20) << "every training pose, active or not";
}

TEST(GpCli, SeveralSubjectsCyclesOnlyAndReplicatedFirstPoses) {
  PRIORTRACK_DATA_OR_SKIP(a, "cmu/07/07_01.amc");
  PRIORTRACK_DATA_OR_SKIP(b, "cmu/35/35_01.amc");
  const fs::path dir = temp_dir("gp_cli_multi");
  const fs::path model = dir / "two.gpdm", report = dir / "learn.json";
  const CliResult learn = run_cli({"learn", "--model", "gpdm", "--subsample", "8", "--iters", "10", "--cycles-only", "--replicate-first",
                                   "--report", report.string(), "--out", model.string(), a.string(), b.string()});
  ASSERT_EQ(learn.exit_code, 0) << describe(learn);
  const json r = read_json(report);
  ASSERT_EQ(r["transferred_files"].size(), 1u) << "35_01 goes onto subject 07's skeleton";
  EXPECT_EQ(r["transferred_files"][0].get<std::string>(), b.string());
  const ModelContext c = context_of(model);
  int poses = 0;
  for (int n : c.sequence_lengths) poses += n;
  EXPECT_GE(c.sequence_lengths.size(), 2u);
  EXPECT_EQ(r["N"].get<int>(), poses + static_cast<int>(c.sequence_lengths.size())) << "one replicated first pose per sequence";
  for (const auto& s : r["sequences"]) EXPECT_GT(s["start"].get<int>() + s["end"].get<int>(), 0) << "cycle ranges: " << r["sequences"];
  // The cycles are a strict part of the file.
  const Motion first = load_motion(a.string());
  EXPECT_LT(c.sequence_lengths[0], (first.num_frames() + 7) / 8);
}

fs::path write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

TEST(GpCli, LearnsFromAPlainMatrix) {
  const fs::path dir = temp_dir("gp_cli_matrix");
  std::ostringstream m;
  m << "# two sequences of a 2-D oscillation in 4 columns, column 3 constant\n";
  for (int s = 0; s < 2; ++s)
    for (int t = 0; t < 20; ++t) {
      const double a = 2.0 * 3.14159265358979 * t / 20.0 + 0.3 * s;
      m << std::cos(a) << " " << std::sin(a) << "\t" << 0.5 * std::cos(2 * a) << " 7.25\n";
    }
  const fs::path matrix = write_text(dir / "poses.txt", m.str());
  const fs::path model = dir / "m.gpdm", report = dir / "learn.json";
  const CliResult learn = run_cli({"learn", "--model", "gpdm", "--latent-dim", "2", "--iters", "25", "--matrix", matrix.string(),
                                   "--sequence-lengths", "20,20", "--report", report.string(), "--out", model.string()});
  ASSERT_EQ(learn.exit_code, 0) << describe(learn);
  const json r = read_json(report);
  EXPECT_EQ(r["N"].get<int>(), 40);
  EXPECT_EQ(r["D"].get<int>(), 3);
  EXPECT_EQ(r["removed_columns"], json::array({3}));
  EXPECT_EQ(r["sequence_lengths"], json::array({20, 20}));
  const ModelContext c = context_of(model);
  EXPECT_FALSE(c.layout.has_value());
  EXPECT_EQ(c.skeleton.num_joints(), 0);
  EXPECT_EQ(c.sequence_lengths, (std::vector<int>{20, 20}));
  // Without a skeleton / layout, commands that need one refuse clearly.
  const CliResult sample = run_cli({"sample", "--model", model.string(), "--out", (dir / "s.bvh").string()});
  EXPECT_NE(sample.exit_code, 0);
  EXPECT_NE(sample.err.find("plain matrix"), std::string::npos) << describe(sample);
  const CliResult track = run_cli({"track", "--prior", model.string(), "--obs", (dir / "none.json").string(), "--out",
                                   (dir / "t.bvh").string()});
  EXPECT_NE(track.exit_code, 0);
  EXPECT_NE(track.err.find("plain matrix"), std::string::npos) << describe(track);
  // Its own training rows can still be evaluated (pose-vector errors; no 3-D figure).
  const CliResult own = run_cli({"eval-prior", "--model", model.string(), "--json"});
  ASSERT_EQ(own.exit_code, 0) << describe(own);
  EXPECT_EQ(json::parse(own.out)["poses"].get<int>(), 40);
  EXPECT_EQ(json::parse(own.out)["mean_joint_error_mm"].get<double>(), 0.0);
  PRIORTRACK_DATA_OR_SKIP(walk, "cmu/07/07_01.amc");
  const CliResult eval = run_cli({"eval-prior", "--model", model.string(), walk.string()});
  EXPECT_NE(eval.exit_code, 0);
  EXPECT_NE(eval.err.find("plain matrix"), std::string::npos) << describe(eval);
}

TEST(GpCli, MalformedMatrixNamesFileAndLine) {
  const fs::path dir = temp_dir("gp_cli_bad_matrix");
  const fs::path out = dir / "m.gpdm";
  const fs::path bad_token = write_text(dir / "token.txt", "1 2 3\n4 5 6\n\n7 x8 9\n");
  CliResult r = run_cli({"learn", "--model", "gpdm", "--matrix", bad_token.string(), "--out", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(bad_token.string() + ":4"), std::string::npos) << describe(r);
  EXPECT_NE(r.err.find("'x8'"), std::string::npos) << describe(r);
  const fs::path ragged = write_text(dir / "ragged.txt", "1 2 3\n4 5 6\n7 8\n");
  r = run_cli({"learn", "--model", "gpdm", "--matrix", ragged.string(), "--out", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(ragged.string() + ":3"), std::string::npos) << describe(r);
  EXPECT_NE(r.err.find("expected 3 numbers per row"), std::string::npos) << describe(r);
  const fs::path empty = write_text(dir / "empty.txt", "# nothing\n\n");
  r = run_cli({"learn", "--model", "gpdm", "--matrix", empty.string(), "--out", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("no numbers"), std::string::npos) << describe(r);
  const fs::path good = write_text(dir / "good.txt", "1 2\n2 1\n3 5\n4 0\n");
  r = run_cli({"learn", "--model", "gpdm", "--matrix", good.string(), "--sequence-lengths", "2,3", "--out", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("sum to 5"), std::string::npos) << describe(r);
  r = run_cli({"learn", "--model", "gpdm", "--matrix", (dir / "missing.txt").string(), "--out", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("missing.txt"), std::string::npos) << describe(r);
  EXPECT_FALSE(fs::exists(out));
}

TEST(GpCli, BadOptionsAreRefused) {
  const fs::path dir = temp_dir("gp_cli_options");
  const fs::path matrix = write_text(dir / "m.txt", "1 2\n2 1\n3 5\n4 0\n5 2\n6 1\n");
  const std::string out = (dir / "x.model").string();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"learn", "--model", "gplvm9", "--matrix", matrix.string(), "--out", out}, "--model must be"},
      {{"learn", "--model", "gpdm", "--optimizer", "newton", "--matrix", matrix.string(), "--out", out}, "newton"},
      {{"learn", "--model", "gpdm", "--init", "tsne", "--matrix", matrix.string(), "--out", out}, "tsne"},
      {{"learn", "--model", "gpdm", "--active-set", "3", "--matrix", matrix.string(), "--out", out}, "--active-set"},
      {{"learn", "--model", "sgplvm", "--replicate-first", "--matrix", matrix.string(), "--out", out}, "--replicate-first"},
      {{"learn", "--model", "gpdm", "--subsample", "0", "--matrix", matrix.string(), "--out", out}, "--subsample"},
      {{"learn", "--model", "gpdm", "--latent-dim", "0", "--matrix", matrix.string(), "--out", out}, "--latent-dim"},
      {{"learn", "--model", "gpdm", "--subsample", "6", "--matrix", matrix.string(), "--out", out}, "at least 2"},
      {{"learn", "--model", "gpdm", "--out", out}, "expected motion files"},
      {{"learn", "--model", "gpdm", "--matrix", matrix.string()}, "--out"},
      {{"learn", "--model", "bgpdm", "--cycles-only", "--matrix", matrix.string(), "--out", out}, "--cycles-only"},
  };
  for (const Case& c : cases) {
    const CliResult r = run_cli(c.args);
    std::string line;
    for (const auto& a : c.args) line += a + " ";
    EXPECT_NE(r.exit_code, 0) << line;
    EXPECT_NE((r.err + r.out).find(c.message), std::string::npos) << line << "\n" << describe(r);
  }
  EXPECT_FALSE(fs::exists(out));
  // A model learned correctly, then sampled with bad options.
  const std::string model = (dir / "ok.gpdm").string();
  ASSERT_EQ(run_cli({"learn", "--model", "gpdm", "--latent-dim", "1", "--iters", "5", "--matrix", matrix.string(), "--out", model}).exit_code,
            0);
  const CliResult plot = run_cli({"plot", "--model", model, "--out", (dir / "p.png").string()});
  EXPECT_NE(plot.exit_code, 0);
  EXPECT_NE(plot.err.find("d >= 2"), std::string::npos) << describe(plot);
}

TEST(GpCli, CorruptModelFilesGiveClearErrors) {
  PRIORTRACK_DATA_OR_SKIP(walk, "cmu/07/07_01.amc");
  const LearnedWalk& w = learned_walk(walk);
  ASSERT_EQ(w.learn.exit_code, 0) << describe(w.learn);
  const fs::path dir = temp_dir("gp_cli_corrupt");
  std::ifstream in(w.model, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  const fs::path truncated = dir / "truncated.model", flipped = dir / "flipped.model", garbage = dir / "garbage.model";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  std::string f = bytes;
  f[f.size() / 2] = static_cast<char>(f[f.size() / 2] ^ 0x5a);
  std::ofstream(flipped, std::ios::binary) << f;
  std::ofstream(garbage, std::ios::binary) << "this is not a model file\n";
  for (const fs::path& bad : {truncated, flipped, garbage}) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"plot", "--model", bad.string(), "--out", (dir / "p.png").string()},
          std::vector<std::string>{"sample", "--model", bad.string(), "--out", (dir / "s.bvh").string()},
          std::vector<std::string>{"eval-prior", "--model", bad.string(), walk.string()}}) {
      const CliResult r = run_cli(args);
      EXPECT_EQ(r.exit_code, 1) << args[0] << " " << bad << "\n" << describe(r);
      EXPECT_NE(r.err.find(bad.string()), std::string::npos) << args[0] << " names the file\n" << describe(r);
    }
  }
  EXPECT_FALSE(fs::exists(dir / "p.png"));
  EXPECT_FALSE(fs::exists(dir / "s.bvh"));
  const CliResult missing = run_cli({"eval-prior", "--model", (dir / "none.model").string()});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("none.model"), std::string::npos) << describe(missing);
}

}  // namespace
}  // namespace priortrack
