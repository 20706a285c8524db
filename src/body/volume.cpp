#include "priortrack/body/volume.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "priortrack/body/joint_sets.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"

namespace priortrack {

namespace {

constexpr std::array<std::string_view, kNumBodyParts> kPartNames = {
    "head",           "torso",          "pelvis",    "left_upper_arm", "right_upper_arm",
    "left_lower_arm", "right_lower_arm", "left_hand", "right_hand",     "left_thigh",
    "right_thigh",    "left_shin",      "right_shin", "left_foot",      "right_foot"};

bool rotation_ok(const Eigen::Matrix3d& r) {
  return r.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         std::abs(r.determinant() - 1.0) < 1e-6;
}

double segment_factor(const BodyProportions& p, int segment) {
  return segment < 0 ? 1.0 : p.factor[static_cast<size_t>(segment)];
}

}  // namespace

std::string_view body_part_name(BodyPart part) noexcept {
  const auto i = static_cast<size_t>(part);
  return i < kPartNames.size() ? kPartNames[i] : std::string_view("?");
}

std::optional<BodyPart> parse_body_part(std::string_view name) noexcept {
  std::string lower(name);
  for (char& c : lower) c = c == '-' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (size_t i = 0; i < kPartNames.size(); ++i)
    if (lower == kPartNames[i]) return static_cast<BodyPart>(i);
  return std::nullopt;
}

// ---- BodyVolume --------------------------------------------------------------------------------

bool BodyVolume::IsValid(const Skeleton& skeleton, std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(level > 0) || !std::isfinite(level)) return fail("level C must be finite and > 0");
  for (size_t i = 0; i < metaballs.size(); ++i) {
    const Metaball& m = metaballs[i];
    const std::string which = "metaball " + std::to_string(i) + " (" + std::string(body_part_name(m.part)) + ")";
    if (m.joint < 0 || m.joint >= skeleton.num_joints())
      return fail(which + ": joint index " + std::to_string(m.joint) + " outside skeleton '" + skeleton.name + "'");
    if (static_cast<int>(m.part) >= kNumBodyParts) return fail(which + ": unknown part");
    if (!m.center.allFinite()) return fail(which + ": centre not finite");
    if (!m.radii.allFinite() || m.radii.minCoeff() <= 0) return fail(which + ": radii must be finite and > 0 mm");
    if (!rotation_ok(m.rotation)) return fail(which + ": rotation not orthonormal and right-handed");
    if (m.segment < -1 || m.segment >= kNumBodySegments) return fail(which + ": segment out of range");
    if (!(m.sharpness > 0) || !std::isfinite(m.sharpness)) return fail(which + ": sharpness must be finite and > 0");
  }
  return true;
}

std::array<std::vector<int>, kNumBodyParts> BodyVolume::part_metaballs() const {
  std::array<std::vector<int>, kNumBodyParts> out;
  for (size_t i = 0; i < metaballs.size(); ++i) out[static_cast<size_t>(metaballs[i].part)].push_back(static_cast<int>(i));
  return out;
}

bool BodyVolumeOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (metaballs_per_long_bone < 1) return fail("metaballs per long bone must be >= 1");
  if (!(thickness > 0) || !std::isfinite(thickness)) return fail("thickness must be finite and > 0");
  if (!(sharpness > 0) || !std::isfinite(sharpness)) return fail("sharpness must be finite and > 0");
  return true;
}

// ---- default body --------------------------------------------------------------------------------

namespace {

// Builds metaballs from the world geometry of the reference pose and converts them into the joints' frames.
class VolumeBuilder {
 public:
  VolumeBuilder(const Skeleton& s, const BodyVolumeOptions& o, const Eigen::VectorXd& pose)
      : s_(s), o_(o), kp_(resolve_keypoints(s)) {
    Kinematics fk(s);
    fk.forward(pose, &rest_);
  }

  const SkeletonKeypoints& kp() const { return kp_; }
  Eigen::Vector3d at(int joint) const { return rest_[static_cast<size_t>(joint)].translation(); }
  Eigen::Vector3d at(Keypoint k) const { return at(kp_[k]); }
  bool has(Keypoint k) const { return kp_.has(k); }

  // A metaball from world geometry: axis x = `axis` (normalised), y = `hint` orthogonalised.
  void add(BodyPart part, int joint, int segment, const Eigen::Vector3d& center, Eigen::Vector3d axis,
           const Eigen::Vector3d& hint, const Eigen::Vector3d& radii) {
    if (axis.norm() < 1e-9) axis = Eigen::Vector3d::UnitX();
    axis.normalize();
    Eigen::Vector3d y = hint - hint.dot(axis) * axis;
    if (y.norm() < 1e-6 * std::max(1.0, hint.norm())) y = axis.unitOrthogonal();
    y.normalize();
    Eigen::Matrix3d world_R;
    world_R.col(0) = axis;
    world_R.col(1) = y;
    world_R.col(2) = axis.cross(y);
    const Eigen::Isometry3d& T = rest_[static_cast<size_t>(joint)];
    Metaball m;
    m.joint = joint;
    m.part = part;
    m.center = T.inverse() * center;
    m.rotation = T.linear().transpose() * world_R;
    // Re-orthonormalise (rest frames are products of many rotations).
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
    m.rotation = svd.matrixU() * svd.matrixV().transpose();
    m.radii = radii;
    m.segment = segment;
    m.sharpness = o_.sharpness;
    volume.metaballs.push_back(m);
  }

  // The polyline of the path from keypoint a to keypoint b (proportions.h segments): the
  // lowest common ancestor's position, then each joint below it down to b. points[k] for
  // k >= 1 ends a link carried by the frame of joint carriers[k - 1] (the parent of the joint
  // at points[k]). Empty when either keypoint is missing or they are unrelated.
  struct Polyline {
    std::vector<Eigen::Vector3d> points;
    std::vector<int> carriers;
    double length = 0.0;
    bool empty() const { return points.size() < 2 || length <= 1e-9; }
    // Point at arc length fraction t in [0, 1], with its carrier and link direction.
    void sample(double t, Eigen::Vector3d* p, int* carrier, Eigen::Vector3d* dir) const {
      double target = std::clamp(t, 0.0, 1.0) * length, acc = 0.0;
      size_t last = 0;
      for (size_t k = 1; k < points.size(); ++k) {
        const double len = (points[k] - points[k - 1]).norm();
        if (len <= 1e-9) continue;
        last = k;
        if (acc + len >= target || k + 1 == points.size()) {
          const double f = std::clamp((target - acc) / len, 0.0, 1.0);
          *p = points[k - 1] + f * (points[k] - points[k - 1]);
          *carrier = carriers[k - 1];
          *dir = (points[k] - points[k - 1]) / len;
          return;
        }
        acc += len;
      }
      *p = points[last];
      *carrier = carriers[last - 1];
      *dir = (points[last] - points[last - 1]).normalized();
    }
  };

  Polyline path(Keypoint a, Keypoint b) const {
    Polyline line;
    const int ja = a == Keypoint::Pelvis && !kp_.has(a) ? 0 : kp_[a];
    const int jb = kp_[b];
    if (ja < 0 || jb < 0 || ja == jb) return line;
    int lca = ja;
    while (lca >= 0 && !s_.is_ancestor(lca, jb)) lca = s_.joint(lca).parent;
    if (lca < 0) return line;
    std::vector<int> chain;
    for (int j = jb; j != lca; j = s_.joint(j).parent) chain.push_back(j);
    std::reverse(chain.begin(), chain.end());
    line.points.push_back(at(lca));
    for (int j : chain) {
      line.points.push_back(at(j));
      line.carriers.push_back(s_.joint(j).parent);
      line.length += (line.points.back() - line.points[line.points.size() - 2]).norm();
    }
    return line;
  }

  // n overlapping metaballs along a polyline, cross radii tapering from r_top to r_bottom.
  void along(BodyPart part, int segment, const Polyline& line, int n, double r_top, double r_bottom,
             const Eigen::Vector3d& hint, double depth_ratio = 1.0, double overlap = 2.0) {
    if (line.empty()) return;
    for (int k = 0; k < n; ++k) {
      const double t = (k + 0.5) / n;
      Eigen::Vector3d p, dir;
      int carrier = 0;
      line.sample(t, &p, &carrier, &dir);
      const double r = (r_top + (r_bottom - r_top) * t) * o_.thickness;
      const double along_r = std::max(overlap * line.length / (2.0 * n), r * 0.8);
      add(part, carrier, segment, p, dir, hint, Eigen::Vector3d(along_r, r, r * depth_ratio));
    }
  }

  BodyVolume volume;

 private:
  const Skeleton& s_;
  const BodyVolumeOptions& o_;
  SkeletonKeypoints kp_;
  std::vector<Eigen::Isometry3d> rest_;
};

double distance(const VolumeBuilder& b, Keypoint x, Keypoint y) {
  return b.has(x) && b.has(y) ? (b.at(x) - b.at(y)).norm() : 0.0;
}

}  // namespace

BodyVolume default_body_volume(const Skeleton& skeleton, const BodyVolumeOptions& options,
                               const Eigen::VectorXd* reference_pose) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("body volume: " + why);
  if (skeleton.num_joints() == 0) throw InvalidArgument("body volume: skeleton '" + skeleton.name + "' has no joints");
  if (reference_pose && (reference_pose->size() != skeleton.num_dofs() || !reference_pose->allFinite()))
    throw InvalidArgument("body volume: reference pose of " + std::to_string(reference_pose->size()) + " values for skeleton '" +
                          skeleton.name + "' of " + std::to_string(skeleton.num_dofs()) + " DOFs (finite values expected)");
  VolumeBuilder b(skeleton, options, reference_pose ? *reference_pose : Eigen::VectorXd(Eigen::VectorXd::Zero(skeleton.num_dofs())));
  using K = Keypoint;
  const bool hips = b.has(K::LeftHip) && b.has(K::RightHip);
  const bool shoulders = b.has(K::LeftShoulder) && b.has(K::RightShoulder);
  if (!hips && !shoulders)
    throw InvalidArgument("body volume: skeleton '" + skeleton.name +
                          "' has neither both hips nor both shoulders among its keypoints (naming " +
                          std::string(naming_name(b.kp().naming)) + "), nothing to size a body from");
  const int n = options.metaballs_per_long_bone;
  const Eigen::Vector3d lateral =
      hips ? Eigen::Vector3d(b.at(K::LeftHip) - b.at(K::RightHip)) : Eigen::Vector3d(b.at(K::LeftShoulder) - b.at(K::RightShoulder));
  const Eigen::Vector3d side = lateral.normalized();

  const double thigh_l = std::max(b.path(K::LeftHip, K::LeftKnee).length, b.path(K::RightHip, K::RightKnee).length);
  const double upper_arm_l = std::max(b.path(K::LeftShoulder, K::LeftElbow).length, b.path(K::RightShoulder, K::RightElbow).length);
  const VolumeBuilder::Polyline torso = b.path(K::Pelvis, K::Neck);
  // Reference widths, each with a fallback from the other measures (CMU ASF: shoulders ~370 mm,
  // hip joints ~205 mm, thigh ~400 mm, torso ~375 mm).
  double shoulder_w = distance(b, K::LeftShoulder, K::RightShoulder);
  double hip_w = distance(b, K::LeftHip, K::RightHip);
  if (shoulder_w <= 0) shoulder_w = hip_w > 0 ? 1.8 * hip_w : 0.9 * thigh_l;
  if (hip_w <= 0) hip_w = 0.55 * shoulder_w;
  const double torso_l = torso.empty() ? shoulder_w : torso.length;
  const double arm_ref = upper_arm_l > 0 ? upper_arm_l : 0.75 * shoulder_w;
  const double t = options.thickness;

  // Up: pelvis to neck (rest pose), else perpendicular to the side.
  Eigen::Vector3d up = side.unitOrthogonal();
  if (!torso.empty()) up = (torso.points.back() - torso.points.front()).normalized();

  // Pelvis: across the hips, between the root and the hip joints.
  if (hips) {
    const int root = b.has(K::Pelvis) ? b.kp()[K::Pelvis] : 0;
    const Eigen::Vector3d mid = 0.5 * (b.at(K::LeftHip) + b.at(K::RightHip));
    const Eigen::Vector3d center = 0.5 * (b.at(root) + mid);
    b.add(BodyPart::Pelvis, root, static_cast<int>(BodySegment::Pelvis), center, side, up,
          Eigen::Vector3d(0.85 * hip_w, 0.5 * hip_w * t, 0.58 * hip_w * t));
  }
  // Torso: abdomen, belly, chest along pelvis -> neck; and the clavicles.
  if (!torso.empty()) {
    const double fractions[3] = {0.2, 0.5, 0.8};
    const double lateral_r[3] = {0.36, 0.37, 0.42}, depth_r[3] = {0.27, 0.27, 0.3};
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d p, dir;
      int carrier = 0;
      torso.sample(fractions[k], &p, &carrier, &dir);
      b.add(BodyPart::Torso, carrier, static_cast<int>(BodySegment::Torso), p, dir, side,
            Eigen::Vector3d(0.3 * torso_l, lateral_r[k] * shoulder_w * t, depth_r[k] * shoulder_w * t));
    }
  }
  for (K shoulder : {K::LeftShoulder, K::RightShoulder}) {
    const VolumeBuilder::Polyline clavicle = b.path(K::Neck, shoulder);
    if (clavicle.empty()) continue;
    Eigen::Vector3d p, dir;
    int carrier = 0;
    clavicle.sample(0.55, &p, &carrier, &dir);
    b.add(BodyPart::Torso, carrier, static_cast<int>(BodySegment::Shoulder), p, dir, up,
          Eigen::Vector3d(0.5 * clavicle.length, 0.14 * shoulder_w * t, 0.14 * shoulder_w * t));
  }
  // Head and neck. When the head keypoint is a leaf (the CMU end site at the top of the head)
  // the head spans up to it; otherwise (iClone: the skull base) the head's height is guessed
  // from the thigh's length (CMU ASF: neck base to top of head ~0.6 of the thigh).
  if (b.has(K::Neck) && b.has(K::Head)) {
    const VolumeBuilder::Polyline neck_head = b.path(K::Neck, K::Head);
    if (!neck_head.empty()) {
      const int head_joint = b.kp()[K::Head];
      const bool leaf = skeleton.children(head_joint).empty();
      const Eigen::Vector3d base = b.at(K::Neck);
      const Eigen::Vector3d dir = (b.at(K::Head) - base).normalized();
      const double h = leaf ? neck_head.length : std::max(neck_head.length, thigh_l > 0 ? 0.56 * thigh_l : 0.68 * torso_l);
      const Eigen::Vector3d top = base + h * dir;
      const int carrier = leaf ? skeleton.joint(head_joint).parent : head_joint;
      const double rv = 0.45 * h;
      b.add(BodyPart::Head, carrier, static_cast<int>(BodySegment::Head), top - rv * dir, dir, side,
            Eigen::Vector3d(rv, 0.33 * h * t, 0.38 * h * t));
      Eigen::Vector3d p, d;
      int neck_carrier = 0;
      neck_head.sample(leaf ? 0.3 : 0.5, &p, &neck_carrier, &d);
      b.add(BodyPart::Head, neck_carrier, static_cast<int>(BodySegment::Head), base + 0.3 * h * dir, dir, side,
            Eigen::Vector3d(0.25 * h, 0.2 * h * t, 0.2 * h * t));
    }
  }
  // Limbs.
  struct Limb {
    BodyPart part;
    BodySegment segment;
    K from, to;
    double r_top, r_bottom;  // times the reference length
    bool leg;
  };
  const Limb limbs[] = {
      {BodyPart::LeftThigh, BodySegment::Thigh, K::LeftHip, K::LeftKnee, 0.2, 0.13, true},
      {BodyPart::RightThigh, BodySegment::Thigh, K::RightHip, K::RightKnee, 0.2, 0.13, true},
      {BodyPart::LeftShin, BodySegment::Shin, K::LeftKnee, K::LeftAnkle, 0.13, 0.085, true},
      {BodyPart::RightShin, BodySegment::Shin, K::RightKnee, K::RightAnkle, 0.13, 0.085, true},
      {BodyPart::LeftUpperArm, BodySegment::UpperArm, K::LeftShoulder, K::LeftElbow, 0.17, 0.14, false},
      {BodyPart::RightUpperArm, BodySegment::UpperArm, K::RightShoulder, K::RightElbow, 0.17, 0.14, false},
      {BodyPart::LeftLowerArm, BodySegment::Forearm, K::LeftElbow, K::LeftWrist, 0.14, 0.1, false},
      {BodyPart::RightLowerArm, BodySegment::Forearm, K::RightElbow, K::RightWrist, 0.14, 0.1, false},
  };
  for (const Limb& l : limbs) {
    const VolumeBuilder::Polyline line = b.path(l.from, l.to);
    // Legs are sized by the thigh (so a short shin is not a thin one), arms by the upper arm.
    const double ref = l.leg ? (thigh_l > 0 ? thigh_l : line.length) : arm_ref;
    b.along(l.part, static_cast<int>(l.segment), line, n, l.r_top * ref, l.r_bottom * ref, side);
  }
  // Hands: along the wrist's first child with a bone, else along the forearm.
  for (auto [part, wrist, elbow] : {std::tuple{BodyPart::LeftHand, K::LeftWrist, K::LeftElbow},
                                    std::tuple{BodyPart::RightHand, K::RightWrist, K::RightElbow}}) {
    if (!b.has(wrist)) continue;
    const int wj = b.kp()[wrist];
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    for (int c : skeleton.children(wj))
      if ((b.at(c) - b.at(wj)).norm() > 1.0) {
        dir = (b.at(c) - b.at(wj)).normalized();
        break;
      }
    if (dir.norm() == 0 && b.has(elbow)) dir = (b.at(wj) - b.at(elbow)).normalized();
    if (dir.norm() == 0) continue;
    const double len = 0.6 * arm_ref;
    b.add(part, wj, -1, b.at(wj) + 0.5 * len * dir, dir, side, Eigen::Vector3d(0.5 * len, 0.2 * len * t, 0.12 * len * t));
  }
  // Feet: from the ankle to the toe base, reaching past the toes and behind the heel.
  for (auto [part, ankle, toe] : {std::tuple{BodyPart::LeftFoot, K::LeftAnkle, K::LeftToe},
                                  std::tuple{BodyPart::RightFoot, K::RightAnkle, K::RightToe}}) {
    const VolumeBuilder::Polyline line = b.path(ankle, toe);
    if (line.empty()) continue;
    const double len = std::max(line.length, 0.25 * (thigh_l > 0 ? thigh_l : line.length));
    const Eigen::Vector3d dir = (line.points.back() - line.points.front()).normalized();
    b.add(part, b.kp()[ankle], static_cast<int>(BodySegment::Foot), line.points.front() + 0.6 * line.length * dir, dir,
          side, Eigen::Vector3d(0.9 * len, 0.4 * len * t, 0.33 * len * t));
  }
  return std::move(b.volume);
}

BodyVolume scale_body_volume(const BodyVolume& volume, const BodyProportions& p) {
  if (!(p.scale > 0)) throw InvalidArgument("body volume: proportions must be > 0");
  for (double f : p.factor)
    if (!(f > 0)) throw InvalidArgument("body volume: proportions must be > 0");
  BodyVolume out = volume;
  for (Metaball& m : out.metaballs) {
    const double along = p.scale * segment_factor(p, m.segment);
    m.center *= along;
    m.radii[0] *= along;
    m.radii[1] *= p.scale;
    m.radii[2] *= p.scale;
  }
  return out;
}

// ---- JSON ------------------------------------------------------------------------------------------

std::string format_body_volume_json(const BodyVolume& volume, const Skeleton& skeleton) {
  std::string why;
  if (!volume.IsValid(skeleton, &why)) throw InvalidArgument("body volume: " + why);
  nlohmann::ordered_json j;
  j["format"] = "priortrack-body-volume";
  j["version"] = 1;
  j["skeleton"] = skeleton.name;
  j["level"] = volume.level;
  nlohmann::ordered_json parts = nlohmann::ordered_json::object();
  const auto groups = volume.part_metaballs();
  for (int b = 0; b < kNumBodyParts; ++b) {
    if (groups[static_cast<size_t>(b)].empty()) continue;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (int i : groups[static_cast<size_t>(b)]) {
      const Metaball& m = volume.metaballs[static_cast<size_t>(i)];
      nlohmann::ordered_json e;
      e["joint"] = skeleton.joint(m.joint).name;
      e["center"] = {m.center.x(), m.center.y(), m.center.z()};
      e["radii"] = {m.radii.x(), m.radii.y(), m.radii.z()};
      nlohmann::ordered_json rows = nlohmann::ordered_json::array();
      for (int r = 0; r < 3; ++r) rows.push_back({m.rotation(r, 0), m.rotation(r, 1), m.rotation(r, 2)});
      e["rotation"] = rows;
      if (m.segment >= 0)
        e["segment"] = std::string(segment_name(static_cast<BodySegment>(m.segment)));
      else
        e["segment"] = nullptr;
      e["sharpness"] = m.sharpness;
      list.push_back(e);
    }
    parts[std::string(body_part_name(static_cast<BodyPart>(b)))] = list;
  }
  j["parts"] = parts;
  return j.dump(1) + "\n";
}

namespace {

int line_of_string(std::string_view text, const std::string& value, int fallback) {
  const auto at = text.find("\"" + value + "\"");
  return at == std::string_view::npos ? fallback : line_of_offset(text, at);
}

Eigen::Vector3d vec3(const nlohmann::json& j, std::string_view text, const std::string& source, int line,
                     const std::string& what) {
  if (!j.is_array() || j.size() != 3)
    throw ParseError(source, line, "an array of 3 numbers for " + what, priortrack::quoted(j.dump()));
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<size_t>(i)].is_number())
      throw ParseError(source, line, "a number in " + what, priortrack::quoted(j[static_cast<size_t>(i)].dump()));
    v[i] = j[static_cast<size_t>(i)].get<double>();
  }
  if (!v.allFinite()) throw ParseError(source, line, "finite numbers for " + what, j.dump());
  return v;
}

}  // namespace

BodyVolume parse_body_volume_json(std::string_view text, const std::string& source, const Skeleton& skeleton) try {
  const nlohmann::json j = nlohmann::json::parse(text.begin(), text.end());
  if (!j.is_object()) throw ParseError(source, 1, "a JSON object", priortrack::quoted(j.type_name()));
  if (j.value("format", std::string()) != "priortrack-body-volume")
    throw ParseError(source, std::max(1, line_of_key(text, "format")), "\"format\": \"priortrack-body-volume\"",
                     j.contains("format") ? priortrack::quoted(j["format"].dump()) : std::string("no format key"));
  if (j.value("version", 0) != 1)
    throw ParseError(source, std::max(1, line_of_key(text, "version")), "version 1",
                     j.contains("version") ? j["version"].dump() : std::string("no version key"));
  BodyVolume volume;
  if (j.contains("level")) {
    if (!j["level"].is_number() || !(j["level"].get<double>() > 0))
      throw ParseError(source, line_of_key(text, "level"), "a number > 0 for the level C", j["level"].dump());
    volume.level = j["level"].get<double>();
  }
  if (!j.contains("parts") || !j["parts"].is_object())
    throw ParseError(source, std::max(1, line_of_key(text, "parts")), "an object \"parts\" keyed by body part",
                     j.contains("parts") ? priortrack::quoted(j["parts"].type_name()) : std::string("no parts key"));
  for (const auto& [name, list] : j["parts"].items()) {
    const int part_line = line_of_key(text, name);
    const auto part = parse_body_part(name);
    if (!part) {
      std::string valid;
      for (auto n : kPartNames) valid += (valid.empty() ? "" : ", ") + std::string(n);
      throw ParseError(source, part_line, "a body part (" + valid + ")", priortrack::quoted(name));
    }
    if (!list.is_array()) throw ParseError(source, part_line, "an array of metaballs for part " + name, list.type_name());
    for (const auto& e : list) {
      if (!e.is_object()) throw ParseError(source, part_line, "a metaball object in part " + name, e.dump());
      Metaball m;
      m.part = *part;
      if (!e.contains("joint") || !e["joint"].is_string())
        throw ParseError(source, part_line, "a joint name for a metaball of part " + name,
                         e.contains("joint") ? e["joint"].dump() : std::string("no joint key"));
      const std::string joint = e["joint"].get<std::string>();
      const int line = line_of_string(text, joint, part_line);
      m.joint = skeleton.find(joint);
      if (m.joint < 0)
        throw ParseError(source, line, "a joint of skeleton '" + skeleton.name + "' for part " + name, priortrack::quoted(joint));
      if (!e.contains("center") || !e.contains("radii"))
        throw ParseError(source, line, "\"center\" and \"radii\" for the metaball on " + joint, e.dump());
      m.center = vec3(e["center"], text, source, line, "the centre (mm)");
      m.radii = vec3(e["radii"], text, source, line, "the radii (mm)");
      if (m.radii.minCoeff() <= 0) throw ParseError(source, line, "radii > 0 mm", e["radii"].dump());
      if (e.contains("rotation")) {
        const auto& r = e["rotation"];
        if (!r.is_array() || r.size() != 3) throw ParseError(source, line, "3 rows of 3 numbers for the rotation", r.dump());
        for (int row = 0; row < 3; ++row) m.rotation.row(row) = vec3(r[static_cast<size_t>(row)], text, source, line, "a rotation row").transpose();
        if (!rotation_ok(m.rotation))
          throw ParseError(source, line, "an orthonormal right-handed rotation (tolerance 1e-6)", r.dump());
      }
      if (e.contains("segment") && !e["segment"].is_null()) {
        const std::string seg = e["segment"].is_string() ? e["segment"].get<std::string>() : e["segment"].dump();
        m.segment = -2;
        for (int s = 0; s < kNumBodySegments; ++s)
          if (seg == segment_name(static_cast<BodySegment>(s))) m.segment = s;
        if (m.segment == -2)
          throw ParseError(source, line, "a body segment (pelvis, torso, head, shoulder, upper_arm, forearm, thigh, shin, foot) or null",
                           priortrack::quoted(seg));
      }
      if (e.contains("sharpness")) {
        if (!e["sharpness"].is_number() || !(e["sharpness"].get<double>() > 0))
          throw ParseError(source, line, "a sharpness > 0", e["sharpness"].dump());
        m.sharpness = e["sharpness"].get<double>();
      }
      volume.metaballs.push_back(m);
    }
  }
  std::string why;
  if (!volume.IsValid(skeleton, &why)) throw ParseError(source, 0, "a valid body volume", why);
  return volume;
} catch (const ParseError&) {
  throw;
} catch (const std::exception& e) {
  throw json_parse_error(text, source, e);
}

BodyVolume read_body_volume(const std::filesystem::path& path, const Skeleton& skeleton) {
  const std::string text = read_file(path);
  return parse_body_volume_json(text, path.string(), skeleton);
}

void write_body_volume(const std::filesystem::path& path, const BodyVolume& volume, const Skeleton& skeleton) {
  write_file_atomic(path, format_body_volume_json(volume, skeleton));
}

// ---- posed volume ------------------------------------------------------------------------------------

void VolumeGradient::reset(int num_joints) {
  twist.setZero(6, num_joints);
  size.setZero();
}

double PosedMetaball::algebraic_distance(const Eigen::Vector3d& p, Eigen::Vector3d* J) const {
  const Eigen::Vector3d e = p - center;
  const Eigen::Vector3d Me = M * e;
  if (J) *J = 2.0 * Me;
  return e.dot(Me);
}

double PosedMetaball::field(const Eigen::Vector3d& p, Eigen::Vector3d* J) const {
  Eigen::Vector3d g;
  const double d = algebraic_distance(p, J ? &g : nullptr);
  const double h = weight * std::exp(-sharpness * d);
  if (J) *J = -sharpness * h * g;
  return h;
}

double PosedMetaball::ray_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double* t_closest,
                                   Eigen::Vector3d* J_center, Eigen::Matrix3d* J_M) const {
  const Eigen::Vector3d w = origin - center;
  const Eigen::Vector3d Mu = M * direction;
  const double A = direction.dot(Mu), B = w.dot(Mu);
  const double t = A > 0 ? std::max(0.0, -B / A) : 0.0;
  const Eigen::Vector3d e = w + t * direction;
  const Eigen::Vector3d Me = M * e;
  if (t_closest) *t_closest = t;
  // Envelope theorem: at the minimiser (interior: d'(t) = 0; boundary t = 0: t held), the
  // derivative is the partial one at fixed t.
  if (J_center) *J_center = -2.0 * Me;
  if (J_M) *J_M = e * e.transpose();
  return e.dot(Me);
}

std::optional<double> PosedMetaball::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d w = origin - center;
  const Eigen::Vector3d Mu = M * direction;
  const double A = direction.dot(Mu), B = w.dot(Mu), D = w.dot(M * w) - 1.0;
  if (!(A > 0)) return std::nullopt;
  const double disc = B * B - A * D;
  if (disc < 0) return std::nullopt;
  const double root = std::sqrt(disc);
  // Numerically stable roots of A t^2 + 2 B t + D = 0.
  const double q = B > 0 ? -(B + root) : -(B - root);
  double t0 = q / A, t1 = q != 0 ? D / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 >= 0) return t0;
  if (t1 >= 0) return t1;  // origin inside
  return std::nullopt;
}

void PosedMetaball::add_distance_gradient(const Eigen::Vector3d& q, double w, const BodyProportions& proportions,
                                          VolumeGradient* gradient) const {
  if (!gradient || w == 0.0) return;
  const Eigen::Vector3d e = q - center;
  const Eigen::Vector3d g = 2.0 * (M * e);  // grad_q d
  auto col = gradient->twist.col(joint);
  col.head<3>() -= w * q.cross(g);  // d d / d omega = -(q x g)
  col.tail<3>() -= w * g;           // d d / d v = -g
  // Sizes: X = m_a d d/d m_a (centre and radius 0), Y = m_c d d/d m_c (radii 1 and 2).
  const Eigen::Vector3d y = rotation.transpose() * e;
  const Eigen::Vector3d ratio = y.cwiseQuotient(radii).cwiseAbs2();
  const double X = -g.dot(lever) - 2.0 * ratio[0];
  const double Y = -2.0 * (ratio[1] + ratio[2]);
  gradient->size[0] += w * (X + Y) / proportions.scale;
  if (segment >= 0) gradient->size[1 + segment] += w * X / proportions.factor[static_cast<size_t>(segment)];
}

double PosedVolume::part_field(BodyPart part, const Eigen::Vector3d& p, Eigen::Vector3d* J_point,
                               VolumeGradient* gradient) const {
  double h = 0.0;
  if (J_point) J_point->setZero();
  for (int i : part_metaballs[static_cast<size_t>(part)]) {
    const PosedMetaball& m = metaballs[static_cast<size_t>(i)];
    Eigen::Vector3d g;
    const double d = m.algebraic_distance(p, J_point ? &g : nullptr);
    const double hi = m.weight * std::exp(-m.sharpness * d);
    h += hi;
    if (J_point) *J_point += -m.sharpness * hi * g;
    m.add_distance_gradient(p, -m.sharpness * hi, proportions, gradient);
  }
  return h;
}

std::optional<BodyPart> PosedVolume::attached_part(const Eigen::Vector3d& p) const {
  std::optional<BodyPart> best;
  double best_gap = std::numeric_limits<double>::infinity();
  for (int b = 0; b < kNumBodyParts; ++b) {
    if (part_metaballs[static_cast<size_t>(b)].empty()) continue;
    const double gap = std::abs(part_field(static_cast<BodyPart>(b), p) - level);
    if (gap < best_gap) {
      best_gap = gap;
      best = static_cast<BodyPart>(b);
    }
  }
  return best;
}

double PosedVolume::stereo_residual(const Eigen::Vector3d& p, BodyPart* part, Eigen::Vector3d* J_point,
                                    VolumeGradient* gradient) const {
  const auto b = attached_part(p);
  if (!b) {
    if (J_point) J_point->setZero();
    return 0.0;
  }
  if (part) *part = *b;
  return part_field(*b, p, J_point, gradient) - level;
}

RayApproach PosedVolume::ray_approach(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                      VolumeGradient* gradient) const {
  RayApproach best;
  best.distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < metaballs.size(); ++i) {
    double t = 0.0;
    const double d = metaballs[i].ray_distance(origin, direction, &t);
    if (d < best.distance) {
      best.distance = d;
      best.t = t;
      best.metaball = static_cast<int>(i);
    }
  }
  if (best.metaball < 0) return best;
  best.closest = origin + best.t * direction;
  metaballs[static_cast<size_t>(best.metaball)].add_distance_gradient(best.closest, 1.0, proportions, gradient);
  return best;
}

double PosedVolume::line_of_sight_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                           VolumeGradient* gradient, RayApproach* approach_out) const {
  const RayApproach a = ray_approach(origin, direction, nullptr);
  if (approach_out) *approach_out = a;
  if (a.metaball < 0 || a.distance <= 1.0) return 0.0;
  const PosedMetaball& m = metaballs[static_cast<size_t>(a.metaball)];
  int k = 0;
  m.radii.minCoeff(&k);
  const double r = m.radii[k], root = std::sqrt(a.distance);
  const double value = (root - 1.0) * r;
  if (gradient) {
    m.add_distance_gradient(a.closest, r / (2.0 * root), proportions, gradient);
    // r_eff = radius k scales with s f (k = 0) or s (k = 1, 2).
    gradient->size[0] += value / proportions.scale;
    if (k == 0 && m.segment >= 0) gradient->size[1 + m.segment] += value / proportions.factor[static_cast<size_t>(m.segment)];
  }
  return value;
}

std::optional<std::pair<double, int>> PosedVolume::intersect(const Eigen::Vector3d& origin,
                                                             const Eigen::Vector3d& direction) const {
  std::optional<std::pair<double, int>> best;
  for (size_t i = 0; i < metaballs.size(); ++i) {
    const auto t = metaballs[i].intersect(origin, direction);
    if (t && (!best || *t < best->first)) best = std::pair{*t, static_cast<int>(i)};
  }
  return best;
}

PosedVolume pose_volume(const BodyVolume& volume, std::span<const Eigen::Isometry3d> world_T_joint,
                        const BodyProportions& proportions) {
  PosedVolume out;
  out.level = volume.level;
  out.proportions = proportions;
  out.world_T_joint.assign(world_T_joint.begin(), world_T_joint.end());
  out.metaballs.reserve(volume.metaballs.size());
  for (size_t i = 0; i < volume.metaballs.size(); ++i) {
    const Metaball& m = volume.metaballs[i];
    if (m.joint < 0 || m.joint >= static_cast<int>(world_T_joint.size()))
      throw InvalidArgument("pose_volume: metaball " + std::to_string(i) + " on joint " + std::to_string(m.joint) + ", but " +
                            std::to_string(world_T_joint.size()) + " joint frames given");
    const Eigen::Isometry3d& T = world_T_joint[static_cast<size_t>(m.joint)];
    PosedMetaball p;
    p.lever = T.linear() * m.center;
    p.center = T.translation() + p.lever;
    p.rotation = T.linear() * m.rotation;
    p.radii = m.radii;
    p.M = p.rotation * m.radii.cwiseAbs2().cwiseInverse().asDiagonal() * p.rotation.transpose();
    p.joint = m.joint;
    p.segment = m.segment;
    p.part = m.part;
    p.sharpness = m.sharpness;
    p.weight = volume.level * std::exp(m.sharpness);
    out.part_metaballs[static_cast<size_t>(m.part)].push_back(static_cast<int>(i));
    out.metaballs.push_back(p);
  }
  return out;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> subtree_twists(const VolumeGradient& gradient, const Skeleton& skeleton) {
  const int n = skeleton.num_joints();
  if (gradient.twist.cols() != n)
    throw InvalidArgument("subtree_twists: gradient of " + std::to_string(gradient.twist.cols()) + " joints for skeleton '" +
                          skeleton.name + "' of " + std::to_string(n));
  Eigen::Matrix<double, 6, Eigen::Dynamic> S = gradient.twist;
  // Joints are in topological order: children after their parents.
  for (int j = n - 1; j >= 1; --j) S.col(skeleton.joint(j).parent) += S.col(j);
  return S;
}

// ---- VolumeKinematics --------------------------------------------------------------------------

VolumeKinematics::VolumeKinematics(const Skeleton& skeleton, BodyVolume volume, const BodyProportions& proportions)
    : base_(skeleton), base_volume_(std::move(volume)), segments_(segment_map(skeleton)) {
  std::string why;
  if (!base_volume_.IsValid(base_, &why)) throw InvalidArgument("body volume for '" + base_.name + "': " + why);
  set_proportions(proportions);
}

void VolumeKinematics::set_proportions(const BodyProportions& proportions) {
  scaled_volume_ = scale_body_volume(base_volume_, proportions);  // validates > 0
  proportions_ = proportions;
  scaled_ = apply_proportions(base_, proportions);
  fk_.reset();
  fk_.emplace(scaled_);
  ws_ = FkWorkspace{};
  posed_ = PosedVolume{};
}

const PosedVolume& VolumeKinematics::update(const Eigen::Ref<const Eigen::VectorXd>& dofs) {
  Eigen::Matrix3Xd positions;
  fk_->positions(dofs, fk_->all_joints(), &ws_, &positions);
  frames_.resize(static_cast<size_t>(scaled_.num_joints()));
  for (int j = 0; j < scaled_.num_joints(); ++j) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = ws_.world_R_joint[static_cast<size_t>(j)];
    T.translation() = ws_.world_p_joint[static_cast<size_t>(j)];
    frames_[static_cast<size_t>(j)] = T;
  }
  posed_ = pose_volume(scaled_volume_, frames_, proportions_);
  return posed_;
}

void VolumeKinematics::chain(const VolumeGradient& g, Eigen::RowVectorXd* J_dofs, ProportionRow* J_prop) const {
  const int n = scaled_.num_joints();
  ensure(g.twist.cols() == n, "VolumeKinematics: gradient of another skeleton");
  ensure(!posed_.world_T_joint.empty(), "VolumeKinematics: update() not called");
  const Eigen::Matrix<double, 6, Eigen::Dynamic> S = subtree_twists(g, scaled_);
  if (J_dofs) {
    J_dofs->setZero(scaled_.num_dofs());
    for (int j = 0; j < n; ++j) {
      const Joint& jt = scaled_.joint(j);
      const Eigen::Vector3d& p = ws_.world_p_joint[static_cast<size_t>(j)];
      for (int c = 0; c < jt.num_dofs(); ++c) {
        const int k = jt.first_dof + c;
        const Eigen::Vector3d& a = ws_.dof_axis_world[static_cast<size_t>(k)];
        if (is_rotation(jt.channels[static_cast<size_t>(c)]))
          (*J_dofs)[k] = a.dot(S.col(j).head<3>()) + p.cross(a).dot(S.col(j).tail<3>());
        else
          (*J_dofs)[k] = a.dot(S.col(j).tail<3>());
      }
    }
  }
  if (J_prop) {
    *J_prop = g.size;
    for (int j = 1; j < n; ++j) {
      const Joint& jt = scaled_.joint(j);
      // d world / d m_j = world_R_parent * offset0_j = u_j / m_j on j's subtree.
      const Eigen::Vector3d u = ws_.world_R_joint[static_cast<size_t>(jt.parent)] * jt.offset;
      const double du = S.col(j).tail<3>().dot(u);
      if (du == 0.0) continue;
      (*J_prop)[0] += du / proportions_.scale;
      const int seg = segments_.segment_of_joint[static_cast<size_t>(j)];
      if (seg >= 0) (*J_prop)[1 + seg] += du / proportions_.factor[static_cast<size_t>(seg)];
    }
  }
}

void VolumeKinematics::dofs_jacobian(const VolumeGradient& gradient, Eigen::RowVectorXd* J) const { chain(gradient, J, nullptr); }

void VolumeKinematics::proportions_jacobian(const VolumeGradient& gradient, ProportionRow* J) const {
  chain(gradient, nullptr, J);
}

double VolumeKinematics::part_field(BodyPart part, const Eigen::Vector3d& p, Eigen::Vector3d* J_point,
                                    Eigen::RowVectorXd* J_dofs, ProportionRow* J_prop) const {
  const bool want = J_dofs || J_prop;
  if (want) scratch_.reset(scaled_.num_joints());
  const double h = posed_.part_field(part, p, J_point, want ? &scratch_ : nullptr);
  if (want) chain(scratch_, J_dofs, J_prop);
  return h;
}

double VolumeKinematics::stereo_residual(const Eigen::Vector3d& p, BodyPart* part, Eigen::RowVectorXd* J_dofs,
                                         ProportionRow* J_prop) const {
  const bool want = J_dofs || J_prop;
  if (want) scratch_.reset(scaled_.num_joints());
  const double r = posed_.stereo_residual(p, part, nullptr, want ? &scratch_ : nullptr);
  if (want) chain(scratch_, J_dofs, J_prop);
  return r;
}

double VolumeKinematics::ray_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                      Eigen::RowVectorXd* J_dofs, ProportionRow* J_prop) const {
  const bool want = J_dofs || J_prop;
  if (want) scratch_.reset(scaled_.num_joints());
  const double d = posed_.ray_approach(origin, direction, want ? &scratch_ : nullptr).distance;
  if (want) chain(scratch_, J_dofs, J_prop);
  return d;
}

double VolumeKinematics::line_of_sight_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                Eigen::RowVectorXd* J_dofs, ProportionRow* J_prop) const {
  const bool want = J_dofs || J_prop;
  if (want) scratch_.reset(scaled_.num_joints());
  const double r = posed_.line_of_sight_distance(origin, direction, want ? &scratch_ : nullptr);
  if (want) chain(scratch_, J_dofs, J_prop);
  return r;
}

// ---- images ----------------------------------------------------------------------------------------

long long VolumeImage::area() const { return static_cast<long long>((metaball >= 0).count()); }

namespace {
// Extent [lo, hi] of the outline conic along one image axis: the tangent lines x = const,
// l = (1, 0, -x) (or (0, 1, -y)), satisfy l^T C* l = 0: C_aa - 2 x C_a2 + x^2 C_22 = 0.
bool conic_extent(const Eigen::Matrix3d& C, int a, double* lo, double* hi) {
  const double c22 = C(2, 2), ca2 = C(a, 2), caa = C(a, a);
  const double disc = ca2 * ca2 - caa * c22;
  if (!(c22 < 0) || disc < 0) return false;
  const double r = std::sqrt(disc);
  const double x0 = (ca2 + r) / c22, x1 = (ca2 - r) / c22;
  *lo = std::min(x0, x1);
  *hi = std::max(x0, x1);
  return std::isfinite(*lo) && std::isfinite(*hi);
}
}  // namespace

PixelBox projected_bounds(const PosedMetaball& m, const PinholeCamera& camera) {
  PixelBox whole{0, 0, camera.width, camera.height};
  const Eigen::Vector3d c = camera.to_camera(m.center);
  const Eigen::Matrix3d R = camera.camera_R_world * m.rotation;
  const Eigen::Matrix3d Minv = R * m.radii.cwiseAbs2().asDiagonal() * R.transpose();  // M^-1 in the camera frame
  const double half_z = std::sqrt(Minv(2, 2));
  if (c.z() + half_z <= 0) return PixelBox{};   // entirely behind the camera
  if (c.z() - half_z <= 1e-6 * half_z) return whole;  // straddles the camera plane
  // Dual quadric of the ellipsoid, projected by K [I | 0]: C* = K (M^-1 - c c^T) K^T.
  const Eigen::Matrix3d K = camera.intrinsics();
  const Eigen::Matrix3d C = K * (Minv - c * c.transpose()) * K.transpose();
  double u0, u1, v0, v1;
  if (!conic_extent(C, 0, &u0, &u1) || !conic_extent(C, 1, &v0, &v1)) return whole;
  // Pixel i is sampled at i + 0.5; one pixel of slack for rounding.
  PixelBox b;
  b.u0 = static_cast<int>(std::max(0.0, std::floor(u0 - 0.5) - 1));
  b.v0 = static_cast<int>(std::max(0.0, std::floor(v0 - 0.5) - 1));
  b.u1 = static_cast<int>(std::min<double>(camera.width, std::ceil(u1 - 0.5) + 2));
  b.v1 = static_cast<int>(std::min<double>(camera.height, std::ceil(v1 - 0.5) + 2));
  if (b.u1 < b.u0) b.u1 = b.u0;
  if (b.v1 < b.v0) b.v1 = b.v0;
  return b;
}

VolumeImage project_volume(const PosedVolume& volume, const PinholeCamera& camera) {
  std::string why;
  if (!camera.IsValid(&why)) throw InvalidArgument("project_volume: invalid camera: " + why);
  VolumeImage img;
  img.width = camera.width;
  img.height = camera.height;
  img.depth = VolumeImage::Depth::Zero(camera.height, camera.width);
  img.metaball = VolumeImage::Index::Constant(camera.height, camera.width, -1);
  img.part = VolumeImage::Index::Constant(camera.height, camera.width, -1);
  ensure(volume.metaballs.size() < 32767, "project_volume: too many metaballs for 16-bit indices");
  std::vector<double> best(static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height),
                           std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < volume.metaballs.size(); ++i) {
    const PosedMetaball& m = volume.metaballs[i];
    const PixelBox box = projected_bounds(m, camera);
    if (box.empty()) continue;
    // In the camera frame the ray of pixel (u, v) is t (x, y, 1), t = depth along +Z.
    const Eigen::Vector3d c = camera.to_camera(m.center);
    const Eigen::Matrix3d Mc = camera.camera_R_world * m.M * camera.camera_R_world.transpose();
    const Eigen::Vector3d Mcc = Mc * c;
    const double D = c.dot(Mcc) - 1.0;
    for (int v = box.v0; v < box.v1; ++v) {
      const double y = (v + 0.5 - camera.cy) / camera.fy;
      for (int u = box.u0; u < box.u1; ++u) {
        const Eigen::Vector3d d((u + 0.5 - camera.cx) / camera.fx, y, 1.0);
        const double A = d.dot(Mc * d), B = -d.dot(Mcc);
        const double disc = B * B - A * D;
        if (disc < 0) continue;
        const double root = std::sqrt(disc);
        double t = (-B - root) / A;
        if (t <= 0) t = (-B + root) / A;  // camera inside the ellipsoid
        if (t <= 0) continue;
        const size_t at = static_cast<size_t>(v) * static_cast<size_t>(camera.width) + static_cast<size_t>(u);
        if (t < best[at]) {
          best[at] = t;
          img.depth(v, u) = static_cast<float>(t);
          img.metaball(v, u) = static_cast<std::int16_t>(i);
          img.part(v, u) = static_cast<std::int16_t>(m.part);
        }
      }
    }
  }
  return img;
}

}  // namespace priortrack
