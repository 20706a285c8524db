// priortrack/track/image_term_options.h — the settings of the tracker's image terms besides the
// 2D joints: the foreground/background term O^fg/bg (track/silhouette_cost.h), the stereo term
// O^stereo (track/stereo_cost.h) and the correspondence term O^corr (track/flow_cost.h,
// track/flow_matching.h). One struct for both trackers: TrackerOptions (track/tracker.h) and
// pca::PcaTrackerOptions (pca/pca_tracker.h) inherit it, so the two share the fields, their
// defaults and their checks.
#pragma once

#include <string>

#include "priortrack/track/silhouettes.h"

namespace priortrack {

struct ImageTermOptions {
  // ---- the foreground/background term (only when silhouettes are given) ----
  /// w_s: weight of the term per frame and view (the cost of a frame whose every sample is one
  /// sigma_s off is about 0.35 w_s: rho_C(1) / 2). Default 100, measured (docs/results/cues.md:
  /// on a rendered walk with 6 points, 20 changed nothing, 100 cut the 3D error most at the same
  /// speed, 1000 overrides the joints and drifts).
  double silhouette_weight = 100.0;
  /// sigma_s, mm: the line-of-sight gap that costs one unit before the loss. 0 (default):
  /// automatic, as sigma_e: the first pass uses silhouette_sigma_first_mm, the final pass the
  /// RMS of the first pass's residuals e (silhouette_noise_mm, track/noise_estimate.h), clamped
  /// to [silhouette_sigma_min_mm, silhouette_sigma_max_mm]. A clean mask that the body volume
  /// explains gives a few mm and a strong term; a noisy mask, or a person the ellipsoids fit
  /// badly, tens of mm and a weak one (docs/results/cues.md, video_cues.md).
  double silhouette_sigma_mm = 0.0;
  double silhouette_sigma_first_mm = 20.0;    ///< sigma_s of the first pass when automatic, mm
  double silhouette_sigma_min_mm = 1.0;       ///< bounds of the automatic estimate, mm
  double silhouette_sigma_max_mm = 100.0;
  int silhouette_samples = 150;               ///< foreground pixels per frame and view
  int silhouette_background_samples = 100;    ///< background pixels per frame and view
  unsigned silhouette_seed = 1;               ///< of the pixel samples
  /// How the pixels are picked (track/silhouettes.h): Thickness (default) weights each pixel by
  /// 1 / its distance to the outline, Uniform is the thesis's.
  SilhouetteSampling silhouette_sampling = SilhouetteSampling::Thickness;
  // ---- the stereo term (only when stereo clouds are given) ----
  /// w_3: weight of the term per frame (all rigs together; a frame whose every point is one
  /// sigma_3 off costs about 0.35 w_3). Default measured in docs/results/stereo.md.
  double stereo_weight = 100.0;
  double stereo_sigma = 0.5;       ///< sigma_3, in units of the level C ((h - C) / C)
  int stereo_points = 300;         ///< points per frame (>= 0)
  double stereo_gate_mm = 1200.0;  ///< points farther than this from the predicted root are left out (> 0)
  /// a_i of eq. 4.10 for this term (b_i = C exp(a_i) keeps the skin where it is); 0: the body
  /// volume's own (4). The field reaches about r / a outside a metaball of radius r: with 4 a
  /// limb 2 cm off its points feels almost nothing. Default chosen on the rendered pair of
  /// docs/results/stereo.md among a = 1, 2, 4 (the sweep is in that file).
  double stereo_sharpness = 1.0;
  unsigned stereo_seed = 1;        ///< of the point order
  // ---- the correspondence (optical-flow) term (only when video frames are given) ----
  /// w_c: weight of the term per frame and view (a frame whose every point is one sigma_c off
  /// costs about 0.35 w_c: rho_C(1) / 2). Default 100, measured on the rendered held-out walk of
  /// docs/results/cues.md (6 points, B-GPDM, the user's defaults: 3D error 45.6 mm with the joints
  /// only; 30: 40.2 mm, 100: 38.1 mm, 300: 52.1 mm, the flow then overrides the joints).
  double flow_weight = 100.0;
  /// sigma_c, px: LK's own error on a textured body is far below 1 px (tests/track/test_flow_cost.cpp);
  /// 2 px leaves room for the body model's error (ellipsoids, not the person's surface).
  double flow_sigma_px = 2.0;
  /// Corners followed per frame and view (>= 0; 0 switches the term off). At most: the corners must
  /// be 3 px apart inside one body part (the rendered walk's small body gives about 30).
  int flow_points = 100;
  /// Lucas-Kanade window, px (odd, >= 3); 0 (default): automatic, a body part's radius at the
  /// body's depth (detail::flow_window_px, track/flow_matching.h), 5 to 21 px.
  int flow_window_px = 0;
  int flow_levels = 3;              ///< Lucas-Kanade pyramid levels (>= 1)
  double flow_max_forward_backward_px = 1.0;  ///< a point whose frame t -> t+1 -> t round trip misses by more is dropped
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error) const;
  /// Whether sigma_s is estimated (silhouette_sigma_mm == 0).
  bool automatic_silhouette_sigma() const { return silhouette_sigma_mm == 0.0; }
  /// The sigma_s a pass uses: silhouette_sigma_mm, or the first pass's when automatic.
  double silhouette_sigma_of_pass() const {
    return automatic_silhouette_sigma() ? silhouette_sigma_first_mm : silhouette_sigma_mm;
  }
};

}  // namespace priortrack
