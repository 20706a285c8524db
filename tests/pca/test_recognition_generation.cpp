// Recognition (pca/recognition.h, eq. 4.18, ch. 4.4.3) and generation (pca/generation.h,
// eqs. 4.18-4.20, cross-validation of ch. 4.5.4.2) on synthetic subjects.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "pca_test_data.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/normalize.h"
#include "priortrack/pca/generation.h"
#include "priortrack/pca/recognition.h"

namespace priortrack::pca {
namespace {

using namespace priortrack::testing;

struct Data {
  MotionDatabase db;
  MotionPca model;
};
const Data& data() {
  static const Data d = [] {
    MotionDatabase db = build_motion_database(synthetic_sources({900, 1300}), {});
    MotionPca m = MotionPca::learn(db, {});
    return Data{std::move(db), std::move(m)};
  }();
  return d;
}

MotionSource walk_of(SyntheticSubject s, double speed, unsigned seed, const std::string& name) {
  s.hip += 0.05 * (speed - 1100) / 400;
  MotionSource src;
  src.motion = synthetic_walk(synthetic_spec(s, speed, seed));
  src.name = name;
  src.label = s.label;
  return src;
}

TEST(Recognition, TrainingVectorsFallInTheirOwnClass) {
  const Data& d = data();
  const Recognizer r(d.model);
  ASSERT_EQ(r.classes().size(), 3u);
  for (Eigen::Index i = 0; i < d.model.training_coefficients().rows(); ++i) {
    const Prediction p = r.classify(d.model.training_coefficients().row(i).transpose());
    EXPECT_EQ(p.label, d.model.training_info()[static_cast<size_t>(i)].label) << "vector " << i;
    EXPECT_EQ(p.class_distances.front().first, p.label);
    EXPECT_EQ(p.distance, p.class_distances.front().second);
  }
}

TEST(Recognition, NewWalkOfAKnownSubjectIsNearerThanAStranger) {
  const Data& d = data();
  const Recognizer r(d.model);
  const MotionSource b = walk_of(synthetic_subjects()[1], 1100, 901, "B_new");
  SyntheticSubject stranger{"Z", 0.75, 0.6, 0.9, 500, 480};
  const MotionSource z = walk_of(stranger, 1100, 902, "Z_new");
  const Prediction pb = r.classify(motion_coefficients(d.model, b));
  const Prediction pz = r.classify(motion_coefficients(d.model, z));
  EXPECT_EQ(pb.label, "B");
  EXPECT_GT(pz.distance, 2.0 * pb.distance) << "a stranger is far from every class (" << pz.distance << " vs " << pb.distance << ")";
  RecognitionOptions knn;
  knn.classifier = Classifier::KNearest;
  knn.k = 3;
  EXPECT_EQ(r.classify(motion_coefficients(d.model, b), knn).label, "B");
  knn.k = 0;
  EXPECT_THROW(r.classify(motion_coefficients(d.model, b), knn), InvalidArgument);
}

TEST(Recognition, LeaveOneCycleOutOnSyntheticSubjects) {
  const Data& d = data();
  const CrossValidationResult cv = leave_one_out(d.db, {});
  EXPECT_EQ(static_cast<int>(cv.results.size()), d.db.num_vectors());
  EXPECT_EQ(cv.recognisable, d.db.num_vectors()) << "every class has several cycles";
  EXPECT_GE(cv.accuracy(), 0.9);
  RecognitionOptions knn;
  knn.classifier = Classifier::KNearest;
  EXPECT_GE(leave_one_out(d.db, {}, knn).accuracy(), 0.9);
  // A class with a single cycle cannot be recognised when held out.
  MotionDatabase small = select_vectors(d.db, {0, 1, 2, 3, static_cast<int>(d.db.num_vectors()) - 1});
  const CrossValidationResult one = leave_one_out(small, {});
  int unrecognisable = 0;
  for (const auto& h : one.results) unrecognisable += !h.recognisable;
  EXPECT_GE(unrecognisable, 1);
  EXPECT_LE(one.recognisable, static_cast<int>(one.results.size()) - unrecognisable);
}

TEST(Recognition, CoefficientPlotIsAPng) {
  const Data& d = data();
  const auto path = temp_dir("pca_plot") / "coefficients.png";
  write_coefficient_plot(path, d.model, {{"query", d.model.training_coefficients().row(0).transpose()}}, 300);
  // The test links no OpenCV: check the PNG signature and the IHDR size (big-endian).
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> head(24);
  in.read(reinterpret_cast<char*>(head.data()), 24);
  ASSERT_TRUE(in.good());
  const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(std::equal(sig, sig + 8, head.begin()));
  auto be32 = [&](int at) { return (head[at] << 24) | (head[at + 1] << 16) | (head[at + 2] << 8) | head[at + 3]; };
  EXPECT_EQ(be32(20), 300 + 80) << "height: panel + margins";
  const int panels = d.model.dims() >= 3 ? 2 : 1;
  EXPECT_EQ(be32(16), panels * (300 + 40) + 40 + 130) << "width: one panel per coefficient pair and a legend";
  EXPECT_THROW(write_coefficient_plot(path, d.model, {}, 50), InvalidArgument);
}

TEST(Generation, ParameterCurvesInterpolateAndExtrapolate) {
  Eigen::MatrixXd v(3, 2);
  v << 0, 1, 1, 3, 4, 2;
  const ParameterCurve c({1.0, 2.0, 3.0}, v);
  for (int i = 0; i < 3; ++i) EXPECT_LT((c.at(1.0 + i) - v.row(i).transpose()).norm(), 1e-12);
  EXPECT_TRUE(c.inside(2.5));
  EXPECT_FALSE(c.inside(3.5));
  // Linear continuation beyond the end: constant slope.
  EXPECT_NEAR((c.at(5.0) - c.at(4.0) - (c.at(4.0) - c.at(3.0))).norm(), 0.0, 1e-12);
  const ParameterCurve one({2.0}, v.topRows(1));
  EXPECT_EQ(one.at(7.0), v.row(0).transpose());
  const ParameterCurve two({2.0, 1.0}, v.topRows(2));  // unsorted input
  EXPECT_LT((two.at(1.5) - 0.5 * (v.row(0) + v.row(1)).transpose()).norm(), 1e-12);
  EXPECT_THROW(ParameterCurve({1.0}, v), InvalidArgument);
}

TEST(Generation, ADatabaseMemberRegeneratesItsOwnOtherTrial) {
  const Data& d = data();
  const MotionGenerator gen(d.model);
  ASSERT_EQ(gen.persons().size(), 3u);
  const PersonCurve& b = gen.persons()[1];
  ASSERT_EQ(b.label, "B");
  const double s1 = b.coefficients.min(), s2 = b.coefficients.max();
  const Generated g = gen.generate(b.coefficients.at(s1), s1, s2);
  EXPECT_LT((g.coefficients - b.coefficients.at(s2)).norm(), 1e-12) << "distance 0 takes all the weight (eq. 4.19)";
  for (const auto& [label, w] : g.weights) EXPECT_EQ(w, label == "B" ? 1.0 : 0.0);
  for (const std::string& w : g.warnings) EXPECT_EQ(w.find("person B"), std::string::npos) << w;
  const Generated far = gen.generate(b.coefficients.at(s1), s1, 3 * s2);
  EXPECT_FALSE(far.warnings.empty()) << "extrapolation is reported";
  EXPECT_THROW(gen.generate(Eigen::VectorXd::Zero(d.model.dims() + 1), s1, s2), InvalidArgument);
}

TEST(Generation, WeightsFollowEq419ForANewPerson) {
  const Data& d = data();
  const MotionGenerator gen(d.model);
  const MotionSource b = walk_of(synthetic_subjects()[1], 1100, 903, "B_new");
  const EncodedMotion e = encode_motion(b, d.model.layout(), d.model.database_options());
  const Eigen::VectorXd x = motion_coefficients(d.model, b);
  const double s1 = e.info[0].parameter;
  const Generated g = gen.generate(x, s1, s1 * 1.2);
  double inv = 0;
  for (const auto& [l, dist] : g.distances) inv += 1.0 / dist;
  for (size_t p = 0; p < g.weights.size(); ++p)
    EXPECT_NEAR(g.weights[p].second, (1.0 / g.distances[p].second) / inv, 1e-12) << g.weights[p].first;
  double best = 0;
  std::string best_label;
  for (const auto& [l, w] : g.weights)
    if (w > best) best = w, best_label = l;
  EXPECT_EQ(best_label, "B") << "the nearest person dominates the new style";
  const Motion m = generated_motion(d.model, g, s1 * 1.2, 2);
  EXPECT_TRUE(m.frames.allFinite());
  // The root advances s2 L T per cycle.
  const double leg = leg_length(d.model.skeleton()).mean_mm;
  const double advance = std::hypot(m.frames(m.num_frames() - 1, 0) - m.frames(0, 0), m.frames(m.num_frames() - 1, 2) - m.frames(0, 2));
  EXPECT_NEAR(advance, 2 * s1 * 1.2 * leg * g.duration_s, 0.03 * advance);
}

TEST(Generation, CrossValidationOrdersErrorsLikeFig433) {
  const Data& d = data();
  const auto rows = cross_validate_generation(d.db, {});
  ASSERT_EQ(rows.size(), 3u);
  for (const GenerationValidation& v : rows) {
    EXPECT_EQ(v.trials, 2) << v.label;
    EXPECT_FALSE(v.same_parameter_only);
    EXPECT_EQ(v.pairs, 2);
    EXPECT_TRUE(std::isfinite(v.intra_variability)) << v.label;
    EXPECT_LT(v.intra_variability, v.inter_variability) << v.label;
    EXPECT_LT(v.interpolation_error, v.inter_variability) << v.label;
  }
  EXPECT_THROW(cross_validate_generation(select_vectors(d.db, {0, 1}), {}), InvalidArgument);
}

}  // namespace
}  // namespace priortrack::pca
