// The multi-view checks of the track area (views.h).
#include "views.h"

#include <algorithm>
#include <cmath>

#include "priortrack/core/error.h"

namespace priortrack::detail {

void validate_views(std::span<const ObservationSequence> views, const std::string& who) {
  if (views.empty()) throw InvalidArgument(who + ": expected at least one observation sequence, found none");
  for (const ObservationSequence& o : views) o.validate();
  const ObservationSequence& first = views.front();
  if (first.num_frames() == 0) throw InvalidArgument(who + ": the observations have no frame");
  auto name = [](const ObservationSequence& o) { return o.source.empty() ? std::string("(in memory)") : "'" + o.source + "'"; };
  for (const ObservationSequence& o : views.subspan(1)) {
    if (o.num_frames() != first.num_frames())
      throw InvalidArgument(who + ": the views must have the same frames: " + name(first) + " has " +
                            std::to_string(first.num_frames()) + ", " + name(o) + " has " + std::to_string(o.num_frames()) +
                            " (cut them to a common range first)");
    if (std::abs(o.fps - first.fps) > 1e-6 * first.fps)
      throw InvalidArgument(who + ": the views must have the same frame rate: " + name(first) + " is at " +
                            std::to_string(first.fps) + " frames/s, " + name(o) + " at " + std::to_string(o.fps) +
                            " (resample one first)");
  }
}

Eigen::Vector3d cameras_up(std::span<const ObservationSequence> views) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const ObservationSequence& o : views) up -= o.camera.camera_R_world.row(1).transpose();
  if (up.norm() > 1e-9) return up.normalized();
  return views.empty() ? Eigen::Vector3d::UnitY() : Eigen::Vector3d(-views.front().camera.camera_R_world.row(1).transpose());
}

Eigen::Vector3d world_up(const Eigen::Vector3d& given, std::span<const ObservationSequence> views) {
  return given.norm() > 0 ? Eigen::Vector3d(given.normalized()) : cameras_up(views);
}

int leading_unobserved_frames(const Skeleton& skeleton, std::span<const ObservationSequence> views) {
  const SkeletonKeypoints kp = resolve_keypoints(skeleton);
  std::vector<std::vector<int>> columns(views.size());  // per view: the columns the skeleton has
  for (size_t v = 0; v < views.size(); ++v) {
    const auto keys = views[v].keypoints();
    for (size_t c = 0; c < keys.size(); ++c)
      if (keys[c] && kp.has(*keys[c])) columns[v].push_back(static_cast<int>(c));
  }
  const int n = views.empty() ? 0 : views.front().num_frames();
  for (int f = 0; f < n; ++f) {
    int seen = 0;
    for (size_t v = 0; v < views.size(); ++v)
      for (int c : columns[v]) seen += views[v].observed(f, c);
    if (seen >= 3) return f;
  }
  return n;
}

ObservationSequence drop_leading_frames(const ObservationSequence& o, int lead) {
  ObservationSequence out = o;
  const Eigen::Index rows = o.num_frames() - std::clamp(lead, 0, o.num_frames());
  out.u = o.u.bottomRows(rows);
  out.v = o.v.bottomRows(rows);
  out.confidence = o.confidence.bottomRows(rows);
  if (o.clean_u) out.clean_u = o.clean_u->bottomRows(rows);
  if (o.clean_v) out.clean_v = o.clean_v->bottomRows(rows);
  return out;
}

namespace {
template <class Sequence>
std::vector<Sequence> drop_leading(std::span<const Sequence> sequences, int lead) {
  std::vector<Sequence> out(sequences.begin(), sequences.end());
  for (Sequence& s : out)
    s.frames.erase(s.frames.begin(), s.frames.begin() + std::min<std::ptrdiff_t>(lead, static_cast<std::ptrdiff_t>(s.frames.size())));
  return out;
}
}  // namespace

LaterCues drop_leading_frames(const ImageCues& cues, int lead) {
  return {drop_leading(cues.silhouettes, lead), drop_leading(cues.stereo, lead), drop_leading(cues.frames, lead)};
}

}  // namespace priortrack::detail
