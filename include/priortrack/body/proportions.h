// priortrack/body/proportions.h — body proportions of a skeleton: a global scale and one
// length factor per body segment, shared by the left and right sides.
//
// Thesis ch. 4.3.4 tracks new people with "rough guesses" of their proportions; priortrack
// estimates them with the motion instead (track/tracker.h, TrackerOptions::estimate_proportions).
// The priors stay in joint angles, so they transfer to the rescaled skeleton unchanged.
//
// Segments are defined by the common keypoints (body/joint_sets.h), not by joint names, so
// that every skeleton dialect (CMU ASF, CMU BVH, iClone, generic) gets the same segments. The
// segment from keypoint A to keypoint B holds the offsets (bones) of the joints on the path
// from the lowest common ancestor of A's and B's joints (exclusive) down to B's joint
// (inclusive); segments are assigned in the order of BodySegment, a joint keeps its first
// segment. Joints on no such path (fingers, twist bones, end sites past a keypoint) are scaled
// by the global scale only.
//
//   segment    from          to
//   Pelvis     pelvis        hips            (hip width and pelvis height)
//   Torso      pelvis        neck
//   Head       neck          head
//   Shoulder   neck          shoulders       (clavicles)
//   UpperArm   shoulder      elbow
//   Forearm    elbow         wrist
//   Thigh      hip           knee
//   Shin       knee          ankle
//   Foot       ankle         toe
//
// A joint j (not the root) of segment s has its rest offset multiplied by scale * factor[s].
// The root's offset is a world position and is left as it is. Lengths in mm.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/skeleton.h"

namespace priortrack {

enum class BodySegment : unsigned char { Pelvis, Torso, Head, Shoulder, UpperArm, Forearm, Thigh, Shin, Foot };
inline constexpr int kNumBodySegments = 9;

/// "pelvis", "torso", "head", "shoulder", "upper_arm", "forearm", "thigh", "shin", "foot".
std::string_view segment_name(BodySegment segment) noexcept;

/// Which segment each joint's offset belongs to (-1: global scale only; the root is -1).
struct SegmentMap {
  std::vector<int> segment_of_joint;          ///< one per joint of the skeleton
  std::array<bool, kNumBodySegments> present{};  ///< the skeleton has the segment's keypoints
  std::array<int, kNumBodySegments> paths{};     ///< sides found (1 for central segments, 2 for sided ones)
};
SegmentMap segment_map(const Skeleton& skeleton);

struct BodyProportions {
  double scale = 1.0;                          ///< global, unitless
  std::array<double, kNumBodySegments> factor; ///< per segment, unitless, on top of scale
  BodyProportions() { factor.fill(1.0); }
  /// The multiplier of joint j's offset: scale * factor[segment] (scale alone for -1).
  double multiplier(const SegmentMap& map, int joint) const;
  bool is_identity(double tolerance = 1e-12) const;
};

/// The skeleton with every non-root offset multiplied by proportions.multiplier(). The
/// skeleton keeps its joints, DOFs, names and limits.
Skeleton apply_proportions(const Skeleton& skeleton, const BodyProportions& proportions);

/// Whether 2D points of the keypoints in `seen` (indexed by Keypoint) determine the segment's
/// length: both ends of one side are seen. The pelvis counts as seen when both hips are, the
/// neck when both shoulders are (detectors rarely give either).
bool segment_observable(BodySegment segment, const std::array<bool, kNumKeypoints>& seen);

/// Length (mm) of each segment: the sum of its joints' offset norms, averaged over the left
/// and right sides; 0 where the skeleton lacks the segment.
std::array<double, kNumBodySegments> segment_lengths(const Skeleton& skeleton);

}  // namespace priortrack
