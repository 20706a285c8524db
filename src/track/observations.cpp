#include "priortrack/track/observations.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"

namespace priortrack {

namespace {
using nlohmann::json;

double number_at(const json& j, std::string_view text, const std::string& source, const std::string& what) {
  if (!j.is_number()) throw ParseError(source, line_of_key(text, "frames"), "a number for " + what, priortrack::quoted(j.dump()));
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw ParseError(source, line_of_key(text, "frames"), "a finite number for " + what, j.dump());
  return x;
}
}  // namespace

std::vector<std::optional<Keypoint>> ObservationSequence::keypoints() const {
  const JointSet& set = joint_set_by_name(joint_set);
  std::vector<std::optional<Keypoint>> out;
  for (const auto& name : joint_names) {
    const int i = set.find(name);
    out.push_back(i >= 0 ? set.keypoints[static_cast<size_t>(i)] : std::nullopt);
  }
  return out;
}

void ObservationSequence::validate() const {
  const std::string where = source.empty() ? std::string("observations") : source;
  const auto n = static_cast<Eigen::Index>(joint_names.size());
  if (u.cols() != n || v.cols() != n || confidence.cols() != n || v.rows() != u.rows() || confidence.rows() != u.rows())
    throw InvalidArgument(where + ": observation matrices do not match " + std::to_string(n) + " joints");
  if (!(fps > 0) || !std::isfinite(fps)) throw InvalidArgument(where + ": fps must be positive");
  std::string why;
  if (!camera.IsValid(&why)) throw InvalidArgument(where + ": invalid camera: " + why);
  for (Eigen::Index f = 0; f < u.rows(); ++f)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double c = confidence(f, j);
      if (!(c >= 0.0 && c <= 1.0))
        throw InvalidArgument(where + ": frame " + std::to_string(f) + " joint " + joint_names[static_cast<size_t>(j)] +
                              ": confidence must be in [0, 1], found " + std::to_string(c));
      if (c > 0 && (!std::isfinite(u(f, j)) || !std::isfinite(v(f, j))))
        throw InvalidArgument(where + ": frame " + std::to_string(f) + " joint " + joint_names[static_cast<size_t>(j)] +
                              " is observed but not finite");
    }
  const JointSet& set = joint_set_by_name(joint_set);
  for (const auto& name : joint_names)
    if (set.find(name) < 0) throw InvalidArgument(where + ": joint '" + name + "' is not in the " + set.name + " joint set");
}

// Lines come from core/json_text.h; the function-try-block turns every nlohmann exception
// (a number such as 1e999, a value of the wrong type) into a ParseError naming the file.
ObservationSequence parse_observations(std::string_view text, const std::string& source) try {
  json j = json::parse(text.begin(), text.end());
  if (!j.is_object()) throw ParseError(source, 1, "a JSON object", priortrack::quoted(j.type_name()));
  auto require = [&](const char* key) -> const json& {
    if (!j.contains(key)) throw ParseError(source, 0, std::string("key \"") + key + "\"", "none");
    return j.at(key);
  };
  if (j.value("format", std::string()) != "priortrack-observations")
    throw ParseError(source, line_of_key(text, "format"), "\"format\": \"priortrack-observations\"",
                     priortrack::quoted(j.contains("format") ? j["format"].dump() : std::string()));
  if (j.value("version", 0) != 1)
    throw ParseError(source, line_of_key(text, "version"), "\"version\": 1", j.contains("version") ? j["version"].dump() : "none");
  ObservationSequence obs;
  obs.source = source;
  obs.camera = parse_camera_json(require("camera").dump(), source + " (camera)");
  const json& fps = require("fps");
  obs.fps = number_at(fps, text, source, "fps");
  obs.joint_set = j.value("joint_set", std::string("common"));
  try {
    (void)joint_set_by_name(obs.joint_set);
  } catch (const InvalidArgument&) {
    throw ParseError(source, line_of_key(text, "joint_set"), "a joint set (common, thesis9, coco17, body25, mediapipe33)",
                     priortrack::quoted(obs.joint_set));
  }
  const json& joints = require("joints");
  if (!joints.is_array() || joints.empty()) throw ParseError(source, line_of_key(text, "joints"), "a non-empty array of joint names", joints.dump());
  for (const auto& n : joints) {
    if (!n.is_string()) throw ParseError(source, line_of_key(text, "joints"), "joint names as strings", n.dump());
    obs.joint_names.push_back(n.get<std::string>());
  }
  const json& frames = require("frames");
  if (!frames.is_array()) throw ParseError(source, line_of_key(text, "frames"), "an array of frames", priortrack::quoted(frames.type_name()));
  const auto nf = static_cast<Eigen::Index>(frames.size()), nj = static_cast<Eigen::Index>(obs.joint_names.size());
  obs.u.setZero(nf, nj);
  obs.v.setZero(nf, nj);
  obs.confidence.setZero(nf, nj);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const json& fr = frames[static_cast<size_t>(f)];
    if (!fr.is_array() || static_cast<Eigen::Index>(fr.size()) != nj)
      throw ParseError(source, line_of_key(text, "frames"),
                       "frame " + std::to_string(f) + " with " + std::to_string(nj) + " [u, v, confidence] entries",
                       fr.is_array() ? std::to_string(fr.size()) + " entries" : priortrack::quoted(fr.dump()));
    for (Eigen::Index k = 0; k < nj; ++k) {
      const json& p = fr[static_cast<size_t>(k)];
      if (p.is_null()) continue;  // missing
      if (!p.is_array() || (p.size() != 3 && p.size() != 2))
        throw ParseError(source, line_of_key(text, "frames"),
                         "[u, v, confidence] for frame " + std::to_string(f) + " joint " + obs.joint_names[static_cast<size_t>(k)],
                         priortrack::quoted(p.dump()));
      const std::string what = "frame " + std::to_string(f) + " joint " + obs.joint_names[static_cast<size_t>(k)];
      const double c = p.size() == 3 ? number_at(p[2], text, source, what + " confidence") : 1.0;
      if (c < 0 || c > 1) throw ParseError(source, line_of_key(text, "frames"), "a confidence in [0, 1] for " + what, p[2].dump());
      obs.confidence(f, k) = c;
      if (c > 0) {
        obs.u(f, k) = number_at(p[0], text, source, what + " u");
        obs.v(f, k) = number_at(p[1], text, source, what + " v");
      }
    }
  }
  if (j.contains("clean")) {
    const json& clean = j["clean"];
    if (!clean.is_array() || static_cast<Eigen::Index>(clean.size()) != nf)
      throw ParseError(source, line_of_key(text, "clean"), std::to_string(nf) + " frames of clean projections", clean.dump().substr(0, 40));
    Eigen::MatrixXd cu(nf, nj), cv(nf, nj);
    for (Eigen::Index f = 0; f < nf; ++f) {
      // Found by fuzz/fuzz_observations: a short row was indexed past its end.
      const json& row = clean[static_cast<size_t>(f)];
      if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != nj)
        throw ParseError(source, line_of_key(text, "clean"),
                         "clean frame " + std::to_string(f) + " with " + std::to_string(nj) + " [u, v] entries",
                         row.is_array() ? std::to_string(row.size()) + " entries" : priortrack::quoted(row.dump()));
      for (Eigen::Index k = 0; k < nj; ++k) {
        const json& p = row[static_cast<size_t>(k)];
        if (!p.is_array() || p.size() < 2) throw ParseError(source, line_of_key(text, "clean"), "[u, v]", priortrack::quoted(p.dump()));
        cu(f, k) = number_at(p[0], text, source, "clean u");
        cv(f, k) = number_at(p[1], text, source, "clean v");
      }
    }
    obs.clean_u = cu;
    obs.clean_v = cv;
  }
  if (j.contains("meta")) obs.meta_json = j["meta"].dump();
  try {
    obs.validate();
  } catch (const InvalidArgument& e) {
    throw ParseError(source, 0, "consistent observations", e.what());
  }
  return obs;
} catch (const json::exception& e) {
  throw json_parse_error(text, source, e);
}

ObservationSequence read_observations(const std::filesystem::path& path) {
  return parse_observations(read_file(path), path.string());
}

std::string format_observations(const ObservationSequence& obs) {
  obs.validate();
  json j;
  j["format"] = "priortrack-observations";
  j["version"] = 1;
  j["camera"] = json::parse(format_camera_json(obs.camera));
  j["fps"] = obs.fps;
  j["joint_set"] = obs.joint_set;
  j["joints"] = obs.joint_names;
  json frames = json::array();
  for (int f = 0; f < obs.num_frames(); ++f) {
    json fr = json::array();
    for (int k = 0; k < obs.num_joints(); ++k) {
      if (obs.confidence(f, k) > 0) fr.push_back({obs.u(f, k), obs.v(f, k), obs.confidence(f, k)});
      else fr.push_back({0.0, 0.0, 0.0});
    }
    frames.push_back(std::move(fr));
  }
  j["frames"] = std::move(frames);
  if (obs.clean_u && obs.clean_v) {
    json clean = json::array();
    for (int f = 0; f < obs.num_frames(); ++f) {
      json fr = json::array();
      for (int k = 0; k < obs.num_joints(); ++k) fr.push_back({(*obs.clean_u)(f, k), (*obs.clean_v)(f, k)});
      clean.push_back(std::move(fr));
    }
    j["clean"] = std::move(clean);
  }
  j["meta"] = json::parse(obs.meta_json.empty() ? "{}" : obs.meta_json);
  // One frame per line keeps the files diff-able and readable.
  std::string out = "{\n";
  bool first = true;
  for (const char* key : {"format", "version", "camera", "fps", "joint_set", "joints", "meta"}) {
    out += std::string(first ? "" : ",\n") + "  \"" + key + "\": " + j[key].dump();
    first = false;
  }
  for (const char* key : {"frames", "clean"}) {
    if (!j.contains(key)) continue;
    out += std::string(",\n  \"") + key + "\": [\n";
    for (size_t f = 0; f < j[key].size(); ++f) out += "    " + j[key][f].dump() + (f + 1 < j[key].size() ? ",\n" : "\n");
    out += "  ]";
  }
  return out + "\n}\n";
}

void write_observations(const std::filesystem::path& path, const ObservationSequence& observations) {
  write_file_atomic(path, format_observations(observations));
}

}  // namespace priortrack
