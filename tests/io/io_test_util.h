// tests/io/io_test_util.h — helpers shared by the io tests.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/motion.h"

namespace priortrack::testing {

/// Largest distance (mm) between the world positions of same-named joints of `a` and `b`, over
/// frames 0, step, 2*step, ... of `a` (both motions must have the same frame count). Every joint
/// of `a` must exist in `b`, except that the roots are paired whatever their names (an ASF root
/// is always "root"). `worst_joint` / `worst_frame` (optional) say where.
inline double max_position_error(const Motion& a, const Motion& b, int step = 1, std::string* worst_joint = nullptr,
                                 int* worst_frame = nullptr) {
  EXPECT_EQ(a.num_frames(), b.num_frames());
  const Kinematics ka(a.skeleton), kb(b.skeleton);
  std::vector<int> map(static_cast<size_t>(a.skeleton.num_joints()));
  for (int j = 0; j < a.skeleton.num_joints(); ++j) {
    map[static_cast<size_t>(j)] = b.skeleton.find(a.skeleton.joint(j).name);
    if (j == 0 && map[0] < 0) map[0] = 0;
    if (map[static_cast<size_t>(j)] < 0) ADD_FAILURE() << "joint '" << a.skeleton.joint(j).name << "' missing in the second motion";
  }
  double worst = 0;
  for (int f = 0; f < std::min(a.num_frames(), b.num_frames()); f += step) {
    const Eigen::Matrix3Xd pa = ka.positions(a.frame(f));
    const Eigen::Matrix3Xd pb = kb.positions(b.frame(f));
    for (int j = 0; j < a.skeleton.num_joints(); ++j) {
      if (map[static_cast<size_t>(j)] < 0) continue;
      const double e = (pa.col(j) - pb.col(map[static_cast<size_t>(j)])).norm();
      if (e > worst) {
        worst = e;
        if (worst_joint) *worst_joint = a.skeleton.joint(j).name;
        if (worst_frame) *worst_frame = f;
      }
    }
  }
  return worst;
}

/// Runs `parse` and checks that it throws ParseError at `line` with `expected` in the message
/// (and the source name). Returns the message for further checks.
template <typename F>
std::string expect_parse_error(F&& parse, const std::string& source, int line, const std::string& expected) {
  try {
    parse();
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.file(), source) << what;
    EXPECT_NE(what.find(source + ":" + std::to_string(line) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find(expected), std::string::npos) << "message '" << what << "' lacks '" << expected << "'";
    EXPECT_NE(what.find(", found "), std::string::npos) << what;
    return what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected ParseError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected ParseError at line " << line << " (" << expected << "), nothing thrown";
  return {};
}

}  // namespace priortrack::testing
