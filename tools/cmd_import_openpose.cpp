// priortrack import-openpose DIR|FILES... [--format openpose|coco-json|mediapipe]
//   [--model body25|body25b|coco] [--camera CAM.json|CALIB.toml|CALIB.yml [--camera-name NAME]
//   | --image-size WxH] [--person X,Y | --person-box X,Y,W,H] [--fps f] --out OBS.json
#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/calibration/calibration.h"
#include "priortrack/core/error.h"
#include "priortrack/track/openpose.h"

#include <nlohmann/json.hpp>

namespace priortrack::cli {
namespace {

struct ImportOptions {
  std::vector<std::string> inputs;
  std::string format = "openpose", camera, camera_name, image_size, model = "auto", person, person_box, out;
  double fps = 30.0, min_confidence = 0.05;
};

CalibratedCamera import_camera(const ImportOptions& o, int fallback_width, int fallback_height) {
  if (!o.camera.empty()) return read_calibrated_camera(o.camera, o.camera_name);
  if (!o.camera_name.empty()) throw InvalidArgument("--camera-name needs --camera CALIB");
  int w = fallback_width, h = fallback_height;
  if (!o.image_size.empty() && (std::sscanf(o.image_size.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0))
    throw InvalidArgument("--image-size: expected WIDTHxHEIGHT, found '" + o.image_size + "'");
  if (w <= 0 || h <= 0) throw InvalidArgument("no --camera: give the video's --image-size WIDTHxHEIGHT");
  CalibratedCamera c;
  c.name = "guessed from the image size";
  c.camera = guess_camera_from_image_size(w, h);
  return c;
}

void run_import(const ImportOptions& o) {
  PersonSelection person;
  if (!o.person.empty() && !o.person_box.empty()) throw InvalidArgument("give --person or --person-box, not both");
  if (!o.person.empty()) person = parse_person_point(o.person, "--person");
  if (!o.person_box.empty()) person = parse_person_box(o.person_box, "--person-box");
  ObservationSequence obs;
  if (o.format == "openpose") {
    std::vector<std::filesystem::path> files;
    for (const auto& in : o.inputs) {
      if (std::filesystem::is_directory(in)) {
        auto more = openpose_frame_files(in);
        files.insert(files.end(), more.begin(), more.end());
      } else {
        files.emplace_back(in);
      }
    }
    OpenPoseImportOptions io;
    io.fps = o.fps;
    io.min_confidence = o.min_confidence;
    io.model = parse_openpose_model(o.model);
    io.person = person;
    io.camera = import_camera(o, 640, 480);
    obs = import_openpose(files, io);
  } else {
    if (o.inputs.size() != 1) throw InvalidArgument("--format " + o.format + " reads one JSON file, found " + std::to_string(o.inputs.size()));
    if (o.model != "auto") throw InvalidArgument("--model applies to --format openpose only");
    const CalibratedCamera cam = import_camera(o, 0, 0);
    const KeypointFrames frames = o.format == "coco-json" ? read_coco_keypoints(o.inputs[0])
                                                          : read_mediapipe_landmarks(o.inputs[0], cam.camera.width, cam.camera.height);
    const std::vector<int> chosen = select_person(frames.frames, person, frames.source);
    obs = to_observations(frames, chosen, cam.camera, o.fps, o.min_confidence);
    undistort_observations(obs, cam);
    obs.meta_json = nlohmann::json{{"generator", "priortrack import-openpose"}, {"format", o.format},
                                   {"model", std::string(keypoint_model_name(frames.model))}, {"camera", cam.name}}
                        .dump();
  }
  write_observations(o.out, obs);
  int seen = 0;
  for (int f = 0; f < obs.num_frames(); ++f) seen += obs.confidence.row(f).maxCoeff() > 0;
  std::cerr << "wrote " << o.out << ": " << obs.num_frames() << " frames x " << obs.num_joints() << " joints (" << obs.joint_set
            << "), person found in " << seen << " frames\n";
}

void add_import(CLI::App& app) {
  auto o = std::make_shared<ImportOptions>();
  auto* sub = app.add_subcommand("import-openpose",
                                 "Convert 2D keypoints (OpenPose per-frame JSON, COCO/PoseTrack JSON, MediaPipe landmarks) into observations");
  sub->add_option("inputs", o->inputs, "folder of OpenPose JSON files or the files in frame order; one file for coco-json / mediapipe")->required();
  sub->add_option("--format", o->format, "openpose (default), coco-json (COCO results / PoseTrack), mediapipe (33 landmarks)")
      ->check(CLI::IsMember({"openpose", "coco-json", "mediapipe"}));
  sub->add_option("--model", o->model, "OpenPose model: body25, body25b or coco (75 values need body25 or body25b)")
      ->check(CLI::IsMember({"auto", "body25", "body25b", "coco"}));
  sub->add_option("--camera", o->camera, "camera JSON, Pose2Sim/AniPose TOML or OpenCV YAML/XML calibration");
  sub->add_option("--camera-name", o->camera_name, "camera of a multi-camera calibration (default: the first)");
  sub->add_option("--image-size", o->image_size, "WIDTHxHEIGHT when no camera is given (focal from a 65 deg diagonal field of view)");
  sub->add_option("--person", o->person, "X,Y: follow the person under this pixel of the first frame with people");
  sub->add_option("--person-box", o->person_box, "X,Y,W,H: follow the person in this box (default: the largest person)");
  sub->add_option("--fps", o->fps, "video frame rate")->check(CLI::PositiveNumber);
  sub->add_option("--min-confidence", o->min_confidence, "points below are missing")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--out", o->out, "observation JSON to write")->required();
  sub->callback([o] { run_import(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("import-openpose", 65, add_import);
}  // namespace priortrack::cli
