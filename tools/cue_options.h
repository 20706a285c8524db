// tools/cue_options.h — the image cues of `track` and `track-video` (thesis ch. 4.3.2-4.4):
// the --cues list, the --background method of background subtraction, and the weights of the
// silhouette, flow and stereo terms, declared once with the library's defaults (TrackerOptions).
#pragma once

#include <CLI/CLI.hpp>
#include <sstream>
#include <string>

#include "priortrack/core/error.h"
#include "priortrack/track/tracker.h"
#include "priortrack/video/background_subtraction.h"

namespace priortrack::cli {

struct CueSelection {
  bool silhouette = false, stereo = false, flow = false;
};

/// "joints[,silhouette][,stereo][,flow]" (joints always; "silhouettes" is accepted too).
/// InvalidArgument naming `command` for an unknown cue.
inline CueSelection parse_cues(const std::string& list, const std::string& command) {
  CueSelection c;
  std::stringstream ss(list);
  std::string cue;
  while (std::getline(ss, cue, ',')) {
    if (cue == "silhouette" || cue == "silhouettes") c.silhouette = true;
    else if (cue == "stereo") c.stereo = true;
    else if (cue == "flow") c.flow = true;
    else if (cue != "joints")
      throw InvalidArgument(command + ": unknown cue '" + cue + "' in --cues (known: joints, silhouette, stereo, flow)");
  }
  return c;
}

/// --background: median, mog2, knn (video/background_subtraction.h) or the path of an image of
/// the empty scene (the Given method).
inline video::BackgroundSubtractionOptions background_options(const std::string& spec) {
  video::BackgroundSubtractionOptions bo;
  if (const auto m = video::parse_background_method(spec)) {
    bo.method = *m;
  } else {
    bo.method = video::BackgroundMethod::Given;
    bo.background = spec;
  }
  return bo;
}

/// The weights of the image terms, TrackerOptions' fields and defaults.
struct CueWeightOptions {
  double silhouette_weight = TrackerOptions{}.silhouette_weight;
  double silhouette_sigma_mm = TrackerOptions{}.silhouette_sigma_mm;
  int silhouette_samples = TrackerOptions{}.silhouette_samples;
  std::string silhouette_sampling =
      TrackerOptions{}.silhouette_sampling == SilhouetteSampling::Thickness ? "thickness" : "uniform";
  double flow_weight = TrackerOptions{}.flow_weight;
  double flow_sigma_px = TrackerOptions{}.flow_sigma_px;
  int flow_points = TrackerOptions{}.flow_points;
  int flow_window_px = TrackerOptions{}.flow_window_px;
  double stereo_weight = TrackerOptions{}.stereo_weight;
  int stereo_points = TrackerOptions{}.stereo_points;
  double stereo_sharpness = TrackerOptions{}.stereo_sharpness;

  void add_to(CLI::App* sub) {
    auto num = [](double v) {
      std::ostringstream s;
      s << v;
      return s.str();
    };
    sub->add_option("--silhouette-weight", silhouette_weight,
                    "weight of the silhouette term per frame and view (default " + num(silhouette_weight) + ")")
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--silhouette-sigma", silhouette_sigma_mm,
                    "sigma_s of the silhouette term, mm: the line-of-sight gap that costs one unit; 0 (default): "
                    "estimated, the RMS of the first pass's silhouette residuals")
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--silhouette-samples", silhouette_samples,
                    "foreground pixels sampled per frame and view (default " + std::to_string(silhouette_samples) + ")")
        ->check(CLI::Range(1, 100000));
    sub->add_option("--silhouette-sampling", silhouette_sampling,
                    std::string("how the silhouette term picks its pixels: thickness (1 / distance to the outline) or uniform "
                                "(the thesis) (default ") +
                        silhouette_sampling + ")")
        ->check(CLI::IsMember({"thickness", "uniform"}));
    sub->add_option("--flow-weight", flow_weight,
                    "weight of the flow (correspondence) term per frame and view (default " + num(flow_weight) + ")")
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--flow-sigma", flow_sigma_px,
                    "sigma_c of the flow term, px (default " + num(flow_sigma_px) + ")")
        ->check(CLI::PositiveNumber);
    sub->add_option("--flow-points", flow_points,
                    "points followed by Lucas-Kanade per frame and view (default " + std::to_string(flow_points) + ")")
        ->check(CLI::Range(1, 100000));
    sub->add_option("--flow-window", flow_window_px,
                    "Lucas-Kanade window of the flow term, px (odd); 0 (default): a body part's radius at the body's depth, "
                    "5 to 21 px")
        ->check([](const std::string& v) {  // the library's own rule (ImageTermOptions::IsValid)
          ImageTermOptions o;
          try {
            o.flow_window_px = std::stoi(v);
          } catch (...) {
            return std::string("expected an integer");
          }
          std::string why;
          return o.IsValid(&why) ? std::string() : why;
        });
    sub->add_option("--stereo-weight", stereo_weight, "weight of the stereo term per frame (default " + num(stereo_weight) + ")")
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--stereo-sharpness", stereo_sharpness,
                    "the body field's sharpness a for the stereo term (default " + num(stereo_sharpness) + "; 0: the volume's own, 4)")
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--stereo-points", stereo_points, "cloud points used per frame (default " + std::to_string(stereo_points) + ")")
        ->check(CLI::Range(1, 100000));
  }

  SilhouetteSampling sampling() const {
    return silhouette_sampling == "uniform" ? SilhouetteSampling::Uniform : SilhouetteSampling::Thickness;
  }

  /// Sets these fields of either tracker's options (the GP tracker's or the PCA motion tracker's).
  void apply(ImageTermOptions* t) const {
    t->silhouette_weight = silhouette_weight;
    t->silhouette_sigma_mm = silhouette_sigma_mm;
    t->silhouette_samples = silhouette_samples;
    t->silhouette_sampling = sampling();
    t->flow_weight = flow_weight;
    t->flow_sigma_px = flow_sigma_px;
    t->flow_points = flow_points;
    t->flow_window_px = flow_window_px;
    t->stereo_weight = stereo_weight;
    t->stereo_points = stereo_points;
    t->stereo_sharpness = stereo_sharpness;
  }
};

}  // namespace priortrack::cli
