// priortrack plot --model MODEL --out latent.png [--all-pairs] [--slice] [--size px] [--no-links]
//
// The latent space of an sgplvm / gpdm / bgpdm model as a PNG (gp/latent_plot.h; figs. 5.3,
// 5.9, 6.2-6.4): background v(x) = -(D/2) ln sigma^2(x) - |x|^2/2 (bright = likely poses),
// training latent positions as crosses (active set blue, the others magenta), consecutive
// poses of each sequence linked in green and jumps (> 5x the median step) in red. For d >= 3
// the first two axes are drawn with the third maximised over (--slice: held at its mean), or
// all three axis pairs side by side with --all-pairs.
#include <iostream>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/latent_plot.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/sequences.h"
#include "priortrack/gp/sgplvm.h"

namespace priortrack::cli {
namespace {

struct PlotOptions {
  std::string model, out;
  bool all_pairs = false, slice = false, no_links = false;
  int size = 400;
};

void run_plot(const PlotOptions& o) {
  gp::LatentPlotOptions p;
  p.panel_width = o.size;
  p.panel_height = o.size;
  p.all_pairs = o.all_pairs;
  p.hidden_axes = o.slice ? gp::HiddenAxes::kSliceAtMean : gp::HiddenAxes::kMaxOver;
  p.draw_links = !o.no_links;
  std::string why;
  if (!p.IsValid(&why)) throw InvalidArgument("plot: " + why);
  const std::string type = gp::model_file_type(o.model);
  int jumps = 0, d = 0, n = 0;
  const auto draw = [&](const auto& model) {
    d = model.latent_dim();
    n = model.size();
    if (d < 2) throw InvalidArgument("plot: " + o.model + " has a " + std::to_string(d) + "-D latent space; plots need d >= 2");
    if (o.all_pairs && d < 3) throw InvalidArgument("plot: --all-pairs needs d >= 3, " + o.model + " has d = " + std::to_string(d));
    gp::write_latent_plot(o.out, model, p);
    jumps = gp::count_jumps(model.latent_positions(), model.sequence_lengths());
  };
  if (type == "sgplvm")
    draw(gp::Sgplvm::load(o.model));
  else if (type == "gpdm" || type == "bgpdm")
    draw(gp::Gpdm::load(o.model));
  else
    throw InvalidArgument("plot: " + o.model + " holds a '" + type +
                          "' model; plot draws the latent space of sgplvm, gpdm and bgpdm models");
  std::cout << "wrote " << o.out << ": " << type << " latent space, d = " << d << ", " << n << " training poses, " << jumps
            << " jump(s)\n";
}

void add_plot(CLI::App& app) {
  auto o = std::make_shared<PlotOptions>();
  auto* sub = app.add_subcommand("plot", "Draw the latent space of a GP prior model (PNG)");
  sub->add_option("--model", o->model, "sgplvm / gpdm / bgpdm model file")->required();
  sub->add_option("--out", o->out, "PNG file to write")->required();
  sub->add_flag("--all-pairs", o->all_pairs, "d >= 3: draw the axis pairs (0,1), (0,2), (1,2) side by side");
  sub->add_flag("--slice", o->slice, "d >= 3: hold the hidden coordinate at its mean instead of maximising over it");
  sub->add_flag("--no-links", o->no_links, "do not draw the temporal links between consecutive poses");
  sub->add_option("--size", o->size, "panel width and height in pixels (default 400)")->check(CLI::Range(64, 4096));
  sub->callback([o] { run_plot(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("plot", 54, add_plot);
}  // namespace priortrack::cli
