// priortrack/track/noise_estimate.h — the image noise sigma_e (px) of 2D joint observations,
// estimated from the data, for TrackerOptions::sigma_e = 0 (automatic; track/tracker.h).
//
// The thesis fixes sigma_e (10 px in eq. 6.21, 3 px in ch. 5, 1 px for noiseless synthetic
// input, ch. 7.2.1), which weighs the image term against the prior: too large and the prior
// forces the training manifold on a new person, too small and the noise is fitted. The
// observation model is m = P(p) + n, n ~ N(0, sigma_e^2 / c I_2) with c the point's confidence.
//
// * track_noise_px(): from the 2D tracks alone. A joint track that moves smoothly has third
//   differences m_t+2 - 3 m_t+1 + 3 m_t - m_t-1 close to zero; for white noise each coordinate of
//   the third difference has variance 20 sigma^2. sigma = MAD / 0.6745 / sqrt(20) over every
//   coordinate of every complete quadruple, weighted by confidence. Motion adds to the
//   differences, so this is an upper estimate at low frame rates; it starts the first pass.
// * residual_noise_px(): from the residuals r_k sqrt(c_k) of a tracking pass (2D distances).
//   For Gaussian noise |n| is Rayleigh distributed with median sigma sqrt(2 ln 2); the median
//   is robust to the few joints the prior cannot reach.
// * triangulation_noise_px(): several calibrated views, per view: the residuals of a linear
//   triangulation of the views (track/triangulation.h, RANSAC over views) into each view, times
//   sqrt(c) and sqrt(2n / (2n - 3)) for a point seen by n views (the fit takes 3 of its 2n
//   degrees of freedom), through residual_noise_px(). Unlike the track noise it also sees what
//   a detector gets wrong slowly (a keypoint placed consistently off for many frames, a camera's
//   calibration): at high frame rates such errors hardly move the third differences.
// * silhouette_noise_mm(): sigma_s of the foreground/background term (track/silhouette_cost.h)
//   from its residuals e (mm) at a tracking pass: the RMS over every sample, zeros included (a
//   pixel the body explains is a zero residual; under a good fit most are, so a median says
//   nothing). Mask errors and a body the ellipsoids fit badly raise it, which weakens the term
//   where it deserves less trust.
#pragma once

#include <span>
#include <vector>

#include "priortrack/track/observations.h"

namespace priortrack {

/// Robust noise of the joint tracks (px); 0 when fewer than 8 complete quadruples exist.
double track_noise_px(const ObservationSequence& observations);

/// sigma from residual distances (already multiplied by sqrt(confidence)); 0 when empty.
double residual_noise_px(std::vector<double> distances);

/// sigma_s (mm) from silhouette residuals e >= 0: sqrt(mean e^2) over the finite ones; 0 when empty.
double silhouette_noise_mm(std::span<const double> gaps);

/// Per view (px): the noise of its observations against a triangulation of all the views; 0
/// for a view with fewer than 20 triangulated observations, and for every view when fewer than
/// two views are given or they share no keypoint.
std::vector<double> triangulation_noise_px(std::span<const ObservationSequence> views);

}  // namespace priortrack
