#include "priortrack/track/multi_prior.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "priortrack/core/error.h"

namespace priortrack {

bool MultiPriorOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (segment_frames < 2) return fail("segment_frames must be >= 2");
  if (!(switch_margin >= 0) || !(switch_margin < 1)) return fail("switch_margin must be in [0, 1)");
  return true;
}

ObservationSequence slice_observations(const ObservationSequence& obs, int start, int end) {
  if (start < 0 || end > obs.num_frames() || start >= end)
    throw InvalidArgument("slice_observations: frames [" + std::to_string(start) + ", " + std::to_string(end) +
                          ") are outside the " + std::to_string(obs.num_frames()) + " frames of " + obs.source);
  ObservationSequence out = obs;
  const int n = end - start;
  out.u = obs.u.middleRows(start, n);
  out.v = obs.v.middleRows(start, n);
  out.confidence = obs.confidence.middleRows(start, n);
  if (obs.clean_u) out.clean_u = Eigen::MatrixXd(obs.clean_u->middleRows(start, n));
  if (obs.clean_v) out.clean_v = Eigen::MatrixXd(obs.clean_v->middleRows(start, n));
  return out;
}

namespace {

double segment_score(const TrackResult& r, int from, int to, double failed_px) {
  double sum = 0;
  int n = 0;
  for (int f = from; f < to && f < static_cast<int>(r.frames.size()); ++f) {
    const FrameReport& fr = r.frames[static_cast<size_t>(f)];
    if (!fr.tracked || fr.observed == 0) continue;
    sum += fr.failed || !std::isfinite(fr.reprojection_px) ? failed_px : fr.reprojection_px;
    ++n;
  }
  return n ? sum / n : std::numeric_limits<double>::infinity();
}

}  // namespace

MultiPriorResult track_multi(const std::vector<TrackingPrior>& priors, const ObservationSequence& obs,
                             const TrackerOptions& options, const MultiPriorOptions& multi, const TrackProgress& progress) {
  std::string why;
  if (!multi.IsValid(&why)) throw InvalidArgument("track (several priors): " + why);
  if (priors.empty()) throw InvalidArgument("track (several priors): no prior given");
  obs.validate();
  if (obs.num_frames() == 0) throw InvalidArgument("track: the observations have no frame");
  const auto t0 = std::chrono::steady_clock::now();

  // One calibration (sigma_e, proportions) with the first prior, shared by all.
  const TrackResult calibration = track(priors[0], obs, options);
  const Skeleton& body = calibration.motion.skeleton;
  std::vector<TrackingPrior> scaled = priors;
  for (size_t m = 0; m < priors.size(); ++m) {
    try {
      scaled[m].layout = std::make_shared<const PoseLayout>(priors[m].layout->with_skeleton(body));
    } catch (const InvalidArgument&) {
      throw InvalidArgument("track (several priors): prior " + std::to_string(m + 1) + " (" + priors[m].model_type +
                            ", skeleton '" + priors[m].skeleton().name +
                            "') does not share the skeleton structure of the first prior ('" + priors[0].skeleton().name + "')");
    }
  }
  TrackerOptions fixed = options;
  fixed.sigma_e = calibration.sigma_e;
  fixed.estimate_proportions = false;
  fixed.estimate_style = false;  // calibrated once above; every segment run is a single pass

  MultiPriorResult out;
  TrackResult& result = out.result;
  result.motion.skeleton = body;
  result.motion.frame_time = 1.0 / obs.fps;
  result.motion.source = "priortrack track (" + std::to_string(priors.size()) + " priors)";
  result.motion.frames.resize(obs.num_frames(), body.num_dofs());
  result.frames.assign(static_cast<size_t>(obs.num_frames()), FrameReport{});
  result.sigma_e = calibration.sigma_e;
  result.sigma_e_first = calibration.sigma_e_first;
  result.sigma_e_per_view = calibration.sigma_e_per_view;
  result.sigma_e_first_per_view = calibration.sigma_e_first_per_view;
  result.proportions = calibration.proportions;
  result.proportions_estimated = calibration.proportions_estimated;
  result.proportion_batch = calibration.proportion_batch;
  result.passes = calibration.passes;
  result.frame_step = calibration.frame_step;
  out.model_of_frame.assign(static_cast<size_t>(obs.num_frames()), 0);

  const int overlap = std::max(1, options.window) * std::max(1, calibration.frame_step);
  const double failed_px = options.sigma_e_max;
  int current = -1;
  for (int a = 0; a < obs.num_frames(); a += multi.segment_frames) {
    const int b = std::min(obs.num_frames(), a + multi.segment_frames);
    const int start = a == 0 ? 0 : std::max(0, a - overlap);
    const ObservationSequence slice = slice_observations(obs, start, b);
    MultiPriorSegment seg;
    seg.start = a;
    seg.end = b;
    std::vector<std::optional<TrackResult>> runs(priors.size());
    for (size_t m = 0; m < priors.size(); ++m) {
      TrackerOptions o = fixed;
      if (a > 0) {
        Motion init;
        init.skeleton = body;
        init.frame_time = result.motion.frame_time;
        init.frames = result.motion.frames.middleRows(start, a - start);
        o.initial_motion = init;
      }
      double score = std::numeric_limits<double>::infinity();
      try {
        runs[m] = track(scaled[m], slice, o);
        score = segment_score(*runs[m], a - start, b - start, failed_px);
      } catch (const InvalidArgument&) {
        runs[m].reset();  // e.g. too few joints in the segment's first frame: this model cannot start
      }
      seg.scores_px.push_back(score);
    }
    int best = 0;
    for (size_t m = 1; m < priors.size(); ++m)
      if (seg.scores_px[m] < seg.scores_px[static_cast<size_t>(best)]) best = static_cast<int>(m);
    if (current < 0 || !runs[static_cast<size_t>(current)] ||
        seg.scores_px[static_cast<size_t>(best)] < (1.0 - multi.switch_margin) * seg.scores_px[static_cast<size_t>(current)])
      current = best;
    if (!runs[static_cast<size_t>(current)])
      throw InvalidArgument("track (several priors): no prior could track frames [" + std::to_string(a) + ", " +
                            std::to_string(b) + ") of " + obs.source);
    const TrackResult& chosen = *runs[static_cast<size_t>(current)];
    seg.model = current;
    for (int f = a; f < b; ++f) {
      result.motion.frames.row(f) = chosen.motion.frames.row(f - start);
      result.frames[static_cast<size_t>(f)] = chosen.frames[static_cast<size_t>(f - start)];
      out.model_of_frame[static_cast<size_t>(f)] = current;
      if (progress) progress(f, obs.num_frames(), result.frames[static_cast<size_t>(f)]);
    }
    out.segments.push_back(std::move(seg));
  }
  for (const auto& r : result.frames) result.failed_frames += r.failed;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.calibration_seconds = calibration.seconds;
  return out;
}

std::string multi_track_report_json(const MultiPriorResult& r, const std::vector<TrackingPrior>& priors,
                                    const std::vector<std::string>& names, const TrackerOptions& options) {
  nlohmann::json j = nlohmann::json::parse(track_report_json(r.result, priors.at(0), options));
  j["prior"] = "several";
  j["models"] = names;
  nlohmann::json segs = nlohmann::json::array();
  for (const MultiPriorSegment& s : r.segments) {
    nlohmann::json scores = nlohmann::json::array();
    for (double v : s.scores_px) scores.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr));
    segs.push_back({{"start", s.start}, {"end", s.end}, {"model", s.model}, {"scores_px", scores}});
  }
  j["segments"] = segs;
  j["model_of_frame"] = r.model_of_frame;
  return j.dump(2);
}

}  // namespace priortrack
