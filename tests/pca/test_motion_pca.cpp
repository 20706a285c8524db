// PCA motion model (pca/motion_pca.h): eqs. 4.4, 4.5, 4.17, 4.18, phase evaluation with
// derivatives (eq. 4.9), sampling, model files.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "pca_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/io/skeleton_json.h"
#include "priortrack/motion/root_statistics.h"
#include "priortrack/pca/motion_pca.h"
#include "priortrack/pca/synthesis.h"

namespace priortrack::pca {
namespace {

using namespace priortrack::testing;

struct Fixture {
  MotionDatabase db;
  MotionPca model;
};

const Fixture& fixture_model() {
  static const Fixture f = [] {
    MotionDatabaseOptions o;
    o.samples = 17;
    MotionDatabase db = build_motion_database(synthetic_sources(), o);
    MotionPca m = MotionPca::learn(db, {});
    return Fixture{std::move(db), std::move(m)};
  }();
  return f;
}

TEST(MotionPca, VarianceCurveAndChosenDimension) {
  const MotionPca& m = fixture_model().model;
  const Eigen::VectorXd q = m.q_curve();
  ASSERT_GT(q.size(), 1);
  for (Eigen::Index i = 1; i < q.size(); ++i) EXPECT_GE(q[i], q[i - 1]);
  EXPECT_NEAR(q[q.size() - 1], 1.0, 1e-12);
  EXPECT_GE(m.q_of_d(m.dims()), 0.9);
  EXPECT_EQ(m.q_of_d(0), 0.0);
  // The variance target alone: d is the smallest with Q(d) >= 0.9; the default keeps at least
  // min_dims (5) eigen-motions, or every one there is.
  MotionPcaOptions variance_only;
  variance_only.min_dims = 0;
  const MotionPca v = MotionPca::learn(fixture_model().db, variance_only);
  EXPECT_GE(v.q_of_d(v.dims()), 0.9);
  EXPECT_LT(v.q_of_d(v.dims() - 1), 0.9) << "d is the smallest with Q(d) >= 0.9";
  const int rank = static_cast<int>(m.eigenvalues().size());
  EXPECT_EQ(m.dims(), std::max(v.dims(), std::min(5, rank))) << "rank " << rank << ", variance alone " << v.dims();
  MotionPcaOptions bad;
  bad.min_dims = -1;
  EXPECT_FALSE(bad.IsValid(nullptr));
  for (Eigen::Index i = 1; i < m.eigenvalues().size(); ++i) EXPECT_GE(m.eigenvalues()[i - 1], m.eigenvalues()[i]);
  // Eigenvalues are the sample covariance's: their sum is the total variance of the vectors.
  const Eigen::MatrixXd c = fixture_model().db.vectors.rowwise() - m.mean().transpose();
  EXPECT_NEAR(m.eigenvalues().sum(), c.squaredNorm() / (c.rows() - 1), 1e-9 * m.eigenvalues().sum());
}

TEST(MotionPca, BasisIsOrthonormalAndProjectionMatchesEq417) {
  const Fixture& f = fixture_model();
  const MotionPca& m = f.model;
  const Eigen::MatrixXd g = m.basis().transpose() * m.basis();
  EXPECT_LT((g - Eigen::MatrixXd::Identity(m.dims(), m.dims())).cwiseAbs().maxCoeff(), 1e-10);
  for (int i = 0; i < f.db.num_vectors(); ++i) {
    const Eigen::VectorXd x = m.project(f.db.vectors.row(i).transpose());
    EXPECT_LT((x - m.training_coefficients().row(i).transpose()).norm(), 1e-9) << "vector " << i;
  }
  // With every component kept, reconstruction (eq. 4.16) is exact.
  MotionPcaOptions all;
  all.dims = static_cast<int>(m.eigenvalues().size());
  const MotionPca full = MotionPca::learn(f.db, all);
  for (int i = 0; i < f.db.num_vectors(); ++i) {
    const Eigen::VectorXd y = f.db.vectors.row(i).transpose();
    EXPECT_LT((full.reconstruct(full.project(y)) - y).cwiseAbs().maxCoeff(), 1e-9) << "vector " << i;
  }
  MotionPcaOptions too_many;
  too_many.dims = all.dims + 1;
  EXPECT_THROW(MotionPca::learn(f.db, too_many), InvalidArgument);
}

TEST(MotionPca, DistanceIsEq418) {
  const MotionPca& m = fixture_model().model;
  const Eigen::VectorXd a = m.training_coefficients().row(0).transpose(), b = m.training_coefficients().row(3).transpose();
  const Eigen::VectorXd l = m.retained_eigenvalues();
  double num = 0;
  for (int i = 0; i < m.dims(); ++i) num += l[i] * (a[i] - b[i]) * (a[i] - b[i]);
  EXPECT_NEAR(m.distance(a, b), std::sqrt(num / l.sum()), 1e-14);
  EXPECT_EQ(m.distance(a, a), 0.0);
  EXPECT_THROW(m.distance(a, Eigen::VectorXd::Zero(1)), InvalidArgument);
}

TEST(MotionPca, PoseAtKnotsIsTheReconstructedMotionVector) {
  const MotionPca& m = fixture_model().model;
  const Eigen::VectorXd x = m.training_coefficients().row(2).transpose();
  const Eigen::VectorXd y = m.reconstruct(x);
  const int d = m.pose_size();
  Eigen::VectorXd pose;
  for (int n = 1; n < m.samples() - 1; ++n) {
    m.pose_at(static_cast<double>(n) / (m.samples() - 1), x, &pose);
    EXPECT_LT((pose - y.segment(n * d, d)).cwiseAbs().maxCoeff(), 1e-10) << "sample " << n;
  }
  // The cycle closes: mu = 0 and mu = 1 give the same pose, between the first and last samples.
  Eigen::VectorXd p0, p1;
  m.pose_at(0.0, x, &p0);
  m.pose_at(1.0, x, &p1);
  EXPECT_LT((p0 - p1).norm(), 1e-12);
  EXPECT_LT((p0 - 0.5 * (y.head(d) + y.tail(d))).norm(), 1e-10);
}

TEST(MotionPca, PhaseAndCoefficientDerivativesMatchCentralDifferences) {
  const MotionPca& m = fixture_model().model;
  const Eigen::VectorXd x = 0.7 * m.training_coefficients().row(1).transpose();
  for (double mu : {0.03, 0.41, 0.88, 1.37}) {
    Eigen::VectorXd pose, dmu;
    Eigen::MatrixXd dx;
    m.pose_at(mu, x, &pose, &dmu, &dx);
    Eigen::VectorXd z(1 + x.size());
    z << mu, x;
    const auto f = [&](const Eigen::VectorXd& v) {
      Eigen::VectorXd out;
      m.pose_at(v[0], v.tail(v.size() - 1), &out);
      return out;
    };
    const Eigen::MatrixXd numeric = numeric_jacobian(f, z);
    Eigen::MatrixXd analytic(pose.size(), z.size());
    analytic << dmu, dx;
    EXPECT_TRUE(jacobians_match(analytic, numeric, 1e-6, "d psi / d(mu, x) at mu " + std::to_string(mu)));
  }
}

TEST(MotionPca, SamplesLieAtTheRequestedMahalanobisRadius) {
  const MotionPca& m = fixture_model().model;
  std::mt19937_64 rng(5);
  for (double sigma : {0.0, 1.0, 3.0}) {
    const Eigen::VectorXd x = m.sample_coefficients(rng, sigma);
    EXPECT_NEAR(std::sqrt((x.array().square() / m.retained_eigenvalues().array()).sum()), sigma, 1e-12);
  }
  std::mt19937_64 a(9), b(9);
  EXPECT_EQ(m.sample_coefficients(a, 2.0), m.sample_coefficients(b, 2.0)) << "seeded sampling is deterministic";
  EXPECT_THROW(m.sample_coefficients(rng, -1.0), InvalidArgument);
}

TEST(MotionPca, LearningIsDeterministicIncludingSigns) {
  const Fixture& f = fixture_model();
  const MotionPca again = MotionPca::learn(f.db, {});
  EXPECT_EQ(again.basis(), f.model.basis());
  EXPECT_EQ(again.training_coefficients(), f.model.training_coefficients());
}

TEST(MotionPca, ModelFileRoundTripsExactly) {
  const MotionPca& m = fixture_model().model;
  const auto path = temp_dir("pca_model") / "walk.model";
  write_motion_pca(path, m);
  EXPECT_EQ(gp::model_file_type(path), "pca-motion");
  const MotionPca back = read_motion_pca(path);
  EXPECT_EQ(back.mean(), m.mean());
  EXPECT_EQ(back.basis(), m.basis());
  EXPECT_EQ(back.eigenvalues(), m.eigenvalues());
  EXPECT_EQ(back.training_coefficients(), m.training_coefficients());
  EXPECT_EQ(back.root_trajectory().position, m.root_trajectory().position);
  EXPECT_EQ(back.legs_together_phases(), m.legs_together_phases());
  EXPECT_EQ(back.kind(), m.kind());
  EXPECT_EQ(back.frame_time(), m.frame_time());
  ASSERT_EQ(back.training_info().size(), m.training_info().size());
  EXPECT_EQ(back.training_info()[3].label, m.training_info()[3].label);
  EXPECT_EQ(back.training_info()[3].key_frames, m.training_info()[3].key_frames);
  EXPECT_EQ(back.layout().names(), m.layout().names());
  Eigen::VectorXd a, b;
  m.pose_at(0.3, m.training_coefficients().row(0).transpose(), &a);
  back.pose_at(0.3, m.training_coefficients().row(0).transpose(), &b);
  EXPECT_EQ(a, b);
}

TEST(MotionPca, RootStatisticsTravelWithTheModel) {
  const Fixture& f = fixture_model();
  const MotionPca& m = f.model;
  // Learned with the training motions (synthetic walks: they move forward and stand upright).
  const auto up = parse_root_statistics(m.root_statistics(), "root_up", "model");
  const auto turn = parse_root_statistics(m.root_statistics(), "root_turn", "model");
  ASSERT_TRUE(up && turn) << m.root_statistics();
  EXPECT_TRUE(up->directed());
  EXPECT_GT(up->samples, 10);
  EXPECT_EQ(m.root_statistics(), f.db.root_statistics);
  const auto sway = parse_root_up_given_pose(m.root_statistics(), m.layout().size(), "model");
  ASSERT_TRUE(sway) << "the up vector given the pose (in the model's layout)";
  EXPECT_LT(sway->residual_covariance.trace(), up->covariance.trace());
  EXPECT_EQ(m.root_statistics_frame_time(), synthetic_sources().front().motion.frame_time);
  // Round trip through the file.
  const auto dir = temp_dir("pca_model_root");
  write_motion_pca(dir / "walk.model", m);
  const MotionPca back = read_motion_pca(dir / "walk.model");
  EXPECT_EQ(back.root_statistics(), m.root_statistics());
  EXPECT_EQ(back.root_statistics_frame_time(), m.root_statistics_frame_time());
  // A file learned before the statistics existed reads with none (the root terms stay off).
  nlohmann::json j = nlohmann::json::from_cbor(encode_motion_pca_payload(m));
  j.erase("root_statistics");
  j.erase("root_statistics_frame_time");
  const std::vector<std::uint8_t> old = nlohmann::json::to_cbor(j);
  const MotionPca before = decode_motion_pca(old, m.layout().to_json_string(), skeleton_to_json(m.skeleton()), "old.model");
  EXPECT_EQ(before.root_statistics(), "{}");
  EXPECT_EQ(before.root_statistics_frame_time(), 0.0);
  // Malformed statistics name the file.
  for (const char* bad : {R"("walk")", R"({"root_up": {"mean": [0, 1]}})"}) {
    nlohmann::json k = nlohmann::json::from_cbor(encode_motion_pca_payload(m));
    k["root_statistics"] = nlohmann::json::parse(bad);
    try {
      decode_motion_pca(nlohmann::json::to_cbor(k), m.layout().to_json_string(), skeleton_to_json(m.skeleton()), "bad.model");
      FAIL() << "expected ParseError for root_statistics " << bad;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.model"), std::string::npos) << bad << ": " << e.what();
    }
  }
}

TEST(MotionPca, CorruptOrForeignModelFilesAreRejected) {
  const MotionPca& m = fixture_model().model;
  const auto dir = temp_dir("pca_model_bad");
  // Another model type in the envelope.
  gp::ModelEnvelope e{"gpdm", gp::kModelFormatVersion, encode_motion_pca_payload(m), {}};
  gp::write_model_file(dir / "gpdm.model", e);
  EXPECT_THROW(read_motion_pca(dir / "gpdm.model"), ParseError);
  // A pca-motion envelope whose payload misses the skeleton slot.
  e.model_type = "pca-motion";
  gp::write_model_file(dir / "noskel.model", e);
  try {
    read_motion_pca(dir / "noskel.model");
    FAIL() << "expected ParseError";
  } catch (const ParseError& ex) {
    EXPECT_NE(std::string(ex.what()).find("noskel.model"), std::string::npos) << ex.what();
  }
  // Truncated file.
  write_motion_pca(dir / "ok.model", m);
  std::string bytes = priortrack::read_file(dir / "ok.model");
  bytes.resize(bytes.size() / 2);
  std::ofstream(dir / "cut.model", std::ios::binary) << bytes;
  EXPECT_THROW(read_motion_pca(dir / "cut.model"), ParseError);
}

TEST(Synthesis, MeanMotionWalksForwardOnTheGround) {
  const MotionPca& m = fixture_model().model;
  SynthesisOptions o;
  o.frames = 150;
  const Motion walk = synthesize_motion(m, Eigen::VectorXd::Zero(m.dims()), o);
  ASSERT_EQ(walk.num_frames(), 150);
  EXPECT_TRUE(walk.frames.allFinite());
  // Forward progress: ~ mean stride per cycle.
  const double dz = walk.frames(149, 2) - walk.frames(0, 2);
  const double cycles = 149 * m.frame_time() / m.mean_duration_s();
  const Eigen::Vector3d stride = m.root_trajectory().position.bottomRows(1).transpose();
  EXPECT_NEAR(std::abs(dz), cycles * stride.norm() * leg_length(m.skeleton()).mean_mm, 60.0);
  const Plausibility p = check_plausibility(walk, m.up());
  EXPECT_EQ(p.frames, 150);
  // The mean motion's feet behave like the training walks' (the synthetic walker does not plant
  // its stance foot, so its lowest foot wobbles by several cm too).
  const Motion train = synthetic_sources()[2].motion;
  const Plausibility t = check_plausibility(train, m.up());
  EXPECT_LT(p.lowest_foot_max_mm - p.lowest_foot_min_mm, t.lowest_foot_max_mm - t.lowest_foot_min_mm + 15.0);
  EXPECT_NEAR(p.lowest_foot_min_mm, t.lowest_foot_min_mm, 40.0) << "same ground level";
  EXPECT_GT(p.highest_foot_max_mm - p.lowest_foot_min_mm, 20.0) << "a swing foot lifts";
  SynthesisOptions in_place = o;
  in_place.root = RootMotion::InPlace;
  const Motion still = synthesize_motion(m, Eigen::VectorXd::Zero(m.dims()), in_place);
  EXPECT_NEAR(still.frames(149, 2), still.frames(0, 2), 1e-9);
  SynthesisOptions faster = o;
  faster.advance_legs = 2.0 * stride.norm();
  const Motion fast = synthesize_motion(m, Eigen::VectorXd::Zero(m.dims()), faster);
  EXPECT_NEAR(std::abs(fast.frames(149, 2) - fast.frames(0, 2)), 2.0 * std::abs(dz), 0.05 * std::abs(dz) + 5.0);
  EXPECT_THROW(synthesize_motion(m, Eigen::VectorXd::Zero(m.dims() + 1), o), InvalidArgument);
}

TEST(Synthesis, PlausibilityCountsLimitViolations) {
  Motion walk = synthesize_motion(fixture_model().model, Eigen::VectorXd::Zero(fixture_model().model.dims()), {});
  const int dof = walk.skeleton.find_dof("LeftLeg.Xrotation");
  ASSERT_GE(dof, 0);
  const auto [j, c] = walk.skeleton.dof_owner(dof);
  walk.skeleton.mutable_joint(j).limits[static_cast<size_t>(c)] = Limit{-0.1, 0.1};
  const Plausibility p = check_plausibility(walk, Eigen::Vector3d::UnitY());
  EXPECT_EQ(p.limited_dofs, 1);
  ASSERT_EQ(p.violations.size(), 1u);
  EXPECT_EQ(p.violations[0].dof, "LeftLeg.Xrotation");
  EXPECT_GT(p.violations[0].frames, 0);
  EXPECT_GT(p.worst_violation, 0.3) << "the knee flexes by ~1 rad";
}

}  // namespace
}  // namespace priortrack::pca
