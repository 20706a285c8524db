// Joint sets: keypoint names, the published orders, naming detection and keypoint -> joint
// mapping for every supported naming (CMU ASF, CMU BVH MotionBuilder / 3dsMax, iClone CC,
// generic rules on Mixamo / 3dsMax Biped / Blender-style names).
#include <gtest/gtest.h>

#include <cctype>
#include <set>
#include <string>
#include <vector>

#include "priortrack/body/joint_sets.h"
#include "priortrack/core/error.h"

namespace priortrack {
namespace {

struct Spec {
  std::string name;
  std::string parent;  // empty for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  bool end_site = false;
};

// Builds a skeleton from (name, parent) rows; joints get 3 rotation channels, the root 6,
// end sites none. Offsets default to 100 mm along -y so chain lengths are non-zero.
Skeleton build(const std::string& name, const std::vector<Spec>& rows) {
  Skeleton s;
  s.name = name;
  for (const Spec& r : rows) {
    Joint j;
    j.name = r.name;
    j.parent = r.parent.empty() ? -1 : s.require(r.parent);
    j.offset = r.offset.isZero() && !r.parent.empty() ? Eigen::Vector3d(0, -100, 0) : r.offset;
    j.is_end_site = r.end_site;
    if (!r.end_site) {
      if (r.parent.empty())
        j.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
      j.channels.insert(j.channels.end(), {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation});
    }
    s.add_joint(std::move(j));
  }
  return s;
}

Skeleton cmu_asf() {
  // Bone names of CMU subject 07 (07.asf); joint = bone start, leaves get "<bone>_end".
  return build("asf", {{"root", ""},          {"lhipjoint", "root"},     {"lfemur", "lhipjoint"},
                       {"ltibia", "lfemur"},  {"lfoot", "ltibia"},       {"ltoes", "lfoot"},
                       {"ltoes_end", "ltoes", {}, true},                 {"rhipjoint", "root"},
                       {"rfemur", "rhipjoint"}, {"rtibia", "rfemur"},    {"rfoot", "rtibia"},
                       {"rtoes", "rfoot"},    {"rtoes_end", "rtoes", {}, true},
                       {"lowerback", "root"}, {"upperback", "lowerback"}, {"thorax", "upperback"},
                       {"lowerneck", "thorax"}, {"upperneck", "lowerneck"}, {"head", "upperneck"},
                       {"head_end", "head", {}, true},                   {"lclavicle", "thorax"},
                       {"lhumerus", "lclavicle"}, {"lradius", "lhumerus"}, {"lwrist", "lradius"},
                       {"lhand", "lwrist"},   {"lfingers", "lhand"},     {"lfingers_end", "lfingers", {}, true},
                       {"lthumb", "lwrist"},  {"lthumb_end", "lthumb", {}, true},
                       {"rclavicle", "thorax"}, {"rhumerus", "rclavicle"}, {"rradius", "rhumerus"},
                       {"rwrist", "rradius"}, {"rhand", "rwrist"},       {"rfingers", "rhand"},
                       {"rfingers_end", "rfingers", {}, true},           {"rthumb", "rwrist"},
                       {"rthumb_end", "rthumb", {}, true}});
}

Skeleton cmu_bvh_motionbuilder() {
  // The CMU MotionBuilder-friendly BVH hierarchy (cgspeed release).
  return build("mb", {{"Hips", ""},
                      {"LHipJoint", "Hips"},     {"LeftUpLeg", "LHipJoint"},   {"LeftLeg", "LeftUpLeg"},
                      {"LeftFoot", "LeftLeg"},   {"LeftToeBase", "LeftFoot"},  {"LeftToeBase_End", "LeftToeBase", {}, true},
                      {"RHipJoint", "Hips"},     {"RightUpLeg", "RHipJoint"},  {"RightLeg", "RightUpLeg"},
                      {"RightFoot", "RightLeg"}, {"RightToeBase", "RightFoot"}, {"RightToeBase_End", "RightToeBase", {}, true},
                      {"LowerBack", "Hips"},     {"Spine", "LowerBack"},       {"Spine1", "Spine"},
                      {"Neck", "Spine1"},        {"Neck1", "Neck"},            {"Head", "Neck1"},
                      {"Head_End", "Head", {}, true},
                      {"LeftShoulder", "Spine1"}, {"LeftArm", "LeftShoulder"}, {"LeftForeArm", "LeftArm"},
                      {"LeftHand", "LeftForeArm"}, {"LeftFingerBase", "LeftHand"}, {"LeftHandIndex1", "LeftFingerBase"},
                      {"LeftHandIndex1_End", "LeftHandIndex1", {}, true},       {"LThumb", "LeftHand"},
                      {"LThumb_End", "LThumb", {}, true},
                      {"RightShoulder", "Spine1"}, {"RightArm", "RightShoulder"}, {"RightForeArm", "RightArm"},
                      {"RightHand", "RightForeArm"}, {"RightFingerBase", "RightHand"},
                      {"RightHandIndex1", "RightFingerBase"}, {"RightHandIndex1_End", "RightHandIndex1", {}, true},
                      {"RThumb", "RightHand"},   {"RThumb_End", "RThumb", {}, true}});
}

Skeleton cmu_bvh_3dsmax() {
  // The 3dsMax-friendly (Character Studio Biped import) naming: LeftShoulder is the upper arm here.
  return build("max", {{"Hips", ""},
                       {"Chest", "Hips"},          {"Chest2", "Chest"},        {"Chest3", "Chest2"},
                       {"Chest4", "Chest3"},       {"Neck", "Chest4"},         {"Head", "Neck"},
                       {"Head_End", "Head", {}, true},
                       {"RightCollar", "Chest4"},  {"RightShoulder", "RightCollar"}, {"RightElbow", "RightShoulder"},
                       {"RightWrist", "RightElbow"}, {"RightWrist_End", "RightWrist", {}, true},
                       {"LeftCollar", "Chest4"},   {"LeftShoulder", "LeftCollar"}, {"LeftElbow", "LeftShoulder"},
                       {"LeftWrist", "LeftElbow"}, {"LeftWrist_End", "LeftWrist", {}, true},
                       {"RightHip", "Hips"},       {"RightKnee", "RightHip"},  {"RightAnkle", "RightKnee"},
                       {"RightToe", "RightAnkle"}, {"RightToe_End", "RightToe", {}, true},
                       {"LeftHip", "Hips"},        {"LeftKnee", "LeftHip"},    {"LeftAnkle", "LeftKnee"},
                       {"LeftToe", "LeftAnkle"},   {"LeftToe_End", "LeftToe", {}, true}});
}

// The iClone / Character Creator hierarchy of the bundled cmu-bvh-iclone files (RL_BoneRoot
// layout), including the twist / share helper bones that must not be picked, fingers and face.
Skeleton iclone_cc(bool bone_root) {
  std::vector<Spec> rows;
  std::string hip_parent;
  if (bone_root) {
    rows.push_back({"RL_BoneRoot", ""});
    hip_parent = "RL_BoneRoot";
  }
  rows.push_back({"CC_Base_Hip", hip_parent});
  rows.push_back({"CC_Base_Pelvis", "CC_Base_Hip"});
  for (const std::string side : {"L", "R"}) {
    const std::string p = "CC_Base_" + side + "_";
    rows.push_back({p + "Thigh", "CC_Base_Pelvis"});
    rows.push_back({p + "ThighTwist01", p + "Thigh"});
    rows.push_back({p + "ThighTwist02", p + "ThighTwist01"});
    rows.push_back({p + "Calf", p + "Thigh"});
    rows.push_back({p + "CalfTwist01", p + "Calf"});
    rows.push_back({p + "KneeShareBone", p + "Calf"});
    rows.push_back({p + "Foot", p + "Calf"});
    rows.push_back({p + "ToeBaseShareBone", p + "Foot"});
    rows.push_back({p + "ToeBase", p + "Foot"});
    rows.push_back({p + "BigToe1", p + "ToeBase"});
    rows.push_back({p + "PinkyToe1", p + "ToeBase"});
  }
  rows.push_back({"CC_Base_Waist", "CC_Base_Hip"});
  rows.push_back({"CC_Base_Spine01", "CC_Base_Waist"});
  rows.push_back({"CC_Base_Spine02", "CC_Base_Spine01"});
  rows.push_back({"CC_Base_NeckTwist01", "CC_Base_Spine02"});
  rows.push_back({"CC_Base_NeckTwist02", "CC_Base_NeckTwist01"});
  rows.push_back({"CC_Base_Head", "CC_Base_NeckTwist02"});
  rows.push_back({"CC_Base_FacialBone", "CC_Base_Head"});
  rows.push_back({"CC_Base_JawRoot", "CC_Base_FacialBone"});
  rows.push_back({"CC_Base_R_Eye", "CC_Base_FacialBone"});
  rows.push_back({"CC_Base_L_Eye", "CC_Base_FacialBone"});
  for (const std::string side : {"L", "R"}) {
    const std::string p = "CC_Base_" + side + "_";
    rows.push_back({p + "Clavicle", "CC_Base_Spine02"});
    rows.push_back({p + "Upperarm", p + "Clavicle"});
    rows.push_back({p + "UpperarmTwist01", p + "Upperarm"});
    rows.push_back({p + "Forearm", p + "Upperarm"});
    rows.push_back({p + "ForearmTwist01", p + "Forearm"});
    rows.push_back({p + "ElbowShareBone", p + "Forearm"});
    rows.push_back({p + "Hand", p + "Forearm"});
    rows.push_back({p + "Mid1", p + "Hand"});
    rows.push_back({p + "Thumb1", p + "Hand"});
  }
  return build(bone_root ? "cc_boneroot" : "cc_hip", rows);
}

// Mixamo-style names (not a known table: exercises the generic rules).
Skeleton mixamo() {
  return build("mixamo", {{"mixamorig:Hips", ""},
                          {"mixamorig:Spine", "mixamorig:Hips"},          {"mixamorig:Spine1", "mixamorig:Spine"},
                          {"mixamorig:Spine2", "mixamorig:Spine1"},       {"mixamorig:Neck", "mixamorig:Spine2"},
                          {"mixamorig:Head", "mixamorig:Neck"},           {"mixamorig:HeadTop_End", "mixamorig:Head", {}, true},
                          {"mixamorig:LeftShoulder", "mixamorig:Spine2"}, {"mixamorig:LeftArm", "mixamorig:LeftShoulder"},
                          {"mixamorig:LeftForeArm", "mixamorig:LeftArm"}, {"mixamorig:LeftHand", "mixamorig:LeftForeArm"},
                          {"mixamorig:LeftHandIndex1", "mixamorig:LeftHand"},
                          {"mixamorig:RightShoulder", "mixamorig:Spine2"}, {"mixamorig:RightArm", "mixamorig:RightShoulder"},
                          {"mixamorig:RightForeArm", "mixamorig:RightArm"}, {"mixamorig:RightHand", "mixamorig:RightForeArm"},
                          {"mixamorig:LeftUpLeg", "mixamorig:Hips"},      {"mixamorig:LeftLeg", "mixamorig:LeftUpLeg"},
                          {"mixamorig:LeftFoot", "mixamorig:LeftLeg"},    {"mixamorig:LeftToeBase", "mixamorig:LeftFoot"},
                          {"mixamorig:RightUpLeg", "mixamorig:Hips"},     {"mixamorig:RightLeg", "mixamorig:RightUpLeg"},
                          {"mixamorig:RightFoot", "mixamorig:RightLeg"},  {"mixamorig:RightToeBase", "mixamorig:RightFoot"}});
}

// 3dsMax Biped export names ("Bip01 L Thigh"), Blender rigify-like ("thigh.L"), upper/lower case.
Skeleton biped() {
  return build("biped", {{"Bip01", ""},
                         {"Bip01 Pelvis", "Bip01"},          {"Bip01 Spine", "Bip01 Pelvis"},
                         {"Bip01 Spine1", "Bip01 Spine"},    {"Bip01 Spine2", "Bip01 Spine1"},
                         {"Bip01 Neck", "Bip01 Spine2"},     {"Bip01 Head", "Bip01 Neck"},
                         {"Bip01 L Clavicle", "Bip01 Neck"}, {"Bip01 L UpperArm", "Bip01 L Clavicle"},
                         {"Bip01 L Forearm", "Bip01 L UpperArm"}, {"Bip01 L Hand", "Bip01 L Forearm"},
                         {"Bip01 R Clavicle", "Bip01 Neck"}, {"Bip01 R UpperArm", "Bip01 R Clavicle"},
                         {"Bip01 R Forearm", "Bip01 R UpperArm"}, {"Bip01 R Hand", "Bip01 R Forearm"},
                         {"Bip01 L Thigh", "Bip01 Pelvis"},  {"Bip01 L Calf", "Bip01 L Thigh"},
                         {"Bip01 L Foot", "Bip01 L Calf"},   {"Bip01 L Toe0", "Bip01 L Foot"},
                         {"Bip01 R Thigh", "Bip01 Pelvis"},  {"Bip01 R Calf", "Bip01 R Thigh"},
                         {"Bip01 R Foot", "Bip01 R Calf"},   {"Bip01 R Toe0", "Bip01 R Foot"}});
}

Skeleton blender() {
  return build("blender", {{"pelvis", ""},
                           {"spine", "pelvis"},         {"chest", "spine"},            {"neck", "chest"},
                           {"head", "neck"},            {"upper_arm.L", "chest"},      {"forearm.L", "upper_arm.L"},
                           {"hand.L", "forearm.L"},     {"upper_arm.R", "chest"},      {"forearm.R", "upper_arm.R"},
                           {"hand.R", "forearm.R"},     {"thigh.L", "pelvis"},         {"shin.L", "thigh.L"},
                           {"foot.L", "shin.L"},        {"toe.L", "foot.L"},           {"thigh.R", "pelvis"},
                           {"shin.R", "thigh.R"},       {"foot.R", "shin.R"},          {"toe.R", "foot.R"}});
}

// Unreal Engine mannequin names (side suffix "_l", "ball" for the ball of the foot, twist bones)
// and SMPL's 24 joints (as in AMASS BVH exports: "L_Foot" is the toes below "L_Ankle",
// "L_Collar" the clavicle, "L_Shoulder" the shoulder joint).
Skeleton unreal() {
  std::vector<Spec> rows = {{"root", ""}, {"pelvis", "root"}, {"spine_01", "pelvis"}, {"spine_02", "spine_01"},
                            {"spine_03", "spine_02"}, {"neck_01", "spine_03"}, {"head", "neck_01"}};
  for (const std::string side : {"l", "r"}) {
    rows.push_back({"clavicle_" + side, "spine_03"});
    rows.push_back({"upperarm_" + side, "clavicle_" + side});
    rows.push_back({"upperarm_twist_01_" + side, "upperarm_" + side});
    rows.push_back({"lowerarm_" + side, "upperarm_" + side});
    rows.push_back({"hand_" + side, "lowerarm_" + side});
    rows.push_back({"thigh_" + side, "pelvis"});
    rows.push_back({"thigh_twist_01_" + side, "thigh_" + side});
    rows.push_back({"calf_" + side, "thigh_" + side});
    rows.push_back({"foot_" + side, "calf_" + side});
    rows.push_back({"ball_" + side, "foot_" + side});
  }
  return build("unreal", rows);
}

Skeleton smpl() {
  std::vector<Spec> rows = {{"Pelvis", ""}, {"Spine1", "Pelvis"}, {"Spine2", "Spine1"}, {"Spine3", "Spine2"},
                            {"Neck", "Spine3"}, {"Head", "Neck"}};
  for (const std::string side : {"L", "R"}) {
    rows.push_back({side + "_Hip", "Pelvis"});
    rows.push_back({side + "_Knee", side + "_Hip"});
    rows.push_back({side + "_Ankle", side + "_Knee"});
    rows.push_back({side + "_Foot", side + "_Ankle"});
    rows.push_back({side + "_Collar", "Spine3"});
    rows.push_back({side + "_Shoulder", side + "_Collar"});
    rows.push_back({side + "_Elbow", side + "_Shoulder"});
    rows.push_back({side + "_Wrist", side + "_Elbow"});
    rows.push_back({side + "_Hand", side + "_Wrist"});
  }
  return build("smpl", rows);
}

std::string joint_name_or_absent(const Skeleton& s, int j) { return j < 0 ? std::string("<absent>") : s.joint(j).name; }

// Expected joint name per common keypoint ("" = absent).
void expect_keypoints(const Skeleton& s, SkeletonNaming naming, const std::vector<std::pair<Keypoint, std::string>>& want) {
  EXPECT_EQ(detect_naming(s), naming) << s.name << ": detected " << naming_name(detect_naming(s));
  const SkeletonKeypoints k = resolve_keypoints(s);
  for (const auto& [kp, name] : want) {
    const std::string got = joint_name_or_absent(s, k[kp]);
    EXPECT_EQ(got, name.empty() ? "<absent>" : name) << s.name << " keypoint " << keypoint_name(kp);
  }
}

TEST(JointSets, KeypointNamesRoundTripAndMirror) {
  std::set<std::string> names;
  for (Keypoint k : all_keypoints()) {
    const std::string n(keypoint_name(k));
    EXPECT_TRUE(names.insert(n).second) << "duplicate keypoint name " << n;
    ASSERT_TRUE(parse_keypoint(n).has_value()) << n;
    EXPECT_EQ(*parse_keypoint(n), k) << n;
    EXPECT_EQ(mirrored(mirrored(k)), k) << n;
  }
  EXPECT_EQ(parse_keypoint("LeftKnee"), Keypoint::LeftKnee);
  EXPECT_EQ(parse_keypoint("RIGHT-ANKLE"), Keypoint::RightAnkle);
  EXPECT_FALSE(parse_keypoint("left_nose").has_value());
  EXPECT_EQ(mirrored(Keypoint::LeftShoulder), Keypoint::RightShoulder);
  EXPECT_EQ(mirrored(Keypoint::Chest), Keypoint::Chest);
  EXPECT_EQ(static_cast<int>(names.size()), kNumKeypoints);
}

TEST(JointSets, PublishedOrdersHaveOfficialSizesAndNames) {
  EXPECT_EQ(coco17().size(), 17);
  EXPECT_EQ(body25().size(), 25);
  EXPECT_EQ(mediapipe33().size(), 33);
  EXPECT_EQ(thesis9().size(), 9);
  EXPECT_EQ(common_keypoints().size(), kNumKeypoints);
  // Spot checks of official indices.
  EXPECT_EQ(coco17().find("nose"), 0);
  EXPECT_EQ(coco17().find("left_shoulder"), 5);
  EXPECT_EQ(coco17().find("right_ankle"), 16);
  EXPECT_EQ(body25().find("Neck"), 1);
  EXPECT_EQ(body25().find("MidHip"), 8);
  EXPECT_EQ(body25().find("LAnkle"), 14);
  EXPECT_EQ(body25().find("RHeel"), 24);
  EXPECT_EQ(mediapipe33().find("left_shoulder"), 11);
  EXPECT_EQ(mediapipe33().find("left_hip"), 23);
  EXPECT_EQ(mediapipe33().find("right_foot_index"), 32);
  for (const JointSet* set : {&coco17(), &body25(), &mediapipe33(), &thesis9(), &common_keypoints()}) {
    EXPECT_EQ(set->keypoint_names.size(), set->keypoints.size()) << set->name;
    EXPECT_EQ(&joint_set_by_name(set->name), set) << set->name;
    // Left/right entries must map to keypoints of the same side.
    for (int i = 0; i < set->size(); ++i) {
      const std::string n = set->keypoint_names[static_cast<size_t>(i)];
      const auto& k = set->keypoints[static_cast<size_t>(i)];
      if (!k) continue;
      const std::string kn(keypoint_name(*k));
      const bool is_left = n.rfind("left", 0) == 0 || (n.size() > 1 && n[0] == 'L' && std::isupper(static_cast<unsigned char>(n[1])));
      const bool is_right = n.rfind("right", 0) == 0 || (n.size() > 1 && n[0] == 'R' && std::isupper(static_cast<unsigned char>(n[1])));
      if (is_left) {
        EXPECT_EQ(kn.rfind("left_", 0), 0u) << set->name << " entry " << n << " -> " << kn;
      }
      if (is_right) {
        EXPECT_EQ(kn.rfind("right_", 0), 0u) << set->name << " entry " << n << " -> " << kn;
      }
    }
  }
  EXPECT_FALSE(coco17().keypoints[0].has_value()) << "COCO nose has no skeleton joint";
  EXPECT_FALSE(coco17().keypoints[3].has_value()) << "COCO left_ear has no skeleton joint";
  EXPECT_EQ(thesis9().keypoints[8], Keypoint::LeftWrist) << "thesis9 left hand is the wrist joint";
  EXPECT_THROW(joint_set_by_name("coco18"), InvalidArgument);
}

TEST(JointSets, CmuAsfNaming) {
  const Skeleton s = cmu_asf();
  expect_keypoints(s, SkeletonNaming::CmuAsf,
                   {{Keypoint::Pelvis, "root"},           {Keypoint::LeftHip, "lfemur"},     {Keypoint::RightHip, "rfemur"},
                    {Keypoint::LeftKnee, "ltibia"},       {Keypoint::RightKnee, "rtibia"},   {Keypoint::LeftAnkle, "lfoot"},
                    {Keypoint::RightAnkle, "rfoot"},      {Keypoint::LeftToe, "ltoes"},      {Keypoint::RightToe, "rtoes"},
                    {Keypoint::Chest, "thorax"},          {Keypoint::Neck, "lowerneck"},     {Keypoint::Head, "head_end"},
                    {Keypoint::LeftShoulder, "lhumerus"}, {Keypoint::RightShoulder, "rhumerus"},
                    {Keypoint::LeftElbow, "lradius"},     {Keypoint::RightElbow, "rradius"},
                    {Keypoint::LeftWrist, "lwrist"},      {Keypoint::RightWrist, "rwrist"},
                    {Keypoint::LeftEye, ""},              {Keypoint::RightEye, ""}});
  EXPECT_EQ(keypoint_of_joint(s, "ltibia"), Keypoint::LeftKnee);
  EXPECT_EQ(keypoint_of_joint(s, "head_end"), Keypoint::Head);
  EXPECT_EQ(keypoint_of_joint(s, "head"), Keypoint::Head) << "the head joint stands for the head too";
  EXPECT_FALSE(keypoint_of_joint(s, "lhipjoint").has_value());
  EXPECT_FALSE(keypoint_of_joint(s, "no_such_joint").has_value());
}

TEST(JointSets, CmuBvhMotionBuilderNaming) {
  const Skeleton s = cmu_bvh_motionbuilder();
  expect_keypoints(s, SkeletonNaming::CmuBvhMotionBuilder,
                   {{Keypoint::Pelvis, "Hips"},          {Keypoint::LeftHip, "LeftUpLeg"},   {Keypoint::RightHip, "RightUpLeg"},
                    {Keypoint::LeftKnee, "LeftLeg"},     {Keypoint::RightKnee, "RightLeg"},  {Keypoint::LeftAnkle, "LeftFoot"},
                    {Keypoint::RightAnkle, "RightFoot"}, {Keypoint::LeftToe, "LeftToeBase"}, {Keypoint::RightToe, "RightToeBase"},
                    {Keypoint::Chest, "Spine1"},         {Keypoint::Neck, "Neck"},           {Keypoint::Head, "Head_End"},
                    {Keypoint::LeftShoulder, "LeftArm"}, {Keypoint::RightShoulder, "RightArm"},
                    {Keypoint::LeftElbow, "LeftForeArm"}, {Keypoint::RightElbow, "RightForeArm"},
                    {Keypoint::LeftWrist, "LeftHand"},   {Keypoint::RightWrist, "RightHand"}});
  // MotionBuilder's LeftShoulder is the clavicle, not a keypoint.
  EXPECT_FALSE(keypoint_of_joint(s, "LeftShoulder").has_value());
}

TEST(JointSets, CmuBvh3dsMaxNaming) {
  const Skeleton s = cmu_bvh_3dsmax();
  expect_keypoints(s, SkeletonNaming::CmuBvh3dsMax,
                   {{Keypoint::Pelvis, "Hips"},           {Keypoint::LeftHip, "LeftHip"},     {Keypoint::RightHip, "RightHip"},
                    {Keypoint::LeftKnee, "LeftKnee"},     {Keypoint::RightKnee, "RightKnee"}, {Keypoint::LeftAnkle, "LeftAnkle"},
                    {Keypoint::RightAnkle, "RightAnkle"}, {Keypoint::LeftToe, "LeftToe"},     {Keypoint::RightToe, "RightToe"},
                    {Keypoint::Chest, "Chest3"},          {Keypoint::Neck, "Neck"},           {Keypoint::Head, "Head_End"},
                    {Keypoint::LeftShoulder, "LeftShoulder"}, {Keypoint::RightShoulder, "RightShoulder"},
                    {Keypoint::LeftElbow, "LeftElbow"},   {Keypoint::RightElbow, "RightElbow"},
                    {Keypoint::LeftWrist, "LeftWrist"},   {Keypoint::RightWrist, "RightWrist"}});
}

TEST(JointSets, ICloneCcNamingBothRootLayouts) {
  for (bool bone_root : {true, false}) {
    const Skeleton s = iclone_cc(bone_root);
    expect_keypoints(
        s, SkeletonNaming::ICloneCC,
        {{Keypoint::Pelvis, "CC_Base_Hip"},           {Keypoint::LeftHip, "CC_Base_L_Thigh"},
         {Keypoint::RightHip, "CC_Base_R_Thigh"},     {Keypoint::LeftKnee, "CC_Base_L_Calf"},
         {Keypoint::RightKnee, "CC_Base_R_Calf"},     {Keypoint::LeftAnkle, "CC_Base_L_Foot"},
         {Keypoint::RightAnkle, "CC_Base_R_Foot"},    {Keypoint::LeftToe, "CC_Base_L_ToeBase"},
         {Keypoint::RightToe, "CC_Base_R_ToeBase"},   {Keypoint::Chest, "CC_Base_Spine02"},
         {Keypoint::Neck, "CC_Base_NeckTwist01"},     {Keypoint::Head, "CC_Base_Head"},
         {Keypoint::LeftShoulder, "CC_Base_L_Upperarm"}, {Keypoint::RightShoulder, "CC_Base_R_Upperarm"},
         {Keypoint::LeftElbow, "CC_Base_L_Forearm"},  {Keypoint::RightElbow, "CC_Base_R_Forearm"},
         {Keypoint::LeftWrist, "CC_Base_L_Hand"},     {Keypoint::RightWrist, "CC_Base_R_Hand"},
         {Keypoint::LeftEye, "CC_Base_L_Eye"},        {Keypoint::RightEye, "CC_Base_R_Eye"}});
  }
}

TEST(JointSets, GenericRulesOnOtherNamings) {
  expect_keypoints(mixamo(), SkeletonNaming::Generic,
                   {{Keypoint::Pelvis, "mixamorig:Hips"},         {Keypoint::LeftHip, "mixamorig:LeftUpLeg"},
                    {Keypoint::RightKnee, "mixamorig:RightLeg"},  {Keypoint::LeftAnkle, "mixamorig:LeftFoot"},
                    {Keypoint::RightToe, "mixamorig:RightToeBase"}, {Keypoint::Neck, "mixamorig:Neck"},
                    {Keypoint::Head, "mixamorig:HeadTop_End"},    {Keypoint::LeftShoulder, "mixamorig:LeftArm"},
                    {Keypoint::RightElbow, "mixamorig:RightForeArm"}, {Keypoint::LeftWrist, "mixamorig:LeftHand"},
                    {Keypoint::Chest, "mixamorig:Spine1"}});
  expect_keypoints(biped(), SkeletonNaming::Generic,
                   {{Keypoint::Pelvis, "Bip01 Pelvis"},       {Keypoint::LeftHip, "Bip01 L Thigh"},
                    {Keypoint::RightKnee, "Bip01 R Calf"},    {Keypoint::LeftAnkle, "Bip01 L Foot"},
                    {Keypoint::LeftToe, "Bip01 L Toe0"},      {Keypoint::Head, "Bip01 Head"},
                    {Keypoint::LeftShoulder, "Bip01 L UpperArm"}, {Keypoint::RightElbow, "Bip01 R Forearm"},
                    {Keypoint::RightWrist, "Bip01 R Hand"},   {Keypoint::Neck, "Bip01 Neck"}});
  expect_keypoints(blender(), SkeletonNaming::Generic,
                   {{Keypoint::Pelvis, "pelvis"},         {Keypoint::LeftHip, "thigh.L"},  {Keypoint::RightKnee, "shin.R"},
                    {Keypoint::LeftAnkle, "foot.L"},      {Keypoint::RightToe, "toe.R"},   {Keypoint::Chest, "chest"},
                    {Keypoint::LeftShoulder, "upper_arm.L"}, {Keypoint::RightElbow, "forearm.R"},
                    {Keypoint::LeftWrist, "hand.L"},      {Keypoint::Head, "head"}});
  expect_keypoints(unreal(), SkeletonNaming::Generic,
                   {{Keypoint::Pelvis, "pelvis"},            {Keypoint::LeftHip, "thigh_l"},      {Keypoint::RightKnee, "calf_r"},
                    {Keypoint::LeftAnkle, "foot_l"},         {Keypoint::RightToe, "ball_r"},      {Keypoint::Neck, "neck_01"},
                    {Keypoint::Head, "head"},                {Keypoint::LeftShoulder, "upperarm_l"},
                    {Keypoint::RightElbow, "lowerarm_r"},    {Keypoint::LeftWrist, "hand_l"},     {Keypoint::Chest, "spine_02"}});
  expect_keypoints(smpl(), SkeletonNaming::Generic,
                   {{Keypoint::Pelvis, "Pelvis"},            {Keypoint::LeftHip, "L_Hip"},        {Keypoint::RightKnee, "R_Knee"},
                    {Keypoint::LeftAnkle, "L_Ankle"},        {Keypoint::RightToe, "R_Foot"},      {Keypoint::Neck, "Neck"},
                    {Keypoint::Head, "Head"},                {Keypoint::LeftShoulder, "L_Shoulder"},
                    {Keypoint::RightElbow, "R_Elbow"},       {Keypoint::LeftWrist, "L_Wrist"},    {Keypoint::Chest, "Spine2"}});
}

TEST(JointSets, GenericRulesAgreeWithKnownTablesOnTheirLimbs) {
  // Forcing the generic rules on the known namings must still find every limb joint the
  // tables give: the rules are not tuned to one exporter.
  for (const Skeleton& s : {cmu_asf(), cmu_bvh_motionbuilder(), cmu_bvh_3dsmax(), iclone_cc(true)}) {
    const SkeletonKeypoints table = resolve_keypoints(s);
    const SkeletonKeypoints generic = resolve_keypoints(s, SkeletonNaming::Generic);
    for (Keypoint k : {Keypoint::LeftHip, Keypoint::RightHip, Keypoint::LeftKnee, Keypoint::RightKnee, Keypoint::LeftAnkle,
                       Keypoint::RightAnkle, Keypoint::LeftToe, Keypoint::RightToe, Keypoint::LeftShoulder,
                       Keypoint::RightShoulder, Keypoint::LeftElbow, Keypoint::RightElbow, Keypoint::LeftWrist,
                       Keypoint::RightWrist, Keypoint::Head}) {
      EXPECT_EQ(joint_name_or_absent(s, generic[k]), joint_name_or_absent(s, table[k]))
          << s.name << " keypoint " << keypoint_name(k);
    }
  }
}

TEST(JointSets, MapToPublishedOrders) {
  const Skeleton s = cmu_asf();
  const std::vector<int> coco = map_keypoints_to_joints(s, coco17());
  ASSERT_EQ(coco.size(), 17u);
  for (int i : {0, 1, 2, 3, 4}) EXPECT_EQ(coco[static_cast<size_t>(i)], -1) << "COCO face point " << i << " absent on ASF";
  EXPECT_EQ(coco[5], s.find("lhumerus"));
  EXPECT_EQ(coco[14], s.find("rtibia"));
  EXPECT_EQ(coco[16], s.find("rfoot"));

  const std::vector<int> op = map_keypoints_to_joints(s, body25());
  ASSERT_EQ(op.size(), 25u);
  EXPECT_EQ(op[1], s.find("lowerneck"));
  EXPECT_EQ(op[8], s.find("root"));
  EXPECT_EQ(op[19], s.find("ltoes"));
  EXPECT_EQ(op[21], -1) << "heel";

  const std::vector<int> mp = map_keypoints_to_joints(s, mediapipe33());
  ASSERT_EQ(mp.size(), 33u);
  EXPECT_EQ(mp[15], s.find("lwrist"));
  EXPECT_EQ(mp[31], s.find("ltoes"));
  EXPECT_EQ(mp[19], -1) << "left_index";

  const std::vector<int> t9 = map_keypoints_to_joints(s, thesis9());
  const std::vector<std::string> want = {"lfoot", "rfoot", "ltibia", "rtibia", "thorax", "head_end", "lhumerus", "lradius", "lwrist"};
  ASSERT_EQ(t9.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(joint_name_or_absent(s, t9[i]), want[i]) << "thesis9 entry " << i;

  // Eyes exist on CC skeletons: COCO eyes map there.
  const Skeleton cc = iclone_cc(true);
  const std::vector<int> cc_coco = map_keypoints_to_joints(cc, coco17());
  EXPECT_EQ(cc_coco[1], cc.find("CC_Base_L_Eye"));
  EXPECT_EQ(cc_coco[0], -1);
  // Every thesis9 point exists in every naming.
  for (const Skeleton& sk : {cmu_asf(), cmu_bvh_motionbuilder(), cmu_bvh_3dsmax(), iclone_cc(false), mixamo(), biped(), blender()}) {
    const std::vector<int> m = map_keypoints_to_joints(sk, thesis9());
    for (size_t i = 0; i < m.size(); ++i) EXPECT_GE(m[i], 0) << sk.name << " lacks thesis9 " << thesis9().keypoint_names[i];
  }
}

TEST(JointSets, RequireKeypointNamesSkeletonAndKeypoint) {
  const Skeleton s = build("armless", {{"pelvis", ""}, {"thigh_l", "pelvis"}, {"calf_l", "thigh_l"}});
  const SkeletonKeypoints k = resolve_keypoints(s);
  EXPECT_EQ(require_keypoint(k, Keypoint::LeftKnee, s), s.find("calf_l"));
  try {
    require_keypoint(k, Keypoint::RightAnkle, s);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("armless"), std::string::npos) << what;
    EXPECT_NE(what.find("right_ankle"), std::string::npos) << what;
  }
}

TEST(JointSets, HierarchyChecksRejectMisplacedCandidates) {
  // A "foot" that does not hang below the knee (a prop attached to the hips, higher in the
  // tree than the real ankle) must not be taken as the ankle.
  const Skeleton s = build("props", {{"hips", ""},        {"l_thigh", "hips"},  {"l_knee", "l_thigh"},
                                     {"l_foot", "hips"}, {"l_ankle", "l_knee"}, {"spine", "hips"},
                                     {"neck", "spine"},   {"head", "neck"}});
  const SkeletonKeypoints k = resolve_keypoints(s);
  EXPECT_EQ(joint_name_or_absent(s, k[Keypoint::LeftAnkle]), "l_ankle");
  EXPECT_EQ(joint_name_or_absent(s, k[Keypoint::Pelvis]), "hips");
  EXPECT_EQ(joint_name_or_absent(s, k[Keypoint::Chest]), "spine");
}

}  // namespace
}  // namespace priortrack
