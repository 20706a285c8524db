// tests/pca/pca_test_data.h — synthetic "subjects" for the PCA tests (no bundled data needed),
// and loaders for the bundled CMU walks.
//
// Each synthetic subject walks with its own style (hip and knee amplitudes, cycle period, leg
// lengths) at several speeds (the motion parameter), with a little joint-angle noise so that
// every rotation channel varies. The walker is tests/motion/test_cycles_walk.h's.
#pragma once

#include <string>
#include <vector>

#include "motion/test_cycles_walk.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/pca/motion_database.h"
#include "support/test_support.h"

namespace priortrack::testing {

struct SyntheticSubject {
  std::string label;
  double hip = 0.45, knee = 1.2, period = 1.1, thigh = 430, shank = 420;
};

inline std::vector<SyntheticSubject> synthetic_subjects() {
  return {{"A", 0.34, 0.95, 1.00, 430, 420}, {"B", 0.46, 1.25, 1.12, 400, 390}, {"C", 0.56, 1.05, 1.24, 460, 450}};
}

inline WalkSpec synthetic_spec(const SyntheticSubject& s, double speed_mm_s, unsigned seed) {
  WalkSpec w;
  w.hip_amplitude = s.hip;
  w.knee_amplitude = s.knee;
  w.period_s = s.period;
  w.thigh_mm = s.thigh;
  w.shank_mm = s.shank;
  w.speed_mm_s = speed_mm_s;
  w.duration_s = 3.4 * s.period;
  w.noise_rad = 0.004;
  w.seed = seed;
  w.fps = 60;
  return w;
}

/// One trial per (subject, speed): `speeds` in mm/s; the walk style grows a little with speed.
inline std::vector<pca::MotionSource> synthetic_sources(const std::vector<double>& speeds = {900, 1300}) {
  std::vector<pca::MotionSource> out;
  unsigned seed = 1;
  for (const SyntheticSubject& s : synthetic_subjects()) {
    for (double v : speeds) {
      SyntheticSubject styled = s;
      styled.hip += 0.05 * (v - 1100) / 400;
      pca::MotionSource src;
      src.motion = synthetic_walk(synthetic_spec(styled, v, seed++));
      src.motion.source = "synthetic_" + s.label + "_" + std::to_string(static_cast<int>(v));
      src.name = src.motion.source;
      src.label = s.label;
      out.push_back(std::move(src));
    }
  }
  return out;
}

/// Bundled CMU motion as a source labelled by its subject (the caller skips when absent).
inline pca::MotionSource bundled_source(const std::filesystem::path& file) {
  pca::MotionSource s;
  s.motion = load_motion(file.string());
  s.name = file.filename().string();
  s.label = subject_label(file);
  return s;
}

}  // namespace priortrack::testing
