// Model context: encoding training motions and the metadata round trip of model files.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "priortrack/core/error.h"
#include "priortrack/io/bvh.h"
#include "priortrack/io/model_context.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

using testing::fixture;

Motion fixture_motion() { return read_bvh(fixture("bvh/cmu_motionbuilder_style.bvh")); }

TEST(ModelContext, EncodesStackedMotionsWithConstantEntriesDropped) {
  Motion a = fixture_motion();
  // Hold the last joint with DOFs still (e.g. an unused finger): its entries must be dropped.
  const Joint* still = nullptr;
  for (const Joint& j : a.skeleton.joints())
    if (j.num_dofs() > 0) still = &j;
  ASSERT_NE(still, nullptr);
  for (int c = 0; c < still->num_dofs(); ++c) a.frames.col(still->first_dof + c).setConstant(0.25 * (c + 1));
  Motion b = a;
  b.source = "second";
  b.frames = a.frames.topRows(3);
  const TrainingPoses t = encode_training_motions({a, b}, Parameterization::ExpMap);
  ASSERT_TRUE(t.context.layout.has_value());
  const PoseLayout& layout = *t.context.layout;
  EXPECT_EQ(t.poses.rows(), a.num_frames() + 3);
  EXPECT_EQ(t.poses.cols(), layout.size());
  EXPECT_EQ(t.context.sequence_lengths, (std::vector<int>{a.num_frames(), 3}));
  EXPECT_DOUBLE_EQ(t.context.fps, a.fps());
  EXPECT_EQ(t.context.template_dofs, a.frame(0));
  ASSERT_EQ(t.context.training_files.size(), 2u);
  EXPECT_EQ(t.context.training_files[1], "second");
  // Every kept column varies, every dropped one is constant; the mean is the column mean.
  EXPECT_LT(layout.size(), layout.full_size()) << still->name << " never moves";
  for (Eigen::Index c = 0; c < t.poses.cols(); ++c)
    EXPECT_GT(t.poses.col(c).maxCoeff() - t.poses.col(c).minCoeff(), 0.0) << "column " << c;
  ASSERT_TRUE(layout.has_mean());
  EXPECT_LT((layout.mean() - t.poses.colwise().mean().transpose()).norm(), 1e-12);
  // The same frames encoded directly give the same rows.
  EXPECT_LT((layout.encode(a) - t.poses.topRows(a.num_frames())).norm(), 1e-9);
}

TEST(ModelContext, LowerDimensionalPoseVectorKeepsTheEntriesThatVaryMost) {
  const Motion a = fixture_motion();
  const TrainingPoses all = encode_training_motions({a}, Parameterization::ExpMap);
  const int D = all.context.layout->size();
  ASSERT_GT(D, 6) << "the fixture varies in more than six entries";
  const Eigen::RowVectorXd mean = all.poses.colwise().mean();
  const Eigen::RowVectorXd var = (all.poses.rowwise() - mean).colwise().squaredNorm();
  std::vector<double> sorted(var.data(), var.data() + var.size());
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  const TrainingPoses low = encode_training_motions({a}, Parameterization::ExpMap, 6);
  const PoseLayout& layout = *low.context.layout;
  ASSERT_EQ(layout.size(), 6);
  ASSERT_EQ(low.poses.cols(), 6);
  for (int i = 0; i < layout.size(); ++i) {
    const int j = all.context.layout->find(layout.entry(i).name);
    ASSERT_GE(j, 0) << layout.entry(i).name;
    EXPECT_GE(var(j), sorted[5]) << layout.entry(i).name << " is among the six of largest variance";
    EXPECT_LT((low.poses.col(i) - all.poses.col(j)).norm(), 1e-12) << layout.entry(i).name << ": the same training values";
  }
  // The entries left out decode to their training mean.
  for (int j = 0; j < D; ++j) {
    const std::string& name = all.context.layout->entry(j).name;
    if (layout.find(name) >= 0) continue;
    const auto value = layout.dropped_value(layout.find_full(name));
    ASSERT_TRUE(value.has_value()) << name;
    EXPECT_NEAR(*value, mean(j), 1e-12) << name;
  }
  EXPECT_LT((layout.mean() - low.poses.colwise().mean().transpose()).norm(), 1e-12);
  // A limit above the varying entries changes nothing; a negative one is refused.
  EXPECT_EQ(encode_training_motions({a}, Parameterization::ExpMap, D + 5).context.layout->size(), D);
  EXPECT_THROW(encode_training_motions({a}, Parameterization::ExpMap, -1), InvalidArgument);
}

TEST(ModelContext, RejectsMotionsOnAnotherSkeleton) {
  const Motion a = fixture_motion();
  Motion other = read_bvh(fixture("bvh/cmu_3dsmax_style.bvh"));
  other.source = "other.bvh";
  try {
    encode_training_motions({a, other}, Parameterization::ExpMap);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("other.bvh"), std::string::npos) << e.what();
  }
  EXPECT_THROW(encode_training_motions({}, Parameterization::ExpMap), InvalidArgument);
}

TEST(ModelContext, MetadataRoundTrip) {
  TrainingPoses t = encode_training_motions({fixture_motion()}, Parameterization::Quaternion);
  t.context.learn_seconds = 1.5;
  t.context.extra_json = R"({"model":"bgpdm"})";
  const ModelContext back = decode_model_context(model_context_layout_json(t.context),
                                                 model_context_skeleton_json(t.context), "test");
  ASSERT_TRUE(back.layout.has_value());
  EXPECT_EQ(back.layout->size(), t.context.layout->size());
  EXPECT_EQ(back.skeleton.num_dofs(), t.context.skeleton.num_dofs());
  EXPECT_EQ(back.sequence_lengths, t.context.sequence_lengths);
  EXPECT_DOUBLE_EQ(back.fps, t.context.fps);
  EXPECT_DOUBLE_EQ(back.learn_seconds, 1.5);
  EXPECT_LT((back.template_dofs - t.context.template_dofs).norm(), 1e-9);
  const Eigen::MatrixXd again = back.layout->encode(fixture_motion());
  EXPECT_LT((again - t.poses).norm(), 1e-9);
  EXPECT_THROW(decode_model_context("{not json", model_context_skeleton_json(t.context), "broken.model"), ParseError);
}

}  // namespace
}  // namespace priortrack
