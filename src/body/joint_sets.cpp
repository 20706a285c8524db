#include "priortrack/body/joint_sets.h"

#include <algorithm>
#include <cctype>
#include <initializer_list>
#include <utility>

#include "priortrack/core/error.h"

namespace priortrack {

namespace {

using K = Keypoint;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// Letters and digits only, lower case: "Left-Knee", "left_knee" and "LeftKnee" compare equal.
std::string squashed(std::string_view s) {
  std::string out;
  for (unsigned char c : s)
    if (std::isalnum(c)) out += static_cast<char>(std::tolower(c));
  return out;
}

constexpr std::array<std::string_view, kNumKeypoints> kKeypointNames = {
    "pelvis",         "left_hip",    "right_hip",   "left_knee",  "right_knee",     "left_ankle",     "right_ankle",
    "left_toe",       "right_toe",   "chest",       "neck",       "head",           "left_shoulder",  "right_shoulder",
    "left_elbow",     "right_elbow", "left_wrist",  "right_wrist", "left_eye",      "right_eye"};

size_t idx(Keypoint k) { return static_cast<size_t>(k); }

JointSet make_set(std::string name, std::initializer_list<std::pair<const char*, std::optional<Keypoint>>> entries) {
  JointSet set;
  set.name = std::move(name);
  for (const auto& [n, k] : entries) {
    set.keypoint_names.emplace_back(n);
    set.keypoints.push_back(k);
  }
  return set;
}

constexpr std::optional<Keypoint> kAbsent = std::nullopt;

// ---- known naming tables: candidate joint names per keypoint, first present wins ----------
struct NamingTable {
  SkeletonNaming naming;
  std::array<std::vector<std::string_view>, kNumKeypoints> names;
};

NamingTable make_table(SkeletonNaming naming,
                       std::initializer_list<std::pair<Keypoint, std::vector<std::string_view>>> rows) {
  NamingTable t{naming, {}};
  for (const auto& [k, names] : rows) t.names[idx(k)] = names;
  return t;
}

const std::vector<NamingTable>& naming_tables() {
  static const std::vector<NamingTable> tables = [] {
    std::vector<NamingTable> t;
    t.push_back(make_table(SkeletonNaming::CmuAsf,
                           {{K::Pelvis, {"root"}},
                            {K::LeftHip, {"lfemur"}},
                            {K::RightHip, {"rfemur"}},
                            {K::LeftKnee, {"ltibia"}},
                            {K::RightKnee, {"rtibia"}},
                            {K::LeftAnkle, {"lfoot"}},
                            {K::RightAnkle, {"rfoot"}},
                            {K::LeftToe, {"ltoes"}},
                            {K::RightToe, {"rtoes"}},
                            {K::Chest, {"thorax", "upperback"}},
                            {K::Neck, {"lowerneck", "upperneck"}},
                            {K::Head, {"head"}},
                            {K::LeftShoulder, {"lhumerus"}},
                            {K::RightShoulder, {"rhumerus"}},
                            {K::LeftElbow, {"lradius"}},
                            {K::RightElbow, {"rradius"}},
                            {K::LeftWrist, {"lwrist"}},
                            {K::RightWrist, {"rwrist"}}}));
    t.push_back(make_table(SkeletonNaming::CmuBvhMotionBuilder,
                           {{K::Pelvis, {"Hips"}},
                            {K::LeftHip, {"LeftUpLeg"}},
                            {K::RightHip, {"RightUpLeg"}},
                            {K::LeftKnee, {"LeftLeg"}},
                            {K::RightKnee, {"RightLeg"}},
                            {K::LeftAnkle, {"LeftFoot"}},
                            {K::RightAnkle, {"RightFoot"}},
                            {K::LeftToe, {"LeftToeBase"}},
                            {K::RightToe, {"RightToeBase"}},
                            {K::Chest, {"Spine1", "Spine"}},
                            {K::Neck, {"Neck"}},
                            {K::Head, {"Head"}},
                            {K::LeftShoulder, {"LeftArm"}},
                            {K::RightShoulder, {"RightArm"}},
                            {K::LeftElbow, {"LeftForeArm"}},
                            {K::RightElbow, {"RightForeArm"}},
                            {K::LeftWrist, {"LeftHand"}},
                            {K::RightWrist, {"RightHand"}}}));
    t.push_back(make_table(SkeletonNaming::CmuBvh3dsMax,
                           {{K::Pelvis, {"Hips"}},
                            {K::LeftHip, {"LeftHip"}},
                            {K::RightHip, {"RightHip"}},
                            {K::LeftKnee, {"LeftKnee"}},
                            {K::RightKnee, {"RightKnee"}},
                            {K::LeftAnkle, {"LeftAnkle"}},
                            {K::RightAnkle, {"RightAnkle"}},
                            {K::LeftToe, {"LeftToe"}},
                            {K::RightToe, {"RightToe"}},
                            {K::Chest, {"Chest3", "Chest2", "Chest"}},
                            {K::Neck, {"Neck"}},
                            {K::Head, {"Head"}},
                            {K::LeftShoulder, {"LeftShoulder"}},
                            {K::RightShoulder, {"RightShoulder"}},
                            {K::LeftElbow, {"LeftElbow"}},
                            {K::RightElbow, {"RightElbow"}},
                            {K::LeftWrist, {"LeftWrist"}},
                            {K::RightWrist, {"RightWrist"}}}));
    t.push_back(make_table(SkeletonNaming::ICloneCC,
                           {{K::Pelvis, {"CC_Base_Hip", "CC_Base_Pelvis"}},
                            {K::LeftHip, {"CC_Base_L_Thigh"}},
                            {K::RightHip, {"CC_Base_R_Thigh"}},
                            {K::LeftKnee, {"CC_Base_L_Calf"}},
                            {K::RightKnee, {"CC_Base_R_Calf"}},
                            {K::LeftAnkle, {"CC_Base_L_Foot"}},
                            {K::RightAnkle, {"CC_Base_R_Foot"}},
                            {K::LeftToe, {"CC_Base_L_ToeBase"}},
                            {K::RightToe, {"CC_Base_R_ToeBase"}},
                            {K::Chest, {"CC_Base_Spine02", "CC_Base_Spine01"}},
                            {K::Neck, {"CC_Base_NeckTwist01", "CC_Base_NeckTwist02"}},
                            {K::Head, {"CC_Base_Head"}},
                            {K::LeftShoulder, {"CC_Base_L_Upperarm"}},
                            {K::RightShoulder, {"CC_Base_R_Upperarm"}},
                            {K::LeftElbow, {"CC_Base_L_Forearm"}},
                            {K::RightElbow, {"CC_Base_R_Forearm"}},
                            {K::LeftWrist, {"CC_Base_L_Hand"}},
                            {K::RightWrist, {"CC_Base_R_Hand"}},
                            {K::LeftEye, {"CC_Base_L_Eye"}},
                            {K::RightEye, {"CC_Base_R_Eye"}}}));
    return t;
  }();
  return tables;
}

// The limb keypoints that identify a naming (the ones every table has and that differ most).
constexpr std::array<Keypoint, 12> kSignature = {K::LeftHip,      K::RightHip,      K::LeftKnee,  K::RightKnee,
                                                 K::LeftAnkle,    K::RightAnkle,    K::LeftShoulder, K::RightShoulder,
                                                 K::LeftElbow,    K::RightElbow,    K::LeftWrist, K::RightWrist};

// Case-insensitive exact lookup, so that lower-cased exports ("lefthip") still match.
int find_ci(const Skeleton& s, std::string_view name) {
  const int exact = s.find(name);
  if (exact >= 0) return exact;
  const std::string want = lower(name);
  for (int j = 0; j < s.num_joints(); ++j)
    if (!s.joint(j).is_end_site && lower(s.joint(j).name) == want) return j;
  return -1;
}

int depth_of(const Skeleton& s, int j) {
  int d = 0;
  for (int p = s.joint(j).parent; p >= 0; p = s.joint(p).parent) ++d;
  return d;
}

// ---- generic rules --------------------------------------------------------------------
enum class Side { None, Left, Right };
enum class Part { None, Toe, Ankle, Knee, Hip, Wrist, Elbow, Shoulder, Eye, Head, Neck, Chest, Spine, Pelvis };

// Splits "CC_Base_L_Thigh" -> cc base l thigh, "LeftUpLeg" -> left up leg, "Bip01 L Calf" -> bip 01 l calf.
std::vector<std::string> words(std::string_view name) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(lower(cur));
    cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const unsigned char prev = static_cast<unsigned char>(cur.back());
      const bool case_break = std::isupper(c) && std::islower(prev);
      const bool digit_break = (std::isdigit(c) != 0) != (std::isdigit(prev) != 0);
      if (case_break || digit_break) flush();
    }
    cur += static_cast<char>(c);
  }
  flush();
  return out;
}

bool contains(const std::string& s, std::string_view part) { return s.find(part) != std::string::npos; }

struct Classified {
  Side side = Side::None;
  Part part = Part::None;
  int rank = 0;  ///< lower = better match among joints of the same part
};

// Words that mark rig helpers rather than anatomical joints.
bool is_helper(const std::string& core) {
  for (std::string_view h : {"twist", "share", "roll", "nub", "ik", "pole", "target", "helper", "ctrl", "end", "jaw",
                             "teeth", "tongue", "facial", "brow", "lid", "lip"})
    if (contains(core, h)) return true;
  return false;
}

Classified classify(std::string_view name) {
  Classified out;
  std::vector<std::string> w = words(name);
  std::string core;
  for (std::string& t : w) {
    if (t == "left" || t == "l") {
      out.side = Side::Left;
      continue;
    }
    if (t == "right" || t == "r") {
      out.side = Side::Right;
      continue;
    }
    core += t;
  }
  // Glued prefixes: "lfemur", "rtibia", "leftupleg", "rightfoot".
  auto strip = [&](std::string_view prefix, Side side, std::size_t min_rest) {
    if (out.side == Side::None && core.size() > prefix.size() + min_rest - 1 && core.rfind(prefix, 0) == 0) {
      const std::string rest = core.substr(prefix.size());
      for (std::string_view part : {"femur", "tibia", "foot", "toe", "humerus", "radius", "wrist", "hand", "hip",
                                    "knee", "ankle", "shoulder", "elbow", "arm", "forearm", "leg", "upleg", "thigh",
                                    "calf", "shin", "upperarm", "uparm", "lowarm", "lowleg", "eye", "clavicle",
                                    "collar", "upperleg", "lowerleg", "lowerarm", "shin"}) {
        if (rest.rfind(part, 0) == 0) {
          out.side = side;
          core = rest;
          return;
        }
      }
    }
  };
  strip("left", Side::Left, 2);
  strip("right", Side::Right, 2);
  strip("l", Side::Left, 2);
  strip("r", Side::Right, 2);
  // Drop rig prefixes and numbering.
  for (std::string_view noise : {"mixamorig", "ccbase", "bip", "base"}) {
    if (core.rfind(noise, 0) == 0 && core.size() > noise.size()) core = core.substr(noise.size());
  }
  while (!core.empty() && std::isdigit(static_cast<unsigned char>(core.front()))) core.erase(core.begin());
  if (core.empty() || is_helper(core)) return out;

  const bool sided = out.side != Side::None;
  auto set = [&](Part p, int rank) {
    out.part = p;
    out.rank = rank;
  };
  const bool fingerish = contains(core, "big") || contains(core, "pinky") || contains(core, "ring") ||
                         contains(core, "mid") || contains(core, "index") || contains(core, "small") ||
                         contains(core, "thumb") || contains(core, "finger");
  if (sided) {
    if (contains(core, "toe") && !fingerish) set(Part::Toe, contains(core, "base") || core == "toes" ? 0 : 1);
    else if (core == "ball") set(Part::Toe, 0);  // Unreal "ball_l": the ball of the foot
    else if (contains(core, "ankle")) set(Part::Ankle, 0);
    else if (contains(core, "foot") && !fingerish) set(Part::Ankle, core == "foot" ? 0 : 1);
    else if (contains(core, "knee")) set(Part::Knee, 0);
    else if (contains(core, "calf") || contains(core, "shin") || contains(core, "tibia")) set(Part::Knee, 0);
    else if (contains(core, "lowleg") || contains(core, "lowerleg")) set(Part::Knee, 0);
    else if (contains(core, "thigh") || contains(core, "upleg") || contains(core, "upperleg") || contains(core, "femur"))
      set(Part::Hip, 0);
    else if (core == "leg") set(Part::Knee, 1);
    else if (core == "hip") set(Part::Hip, 1);
    else if (contains(core, "wrist")) set(Part::Wrist, 0);
    else if (core == "hand") set(Part::Wrist, 1);
    else if (contains(core, "elbow") || contains(core, "forearm") || contains(core, "lowarm") ||
             contains(core, "lowerarm") || contains(core, "radius"))
      set(Part::Elbow, 0);
    else if (contains(core, "upperarm") || contains(core, "uparm") || contains(core, "humerus")) set(Part::Shoulder, 0);
    else if (core == "arm") set(Part::Shoulder, 1);
    else if (core == "shoulder") set(Part::Shoulder, 2);
    else if (contains(core, "eye") && !contains(core, "brow") && !contains(core, "lash")) set(Part::Eye, 0);
    return out;
  }
  if (core == "head") set(Part::Head, 0);
  else if (contains(core, "head") && !contains(core, "top")) set(Part::Head, 1);
  else if (contains(core, "neck")) set(Part::Neck, 0);
  else if (contains(core, "thorax") || contains(core, "chest")) set(Part::Chest, 0);
  else if (contains(core, "spine") || contains(core, "back") || contains(core, "torso") || contains(core, "waist"))
    set(Part::Spine, 0);
  else if (core == "hips" || core == "pelvis" || core == "hip") set(Part::Pelvis, 0);
  return out;
}

// Best candidate of `part` / `side` that descends from `ancestor` (if >= 0).
int pick(const Skeleton& s, const std::vector<Classified>& cls, Part part, Side side, int ancestor) {
  int best = -1, best_rank = 1 << 30, best_depth = 1 << 30;
  for (int j = 0; j < s.num_joints(); ++j) {
    const Classified& c = cls[static_cast<size_t>(j)];
    if (c.part != part || c.side != side || s.joint(j).is_end_site) continue;
    if (ancestor >= 0 && (j == ancestor || !s.is_ancestor(ancestor, j))) continue;
    const int d = depth_of(s, j);
    if (c.rank < best_rank || (c.rank == best_rank && d < best_depth)) {
      best = j;
      best_rank = c.rank;
      best_depth = d;
    }
  }
  return best;
}

// Arc length (sum of rest offsets) from `from` down to its descendant `to`.
double chain_length(const Skeleton& s, int from, int to) {
  double len = 0;
  for (int j = to; j >= 0 && j != from; j = s.joint(j).parent) len += s.joint(j).offset.norm();
  return len;
}

// Chest: the joint on the pelvis->neck chain nearest 60 % of its length, preferring chest /
// thorax names, then spine names, then any joint of the chain. Pose-independent (rest offsets
// only), so it works for skeletons whose rest pose is not standing.
int pick_chest(const Skeleton& s, const std::vector<Classified>& cls, int pelvis, int neck) {
  if (pelvis < 0 || neck < 0 || !s.is_ancestor(pelvis, neck)) return -1;
  const double total = chain_length(s, pelvis, neck);
  for (Part want : {Part::Chest, Part::Spine, Part::None}) {
    int best = -1;
    double best_err = 1e300;
    for (int j = s.joint(neck).parent; j >= 0 && j != pelvis; j = s.joint(j).parent) {
      if (want != Part::None && cls[static_cast<size_t>(j)].part != want) continue;
      const double err = std::abs(chain_length(s, pelvis, j) - 0.6 * total);
      if (err < best_err) {
        best_err = err;
        best = j;
      }
    }
    if (best >= 0) return best;
  }
  return -1;
}

SkeletonKeypoints resolve_generic(const Skeleton& s) {
  SkeletonKeypoints out;
  out.naming = SkeletonNaming::Generic;
  out.joint.fill(-1);
  std::vector<Classified> cls;
  cls.reserve(static_cast<size_t>(s.num_joints()));
  for (const Joint& j : s.joints()) cls.push_back(classify(j.name));

  for (Side side : {Side::Left, Side::Right}) {
    const bool left = side == Side::Left;
    const int hip = pick(s, cls, Part::Hip, side, -1);
    const int knee = pick(s, cls, Part::Knee, side, hip);
    const int ankle = pick(s, cls, Part::Ankle, side, knee);
    int toe = pick(s, cls, Part::Toe, side, ankle);
    // SMPL names its toes "L_Foot", below "L_Ankle": a second foot joint under the ankle is the toe.
    if (toe < 0 && ankle >= 0) toe = pick(s, cls, Part::Ankle, side, ankle);
    const int shoulder = pick(s, cls, Part::Shoulder, side, -1);
    const int elbow = pick(s, cls, Part::Elbow, side, shoulder);
    const int wrist = pick(s, cls, Part::Wrist, side, elbow);
    const int eye = pick(s, cls, Part::Eye, side, -1);
    out.joint[idx(left ? K::LeftHip : K::RightHip)] = hip;
    out.joint[idx(left ? K::LeftKnee : K::RightKnee)] = knee;
    out.joint[idx(left ? K::LeftAnkle : K::RightAnkle)] = ankle;
    out.joint[idx(left ? K::LeftToe : K::RightToe)] = toe;
    out.joint[idx(left ? K::LeftShoulder : K::RightShoulder)] = shoulder;
    out.joint[idx(left ? K::LeftElbow : K::RightElbow)] = elbow;
    out.joint[idx(left ? K::LeftWrist : K::RightWrist)] = wrist;
    out.joint[idx(left ? K::LeftEye : K::RightEye)] = eye;
  }
  int pelvis = -1;
  const int lh = out[K::LeftHip], rh = out[K::RightHip];
  if (lh >= 0 && rh >= 0) pelvis = s.lowest_common_ancestor(lh, rh);
  if (pelvis < 0) pelvis = pick(s, cls, Part::Pelvis, Side::None, -1);
  if (pelvis < 0 && s.num_joints() > 0) pelvis = 0;
  out.joint[idx(K::Pelvis)] = pelvis;
  const int neck = pick(s, cls, Part::Neck, Side::None, -1);
  out.joint[idx(K::Neck)] = neck;
  out.joint[idx(K::Head)] = pick(s, cls, Part::Head, Side::None, neck);
  if (out[K::Head] < 0) out.joint[idx(K::Head)] = pick(s, cls, Part::Head, Side::None, -1);
  out.joint[idx(K::Chest)] = pick_chest(s, cls, pelvis, neck);
  return out;
}

// Head end site preference (see header): the first end-site child of the head joint.
void prefer_head_end_site(const Skeleton& s, SkeletonKeypoints* k) {
  const int head = (*k)[K::Head];
  if (head < 0) return;
  for (int c : s.children(head)) {
    if (s.joint(c).is_end_site) {
      k->joint[idx(K::Head)] = c;
      return;
    }
  }
}

const NamingTable* table_of(SkeletonNaming naming) {
  for (const NamingTable& t : naming_tables())
    if (t.naming == naming) return &t;
  return nullptr;
}

}  // namespace

std::string_view keypoint_name(Keypoint keypoint) noexcept { return kKeypointNames[idx(keypoint)]; }

std::optional<Keypoint> parse_keypoint(std::string_view name) noexcept {
  const std::string want = squashed(name);
  for (size_t i = 0; i < kKeypointNames.size(); ++i)
    if (squashed(kKeypointNames[i]) == want) return static_cast<Keypoint>(i);
  return std::nullopt;
}

const std::array<Keypoint, kNumKeypoints>& all_keypoints() noexcept {
  static const std::array<Keypoint, kNumKeypoints> all = [] {
    std::array<Keypoint, kNumKeypoints> a{};
    for (int i = 0; i < kNumKeypoints; ++i) a[static_cast<size_t>(i)] = static_cast<Keypoint>(i);
    return a;
  }();
  return all;
}

Keypoint mirrored(Keypoint k) noexcept {
  const std::string_view n = keypoint_name(k);
  std::string m;
  if (n.rfind("left_", 0) == 0) m = "right_" + std::string(n.substr(5));
  else if (n.rfind("right_", 0) == 0) m = "left_" + std::string(n.substr(6));
  else return k;
  return *parse_keypoint(m);
}

int JointSet::find(std::string_view name) const noexcept {
  const std::string want = lower(name);
  for (size_t i = 0; i < keypoint_names.size(); ++i)
    if (lower(keypoint_names[i]) == want) return static_cast<int>(i);
  return -1;
}

const JointSet& common_keypoints() {
  static const JointSet set = [] {
    JointSet s;
    s.name = "common";
    for (Keypoint k : all_keypoints()) {
      s.keypoint_names.emplace_back(keypoint_name(k));
      s.keypoints.emplace_back(k);
    }
    return s;
  }();
  return set;
}

const JointSet& coco17() {
  static const JointSet set = make_set(
      "coco17", {{"nose", kAbsent},           {"left_eye", K::LeftEye},         {"right_eye", K::RightEye},
                 {"left_ear", kAbsent},       {"right_ear", kAbsent},           {"left_shoulder", K::LeftShoulder},
                 {"right_shoulder", K::RightShoulder}, {"left_elbow", K::LeftElbow}, {"right_elbow", K::RightElbow},
                 {"left_wrist", K::LeftWrist}, {"right_wrist", K::RightWrist},  {"left_hip", K::LeftHip},
                 {"right_hip", K::RightHip},  {"left_knee", K::LeftKnee},       {"right_knee", K::RightKnee},
                 {"left_ankle", K::LeftAnkle}, {"right_ankle", K::RightAnkle}});
  return set;
}

const JointSet& body25() {
  static const JointSet set = make_set(
      "body25", {{"Nose", kAbsent},          {"Neck", K::Neck},            {"RShoulder", K::RightShoulder},
                 {"RElbow", K::RightElbow},  {"RWrist", K::RightWrist},    {"LShoulder", K::LeftShoulder},
                 {"LElbow", K::LeftElbow},   {"LWrist", K::LeftWrist},     {"MidHip", K::Pelvis},
                 {"RHip", K::RightHip},      {"RKnee", K::RightKnee},      {"RAnkle", K::RightAnkle},
                 {"LHip", K::LeftHip},       {"LKnee", K::LeftKnee},       {"LAnkle", K::LeftAnkle},
                 {"REye", K::RightEye},      {"LEye", K::LeftEye},         {"REar", kAbsent},
                 {"LEar", kAbsent},          {"LBigToe", K::LeftToe},      {"LSmallToe", kAbsent},
                 {"LHeel", kAbsent},         {"RBigToe", K::RightToe},     {"RSmallToe", kAbsent},
                 {"RHeel", kAbsent}});
  return set;
}

const JointSet& mediapipe33() {
  static const JointSet set = make_set(
      "mediapipe33",
      {{"nose", kAbsent},           {"left_eye_inner", kAbsent},       {"left_eye", K::LeftEye},
       {"left_eye_outer", kAbsent}, {"right_eye_inner", kAbsent},      {"right_eye", K::RightEye},
       {"right_eye_outer", kAbsent}, {"left_ear", kAbsent},            {"right_ear", kAbsent},
       {"mouth_left", kAbsent},     {"mouth_right", kAbsent},          {"left_shoulder", K::LeftShoulder},
       {"right_shoulder", K::RightShoulder}, {"left_elbow", K::LeftElbow}, {"right_elbow", K::RightElbow},
       {"left_wrist", K::LeftWrist}, {"right_wrist", K::RightWrist},   {"left_pinky", kAbsent},
       {"right_pinky", kAbsent},    {"left_index", kAbsent},           {"right_index", kAbsent},
       {"left_thumb", kAbsent},     {"right_thumb", kAbsent},          {"left_hip", K::LeftHip},
       {"right_hip", K::RightHip},  {"left_knee", K::LeftKnee},        {"right_knee", K::RightKnee},
       {"left_ankle", K::LeftAnkle}, {"right_ankle", K::RightAnkle},   {"left_heel", kAbsent},
       {"right_heel", kAbsent},     {"left_foot_index", K::LeftToe},   {"right_foot_index", K::RightToe}});
  return set;
}

const JointSet& thesis9() {
  static const JointSet set = make_set(
      "thesis9", {{"left_ankle", K::LeftAnkle},    {"right_ankle", K::RightAnkle}, {"left_knee", K::LeftKnee},
                  {"right_knee", K::RightKnee},    {"chest", K::Chest},            {"head", K::Head},
                  {"left_shoulder", K::LeftShoulder}, {"left_elbow", K::LeftElbow}, {"left_hand", K::LeftWrist}});
  return set;
}

const JointSet& joint_set_by_name(std::string_view name) {
  const std::string n = squashed(name);
  for (const JointSet* set : {&common_keypoints(), &coco17(), &body25(), &mediapipe33(), &thesis9()})
    if (squashed(set->name) == n) return *set;
  throw InvalidArgument("unknown joint set '" + std::string(name) +
                        "': expected one of common, coco17, body25, mediapipe33, thesis9");
}

std::string_view naming_name(SkeletonNaming naming) noexcept {
  switch (naming) {
    case SkeletonNaming::CmuAsf: return "cmu-asf";
    case SkeletonNaming::CmuBvhMotionBuilder: return "cmu-bvh-motionbuilder";
    case SkeletonNaming::CmuBvh3dsMax: return "cmu-bvh-3dsmax";
    case SkeletonNaming::ICloneCC: return "iclone-cc";
    case SkeletonNaming::Generic: return "generic";
  }
  return "?";
}

SkeletonNaming detect_naming(const Skeleton& skeleton) {
  SkeletonNaming best = SkeletonNaming::Generic;
  int best_hits = 0;
  for (const NamingTable& t : naming_tables()) {
    int hits = 0;
    for (Keypoint k : kSignature) {
      for (std::string_view n : t.names[idx(k)]) {
        if (find_ci(skeleton, n) >= 0) {
          ++hits;
          break;
        }
      }
    }
    if (hits > best_hits) {
      best_hits = hits;
      best = t.naming;
    }
  }
  // Most of the limbs must be named as the table says; a few renamed joints are tolerated
  // (e.g. a skeleton without arms still has its 6 leg joints).
  return best_hits >= 6 ? best : SkeletonNaming::Generic;
}

SkeletonKeypoints resolve_keypoints(const Skeleton& skeleton) { return resolve_keypoints(skeleton, detect_naming(skeleton)); }

SkeletonKeypoints resolve_keypoints(const Skeleton& skeleton, SkeletonNaming naming) {
  SkeletonKeypoints generic = resolve_generic(skeleton);
  SkeletonKeypoints out = generic;
  out.naming = naming;
  if (const NamingTable* t = table_of(naming)) {
    for (Keypoint k : all_keypoints()) {
      for (std::string_view n : t->names[idx(k)]) {
        const int j = find_ci(skeleton, n);
        if (j >= 0) {
          out.joint[idx(k)] = j;
          break;
        }
      }
    }
  }
  prefer_head_end_site(skeleton, &out);
  return out;
}

std::vector<int> map_keypoints_to_joints(const SkeletonKeypoints& keypoints, const JointSet& set) {
  std::vector<int> out;
  out.reserve(set.keypoints.size());
  for (const std::optional<Keypoint>& k : set.keypoints) out.push_back(k ? keypoints[*k] : -1);
  return out;
}

std::vector<int> map_keypoints_to_joints(const Skeleton& skeleton, const JointSet& set) {
  return map_keypoints_to_joints(resolve_keypoints(skeleton), set);
}

std::optional<Keypoint> keypoint_of_joint(const Skeleton& skeleton, int joint) {
  if (joint < 0 || joint >= skeleton.num_joints()) return std::nullopt;
  const SkeletonKeypoints k = resolve_keypoints(skeleton);
  for (Keypoint kp : all_keypoints())
    if (k[kp] == joint) return kp;
  // The head joint itself also stands for the head when its end site was preferred.
  const int head = k[K::Head];
  if (head >= 0 && skeleton.joint(head).is_end_site && skeleton.joint(head).parent == joint) return K::Head;
  return std::nullopt;
}

std::optional<Keypoint> keypoint_of_joint(const Skeleton& skeleton, std::string_view joint_name) {
  return keypoint_of_joint(skeleton, skeleton.find(joint_name));
}

int require_keypoint(const SkeletonKeypoints& keypoints, Keypoint keypoint, const Skeleton& skeleton) {
  const int j = keypoints[keypoint];
  if (j < 0) {
    throw InvalidArgument("skeleton '" + skeleton.name + "': expected a joint for keypoint '" +
                          std::string(keypoint_name(keypoint)) + "' (naming " +
                          std::string(naming_name(keypoints.naming)) + "), found none among " +
                          std::to_string(skeleton.num_joints()) + " joints");
  }
  return j;
}

}  // namespace priortrack
