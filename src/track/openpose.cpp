#include "priortrack/track/openpose.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack {

namespace {
const std::vector<std::string>& coco18_names() {
  static const std::vector<std::string> names = {"Nose", "Neck",  "RShoulder", "RElbow", "RWrist", "LShoulder",
                                                 "LElbow", "LWrist", "RHip",  "RKnee",  "RAnkle", "LHip",
                                                 "LKnee", "LAnkle", "REye",  "LEye",   "REar",   "LEar"};
  return names;
}
}  // namespace

PinholeCamera default_video_camera(int width, int height) {
  if (width <= 0 || height <= 0) throw InvalidArgument("image size must be positive");
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = width;
  c.cx = width / 2.0;
  c.cy = height / 2.0;
  return c;
}

std::vector<std::filesystem::path> openpose_frame_files(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) throw IoError("'" + folder.string() + "' is not a folder");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw IoError("'" + folder.string() + "' holds no OpenPose .json files");
  return files;
}

ObservationSequence import_openpose(const std::vector<std::filesystem::path>& files, const OpenPoseImportOptions& options) {
  if (files.empty()) throw InvalidArgument("import_openpose: no frame files");
  const JointSet& body25 = joint_set_by_name("body25");
  ObservationSequence obs;
  obs.camera = options.camera;
  obs.fps = options.fps;
  obs.joint_set = body25.name;
  OpenPoseModel model = options.model;
  std::vector<int> column_of_point;  // OpenPose point index -> observation column
  const auto nf = static_cast<Eigen::Index>(files.size());
  for (size_t fi = 0; fi < files.size(); ++fi) {
    const std::string source = files[fi].string();
    const std::string text = read_file(files[fi]);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      int line = 1;
      for (size_t i = 0; i < std::min<size_t>(e.byte, text.size()); ++i) line += text[i] == '\n';
      throw ParseError(source, line, "OpenPose JSON", e.what());
    }
    if (!j.is_object() || !j.contains("people") || !j["people"].is_array())
      throw ParseError(source, 1, "an OpenPose frame object with a \"people\" array", priortrack::quoted(j.dump().substr(0, 40)));
    // The most confident person.
    const nlohmann::json* best = nullptr;
    double best_score = -1.0;
    for (const auto& person : j["people"]) {
      if (!person.contains("pose_keypoints_2d")) continue;
      const auto& k = person["pose_keypoints_2d"];
      if (!k.is_array() || k.size() % 3 != 0)
        throw ParseError(source, 1, "pose_keypoints_2d as x, y, c triples", std::to_string(k.size()) + " values");
      double score = 0.0;
      for (size_t i = 2; i < k.size(); i += 3)
        if (k[i].is_number()) score += k[i].get<double>();
      if (score > best_score) {
        best_score = score;
        best = &k;
      }
    }
    if (model == OpenPoseModel::Auto && best) {
      if (best->size() == 75) model = OpenPoseModel::Body25;
      else if (best->size() == 54) model = OpenPoseModel::Coco18;
      else throw ParseError(source, 1, "75 (BODY_25) or 54 (COCO) keypoint values", std::to_string(best->size()));
    }
    if (column_of_point.empty() && model != OpenPoseModel::Auto) {
      const std::vector<std::string>& names = model == OpenPoseModel::Body25 ? body25.keypoint_names : coco18_names();
      for (const auto& name : names) {
        column_of_point.push_back(static_cast<int>(obs.joint_names.size()));
        obs.joint_names.push_back(name);
        if (body25.find(name) < 0) throw InternalError("COCO-18 name missing from BODY_25");
      }
      obs.u.setZero(nf, static_cast<Eigen::Index>(names.size()));
      obs.v.setZero(nf, static_cast<Eigen::Index>(names.size()));
      obs.confidence.setZero(nf, static_cast<Eigen::Index>(names.size()));
    }
    if (!best) continue;
    const size_t expected = column_of_point.size() * 3;
    if (best->size() != expected)
      throw ParseError(source, 1, std::to_string(expected) + " keypoint values (same model in every frame)", std::to_string(best->size()));
    for (size_t p = 0; p < column_of_point.size(); ++p) {
      const auto& x = (*best)[3 * p];
      const auto& y = (*best)[3 * p + 1];
      const auto& c = (*best)[3 * p + 2];
      if (!x.is_number() || !y.is_number() || !c.is_number())
        throw ParseError(source, 1, "numbers in pose_keypoints_2d", priortrack::quoted((*best).dump().substr(0, 40)));
      const double conf = std::clamp(c.get<double>(), 0.0, 1.0);
      if (conf < options.min_confidence || !std::isfinite(x.get<double>()) || !std::isfinite(y.get<double>())) continue;
      const auto fr = static_cast<Eigen::Index>(fi);
      const auto col = static_cast<Eigen::Index>(column_of_point[p]);
      obs.u(fr, col) = x.get<double>();
      obs.v(fr, col) = y.get<double>();
      obs.confidence(fr, col) = conf;
    }
  }
  if (obs.joint_names.empty()) throw ParseError(files.front().string(), 1, "at least one detected person in some frame", "none");
  obs.source = files.front().parent_path().string();
  obs.meta_json = nlohmann::json{{"generator", "priortrack import-openpose"},
                                 {"model", model == OpenPoseModel::Body25 ? "BODY_25" : "COCO"},
                                 {"frames", files.size()}}
                      .dump();
  obs.validate();
  return obs;
}

}  // namespace priortrack
