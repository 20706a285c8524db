#include "priortrack/track/keypoint_formats.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"

namespace priortrack {

namespace {

using K = Keypoint;

const std::vector<std::string>& body25b_names() {
  static const std::vector<std::string> names = {
      "Nose",  "LEye",  "REye",  "LEar",  "REar", "LShoulder", "RShoulder", "LElbow",    "RElbow",
      "LWrist", "RWrist", "LHip", "RHip", "LKnee", "RKnee",    "LAnkle",    "RAnkle",    "Neck",
      "Head",  "LBigToe", "LSmallToe", "LHeel", "RBigToe", "RSmallToe", "RHeel"};
  return names;
}

/// BODY_25B point -> common keypoint (the points a skeleton carries).
const std::map<std::string, Keypoint>& body25b_keypoints() {
  static const std::map<std::string, Keypoint> m = {
      {"LEye", K::LeftEye},           {"REye", K::RightEye},         {"LShoulder", K::LeftShoulder},
      {"RShoulder", K::RightShoulder}, {"LElbow", K::LeftElbow},      {"RElbow", K::RightElbow},
      {"LWrist", K::LeftWrist},       {"RWrist", K::RightWrist},     {"LHip", K::LeftHip},
      {"RHip", K::RightHip},          {"LKnee", K::LeftKnee},        {"RKnee", K::RightKnee},
      {"LAnkle", K::LeftAnkle},       {"RAnkle", K::RightAnkle},     {"Neck", K::Neck},
      {"Head", K::Head},              {"LBigToe", K::LeftToe},       {"RBigToe", K::RightToe}};
  return m;
}

const std::vector<std::string>& coco18_names() {
  static const std::vector<std::string> names = {"Nose", "Neck",  "RShoulder", "RElbow", "RWrist", "LShoulder",
                                                 "LElbow", "LWrist", "RHip",  "RKnee",  "RAnkle", "LHip",
                                                 "LKnee", "LAnkle", "REye",  "LEye",   "REar",   "LEar"};
  return names;
}

nlohmann::json parse_json_file(const std::filesystem::path& path, const std::string& what) {
  const std::string text = read_file(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw json_parse_error(text, path.string(), e, what);
  }
}

std::string snippet(const nlohmann::json& j) {
  std::string s = j.dump();
  if (s.size() > 40) s = s.substr(0, 40) + "...";
  return priortrack::quoted(s);
}

double number(const nlohmann::json& j, const std::string& source, const std::string& what) {
  if (!j.is_number()) throw ParseError(source, 0, "a number for " + what, snippet(j));
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw ParseError(source, 0, "a finite number for " + what, snippet(j));
  return x;
}

/// x, y, c triples into a person; non-finite or negative confidences count as missing.
PersonKeypoints person_from_triples(const nlohmann::json& k, int points, const std::string& source, const std::string& key) {
  if (!k.is_array() || static_cast<int>(k.size()) != 3 * points)
    throw ParseError(source, 0, std::to_string(3 * points) + " values in " + key,
                     k.is_array() ? std::to_string(k.size()) + " values" : snippet(k));
  PersonKeypoints p;
  p.u.setZero(points);
  p.v.setZero(points);
  p.confidence.setZero(points);
  for (int i = 0; i < points; ++i) {
    const double x = number(k[3 * i], source, key + " x of point " + std::to_string(i));
    const double y = number(k[3 * i + 1], source, key + " y of point " + std::to_string(i));
    const double c = number(k[3 * i + 2], source, key + " confidence of point " + std::to_string(i));
    if (c <= 0.0) continue;
    p.u[i] = x;
    p.v[i] = y;
    p.confidence[i] = std::min(c, 1.0);
  }
  p.score = p.confidence.sum();
  return p;
}

}  // namespace

std::string_view keypoint_model_name(KeypointModel model) noexcept {
  switch (model) {
    case KeypointModel::Body25: return "body25";
    case KeypointModel::Body25B: return "body25b";
    case KeypointModel::Coco18: return "coco18";
    case KeypointModel::Coco17: return "coco17";
    case KeypointModel::MediaPipe33: return "mediapipe33";
  }
  return "?";
}

const std::vector<std::string>& keypoint_model_points(KeypointModel model) {
  switch (model) {
    case KeypointModel::Body25: return body25().keypoint_names;
    case KeypointModel::Body25B: return body25b_names();
    case KeypointModel::Coco18: return coco18_names();
    case KeypointModel::Coco17: return coco17().keypoint_names;
    case KeypointModel::MediaPipe33: return mediapipe33().keypoint_names;
  }
  throw InternalError("unknown keypoint model");
}

std::string_view observation_joint_set(KeypointModel model) noexcept {
  switch (model) {
    case KeypointModel::Body25:
    case KeypointModel::Coco18: return "body25";
    case KeypointModel::Body25B: return "common";
    case KeypointModel::Coco17: return "coco17";
    case KeypointModel::MediaPipe33: return "mediapipe33";
  }
  return "common";
}

int PersonKeypoints::count(double min_confidence) const noexcept {
  return static_cast<int>((confidence >= min_confidence && confidence > 0.0).count());
}

Eigen::Vector4d PersonKeypoints::box(double min_confidence) const noexcept {
  Eigen::Vector4d b(1e300, 1e300, -1e300, -1e300);
  bool any = false;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (confidence[i] <= 0.0 || confidence[i] < min_confidence) continue;
    any = true;
    b[0] = std::min(b[0], u[i]);
    b[1] = std::min(b[1], v[i]);
    b[2] = std::max(b[2], u[i]);
    b[3] = std::max(b[3], v[i]);
  }
  return any ? b : Eigen::Vector4d::Zero();
}

KeypointFrames read_openpose_frames(const std::vector<std::filesystem::path>& files, std::optional<KeypointModel> model) {
  if (files.empty()) throw InvalidArgument("read_openpose_frames: no frame files");
  if (model && *model != KeypointModel::Body25 && *model != KeypointModel::Body25B && *model != KeypointModel::Coco18)
    throw InvalidArgument("OpenPose model must be body25, body25b or coco, not " + std::string(keypoint_model_name(*model)));
  KeypointFrames out;
  out.source = files.front().parent_path().string();
  for (const auto& file : files) {
    const std::string source = file.string();
    const nlohmann::json j = parse_json_file(file, "OpenPose JSON");
    if (!j.is_object() || !j.contains("people") || !j["people"].is_array())
      throw ParseError(source, 1, "an OpenPose frame object with a \"people\" array", snippet(j));
    std::vector<PersonKeypoints> people;
    for (const auto& person : j["people"]) {
      if (!person.is_object() || !person.contains("pose_keypoints_2d")) continue;
      const auto& k = person["pose_keypoints_2d"];
      if (!k.is_array() || k.size() % 3 != 0)
        throw ParseError(source, 1, "pose_keypoints_2d as x, y, c triples", k.is_array() ? std::to_string(k.size()) + " values" : snippet(k));
      if (k.empty()) continue;
      if (!model) {
        if (k.size() == 54) model = KeypointModel::Coco18;
        else if (k.size() == 75)
          throw ParseError(source, 1,
                           "--model body25 or --model body25b: 75 values are BODY_25 or BODY_25B, whose keypoint orders differ "
                           "and cannot be told apart from the file",
                           "75 values and no model given");
        else
          throw ParseError(source, 1, "75 (BODY_25, BODY_25B) or 54 (COCO) keypoint values", std::to_string(k.size()));
      }
      const int points = static_cast<int>(keypoint_model_points(*model).size());
      PersonKeypoints p = person_from_triples(k, points, source, "pose_keypoints_2d (OpenPose " + std::string(keypoint_model_name(*model)) + ")");
      if (person.contains("person_id") && person["person_id"].is_array() && !person["person_id"].empty() &&
          person["person_id"][0].is_number_integer())
        p.track_id = person["person_id"][0].get<int>();
      people.push_back(std::move(p));
    }
    out.frames.push_back(std::move(people));
    out.frame_sources.push_back(source);
  }
  if (!model) throw ParseError(files.front().string(), 1, "at least one detected person in some frame", "none");
  out.model = *model;
  return out;
}

KeypointFrames read_coco_keypoints(const std::filesystem::path& path) {
  const std::string source = path.string();
  const nlohmann::json j = parse_json_file(path, "COCO keypoint JSON");
  const nlohmann::json* annotations = nullptr;
  std::vector<long long> frame_ids;  // image id of each frame, in frame order
  if (j.is_array()) {
    annotations = &j;
    for (const auto& a : j) {
      if (!a.is_object() || !a.contains("image_id") || !a["image_id"].is_number_integer())
        throw ParseError(source, 0, "COCO results entries with an integer \"image_id\"", snippet(a));
      frame_ids.push_back(a["image_id"].get<long long>());
    }
    std::sort(frame_ids.begin(), frame_ids.end());
    frame_ids.erase(std::unique(frame_ids.begin(), frame_ids.end()), frame_ids.end());
  } else if (j.is_object() && j.contains("annotations") && j["annotations"].is_array()) {
    annotations = &j["annotations"];
    if (!j.contains("images") || !j["images"].is_array())
      throw ParseError(source, 0, "an \"images\" array beside \"annotations\" (PoseTrack / COCO layout)", snippet(j));
    std::vector<std::pair<long long, long long>> order;  // (frame key, id)
    for (const auto& im : j["images"]) {
      if (!im.is_object() || !im.contains("id") || !im["id"].is_number_integer())
        throw ParseError(source, 0, "images with an integer \"id\"", snippet(im));
      const long long id = im["id"].get<long long>();
      const long long key = im.contains("frame_id") && im["frame_id"].is_number_integer() ? im["frame_id"].get<long long>() : id;
      order.emplace_back(key, id);
    }
    std::sort(order.begin(), order.end());
    for (const auto& o : order) frame_ids.push_back(o.second);
  } else {
    throw ParseError(source, 1, "a COCO results list or an object with \"images\" and \"annotations\"", snippet(j));
  }
  KeypointFrames out;
  out.model = KeypointModel::Coco17;
  out.source = source;
  out.frames.resize(frame_ids.size());
  std::map<long long, size_t> frame_of;
  for (size_t f = 0; f < frame_ids.size(); ++f) {
    frame_of[frame_ids[f]] = f;
    out.frame_sources.push_back(source + " image_id " + std::to_string(frame_ids[f]));
  }
  for (const auto& a : *annotations) {
    if (!a.is_object() || !a.contains("image_id") || !a["image_id"].is_number_integer())
      throw ParseError(source, 0, "annotations with an integer \"image_id\"", snippet(a));
    const long long id = a["image_id"].get<long long>();
    const auto it = frame_of.find(id);
    if (it == frame_of.end()) throw ParseError(source, 0, "an image_id listed in \"images\"", std::to_string(id));
    if (!a.contains("keypoints")) continue;  // e.g. crowd annotations
    PersonKeypoints p = person_from_triples(a["keypoints"], 17, source, "keypoints of image " + std::to_string(id));
    if (a.contains("score") && a["score"].is_number()) p.score = a["score"].get<double>();
    if (a.contains("track_id") && a["track_id"].is_number_integer()) p.track_id = a["track_id"].get<int>();
    out.frames[it->second].push_back(std::move(p));
  }
  if (out.frames.empty()) throw ParseError(source, 1, "at least one image", "none");
  return out;
}

KeypointFrames read_mediapipe_landmarks(const std::filesystem::path& path, int width, int height) {
  if (width <= 0 || height <= 0) throw InvalidArgument("MediaPipe landmarks need the image size (normalised coordinates)");
  const std::string source = path.string();
  const nlohmann::json j = parse_json_file(path, "MediaPipe landmark JSON");
  const nlohmann::json& list = j.is_object() && j.contains("frames") ? j["frames"] : j;
  if (!list.is_array()) throw ParseError(source, 1, "a list of frames of MediaPipe Pose landmarks", snippet(j));
  KeypointFrames out;
  out.model = KeypointModel::MediaPipe33;
  out.source = source;
  for (size_t f = 0; f < list.size(); ++f) {
    const std::string where = source + " frame " + std::to_string(f);
    const nlohmann::json* marks = &list[f];
    if (marks->is_object()) {
      if (marks->contains("landmarks")) marks = &(*marks)["landmarks"];
      else if (marks->contains("pose_landmarks")) marks = &(*marks)["pose_landmarks"];
      else throw ParseError(source, 0, "frame " + std::to_string(f) + " with \"landmarks\"", snippet(*marks));
    }
    std::vector<PersonKeypoints> people;
    if (!marks->is_null() && !(marks->is_array() && marks->empty())) {
      if (!marks->is_array() || marks->size() != 33)
        throw ParseError(source, 0, "33 landmarks in frame " + std::to_string(f),
                         marks->is_array() ? std::to_string(marks->size()) : snippet(*marks));
      PersonKeypoints p;
      p.u.setZero(33);
      p.v.setZero(33);
      p.confidence.setZero(33);
      for (int i = 0; i < 33; ++i) {
        const auto& m = (*marks)[i];
        if (!m.is_object() || !m.contains("x") || !m.contains("y"))
          throw ParseError(source, 0, "landmark objects with x and y in frame " + std::to_string(f), snippet(m));
        const double x = number(m["x"], where, "landmark x");
        const double y = number(m["y"], where, "landmark y");
        double c = m.contains("visibility") ? number(m["visibility"], where, "landmark visibility") : 1.0;
        if (m.contains("presence")) c = std::min(c, number(m["presence"], where, "landmark presence"));
        if (c <= 0.0) continue;
        p.u[i] = x * width;
        p.v[i] = y * height;
        p.confidence[i] = std::min(c, 1.0);
      }
      p.score = p.confidence.sum();
      people.push_back(std::move(p));
    }
    out.frames.push_back(std::move(people));
    out.frame_sources.push_back(where);
  }
  if (out.frames.empty()) throw ParseError(source, 1, "at least one frame", "none");
  return out;
}

ObservationSequence to_observations(const KeypointFrames& frames, const std::vector<int>& person, const PinholeCamera& camera,
                                    double fps, double min_confidence) {
  if (person.size() != frames.frames.size())
    throw InvalidArgument("to_observations: " + std::to_string(person.size()) + " person indices for " +
                          std::to_string(frames.frames.size()) + " frames");
  const std::vector<std::string>& points = keypoint_model_points(frames.model);
  ObservationSequence obs;
  obs.camera = camera;
  obs.fps = fps;
  obs.joint_set = std::string(observation_joint_set(frames.model));
  std::vector<int> point_of_column;
  for (size_t i = 0; i < points.size(); ++i) {
    if (frames.model == KeypointModel::Body25B) {
      const auto it = body25b_keypoints().find(points[i]);
      if (it == body25b_keypoints().end()) continue;
      obs.joint_names.emplace_back(keypoint_name(it->second));
    } else {
      obs.joint_names.push_back(points[i]);
    }
    point_of_column.push_back(static_cast<int>(i));
  }
  const auto nf = static_cast<Eigen::Index>(frames.frames.size());
  const auto nj = static_cast<Eigen::Index>(point_of_column.size());
  obs.u.setZero(nf, nj);
  obs.v.setZero(nf, nj);
  obs.confidence.setZero(nf, nj);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int p = person[static_cast<size_t>(f)];
    if (p < 0) continue;
    const PersonKeypoints& k = frames.frames[static_cast<size_t>(f)].at(static_cast<size_t>(p));
    if (k.size() != static_cast<int>(points.size()))
      throw InvalidArgument(frames.frame_sources.at(static_cast<size_t>(f)) + ": person with " + std::to_string(k.size()) +
                            " points, expected " + std::to_string(points.size()));
    for (Eigen::Index c = 0; c < nj; ++c) {
      const int i = point_of_column[static_cast<size_t>(c)];
      if (k.confidence[i] <= 0.0 || k.confidence[i] < min_confidence) continue;
      obs.u(f, c) = k.u[i];
      obs.v(f, c) = k.v[i];
      obs.confidence(f, c) = std::clamp(k.confidence[i], 0.0, 1.0);
    }
  }
  obs.source = frames.source;
  obs.validate();
  return obs;
}

}  // namespace priortrack
