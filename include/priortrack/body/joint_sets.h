// priortrack/body/joint_sets.h — one common set of body keypoints, found in any skeleton naming,
// and the standard 2D keypoint orders (COCO-17, OpenPose BODY_25, MediaPipe Pose 33, thesis9).
//
// Thesis ch. 4.3.4.1: the monocular walking experiments track 9 image points, "the ankles,
// knees, chest, head, left shoulder, elbow and hand" (thesis9 below). Image detectors report
// other orders; every one of them is expressed here in terms of the common `Keypoint` set, and
// each Keypoint is found in a skeleton through the skeleton's joint naming:
//
//   keypoint  | CMU ASF (joint = bone START) | CMU BVH MotionBuilder | CMU BVH 3dsMax (Biped) | iClone / CC       |
//   ----------+------------------------------+-----------------------+------------------------+-------------------|
//   pelvis    | root                         | Hips                  | Hips                   | CC_Base_Hip       |
//   hip       | lfemur                       | LeftUpLeg             | LeftHip                | CC_Base_L_Thigh   |
//   knee      | ltibia                       | LeftLeg               | LeftKnee               | CC_Base_L_Calf    |
//   ankle     | lfoot                        | LeftFoot              | LeftAnkle              | CC_Base_L_Foot    |
//   toe       | ltoes                        | LeftToeBase           | LeftToe                | CC_Base_L_ToeBase |
//   chest     | thorax                       | Spine1                | Chest3 (Chest2, Chest) | CC_Base_Spine02   |
//   neck      | lowerneck                    | Neck                  | Neck                   | CC_Base_NeckTwist01 |
//   head      | head -> its end site         | Head -> its end site  | Head -> its end site   | CC_Base_Head      |
//   shoulder  | lhumerus                     | LeftArm               | LeftShoulder           | CC_Base_L_Upperarm|
//   elbow     | lradius                      | LeftForeArm           | LeftElbow              | CC_Base_L_Forearm |
//   wrist     | lwrist                       | LeftHand              | LeftWrist              | CC_Base_L_Hand    |
//   eye       | -                            | -                     | -                      | CC_Base_L_Eye     |
//
// (right side alike: r..., Right..., CC_Base_R_...). In this project an ASF joint sits at the
// START of its bone (io/asf_amc.h), so joint "ltibia" is the knee and "lfoot" the ankle.
//
// Head: in all three CMU namings the head joint sits at the BASE of the skull (top of the
// neck) and its end site at the top of the head; the image "head" point is nearer the top, so
// when the head joint has an end-site child, Keypoint::Head is that end site (ASF "head_end").
// iClone / CC heads have no end site (the head joint carries the face rig), so the head joint
// itself is used. Toe: the base of the toes (ball of the foot), a joint in every naming; BODY_25
// big toes and MediaPipe foot_index points map to it (a few cm behind the tip). thesis9's "left
// hand" is the wrist joint, which every naming has; COCO / BODY_25 / MediaPipe points that no
// skeleton carries (nose, ears, mouth, heels, fingers) are absent (-1).
//
// Skeletons in another naming are matched by a generic rule set: case-insensitive words
// (left/l/l_/_l, right/r...; thigh/upleg/femur/upperleg, knee/calf/shin/tibia/lowleg/leg,
// ankle/foot, toe/ball, upperarm/uparm/humerus/arm, elbow/forearm/lowarm/radius, wrist/hand, neck,
// head, chest/thorax/spine...), helper bones (twist, share, roll, nub, ik, end) excluded, and
// hierarchy checks (the knee descends from the hip, the ankle from the knee, ...; a second foot
// joint below the ankle, SMPL's "L_Foot", is the toe). Tested on Mixamo, 3dsMax Biped, Blender,
// Unreal mannequin and SMPL names.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "priortrack/body/skeleton.h"

namespace priortrack {

/// The common keypoint set, in a fixed order (the values index `std::array`s below).
enum class Keypoint : unsigned char {
  Pelvis,
  LeftHip,
  RightHip,
  LeftKnee,
  RightKnee,
  LeftAnkle,
  RightAnkle,
  LeftToe,
  RightToe,
  Chest,
  Neck,
  Head,
  LeftShoulder,
  RightShoulder,
  LeftElbow,
  RightElbow,
  LeftWrist,
  RightWrist,
  LeftEye,
  RightEye,
};
inline constexpr int kNumKeypoints = 20;

/// snake_case name: "pelvis", "left_knee", ...
std::string_view keypoint_name(Keypoint keypoint) noexcept;
/// Parses keypoint_name() spellings case-insensitively, also "LeftKnee" / "left-knee" forms.
std::optional<Keypoint> parse_keypoint(std::string_view name) noexcept;
/// All keypoints in enum order.
const std::array<Keypoint, kNumKeypoints>& all_keypoints() noexcept;
/// The mirror keypoint (LeftKnee <-> RightKnee); central keypoints map to themselves.
Keypoint mirrored(Keypoint keypoint) noexcept;

/// A published keypoint order: `keypoint_names` are the official names in official order and
/// `keypoints[i]` the common keypoint that entry i corresponds to (nullopt: no skeleton joint).
struct JointSet {
  std::string name;
  std::vector<std::string> keypoint_names;
  std::vector<std::optional<Keypoint>> keypoints;

  int size() const noexcept { return static_cast<int>(keypoint_names.size()); }
  /// Index of the entry with this official name (case-insensitive), or -1.
  int find(std::string_view keypoint_name) const noexcept;
};

/// Every Keypoint, in enum order, named by keypoint_name().
const JointSet& common_keypoints();
/// COCO-17 person keypoints (nose, left_eye, ... right_ankle).
const JointSet& coco17();
/// OpenPose BODY_25 (Nose, Neck, RShoulder, ... RHeel; the Background channel excluded).
const JointSet& body25();
/// MediaPipe Pose landmarks (33: nose ... right_foot_index).
const JointSet& mediapipe33();
/// Thesis 4.3.4.1 WSL points: ankles, knees, chest, head, left shoulder, left elbow, left hand.
const JointSet& thesis9();
/// "common", "coco17", "body25", "mediapipe33", "thesis9" (case-insensitive); InvalidArgument otherwise.
const JointSet& joint_set_by_name(std::string_view name);

/// Naming conventions recognised by detect_naming().
enum class SkeletonNaming : unsigned char { CmuAsf, CmuBvhMotionBuilder, CmuBvh3dsMax, ICloneCC, Generic };
std::string_view naming_name(SkeletonNaming naming) noexcept;

/// The naming whose leg and arm joint names the skeleton carries (exact, case-insensitive);
/// Generic when none of the known tables fits.
SkeletonNaming detect_naming(const Skeleton& skeleton);

/// Joint index of every common keypoint in one skeleton (-1 where absent).
struct SkeletonKeypoints {
  SkeletonNaming naming = SkeletonNaming::Generic;
  std::array<int, kNumKeypoints> joint{};

  int operator[](Keypoint k) const noexcept { return joint[static_cast<size_t>(k)]; }
  bool has(Keypoint k) const noexcept { return (*this)[k] >= 0; }
};

/// Finds every keypoint of the skeleton with the detected naming (falling back to the generic
/// rules for keypoints the naming's table misses, e.g. renamed spines).
SkeletonKeypoints resolve_keypoints(const Skeleton& skeleton);
/// As above with a forced naming (still generic fallback per keypoint).
SkeletonKeypoints resolve_keypoints(const Skeleton& skeleton, SkeletonNaming naming);

/// Joint index for each entry of `set` (-1 where the entry has no keypoint or the skeleton lacks it).
std::vector<int> map_keypoints_to_joints(const Skeleton& skeleton, const JointSet& set);
std::vector<int> map_keypoints_to_joints(const SkeletonKeypoints& keypoints, const JointSet& set);

/// The keypoint this joint stands for, if any (e.g. "ltibia" -> LeftKnee; "head_end" -> Head).
std::optional<Keypoint> keypoint_of_joint(const Skeleton& skeleton, int joint);
std::optional<Keypoint> keypoint_of_joint(const Skeleton& skeleton, std::string_view joint_name);

/// Joint index of one keypoint, or InvalidArgument naming the skeleton, the keypoint and the
/// naming that was tried (for code that cannot work without it, e.g. gait-cycle detection).
int require_keypoint(const SkeletonKeypoints& keypoints, Keypoint keypoint, const Skeleton& skeleton);

}  // namespace priortrack
