// priortrack view --motion RESULT.bvh [--motion M2 ...] [--truth TRUTH.bvh] [--obs OBS.json]
//   [--video V.mp4] [--model MODEL] [--latent-csv LATENT.csv] [--side-by-side] --out view.html
// — one self-contained HTML page with a three.js 3D view of the motions (track/viewer.h).
#include <fstream>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/sgplvm.h"
#include "priortrack/track/viewer.h"

namespace priortrack::cli {
namespace {

struct ViewOptions {
  std::vector<std::string> motions;
  std::string truth, obs, video, model, latent_csv, out, title;
  bool side_by_side = false;
  MotionInputOptions input;
};

// The tracked latent path written by `track --latent-csv`: a header "frame,x0,x1,..." then one
// row per frame.
Eigen::MatrixXd read_latent_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open latent CSV '" + path + "'");
  std::string line;
  int line_number = 0;
  std::vector<std::vector<double>> rows;
  size_t columns = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (line_number == 1) {
      if (cells.size() < 2 || cells[0] != "frame")
        throw ParseError(path, line_number, "a header 'frame,x0,x1,...'", priortrack::quoted(line));
      columns = cells.size();
      continue;
    }
    if (cells.size() != columns)
      throw ParseError(path, line_number, std::to_string(columns) + " comma-separated values", std::to_string(cells.size()));
    std::vector<double> row;
    for (size_t c = 1; c < cells.size(); ++c) {
      try {
        size_t used = 0;
        row.push_back(std::stod(cells[c], &used));
        if (used != cells[c].size()) throw std::invalid_argument(cells[c]);
      } catch (const std::logic_error&) {
        throw ParseError(path, line_number, "a number", priortrack::quoted(cells[c]));
      }
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw ParseError(path, line_number, "at least one latent row after the header", "none");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(columns - 1));
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t c = 0; c + 1 < columns; ++c) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) = rows[i][c];
  return m;
}

void run_view(const ViewOptions& o) {
  if (o.motions.empty() && o.truth.empty()) throw InvalidArgument("view: expected --motion FILE (or --truth FILE), found none");
  ViewerInput in;
  for (const std::string& file : o.motions) in.motions.push_back({std::filesystem::path(file).filename().string(), o.input.load(file), ""});
  if (!o.truth.empty()) {
    in.truth_index = static_cast<int>(in.motions.size());
    in.motions.push_back({std::filesystem::path(o.truth).filename().string(), o.input.load(o.truth), ""});
  }
  if (!o.obs.empty()) in.observations = read_observations(o.obs);
  if (!o.video.empty()) {
    if (!std::filesystem::exists(o.video)) throw IoError("view: video '" + o.video + "' not found");
    if (!in.observations) throw InvalidArgument("view: --video needs --obs (the camera of the video's view)");
    in.video = o.video;
  }
  if (!o.model.empty()) {
    const std::string type = gp::model_file_type(o.model);
    if (type == "gpdm" || type == "bgpdm") {
      const gp::Gpdm model = gp::Gpdm::load(o.model);
      in.training_latent = model.latent_positions();
      in.training_sequence_lengths = model.sequence_lengths();
    } else if (type == "sgplvm") {
      const gp::Sgplvm model = gp::Sgplvm::load(o.model);
      in.training_latent = model.latent_positions();
      in.training_sequence_lengths = model.sequence_lengths();
    } else {
      throw ParseError(o.model, 0, "a GP prior model (sgplvm, gpdm or bgpdm) for the latent inset", "model type '" + type + "'");
    }
  }
  if (!o.latent_csv.empty()) {
    if (!in.training_latent) throw InvalidArgument("view: --latent-csv needs --model (the latent space it lies in)");
    in.tracked_latent = read_latent_csv(o.latent_csv);
  }
  in.title = o.title.empty() ? "priortrack: " + std::filesystem::path(in.motions.front().label).string() : o.title;
  in.side_by_side = o.side_by_side;
  write_viewer_html(o.out, in);
  std::cout << "wrote " << o.out << " (" << in.motions.size() << " motion(s)" << (in.observations ? ", observations" : "")
            << (in.training_latent ? ", latent space" : "") << "); open it in a browser\n";
}

void add_view(CLI::App& app) {
  auto o = std::make_shared<ViewOptions>();
  auto* sub = app.add_subcommand("view", "Write a self-contained 3D viewer page (three.js) of motions, observations and a prior");
  sub->add_option("--motion", o->motions, "motion to show (BVH, AMC, FILE:START:END); repeat for several");
  sub->add_option("--truth", o->truth, "ground-truth motion: shown in green, per-frame error of the others against it");
  sub->add_option("--obs", o->obs, "observation JSON: 2D points in the camera's view");
  sub->add_option("--video", o->video, "video of the observations: background of the camera view (linked, not embedded)");
  sub->add_option("--model", o->model, "prior model: its latent training trajectory in an inset");
  sub->add_option("--latent-csv", o->latent_csv, "tracked latent path (track --latent-csv) drawn in the inset");
  sub->add_option("--title", o->title, "page title");
  sub->add_flag("--side-by-side", o->side_by_side, "start with the skeletons side by side instead of overlaid");
  sub->add_option("--out", o->out, "HTML file to write")->required();
  o->input.add_to(sub);
  sub->callback([o] { run_view(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("view", 95, add_view);
}  // namespace priortrack::cli
