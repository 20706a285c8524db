// priortrack/video/appearance.h — what the followed person looks like, so that a passer-by whose
// keypoints the detector reports in the person's place (the single-person crop sees the nearer
// of two people who cross) is refused instead of being tracked as the person.
//
// The model is a hue-saturation histogram (OpenCV calcHist, 12 x 6 bins, value >= 40 so that
// shadows do not count) of the pixels of the torso quadrilateral (shoulders and hips, COCO-17
// points 5, 6, 12, 11; seen from the side, where they line up, a box 0.4 x the torso's height
// wide) shrunk by a quarter toward its centre, so the background and the arms around it stay
// out. It starts from the first accepted frame and follows slow changes (light,
// turning) as a running mean, weight `adapt` per accepted frame. A candidate whose histogram
// lies farther than `max_distance` from the model (Bhattacharyya distance, 0 = the same, 1 =
// disjoint) is not the person; frames without the four torso points confidently seen are not
// judged. The default 0.8 refuses only clear mismatches: frame to frame one person stays far
// below it (shading, arms swinging across the torso), two people dressed differently far above.
// After relearn_after refusals in a row the model restarts from the candidate (the look
// itself changed), so a wrong model cannot lose the person for good.
#pragma once

#include <memory>
#include <optional>

#include "priortrack/track/keypoint_formats.h"
#include "priortrack/video/video_source.h"

namespace priortrack::video {

struct AppearanceOptions {
  bool enabled = true;
  double max_distance = 0.8;  ///< Bhattacharyya distance above which a candidate is refused
  int relearn_after = 30;     ///< refusals in a row after which the model restarts
  double adapt = 0.1;         ///< running-mean weight of each accepted frame, in (0, 1]
  double min_confidence = 0.3;
  bool IsValid(std::string* error = nullptr) const;
};

class PersonAppearance {
 public:
  explicit PersonAppearance(AppearanceOptions options = {});
  ~PersonAppearance();
  PersonAppearance(PersonAppearance&&) noexcept;
  PersonAppearance& operator=(PersonAppearance&&) noexcept;
  /// Distance of `person` (COCO-17) in `frame` from the model; nullopt when there is no model
  /// yet or the torso is not seen well enough to judge.
  std::optional<double> distance(const ImageView& frame, const PersonKeypoints& person) const;
  /// Adds `person` in `frame` to the model (the first call starts it); false when the torso is not seen.
  bool update(const ImageView& frame, const PersonKeypoints& person);
  /// True when `person` is judged another person (distance above max_distance).
  bool refuses(const ImageView& frame, const PersonKeypoints& person);
  const AppearanceOptions& options() const noexcept { return o_; }

 private:
  struct Impl;
  AppearanceOptions o_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace priortrack::video
