// priortrack import-openpose DIR|FILES... [--camera CAM.json | --image-size WxH] [--fps f] --out OBS.json
#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/track/openpose.h"

namespace priortrack::cli {
namespace {

struct ImportOptions {
  std::vector<std::string> inputs;
  std::string camera, image_size = "640x480", model = "auto", out;
  double fps = 30.0, min_confidence = 0.05;
};

void run_import(const ImportOptions& o) {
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
  io.model = o.model == "body25" ? OpenPoseModel::Body25 : o.model == "coco" ? OpenPoseModel::Coco18 : OpenPoseModel::Auto;
  if (!o.camera.empty()) {
    io.camera = read_camera(o.camera);
  } else {
    int w = 0, h = 0;
    if (std::sscanf(o.image_size.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0)
      throw InvalidArgument("--image-size: expected WIDTHxHEIGHT, found '" + o.image_size + "'");
    io.camera = default_video_camera(w, h);
  }
  const ObservationSequence obs = import_openpose(files, io);
  write_observations(o.out, obs);
  std::cerr << "wrote " << o.out << ": " << obs.num_frames() << " frames x " << obs.num_joints() << " joints\n";
}

void add_import(CLI::App& app) {
  auto o = std::make_shared<ImportOptions>();
  auto* sub = app.add_subcommand("import-openpose", "Convert OpenPose per-frame JSON (BODY_25 or COCO) into observations");
  sub->add_option("inputs", o->inputs, "folder of OpenPose JSON files, or the files in frame order")->required();
  sub->add_option("--camera", o->camera, "camera JSON of the video");
  sub->add_option("--image-size", o->image_size, "WIDTHxHEIGHT when no camera is given (focal = width)");
  sub->add_option("--model", o->model, "auto (default), body25 or coco")->check(CLI::IsMember({"auto", "body25", "coco"}));
  sub->add_option("--fps", o->fps, "video frame rate")->check(CLI::PositiveNumber);
  sub->add_option("--min-confidence", o->min_confidence, "points below are missing")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--out", o->out, "observation JSON to write")->required();
  sub->callback([o] { run_import(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("import-openpose", 65, add_import);
}  // namespace priortrack::cli
