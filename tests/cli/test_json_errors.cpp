// Malformed JSON inputs name the file and the line (core/json_text.h), for the three JSON
// readers (camera, pose layout, observations) and through the CLI: syntax errors at the line of
// the offending byte, numbers beyond double such as 1e999 at the literal's line, values of the
// wrong type as a ParseError of the file -- never a bare nlohmann message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "priortrack/body/camera.h"
#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"
#include "priortrack/track/observations.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

// A valid observation file, one key per line; `fps` and `joint` replace those values verbatim.
// Line numbers: 1 "{", 2 format, 3 version, 4 camera, 5 fps, 6 joint_set, 7 joints, 8 frames, 9 "}".
std::string observation_text(const std::string& fps = "30", const std::string& joint = "\"head\"") {
  const std::string camera = nlohmann::json::parse(format_camera_json(PinholeCamera{})).dump();
  return "{\n"
         "  \"format\": \"priortrack-observations\",\n"
         "  \"version\": 1,\n"
         "  \"camera\": " + camera + ",\n"
         "  \"fps\": " + fps + ",\n"
         "  \"joint_set\": \"common\",\n"
         "  \"joints\": [" + joint + "],\n"
         "  \"frames\": [[[100, 120, 1]]]\n"
         "}\n";
}

// The ParseError `f` throws (fails the test when it throws something else or nothing).
template <class F>
std::optional<ParseError> parse_error_of(F&& f) {
  try {
    f();
  } catch (const ParseError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ParseError: " << e.what();
    return std::nullopt;
  }
  ADD_FAILURE() << "no exception";
  return std::nullopt;
}

TEST(JsonText, LinesOfOffsetsKeysAndParseErrorBytes) {
  const std::string text = "{\n \"a\": 1,\n \"b\": [\n";
  EXPECT_EQ(line_of_offset(text, 0), 1);
  EXPECT_EQ(line_of_offset(text, 1), 1) << "the newline ends line 1";
  EXPECT_EQ(line_of_offset(text, 2), 2);
  EXPECT_EQ(line_of_offset(text, 1000), 4) << "past the end: the last line";
  EXPECT_EQ(line_of_key(text, "b"), 3);
  EXPECT_EQ(line_of_key(text, "c"), 0);
  EXPECT_EQ(line_of_parse_error_byte(text, 0), 1);
  EXPECT_EQ(line_of_parse_error_byte(text, 2), 1) << "byte 2 = the newline at offset 1, still line 1";
  EXPECT_EQ(line_of_parse_error_byte(text, 3), 2);
}

TEST(JsonText, ObservationSyntaxErrorIsOnTheLineOfTheOffendingByte) {
  // A raw line break inside the joint name on line 7: nlohmann stops at that newline, the last
  // byte of line 7 (its own message says "line 8, column 0"; counting the newline as the next
  // line was the old off-by-one of observations.cpp).
  const auto e = parse_error_of([] { parse_observations(observation_text("30", "\"he\nad\""), "obs.json"); });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->file(), "obs.json");
  EXPECT_EQ(e->line(), 7) << e->what();
  EXPECT_NE(std::string(e->what()).find("obs.json:7: expected valid JSON"), std::string::npos) << e->what();
  // A missing value on line 5.
  const auto missing = parse_error_of([] { parse_observations(observation_text(""), "obs.json"); });
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->line(), 5) << missing->what();
}

TEST(JsonText, NumberOverflowNamesTheFileTheLineAndTheLiteral) {
  const auto e = parse_error_of([] { parse_observations(observation_text("1e999"), "walk_obs.json"); });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->file(), "walk_obs.json");
  EXPECT_EQ(e->line(), 5) << e->what();
  const std::string what = e->what();
  EXPECT_NE(what.find("walk_obs.json:5: expected a number within the range of double"), std::string::npos) << what;
  EXPECT_NE(what.find("'1e999'"), std::string::npos) << what;
  EXPECT_EQ(what.find("json.exception"), std::string::npos) << what;

  const auto negative = parse_error_of([] { parse_observations(observation_text("-1e400"), "obs.json"); });
  ASSERT_TRUE(negative);
  EXPECT_EQ(negative->line(), 5) << negative->what();

  // The camera reader: fx on its own line.
  std::string camera = nlohmann::json::parse(format_camera_json(PinholeCamera{})).dump(1);
  const auto fx = camera.find("\"fx\": ");
  ASSERT_NE(fx, std::string::npos) << camera;
  const auto end = camera.find_first_of(",\n}", fx);
  camera.replace(fx + 6, end - fx - 6, "2E+999");
  const auto c = parse_error_of([&] { parse_camera_json(camera, "cam.json"); });
  ASSERT_TRUE(c);
  EXPECT_EQ(c->file(), "cam.json");
  EXPECT_EQ(c->line(), line_of_key(camera, "fx")) << c->what();
  EXPECT_NE(std::string(c->what()).find("'2E+999'"), std::string::npos) << c->what();
}

TEST(JsonText, WrongTypesAreParseErrorsOfTheFile) {
  std::string text = observation_text();
  const auto at = text.find("\"priortrack-observations\"");
  text.replace(at, std::string("\"priortrack-observations\"").size(), "7");
  const auto e = parse_error_of([&] { parse_observations(text, "obs.json"); });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->file(), "obs.json");
}

TEST(JsonText, ShortCleanRowsAreRejectedNotReadPastTheirEnd) {
  // Regression (fuzz/fuzz_observations, heap-buffer-overflow): a "clean" frame with fewer
  // entries than joints was indexed past its end.
  for (const char* clean : {"[[]]", "[7]", "[{\"a\": 1}]"}) {
    std::string text = observation_text();
    const std::string frames = "\"frames\": [[[100, 120, 1]]]\n";
    text.replace(text.find(frames), frames.size(), "\"frames\": [[[100, 120, 1]]],\n  \"clean\": " + std::string(clean) + "\n");
    const auto e = parse_error_of([&] { parse_observations(text, "obs.json"); });
    ASSERT_TRUE(e) << clean;
    EXPECT_EQ(e->line(), 9) << clean << ": " << e->what();
    EXPECT_NE(std::string(e->what()).find("clean frame 0 with 1 [u, v] entries"), std::string::npos) << clean << ": " << e->what();
  }
}

TEST(JsonText, TheCliReportsAnOverflowWithTheFileName) {
  const auto dir = testing::temp_dir("json_errors");
  const auto obs = dir / "overflow_obs.json";
  std::ofstream(obs) << observation_text("1e999");
  const auto bvh = testing::fixture("bvh/cmu_motionbuilder_style.bvh").string();
  const testing::CliResult r = testing::run_cli({"eval", "--truth", bvh, "--result", bvh, "--obs", obs.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(obs.string() + ":5: expected a number within the range of double"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("unexpected error"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

// The other user-written JSON inputs: OpenPose keypoint files and track-many manifests. A
// number beyond double used to escape as "unexpected error: [json.exception.out_of_range.406]".
TEST(JsonText, OpenPoseFilesAndManifestsReportAnOverflowWithTheFileAndLine) {
  const auto dir = testing::temp_dir("json_errors_more");
  const auto poses = dir / "poses";
  std::filesystem::create_directories(poses);
  std::string keypoints;
  for (int k = 0; k < 25; ++k) keypoints += std::string(k ? "," : "") + (k == 3 ? "1e999" : "100") + ",200,0.9";
  std::ofstream(poses / "clip_000000000000_keypoints.json") << "{\"version\": 1.3,\n\"people\": [{\"pose_keypoints_2d\": ["
                                                              << keypoints << "]}]}\n";
  const testing::CliResult r = testing::run_cli(
      {"import-openpose", poses.string(), "--model", "body25", "--fps", "30", "--out", (dir / "obs.json").string()});
  EXPECT_NE(r.exit_code, 0);
  const std::string where = (poses / "clip_000000000000_keypoints.json").string() + ":2: expected a number within the range of double";
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("unexpected error"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "obs.json"));

  const auto manifest = dir / "batch.json";
  std::ofstream(manifest) << "{\n  \"threads\": 1,\n  \"sigma_e\": -1e999,\n  \"sequences\": []\n}\n";
  const testing::CliResult m = testing::run_cli({"track-many", manifest.string()});
  EXPECT_NE(m.exit_code, 0);
  EXPECT_NE(m.err.find(manifest.string() + ":3: expected a number within the range of double"), std::string::npos) << m.err;
  EXPECT_EQ(m.err.find("unexpected error"), std::string::npos) << m.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace priortrack
