// priortrack/motion/cycles.h — automatic gait-cycle segmentation of walks and runs.
//
// Thesis 4.1.2 / 4.5.2.1: training walks and runs are "broken into individual cycles" (there
// identified by hand) before being time-warped and resampled (motion/resample.h). This module
// finds the complete cycles automatically, for any skeleton whose legs joint_sets.h can name.
//
// Signal. With forward kinematics (body/kinematics.h) of every frame, the up direction u
// (motion/normalize.h, from the motion's own frames) and the body's forward direction
//
//     d_t = normalise( horizontal( (p_lhip - p_rhip) x u ) )       (right-handed world frames)
//
// smoothed over about one second (pelvis yaw oscillates within a stride) and flipped if the
// toes point backwards along it on average (a left-handed file frame, or swapped sides), the
// signed ankle separation is
//
//     s_t = (p_lankle - p_rankle) . d_t      [mm]; > 0 while the left foot is ahead.
//
// It is the same for translating and treadmill captures (it uses positions relative to the
// body), it does not depend on the up axis or the naming of the skeleton, and it oscillates
// once per gait cycle for walks and runs alike: maximal at left heel strike (the left foot
// lands in front), minimal at right heel strike.
//
// Period. s is smoothed (Gaussian, sigma = smoothing_s), its mean removed, and its normalised
// autocorrelation r(L) = sum s_t s_{t+L} / sqrt(sum s_t^2 sum s_{t+L}^2) over the overlap is
// evaluated for lags L between min_period_s and max_period_s (and at most 3/4 of the analysed
// length). The period T is the first local maximum of r whose value is within 85 % of the
// largest one (so that the double period 2T of a regular walk is not taken), refined to a
// fractional lag by a parabola through its neighbours. Without a usable maximum (shorter than
// ~1.3 cycles) T comes from the spacing of the separation's extrema instead.
//
// Key events. Left heel strike (default) = a turning point of the smoothed s, at least 2 frames
// from either end of the analysed range, that stands out of its surroundings: it is the largest
// value within +-0.35 T, it lies in the upper half of the signal (>= 0.5 * robust amplitude A,
// A = half the 5..95 % range of the mean-free s), and within half a period s drops below it by
// at least 0.4 A on each side. Where half a period does not fit before the start (or after the
// end) of the recording, that side only has to show that s turned: the landing itself was
// recorded, so the cycle it bounds is complete; a rise still climbing at the end, or a descent
// from a peak before the start, is no event. The position is then refined on the unsmoothed s
// (smoothing flattens peaks, merges nearby bumps into them and shifts them near the ends of a
// recording): the vertex of the least-squares parabola over +-0.08 T around the smoothed peak,
// refitted once around that vertex, and kept within +-0.1 T of the smoothed peak (fractional
// frames). An asymmetric peak biases the vertex by a fraction
// of a frame (0.6 frames, 5 ms, on the synthetic walker). On the CMU and iClone walks this maximum coincides with
// initial contact within a few frames: the landing foot's toe comes down from its
// dorsiflexion peak right after it. Right heel strike uses -s.
//
// Cycles. Consecutive events e_i < e_{i+1} whose spacing lies in
// [min_cycle_ratio, max_cycle_ratio] * T form the cycle [round(e_i), round(e_{i+1})): start =
// heel strike, end = the next heel strike of the same foot (exclusive), so consecutive cycles
// share their boundary frame. A longer gap (a pause, a missed event) does not make a cycle.
//
// Confidence in [0, 1] = periodicity * regularity * stride, periodicity = clamp(r(T), 0, 1) (0.5
// when T came from a single stride), regularity =
// exp(-(cv / 0.15)^2) for the coefficient of variation cv of the cycle lengths (1 for fewer than
// two cycles) and stride = min(1, amplitude / (0.15 * leg length)) — a shuffle or standing
// still has tiny separations. No cycles: 0.
//
// Ends: a frame that jumps away from its neighbour (the T-pose prepended to the iClone files)
// is trimmed (CycleOptions::trim_discontinuous_ends) before anything else.
//
// Manual override: cycles_from_key_frames() turns hand-picked key frames into cycles.
// Frames and periods in source frames; seconds where the name says so.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "priortrack/body/joint_sets.h"
#include "priortrack/motion/motion.h"

namespace priortrack {

enum class GaitEvent : unsigned char {
  LeftHeelStrike,   ///< maximum of s: left foot furthest ahead (default)
  RightHeelStrike,  ///< minimum of s: right foot furthest ahead
};
std::string_view gait_event_name(GaitEvent event) noexcept;

struct CycleOptions {
  int first_frame = 0;         ///< analysed range [first_frame, end_frame); e.g. 1 skips an added T-pose
  int end_frame = -1;          ///< < 0: to the end
  double min_period_s = 0.4;   ///< fastest plausible gait cycle (sprint ~0.6 s)
  double max_period_s = 2.5;   ///< slowest plausible gait cycle (slow / stylised walk)
  double smoothing_s = 0.04;   ///< Gaussian sigma of the pre-smoothing (mocap noise, jitter)
  GaitEvent event = GaitEvent::LeftHeelStrike;
  double min_cycle_ratio = 0.6;   ///< accepted cycle length / period, lower bound
  double max_cycle_ratio = 1.5;   ///< upper bound
  /// Drop up to two frames at each end that jump away from their neighbour (separation and
  /// ankle heights change by > 8x the median per-frame change and > 0.1 leg length), e.g. the
  /// T-pose frame prepended to the iClone files.
  bool trim_discontinuous_ends = true;

  /// False (and a reason) for inconsistent settings.
  bool IsValid(std::string* error = nullptr) const;
};

struct GaitCycle {
  int start = 0;                ///< first frame (the key event's frame, rounded)
  int end = 0;                  ///< one past the last frame (the next key event, rounded)
  double start_position = 0;    ///< fractional key-event frame positions (for resample())
  double end_position = 0;
  int length() const noexcept { return end - start; }
};

/// Per-frame signals of the analysed range (index 0 = options.first_frame).
struct GaitSignals {
  Eigen::VectorXd separation_mm;        ///< s_t (unsmoothed)
  Eigen::VectorXd left_ankle_height_mm; ///< along up, relative to the lowest ankle height of the range
  Eigen::VectorXd right_ankle_height_mm;
  Eigen::Matrix3Xd forward;             ///< d_t, one unit column per frame
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  double travel_mm = 0;                 ///< horizontal pelvis displacement first -> last frame
  double leg_length_mm = 0;
  SkeletonNaming naming = SkeletonNaming::Generic;
};

struct CycleDetection {
  int first_frame = 0;             ///< analysed range [first_frame, end_frame), after trimming
  int end_frame = 0;
  std::vector<GaitCycle> cycles;   ///< complete cycles, in source frame numbers
  std::vector<double> events;      ///< every key event found (fractional source frames)
  double period_frames = 0;        ///< T
  double period_s = 0;
  double autocorrelation = 0;      ///< r(T)
  double confidence = 0;
  std::string event_definition;    ///< e.g. "start = left heel strike (max left-ahead ankle separation); end = next left heel strike"
  GaitSignals signals;             ///< of the analysed range (index 0 = first_frame)
};

/// Computes the gait signals of frames [first_frame, end_frame). Throws InvalidArgument when
/// the skeleton has no left / right ankle and hip keypoints or the range has < 3 frames.
GaitSignals gait_signals(const Motion& motion, int first_frame = 0, int end_frame = -1);

/// Finds every complete gait cycle (see above). Throws InvalidArgument for invalid options or a
/// skeleton without legs; a motion without gait (standing, too short) gives no cycles and
/// confidence 0.
CycleDetection detect_cycles(const Motion& motion, const CycleOptions& options = {});

/// Cycles between consecutive hand-picked key frames (strictly increasing, within
/// [0, num_frames - 1]); InvalidArgument otherwise.
std::vector<GaitCycle> cycles_from_key_frames(const std::vector<double>& key_frames, int num_frames);

}  // namespace priortrack
