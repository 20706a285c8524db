// Round trips on every bundled CMU file: AMC -> BVH text -> AMC and BVH -> BVH text -> BVH keep
// every joint's world position within 1e-3 mm. All frames of every file are checked (the whole
// set takes about a second), and the worst error per file is printed and recorded.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "io/io_test_util.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"
#include "priortrack/io/convert.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

constexpr double kToleranceMm = 1e-3;

struct AmcCase {
  const char* asf;
  const char* amc;
};

class AmcBvhAmcRoundTrip : public ::testing::TestWithParam<AmcCase> {};

TEST_P(AmcBvhAmcRoundTrip, WorldPositionsWithinAMicrometre) {
  const AmcCase c = GetParam();
  PRIORTRACK_DATA_OR_SKIP(asf, c.asf);
  PRIORTRACK_DATA_OR_SKIP(amc, c.amc);
  const Skeleton skeleton = read_asf(asf);
  const Motion original = read_amc(amc, skeleton);
  const Motion bvh_form = to_bvh_form(original, "ZXY");
  const std::string text = format_bvh(bvh_form);  // cm, 9 significant digits, >= 6 decimals
  const Motion bvh = parse_bvh(text, std::filesystem::path(c.amc).stem().string() + ".bvh");
  EXPECT_DOUBLE_EQ(bvh.skeleton.source_length_unit_mm, 10.0) << "the unit guess should recognise cm";
  double residual = -1;
  const Motion back = transfer_to_skeleton(bvh, skeleton, &residual);
  ASSERT_EQ(back.num_frames(), original.num_frames());

  std::string joint_bvh, joint_back;
  int frame_bvh = -1, frame_back = -1;
  const double err_bvh = testing::max_position_error(original, bvh, 1, &joint_bvh, &frame_bvh);
  const double err_back = testing::max_position_error(original, back, 1, &joint_back, &frame_back);
  std::cout << "[ round trip ] " << c.amc << " (" << original.num_frames() << " frames): AMC->BVH " << err_bvh
            << " mm, AMC->BVH->AMC " << err_back << " mm (worst " << joint_back << " frame " << frame_back
            << "), rotation residual " << residual << " rad\n";
  RecordProperty("max_error_mm_amc_bvh", std::to_string(err_bvh));
  RecordProperty("max_error_mm_amc_bvh_amc", std::to_string(err_back));
  EXPECT_LT(err_bvh, kToleranceMm) << "worst joint " << joint_bvh << " frame " << frame_bvh;
  EXPECT_LT(err_back, kToleranceMm) << "worst joint " << joint_back << " frame " << frame_back;
  EXPECT_LT(residual, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(BundledCmu, AmcBvhAmcRoundTrip,
                         ::testing::Values(AmcCase{"cmu/07/07.asf", "cmu/07/07_01.amc"}, AmcCase{"cmu/07/07.asf", "cmu/07/07_02.amc"},
                                           AmcCase{"cmu/07/07.asf", "cmu/07/07_09.amc"}, AmcCase{"cmu/07/07.asf", "cmu/07/07_10.amc"},
                                           AmcCase{"cmu/07/07.asf", "cmu/07/07_11.amc"}, AmcCase{"cmu/35/35.asf", "cmu/35/35_01.amc"},
                                           AmcCase{"cmu/49/49.asf", "cmu/49/49_18.amc"}, AmcCase{"cmu/49/49.asf", "cmu/49/49_19.amc"},
                                           AmcCase{"cmu/49/49.asf", "cmu/49/49_20.amc"}),
                         [](const ::testing::TestParamInfo<AmcCase>& info) {
                           return std::filesystem::path(info.param.amc).stem().string();
                         });

class BvhBvhRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(BvhBvhRoundTrip, WorldPositionsWithinAMicrometre) {
  PRIORTRACK_DATA_OR_SKIP(file, GetParam());
  const Motion original = read_bvh(file);
  const std::string text = format_bvh(original, {.length_unit_mm = original.skeleton.source_length_unit_mm});
  const Motion back = parse_bvh(text, file.string());
  EXPECT_DOUBLE_EQ(back.skeleton.source_length_unit_mm, original.skeleton.source_length_unit_mm);
  std::string joint;
  int frame = -1;
  const double err = testing::max_position_error(original, back, 1, &joint, &frame);
  std::cout << "[ round trip ] " << GetParam() << " (" << original.num_frames() << " frames, " << original.skeleton.num_joints()
            << " joints): BVH->BVH " << err << " mm (worst " << joint << " frame " << frame << ")\n";
  RecordProperty("max_error_mm_bvh_bvh", std::to_string(err));
  EXPECT_LT(err, kToleranceMm) << "worst joint " << joint << " frame " << frame;
  // A second pass is a fixed point: the text is reproduced exactly.
  EXPECT_EQ(format_bvh(back, {.length_unit_mm = back.skeleton.source_length_unit_mm}), text);
}

INSTANTIATE_TEST_SUITE_P(BundledICloneBvh, BvhBvhRoundTrip,
                         ::testing::Values("cmu-bvh-iclone/02/002_01.bvh", "cmu-bvh-iclone/02/002_02.bvh",
                                           "cmu-bvh-iclone/02/002_03.bvh", "cmu-bvh-iclone/02/002_04.bvh",
                                           "cmu-bvh-iclone/03/003_01.bvh", "cmu-bvh-iclone/05/005_01.bvh",
                                           "cmu-bvh-iclone/07/007_01.bvh"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::filesystem::path(info.param).stem().string();
                         });

}  // namespace
}  // namespace priortrack
