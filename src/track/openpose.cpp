#include "priortrack/track/openpose.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "priortrack/core/error.h"

namespace priortrack {

OpenPoseModel parse_openpose_model(const std::string& name) {
  if (name == "auto") return OpenPoseModel::Auto;
  if (name == "body25") return OpenPoseModel::Body25;
  if (name == "body25b") return OpenPoseModel::Body25B;
  if (name == "coco" || name == "coco18") return OpenPoseModel::Coco18;
  throw InvalidArgument("unknown OpenPose model '" + name + "': expected body25, body25b or coco");
}

PinholeCamera default_video_camera(int width, int height) { return guess_camera_from_image_size(width, height); }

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

void undistort_observations(ObservationSequence& obs, const CalibratedCamera& camera) {
  obs.camera = camera.camera;
  if (camera.distortion.is_zero()) return;
  for (int f = 0; f < obs.num_frames(); ++f)
    for (int j = 0; j < obs.num_joints(); ++j) {
      if (!obs.observed(f, j)) continue;
      const Eigen::Vector2d p = camera.undistort_pixel({obs.u(f, j), obs.v(f, j)});
      obs.u(f, j) = p.x();
      obs.v(f, j) = p.y();
    }
}

bool OpenPoseImportOptions::IsValid(std::string* error) const {
  if (!(fps > 0) || !std::isfinite(fps)) return invalid_option(error, "fps must be > 0, found " + number_text(fps));
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return invalid_option(error, "min_confidence must be in [0, 1], found " + number_text(min_confidence));
  return true;
}

ObservationSequence import_openpose(const std::vector<std::filesystem::path>& files, const OpenPoseImportOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("import-openpose: " + why);
  std::optional<KeypointModel> model;
  switch (options.model) {
    case OpenPoseModel::Auto: break;
    case OpenPoseModel::Body25: model = KeypointModel::Body25; break;
    case OpenPoseModel::Body25B: model = KeypointModel::Body25B; break;
    case OpenPoseModel::Coco18: model = KeypointModel::Coco18; break;
  }
  const KeypointFrames frames = read_openpose_frames(files, model);
  const std::vector<int> person = select_person(frames.frames, options.person, frames.source);
  ObservationSequence obs = to_observations(frames, person, options.camera.camera, options.fps, options.min_confidence);
  undistort_observations(obs, options.camera);
  int found = 0;
  for (int p : person) found += p >= 0;
  obs.meta_json = nlohmann::json{{"generator", "priortrack import-openpose"},
                                 {"model", std::string(keypoint_model_name(frames.model))},
                                 {"camera", options.camera.name},
                                 {"undistorted", !options.camera.distortion.is_zero()},
                                 {"frames", files.size()},
                                 {"person_found_frames", found}}
                      .dump();
  return obs;
}

}  // namespace priortrack
