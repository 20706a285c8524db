// Malformed input: every reader rejects it with a ParseError naming the file, the 1-based line
// and what was expected versus found. One test per malformation; each edits one line of a valid
// base file, so the expected line number is known exactly.
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "io/io_test_util.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"

namespace priortrack {
namespace {

using testing::expect_parse_error;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// `text` with 1-based line `n` replaced (or removed when `replacement` is nullptr).
std::string with_line(const std::string& text, int n, const char* replacement) {
  std::vector<std::string> l = lines_of(text);
  if (replacement) l.at(static_cast<size_t>(n - 1)) = replacement;
  else l.erase(l.begin() + (n - 1));
  return join(l);
}

// The first `n` lines only.
std::string first_lines(const std::string& text, int n) {
  std::vector<std::string> l = lines_of(text);
  l.resize(static_cast<size_t>(n));
  return join(l);
}

const std::string kAsf = join({":version 1.10",            // 1
                               ":name t",                  // 2
                               ":units",                   // 3
                               "  length 0.45",            // 4
                               "  angle deg",              // 5
                               ":root",                    // 6
                               "  order TX TY TZ RX RY RZ",// 7
                               "  axis XYZ",               // 8
                               "  position 0 0 0",         // 9
                               "  orientation 0 0 0",      // 10
                               ":bonedata",                // 11
                               "  begin",                  // 12
                               "    id 1",                 // 13
                               "    name thigh",           // 14
                               "    direction 0 -1 0",     // 15
                               "    length 7",             // 16
                               "    axis 0 0 0 XYZ",       // 17
                               "    dof rx ry rz",         // 18
                               "    limits (-90 90)",      // 19
                               "           (-45 45)",      // 20
                               "           (-30 30)",      // 21
                               "  end",                    // 22
                               "  begin",                  // 23
                               "    id 2",                 // 24
                               "    name shin",            // 25
                               "    direction 0 -1 0",     // 26
                               "    length 7",             // 27
                               "    axis 0 0 0 XYZ",       // 28
                               "    dof rx",               // 29
                               "  end",                    // 30
                               ":hierarchy",               // 31
                               "  begin",                  // 32
                               "    root thigh",           // 33
                               "    thigh shin",           // 34
                               "  end"});                  // 35

const std::string kAmc = join({":FULLY-SPECIFIED",   // 1
                               ":DEGREES",           // 2
                               "1",                  // 3
                               "root 0 17 0 0 0 0",  // 4
                               "thigh 10 20 30",     // 5
                               "shin 40",            // 6
                               "2",                  // 7
                               "root 1 17 0 0 0 0",  // 8
                               "thigh 11 21 31",     // 9
                               "shin 41"});          // 10

const std::string kBvh = join({"HIERARCHY",                                                                   // 1
                               "ROOT hips",                                                                   // 2
                               "{",                                                                           // 3
                               "  OFFSET 0 90 0",                                                             // 4
                               "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",    // 5
                               "  JOINT arm",                                                                 // 6
                               "  {",                                                                         // 7
                               "    OFFSET 20 0 0",                                                           // 8
                               "    CHANNELS 3 Zrotation Xrotation Yrotation",                                // 9
                               "    End Site",                                                                // 10
                               "    {",                                                                       // 11
                               "      OFFSET 30 0 0",                                                         // 12
                               "    }",                                                                       // 13
                               "  }",                                                                         // 14
                               "}",                                                                           // 15
                               "MOTION",                                                                      // 16
                               "Frames: 2",                                                                   // 17
                               "Frame Time: 0.04",                                                            // 18
                               "0 90 0 0 0 0 10 20 30",                                                       // 19
                               "1 90 0 5 0 0 15 25 35"});                                                     // 20

Skeleton base_skeleton() { return parse_asf(kAsf, "base.asf"); }

TEST(MalformedInput, BaseFilesAreValid) {
  const Skeleton s = base_skeleton();
  EXPECT_EQ(s.num_dofs(), 10);
  EXPECT_EQ(parse_amc(kAmc, s, "base.amc").num_frames(), 2);
  EXPECT_EQ(parse_bvh(kBvh, "base.bvh").num_frames(), 2);
}

// ---- ASF ---------------------------------------------------------------------------------

TEST(MalformedInput, AsfMissingBonedata) {
  std::vector<std::string> l = lines_of(kAsf);
  l.erase(l.begin() + 10, l.begin() + 30);  // drop :bonedata .. the second bone's end
  l.erase(l.begin() + 10, l.end());          // and the hierarchy that would name them
  l.push_back(":hierarchy");
  l.push_back("  begin");
  l.push_back("  end");
  const std::string text = join(l);
  expect_parse_error([&] { parse_asf(text, "nobones.asf"); }, "nobones.asf", 13, "a ':bonedata' section");
}

TEST(MalformedInput, AsfUnknownParentInHierarchy) {
  const std::string text = with_line(kAsf, 34, "    thigg shin");
  const std::string what =
      expect_parse_error([&] { parse_asf(text, "parent.asf"); }, "parent.asf", 34, "'root' or a bone defined in :bonedata");
  EXPECT_NE(what.find("'thigg'"), std::string::npos) << what;
}

TEST(MalformedInput, AsfBadNumber) {
  const std::string text = with_line(kAsf, 16, "    length 7,5");
  expect_parse_error([&] { parse_asf(text, "number.asf"); }, "number.asf", 16, "a number for bone length");
}

TEST(MalformedInput, AsfTruncatedInsideABone) {
  const std::string text = first_lines(kAsf, 27);
  expect_parse_error([&] { parse_asf(text, "truncated.asf"); }, "truncated.asf", 27, "'end' closing the bone that begins at line 23");
}

TEST(MalformedInput, AsfUnknownDof) {
  const std::string text = with_line(kAsf, 29, "    dof rw");
  expect_parse_error([&] { parse_asf(text, "dof.asf"); }, "dof.asf", 29, "a DOF name (rx ry rz tx ty tz)");
}

TEST(MalformedInput, AsfLimitsDoNotMatchDofs) {
  const std::string text = with_line(kAsf, 21, "  ");
  expect_parse_error([&] { parse_asf(text, "limits.asf"); }, "limits.asf", 19, "3 limits pairs for bone 'thigh'");
}

TEST(MalformedInput, AsfDuplicateBone) {
  const std::string text = with_line(kAsf, 25, "    name thigh");
  expect_parse_error([&] { parse_asf(text, "dup.asf"); }, "dup.asf", 25, "a unique bone name");
}

TEST(MalformedInput, AsfMissingBracketInLimits) {
  const std::string text = with_line(kAsf, 20, "           (-45 45");
  expect_parse_error([&] { parse_asf(text, "bracket.asf"); }, "bracket.asf", 20, "')' closing a limits pair");
}

TEST(MalformedInput, AsfBoneNameThatCannotRoundTrip) {
  // An AMC line "123" would be a frame number, a hierarchy line "end ..." would close the block.
  for (const char* name : {"    name 123", "    name end", "    name :shin", "    name root"}) {
    const std::string text = with_line(kAsf, 25, name);
    expect_parse_error([&] { parse_asf(text, "name.asf"); }, "name.asf", 25, "a bone name that is not 'root', 'begin', 'end'");
  }
}

TEST(MalformedInput, AsfBoneLengthOverflowsInMm) {
  const std::string text = with_line(kAsf, 27, "    length 1e307");
  expect_parse_error([&] { parse_asf(text, "huge.asf"); }, "huge.asf", 23, "a bone length that is finite in mm (bone 'shin')");
}

// ---- AMC ---------------------------------------------------------------------------------

TEST(MalformedInput, AmcValueOverflowsInMm) {
  const std::string text = with_line(kAmc, 8, "root 1e307 17 0 0 0 0");
  expect_parse_error([&] { parse_amc(text, base_skeleton(), "huge.amc"); }, "huge.amc", 8, "a value of root.Xposition that fits a double");
}

TEST(MalformedInput, AmcUnknownBone) {
  const std::string text = with_line(kAmc, 9, "tibia 11 21 31");
  expect_parse_error([&] { parse_amc(text, base_skeleton(), "bone.amc"); }, "bone.amc", 9, "a bone of skeleton 't'");
}

TEST(MalformedInput, AmcWrongValueCount) {
  const std::string text = with_line(kAmc, 5, "thigh 10 20");
  const std::string what = expect_parse_error([&] { parse_amc(text, base_skeleton(), "count.amc"); }, "count.amc", 5,
                                              "3 values for bone 'thigh'");
  EXPECT_NE(what.find("found 2"), std::string::npos) << what;
}

TEST(MalformedInput, AmcNanValue) {
  const std::string text = with_line(kAmc, 9, "thigh 11 nan 31");
  expect_parse_error([&] { parse_amc(text, base_skeleton(), "nan.amc"); }, "nan.amc", 9, "a finite number for thigh.Yrotation in frame 2");
}

TEST(MalformedInput, AmcTruncatedLastFrame) {
  const std::string text = first_lines(kAmc, 9);
  expect_parse_error([&] { parse_amc(text, base_skeleton(), "short.amc"); }, "short.amc", 9, "a line for bone 'shin' in frame 2");
}

TEST(MalformedInput, AmcFrameNumbersNotConsecutive) {
  const std::string text = with_line(kAmc, 7, "5");
  expect_parse_error([&] { parse_amc(text, base_skeleton(), "frames.amc"); }, "frames.amc", 7, "frame number 2");
}

TEST(MalformedInput, AmcBoneBeforeFirstFrame) {
  const std::string text = with_line(kAmc, 3, "shin 3");
  expect_parse_error([&] { parse_amc(text, base_skeleton(), "order.amc"); }, "order.amc", 3, "a frame number before the first bone line");
}

// ---- BVH ---------------------------------------------------------------------------------

TEST(MalformedInput, BvhChannelCountMismatchInFrameLine) {
  const std::string text = with_line(kBvh, 20, "1 90 0 5 0 0 15 25");
  const std::string what =
      expect_parse_error([&] { parse_bvh(text, "values.bvh"); }, "values.bvh", 20, "9 values in frame 1 (the CHANNELS of the hierarchy)");
  EXPECT_NE(what.find("found 8"), std::string::npos) << what;
}

TEST(MalformedInput, BvhInfinityValue) {
  const std::string text = with_line(kBvh, 19, "0 90 0 0 0 0 10 inf 30");
  expect_parse_error([&] { parse_bvh(text, "inf.bvh"); }, "inf.bvh", 19, "a finite number for arm.Xrotation in frame 0");
}

TEST(MalformedInput, BvhMissingClosingBrace) {
  const std::string text = with_line(kBvh, 14, nullptr);  // arm's '}' gone: root's '}' closes arm
  expect_parse_error([&] { parse_bvh(text, "brace.bvh"); }, "brace.bvh", 14, "'}' closing joint 'hips' (opened at line 2)");
}

TEST(MalformedInput, BvhMissingOpeningBrace) {
  const std::string text = with_line(kBvh, 7, "  ");
  expect_parse_error([&] { parse_bvh(text, "open.bvh"); }, "open.bvh", 8, "'{' opening joint 'arm'");
}

TEST(MalformedInput, BvhMissingMotion) {
  const std::string text = first_lines(kBvh, 15);
  expect_parse_error([&] { parse_bvh(text, "nomotion.bvh"); }, "nomotion.bvh", 15, "'MOTION' after the hierarchy");
}

TEST(MalformedInput, BvhFramesCountMismatch) {
  const std::string text = with_line(kBvh, 17, "Frames: 3");
  const std::string what = expect_parse_error([&] { parse_bvh(text, "frames.bvh"); }, "frames.bvh", 20, "3 frame lines (Frames: 3)");
  EXPECT_NE(what.find("found 2"), std::string::npos) << what;
}

TEST(MalformedInput, BvhMoreFrameLinesThanDeclared) {
  const std::string text = with_line(kBvh, 17, "Frames: 1");
  expect_parse_error([&] { parse_bvh(text, "extra.bvh"); }, "extra.bvh", 20, "end of input after 1 frames (Frames: 1)");
}

TEST(MalformedInput, BvhBadFrameTime) {
  const std::string text = with_line(kBvh, 18, "Frame Time: -0.04");
  expect_parse_error([&] { parse_bvh(text, "time.bvh"); }, "time.bvh", 18, "a positive frame time in seconds");
}

TEST(MalformedInput, BvhUnknownChannelName) {
  const std::string text = with_line(kBvh, 9, "    CHANNELS 3 Zrotation Wrotation Yrotation");
  expect_parse_error([&] { parse_bvh(text, "channel.bvh"); }, "channel.bvh", 9, "channel 2 of 3 of joint 'arm'");
}

TEST(MalformedInput, BvhChannelsLineShorterThanItsCount) {
  const std::string text = with_line(kBvh, 9, "    CHANNELS 4 Zrotation Xrotation Yrotation");
  const std::string what = expect_parse_error([&] { parse_bvh(text, "short.bvh"); }, "short.bvh", 10, "channel 4 of 4 of joint 'arm'");
  EXPECT_NE(what.find("'End'"), std::string::npos) << what;
}

TEST(MalformedInput, BvhDuplicateJoint) {
  const std::string text = with_line(kBvh, 6, "  JOINT hips");
  expect_parse_error([&] { parse_bvh(text, "dup.bvh"); }, "dup.bvh", 6, "a unique joint name");
}

TEST(MalformedInput, BvhBadOffsetNumber) {
  const std::string text = with_line(kBvh, 8, "    OFFSET 20 x 0");
  expect_parse_error([&] { parse_bvh(text, "offset.bvh"); }, "offset.bvh", 8, "a number for OFFSET of joint 'arm'");
}

TEST(MalformedInput, BvhTruncatedMidFrame) {
  std::string text = kBvh.substr(0, kBvh.size() - 8);  // cut inside the last frame line
  expect_parse_error([&] { parse_bvh(text, "cut.bvh"); }, "cut.bvh", 20, "9 values in frame 1");
}

TEST(MalformedInput, BvhOffsetOverflowsInMm) {
  const std::string text = with_line(kBvh, 8, "    OFFSET 1e308 0 0");
  expect_parse_error([&] { parse_bvh(text, "huge.bvh", {.length_unit_mm = 10.0}); }, "huge.bvh", 6, "an OFFSET whose size in mm is finite");
}

TEST(MalformedInput, BvhMissingFramesHeader) {
  const std::string text = with_line(kBvh, 17, "Frame: 2");
  expect_parse_error([&] { parse_bvh(text, "header.bvh"); }, "header.bvh", 17, "'Frames: <count>'");
}

}  // namespace
}  // namespace priortrack
