#include "priortrack/body/proportions.h"

#include <cmath>
#include <utility>

#include "priortrack/body/joint_sets.h"

namespace priortrack {

namespace {

struct SegmentEnds {
  BodySegment segment;
  Keypoint from, to;
};

// One entry per side; central segments appear once. Order = assignment priority.
constexpr SegmentEnds kEnds[] = {
    {BodySegment::Pelvis, Keypoint::Pelvis, Keypoint::LeftHip},
    {BodySegment::Pelvis, Keypoint::Pelvis, Keypoint::RightHip},
    {BodySegment::Torso, Keypoint::Pelvis, Keypoint::Neck},
    {BodySegment::Head, Keypoint::Neck, Keypoint::Head},
    {BodySegment::Shoulder, Keypoint::Neck, Keypoint::LeftShoulder},
    {BodySegment::Shoulder, Keypoint::Neck, Keypoint::RightShoulder},
    {BodySegment::UpperArm, Keypoint::LeftShoulder, Keypoint::LeftElbow},
    {BodySegment::UpperArm, Keypoint::RightShoulder, Keypoint::RightElbow},
    {BodySegment::Forearm, Keypoint::LeftElbow, Keypoint::LeftWrist},
    {BodySegment::Forearm, Keypoint::RightElbow, Keypoint::RightWrist},
    {BodySegment::Thigh, Keypoint::LeftHip, Keypoint::LeftKnee},
    {BodySegment::Thigh, Keypoint::RightHip, Keypoint::RightKnee},
    {BodySegment::Shin, Keypoint::LeftKnee, Keypoint::LeftAnkle},
    {BodySegment::Shin, Keypoint::RightKnee, Keypoint::RightAnkle},
    {BodySegment::Foot, Keypoint::LeftAnkle, Keypoint::LeftToe},
    {BodySegment::Foot, Keypoint::RightAnkle, Keypoint::RightToe},
};

}  // namespace

std::string_view segment_name(BodySegment segment) noexcept {
  switch (segment) {
    case BodySegment::Pelvis: return "pelvis";
    case BodySegment::Torso: return "torso";
    case BodySegment::Head: return "head";
    case BodySegment::Shoulder: return "shoulder";
    case BodySegment::UpperArm: return "upper_arm";
    case BodySegment::Forearm: return "forearm";
    case BodySegment::Thigh: return "thigh";
    case BodySegment::Shin: return "shin";
    case BodySegment::Foot: return "foot";
  }
  return "?";
}

SegmentMap segment_map(const Skeleton& skeleton) {
  SegmentMap map;
  map.segment_of_joint.assign(static_cast<size_t>(skeleton.num_joints()), -1);
  if (skeleton.num_joints() == 0) return map;
  const SkeletonKeypoints kp = resolve_keypoints(skeleton);
  for (const SegmentEnds& e : kEnds) {
    // The pelvis keypoint falls back to the root.
    const int a = e.from == Keypoint::Pelvis && !kp.has(e.from) ? 0 : kp[e.from];
    const int b = kp[e.to];
    if (a < 0 || b < 0 || a == b) continue;
    const int lca = skeleton.lowest_common_ancestor(a, b);
    if (lca < 0) continue;
    bool any = false;
    for (int j = b; j >= 0 && j != lca; j = skeleton.joint(j).parent) {
      if (j == 0) break;
      if (map.segment_of_joint[static_cast<size_t>(j)] < 0) {
        map.segment_of_joint[static_cast<size_t>(j)] = static_cast<int>(e.segment);
        any = true;
      }
    }
    if (any) {
      map.present[static_cast<size_t>(e.segment)] = true;
      ++map.paths[static_cast<size_t>(e.segment)];
    }
  }
  return map;
}

bool segment_observable(BodySegment segment, const std::array<bool, kNumKeypoints>& seen_in) {
  std::array<bool, kNumKeypoints> seen = seen_in;
  auto at = [&](Keypoint k) -> bool& { return seen[static_cast<size_t>(k)]; };
  if (at(Keypoint::LeftHip) && at(Keypoint::RightHip)) at(Keypoint::Pelvis) = true;
  if (at(Keypoint::LeftShoulder) && at(Keypoint::RightShoulder)) at(Keypoint::Neck) = true;
  for (const SegmentEnds& e : kEnds)
    if (e.segment == segment && at(e.from) && at(e.to)) return true;
  return false;
}

double BodyProportions::multiplier(const SegmentMap& map, int joint) const {
  const int s = map.segment_of_joint.at(static_cast<size_t>(joint));
  return s < 0 ? scale : scale * factor[static_cast<size_t>(s)];
}

bool BodyProportions::is_identity(double tolerance) const {
  if (std::abs(scale - 1.0) > tolerance) return false;
  for (double f : factor)
    if (std::abs(f - 1.0) > tolerance) return false;
  return true;
}

Skeleton apply_proportions(const Skeleton& skeleton, const BodyProportions& proportions) {
  Skeleton out = skeleton;
  const SegmentMap map = segment_map(skeleton);
  for (int j = 1; j < out.num_joints(); ++j) out.mutable_joint(j).offset *= proportions.multiplier(map, j);
  return out;
}

std::array<double, kNumBodySegments> segment_lengths(const Skeleton& skeleton) {
  std::array<double, kNumBodySegments> sum{};
  const SegmentMap map = segment_map(skeleton);
  for (int j = 1; j < skeleton.num_joints(); ++j) {
    const int s = map.segment_of_joint[static_cast<size_t>(j)];
    if (s >= 0) sum[static_cast<size_t>(s)] += skeleton.joint(j).offset.norm();
  }
  // Sided segments were summed over the sides found.
  for (int s = 0; s < kNumBodySegments; ++s)
    if (map.paths[static_cast<size_t>(s)] > 1) sum[static_cast<size_t>(s)] /= map.paths[static_cast<size_t>(s)];
  return sum;
}

}  // namespace priortrack
