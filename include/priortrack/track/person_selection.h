// priortrack/track/person_selection.h — pick one person in a multi-person video and follow
// them, never swapping to the next person who walks by.
//
// Detectors report people per frame without identities (OpenPose, MoveNet MultiPose) or with
// identities that break (PoseTrack). The chosen person is found in the first frame that has
// anyone (or exactly the first frame when `require_in_first_frame`):
//   * Largest (the default): the person with the largest keypoint bounding box;
//   * Point (--person X,Y): the person whose box, grown by 10 %, contains the pixel; of
//     several, the one whose box centre is nearest;
//   * Box (--person-box X,Y,W,H): of the people with at least half of their keypoint box inside
//     the given box, the one whose box overlaps it most (IoU); a larger person who only reaches
//     into the box is not chosen.
// Then frame after frame the candidate nearest to the person's last seen keypoints is taken
// when it is close enough: distance = median over the points both confidently hold of the
// pixel distance (box-centre distance when they share none), accepted below
// `max_jump` x (the last box's diagonal) x (1 + 0.5 x the frames since last seen). A
// candidate that is closer to another person's last position than to ours is refused too,
// so two people crossing do not swap. Frames where nobody is accepted are missing (-1).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "priortrack/track/keypoint_formats.h"

namespace priortrack {

struct PersonSelection {
  enum class Mode : unsigned char { Largest, Point, Box } mode = Mode::Largest;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  ///< px (Point)
  Eigen::Vector4d box = Eigen::Vector4d::Zero();    ///< px: x, y, width, height (Box)
  double min_confidence = 0.1;       ///< points that count for boxes and distances
  int min_points = 4;                ///< fewer confident points: not a person
  double max_jump = 0.5;             ///< gate, fraction of the box diagonal per frame
  bool require_in_first_frame = false;

  bool IsValid(std::string* error) const;
};

/// Parses "X,Y" (Point) or "X,Y,W,H" (Box); InvalidArgument naming `option` otherwise.
PersonSelection parse_person_point(const std::string& text, const std::string& option);
PersonSelection parse_person_box(const std::string& text, const std::string& option);

/// Index of the followed person in every frame (-1: not found). Throws InvalidArgument
/// ("person not found in the first frame ..." naming `source`) when the person cannot be
/// found: with Point / Box in the first frame that has anyone, or with
/// require_in_first_frame in frame 0.
std::vector<int> select_person(const std::vector<std::vector<PersonKeypoints>>& frames, const PersonSelection& selection,
                               const std::string& source);

/// Incremental form of select_person for a video processed frame by frame.
class PersonFollower {
 public:
  explicit PersonFollower(PersonSelection selection, std::string source = "video");
  /// The index of the followed person among `people` in the next frame, or -1. Throws like
  /// select_person() when the person is not found where it must be.
  int next(const std::vector<PersonKeypoints>& people);
  /// The last accepted keypoints (empty before the first).
  const PersonKeypoints& last() const noexcept { return last_; }
  /// The person next() just accepted is not ours after all (e.g. video/appearance.h judged it
  /// another person): the frame becomes missing, the follower goes back to the person's last
  /// keypoints before it, and the refused candidate counts among the others.
  void reject_last();
  bool started() const noexcept { return started_; }
  int frames_since_seen() const noexcept { return missing_; }

 private:
  int first(const std::vector<PersonKeypoints>& people) const;
  PersonSelection selection_;
  std::string source_;
  PersonKeypoints last_;
  PersonKeypoints before_last_;          ///< last_ before next() accepted a candidate (reject_last)
  int before_missing_ = 0;
  bool can_reject_ = false;
  std::vector<PersonKeypoints> others_;  ///< the other people of the last frame
  bool started_ = false;
  int frame_ = 0;
  int missing_ = 0;
};

}  // namespace priortrack
