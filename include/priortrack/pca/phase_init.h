// priortrack/pca/phase_init.h — initial phases mu_t for tracking with the PCA motion model
// (thesis ch. 4.3.4, 4.3.4.1 and 7.2.1.2).
//
// * Linear (ch. 7.2.1.2: "We initialize the normalized time mu_t to a linear function, 0 at the
//   beginning and 1 at the end of the sequence"): mu_t = mu_0 + t / P with P frames per cycle
//   (default: the model's mean segment duration times the observation rate, so sequences of
//   several cycles are covered), or from a given start to a given end phase over the sequence
//   (the thesis's 0 -> 1 for one cycle). When mu_0 is not given, candidates mu_0 = k / K are
//   returned and the tracker keeps the one whose initial global-pose fit is best.
// * Key postures (ch. 4.3.4.1: "Times at which the mask width was minimal were taken to be the
//   times at which the legs were together (i.e., mu_t = 0.25 or mu_t = 0.75). Spline
//   interpolation was then used to approximate mu_t at all other frames"): with 2D joints the
//   silhouette width is replaced by the image distance between the two ankles, |m_lankle -
//   m_rankle| (px); its local minima (after Gaussian smoothing over ~1/20 cycle, separated by
//   at least 0.3 cycle and at least 25 % of the signal's range below the neighbouring maxima)
//   are the legs-together frames. They get the model's own legs-together phases alternately
//   (MotionPca::legs_together_phases(), ~0.3 / ~0.8 for the CMU walks, 0.25 / 0.75 when
//   unknown): which of the two comes first is ambiguous in the image, so both assignments are
//   candidates. With PhaseInitOptions::leg_spread (e.g. the silhouettes' leg width, which is
//   what the thesis measured) that signal replaces the ankle distance. Between key frames mu_t is a natural cubic spline of the key phases over the
//   frame index; before the first and after the last key frame it continues linearly with the
//   slope of the neighbouring interval. Fewer than two key frames fall back to Linear.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "priortrack/pca/motion_pca.h"
#include "priortrack/track/observations.h"

namespace priortrack::pca {

enum class PhaseInitMethod : unsigned char { Linear, KeyPostures };

struct PhaseInitOptions {
  PhaseInitMethod method = PhaseInitMethod::Linear;
  /// Linear: mu_0 (NaN: candidates k / start_candidates). With `end_phase` too, linear from
  /// start to end over the sequence instead of using a period.
  double start_phase = std::numeric_limits<double>::quiet_NaN();
  double end_phase = std::numeric_limits<double>::quiet_NaN();
  double frames_per_cycle = 0;  ///< P; 0 = model mean duration x observation fps
  int start_candidates = 8;
  /// KeyPostures: the legs' spread per observation frame from another source (px; NaN =
  /// unknown), e.g. the silhouettes' leg width (track/silhouettes.h silhouette_leg_widths, the
  /// thesis's own cue); empty: the ankles' image distance. Must have one value per frame.
  std::vector<double> leg_spread;

  bool IsValid(std::string* error) const;
};

/// mu_t = start + t * step for t = 0 .. frames - 1.
std::vector<double> linear_phases(int frames, double start, double step);

/// Natural cubic spline through (key_frames[i], key_phases[i]) evaluated at t = 0 .. frames-1,
/// linear beyond the first / last key. key_frames strictly increasing, >= 2 entries.
std::vector<double> spline_phases(const std::vector<double>& key_frames, const std::vector<double>& key_phases, int frames);

/// Frames (fractional, parabola-refined) where the image distance between the ankles is
/// locally minimal (see header). `frames_per_cycle` sets the smoothing and spacing. Empty when
/// the observation lacks either ankle.
std::vector<double> legs_together_frames(const ObservationSequence& observations, double frames_per_cycle);
/// The same from any per-frame spread signal (NaN = unknown, filled linearly from the neighbours).
std::vector<double> legs_together_frames(const std::vector<double>& spread, double frames_per_cycle);

/// Candidate initial phase sequences (each of observations.num_frames() values).
std::vector<std::vector<double>> phase_candidates(const MotionPca& model, const ObservationSequence& observations,
                                                  const PhaseInitOptions& options);

}  // namespace priortrack::pca
