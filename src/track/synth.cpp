#include "priortrack/track/synth.h"

#include <algorithm>
#include <charconv>
#include <optional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"

namespace priortrack {

namespace {
int parse_int(const std::string& s, const std::string& whole) {
  int value = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || p != s.data() + s.size())
    throw InvalidArgument("occlusion '" + whole + "': expected START:END[:JOINTS] with integer frames, found '" + s + "'");
  return value;
}

// --joints: "all", a joint-set name, or a comma list of common keypoint names. Returns the
// keypoints of a list (nullopt for "all" and set names); InvalidArgument naming the bad entry
// and the valid spellings otherwise.
std::optional<std::vector<Keypoint>> keypoint_list(const std::string& joints) {
  if (joints == "all") return std::nullopt;
  try {
    (void)joint_set_by_name(joints);
    return std::nullopt;
  } catch (const InvalidArgument&) {
  }
  std::vector<Keypoint> out;
  std::stringstream ss(joints);
  for (std::string item; std::getline(ss, item, ',');) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    item = b == std::string::npos ? std::string() : item.substr(b, e - b + 1);
    const auto k = item.empty() ? std::nullopt : parse_keypoint(item);
    if (!k) {
      std::string valid;
      for (Keypoint c : all_keypoints()) valid += (valid.empty() ? "" : ", ") + std::string(keypoint_name(c));
      throw InvalidArgument("joints '" + joints + "': " + (item.empty() ? std::string("empty entry") : "unknown keypoint '" + item + "'") +
                            "; expected all, a joint set (thesis9, coco17, body25, mediapipe33, common) or a comma list of " +
                            valid);
    }
    if (std::find(out.begin(), out.end(), *k) != out.end())
      throw InvalidArgument("joints '" + joints + "': keypoint '" + std::string(keypoint_name(*k)) + "' listed twice");
    out.push_back(*k);
  }
  return out;
}

int pelvis_or_root(const Skeleton& s) {
  const SkeletonKeypoints k = resolve_keypoints(s);
  return k.has(Keypoint::Pelvis) ? k[Keypoint::Pelvis] : 0;
}
}  // namespace

Occlusion parse_occlusion(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
  if (parts.size() < 2 || parts.size() > 3)
    throw InvalidArgument("occlusion '" + text + "': expected START:END or START:END:JOINT,JOINT");
  Occlusion o;
  o.start = parse_int(parts[0], text);
  o.end = parse_int(parts[1], text);
  if (o.end <= o.start || o.start < 0) throw InvalidArgument("occlusion '" + text + "': expected 0 <= START < END");
  if (parts.size() == 3) {
    std::stringstream js(parts[2]);
    for (std::string j; std::getline(js, j, ',');)
      if (!j.empty()) o.joints.push_back(j);
  }
  return o;
}

bool SynthOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(noise_px >= 0) || !std::isfinite(noise_px)) return fail("noise must be a finite value >= 0 px");
  if (!(drop_prob >= 0 && drop_prob <= 1)) return fail("drop probability must be in [0, 1]");
  if (subsample < 1) return fail("subsample must be >= 1");
  try {
    (void)keypoint_list(joints);
  } catch (const InvalidArgument& e) {
    return fail(e.what());
  }
  std::string why;
  if (camera && !camera->IsValid(&why)) return fail("camera: " + why);
  return true;
}

Motion remove_global_motion(const Motion& motion) {
  Motion out = motion;
  if (motion.num_frames() == 0) return out;
  const Joint& root = motion.skeleton.joint(0);
  const Eigen::VectorXd frame0 = motion.frame(0);
  const Eigen::Vector3d up = estimate_up_axis(motion.skeleton, &frame0);
  const Eigen::Vector3d t0 = joint_translation(root, motion.frames.row(0).data() + root.first_dof);
  for (int f = 0; f < motion.num_frames(); ++f) {
    const Eigen::Vector3d t = joint_translation(root, motion.frames.row(f).data() + root.first_dof);
    // Keep the vertical component, hold the horizontal one at frame 0.
    const Eigen::Vector3d target = t0 + up * up.dot(t - t0);
    for (int c = 0; c < root.num_dofs(); ++c) {
      const Channel ch = root.channels[static_cast<size_t>(c)];
      if (!is_rotation(ch)) out.frames(f, root.first_dof + c) = target[channel_axis(ch)];
    }
  }
  return out;
}

ObservationSequence synthesize_observations(const Motion& input, const SynthOptions& options, Motion* effective_truth) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("synth: " + why);
  input.validate();
  const Motion sampled = subsample_motion(input, options.subsample);
  const Motion motion = options.no_global_motion ? remove_global_motion(sampled) : sampled;
  const Skeleton& s = motion.skeleton;

  // Which joints, under which names.
  ObservationSequence obs;
  std::vector<int> joint_of_column;
  const SkeletonKeypoints kp = resolve_keypoints(s);
  if (const auto list = keypoint_list(options.joints)) {
    obs.joint_set = "common";
    for (Keypoint k : *list) {
      if (!kp.has(k))
        throw InvalidArgument("synth: skeleton '" + s.name + "' has no joint for keypoint '" + std::string(keypoint_name(k)) +
                              "' (naming " + std::string(naming_name(kp.naming)) + ")");
      obs.joint_names.emplace_back(keypoint_name(k));
      joint_of_column.push_back(kp[k]);
    }
  } else if (options.joints == "all") {
    obs.joint_set = "common";
    for (Keypoint k : all_keypoints()) {
      if (!kp.has(k)) continue;
      obs.joint_names.emplace_back(keypoint_name(k));
      joint_of_column.push_back(kp[k]);
    }
  } else {
    const JointSet& set = joint_set_by_name(options.joints);
    obs.joint_set = set.name;
    const std::vector<int> mapped = map_keypoints_to_joints(kp, set);
    for (int i = 0; i < set.size(); ++i) {
      if (mapped[static_cast<size_t>(i)] < 0) continue;
      obs.joint_names.push_back(set.keypoint_names[static_cast<size_t>(i)]);
      joint_of_column.push_back(mapped[static_cast<size_t>(i)]);
    }
  }
  if (joint_of_column.empty())
    throw InvalidArgument("synth: skeleton '" + s.name + "' has none of the joints of the '" + options.joints + "' set");

  const int nf = motion.num_frames(), nj = static_cast<int>(joint_of_column.size());
  const Kinematics fk(s);
  Eigen::Matrix3Xd all(3, static_cast<Eigen::Index>(nf) * s.num_joints());
  for (int f = 0; f < nf; ++f) all.middleCols(static_cast<Eigen::Index>(f) * s.num_joints(), s.num_joints()) = fk.positions(motion.frame(f));

  if (options.camera) {
    obs.camera = *options.camera;
  } else {
    SyntheticCameraOptions co = options.camera_options;
    const Eigen::VectorXd frame0 = motion.frame(0);
    if (co.up == Eigen::Vector3d::UnitY()) co.up = estimate_up_axis(s, &frame0);
    if (!co.facing) co.facing = estimate_facing(s, all.leftCols(s.num_joints()), co.up);
    const Eigen::Vector3d root0 = all.col(pelvis_or_root(s));
    obs.camera = synthetic_camera(all, s.num_joints(), root0, co);
  }
  obs.fps = motion.fps();
  obs.u.setZero(nf, nj);
  obs.v.setZero(nf, nj);
  obs.confidence.setZero(nf, nj);
  Eigen::MatrixXd cu(nf, nj), cv(nf, nj);
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < nj; ++k) {
      const Eigen::Vector3d p = all.col(static_cast<Eigen::Index>(f) * s.num_joints() + joint_of_column[static_cast<size_t>(k)]);
      const Eigen::Vector2d px = obs.camera.project(p);
      cu(f, k) = px.x();
      cv(f, k) = px.y();
      // Draw every random number whatever happens, so that changing one option (e.g. an
      // occlusion) leaves the noise of the other points unchanged.
      const double nu = noise(rng), nv = noise(rng), drop = unit(rng);
      bool visible = obs.camera.in_front(p, 1.0) && obs.camera.in_image(px);
      if (drop < options.drop_prob) visible = false;
      for (const Occlusion& o : options.occlusions) {
        if (f < o.start || f >= o.end) continue;
        if (o.joints.empty()) visible = false;
        for (const auto& name : o.joints)
          if (name == obs.joint_names[static_cast<size_t>(k)]) visible = false;
      }
      if (!visible) continue;
      obs.u(f, k) = px.x() + options.noise_px * nu;
      obs.v(f, k) = px.y() + options.noise_px * nv;
      obs.confidence(f, k) = 1.0;
    }
  }
  for (const Occlusion& o : options.occlusions)
    for (const auto& name : o.joints)
      if (std::find(obs.joint_names.begin(), obs.joint_names.end(), name) == obs.joint_names.end())
        throw InvalidArgument("synth: occluded joint '" + name + "' is not one of the observed joints");
  obs.clean_u = cu;
  obs.clean_v = cv;
  nlohmann::json meta;
  meta["generator"] = "priortrack synth";
  meta["mocap"] = motion.source;
  meta["noise_px"] = options.noise_px;
  meta["drop_prob"] = options.drop_prob;
  meta["no_global_motion"] = options.no_global_motion;
  meta["seed"] = options.seed;
  meta["subsample"] = options.subsample;
  nlohmann::json occ = nlohmann::json::array();
  for (const auto& o : options.occlusions) occ.push_back({{"start", o.start}, {"end", o.end}, {"joints", o.joints}});
  meta["occlusions"] = occ;
  obs.meta_json = meta.dump();
  obs.source = "synth(" + motion.source + ")";
  obs.validate();
  if (effective_truth) *effective_truth = motion;
  return obs;
}

}  // namespace priortrack
