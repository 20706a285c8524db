// The self-contained 3D viewer page (track/viewer.h).
#include "priortrack/track/viewer.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/normalize.h"
#include "priortrack/track/evaluation.h"
#include "track/viewer_assets.h"

namespace priortrack {
namespace {

constexpr const char* kPalette[] = {"#e8453c", "#3b82f6", "#f59e0b", "#a855f7", "#14b8a6", "#ec4899"};
constexpr const char* kTruthColor = "#22c55e";

std::string base64(std::string_view bytes) {
  static constexpr char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned n = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += table[(n >> 6) & 63];
    out += table[n & 63];
  }
  if (i < bytes.size()) {
    unsigned n = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// Rounded to 0.1 mm / 1e-4: the page stays small and the numbers exact enough to see.
double round_to(double v, double step) { return std::isfinite(v) ? std::round(v / step) * step : 0.0; }

nlohmann::json motion_json(const ViewerMotion& vm, const std::string& color) {
  const Motion& m = vm.motion;
  const Skeleton& s = m.skeleton;
  nlohmann::json j;
  j["label"] = vm.label.empty() ? m.source : vm.label;
  j["color"] = color;
  j["fps"] = m.fps();
  j["frames"] = m.num_frames();
  std::vector<int> parents;
  std::vector<std::string> names;
  for (const Joint& joint : s.joints()) {
    parents.push_back(joint.parent);
    names.push_back(joint.name);
  }
  j["parents"] = parents;
  j["names"] = names;
  const Kinematics kin(s);
  std::vector<double> flat;
  flat.reserve(static_cast<size_t>(m.num_frames()) * s.num_joints() * 3);
  for (int f = 0; f < m.num_frames(); ++f) {
    const Eigen::Matrix3Xd p = kin.positions(m.frame(f));
    for (int k = 0; k < p.cols(); ++k)
      for (int c = 0; c < 3; ++c) flat.push_back(round_to(p(c, k), 0.1));
  }
  j["positions"] = std::move(flat);
  return j;
}

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> r;
    for (Eigen::Index c = 0; c < m.cols(); ++c) r.push_back(round_to(m(i, c), 1e-4));
    rows.push_back(std::move(r));
  }
  return rows;
}

nlohmann::json observations_json(const ObservationSequence& o) {
  nlohmann::json j;
  const PinholeCamera& c = o.camera;
  std::vector<double> R;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) R.push_back(c.camera_R_world(r, k));
  j["camera"] = {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"width", c.width}, {"height", c.height},
                 {"R", R}, {"t", {c.camera_t_world.x(), c.camera_t_world.y(), c.camera_t_world.z()}}};
  j["fps"] = o.fps;
  j["frames"] = o.num_frames();
  j["joints"] = o.joint_names;
  std::vector<double> flat;  // u, v, c per frame and joint; missing points have c = 0
  flat.reserve(static_cast<size_t>(o.num_frames()) * o.num_joints() * 3);
  for (int f = 0; f < o.num_frames(); ++f)
    for (int k = 0; k < o.num_joints(); ++k) {
      flat.push_back(round_to(o.u(f, k), 0.01));
      flat.push_back(round_to(o.v(f, k), 0.01));
      flat.push_back(round_to(o.confidence(f, k), 0.001));
    }
  j["points"] = std::move(flat);
  return j;
}

// Replaces every @NAME@ of the template by its value (one pass: values are never scanned).
std::string substitute(std::string_view tmpl, const std::vector<std::pair<std::string, std::string_view>>& values) {
  std::string out;
  size_t pos = 0;
  while (pos < tmpl.size()) {
    const size_t at = tmpl.find('@', pos);
    if (at == std::string_view::npos) break;
    bool replaced = false;
    for (const auto& [name, value] : values) {
      const std::string token = "@" + name + "@";
      if (tmpl.compare(at, token.size(), token) == 0) {
        out.append(tmpl.substr(pos, at - pos));
        out.append(value);
        pos = at + token.size();
        replaced = true;
        break;
      }
    }
    if (!replaced) {
      out.append(tmpl.substr(pos, at + 1 - pos));
      pos = at + 1;
    }
  }
  out.append(tmpl.substr(pos));
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string viewer_html_with_video(const ViewerInput& in, const std::string& video) {
  if (!viewer_available())
    throw InvalidArgument(
        "view: three.js is not part of this build: run `npm ci` in viewer/ (scripts/setup.sh does) and rebuild");
  if (in.motions.empty()) throw InvalidArgument("view: expected at least one motion, found none");
  const int n = static_cast<int>(in.motions.size());
  if (in.truth_index < -1 || in.truth_index >= n)
    throw InvalidArgument("view: truth index " + std::to_string(in.truth_index) + " outside the " + std::to_string(n) +
                          " motions");
  nlohmann::json data;
  data["format"] = "priortrack-viewer";
  data["version"] = 1;
  data["title"] = in.title;
  const Eigen::Vector3d up = detect_up_axis(in.motions.front().motion);
  data["up"] = {up.x(), up.y(), up.z()};
  data["side_by_side"] = in.side_by_side;
  data["truth"] = in.truth_index;
  nlohmann::json motions = nlohmann::json::array();
  int palette = 0;
  for (int i = 0; i < n; ++i) {
    const ViewerMotion& vm = in.motions[static_cast<size_t>(i)];
    if (vm.motion.num_frames() < 1) throw InvalidArgument("view: motion '" + vm.label + "' has no frames");
    std::string color = vm.color;
    if (color.empty()) color = i == in.truth_index ? kTruthColor : kPalette[palette++ % 6];
    nlohmann::json mj = motion_json(vm, color);
    const Motion* truth = in.truth_index >= 0 ? &in.motions[static_cast<size_t>(in.truth_index)].motion : nullptr;
    // Frame i against truth frame i: only for motions at the truth's rate (others show none).
    if (truth && i != in.truth_index && std::abs(vm.motion.fps() - truth->fps()) <= 1e-6 * truth->fps()) {
      const Motion compared = vm.motion.num_frames() > truth->num_frames() ? vm.motion.slice(0, truth->num_frames()) : vm.motion;
      const Evaluation e = evaluate_motion(*truth, compared);
      std::vector<double> per_frame;
      for (const FrameError& fe : e.per_frame) per_frame.push_back(round_to(fe.mpjpe_mm, 0.01));
      mj["error_mm"] = per_frame;
      mj["mpjpe_mm"] = e.mpjpe_mm;
    }
    motions.push_back(std::move(mj));
  }
  data["motions"] = std::move(motions);
  if (in.observations) data["observations"] = observations_json(*in.observations);
  if (!video.empty()) data["video"] = video;
  if (in.training_latent) {
    const Eigen::MatrixXd& X = *in.training_latent;
    long total = 0;
    for (int l : in.training_sequence_lengths) total += l;
    if (!in.training_sequence_lengths.empty() && total != X.rows())
      throw InvalidArgument("view: training sequence lengths sum to " + std::to_string(total) + ", expected the " +
                            std::to_string(X.rows()) + " latent positions");
    data["latent"] = {{"training", matrix_json(X)},
                      {"lengths", in.training_sequence_lengths.empty() ? std::vector<int>{static_cast<int>(X.rows())}
                                                                       : in.training_sequence_lengths}};
    if (in.tracked_latent) {
      if (in.tracked_latent->cols() != X.cols())
        throw InvalidArgument("view: tracked latent has " + std::to_string(in.tracked_latent->cols()) +
                              " dimensions, expected the prior's " + std::to_string(X.cols()));
      data["latent"]["tracked"] = matrix_json(*in.tracked_latent);
    }
  }
  std::string json = data.dump();
  // "</" only occurs inside JSON strings, where "<\/" means the same: the script element stays closed.
  for (size_t p = json.find("</"); p != std::string::npos; p = json.find("</", p + 3)) json.replace(p, 2, "<\\/");
  const std::string core = base64(detail::viewer_three_core_js());
  const std::string module = base64(detail::viewer_three_module_js());
  const std::string title = html_escape(in.title);
  return substitute(detail::viewer_page_template(), {{"TITLE", title},
                                                     {"THREE_REVISION", detail::viewer_three_version()},
                                                     {"THREE_CORE_B64", core},
                                                     {"THREE_MODULE_B64", module},
                                                     {"DATA_JSON", json},
                                                     {"APP_JS", detail::viewer_app_js()}});
}

}  // namespace

bool viewer_available() { return !detail::viewer_three_core_js().empty() && !detail::viewer_three_module_js().empty(); }

std::string viewer_html(const ViewerInput& input) { return viewer_html_with_video(input, input.video); }

void write_viewer_html(const std::filesystem::path& path, const ViewerInput& input) {
  std::string video = input.video;
  if (!video.empty()) {
    std::error_code ec;
    const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
    const std::filesystem::path rel = std::filesystem::relative(std::filesystem::absolute(video), folder, ec);
    if (!ec && !rel.empty()) video = rel.generic_string();
  }
  write_file_atomic(path, viewer_html_with_video(input, video));
}

}  // namespace priortrack

namespace priortrack {

ViewerInput track_viewer_input(const TrackResult& result, const TrackingPrior& prior, const ObservationSequence& observations,
                               const std::string& label, const std::string& video, const Motion* truth) {
  ViewerInput in;
  in.motions.push_back({label, result.motion, ""});
  if (truth) {
    in.truth_index = 1;
    in.motions.push_back({"truth", *truth, ""});
  }
  in.observations = observations;
  in.video = video;
  if (prior.pose && prior.latent_dim() > 0) {
    in.training_latent = prior.pose->latent_positions();
    if (result.latent.rows() > 0 && result.latent.cols() == prior.latent_dim()) in.tracked_latent = result.latent;
  }
  in.title = "priortrack: " + label + " (" + prior.model_type + " prior)";
  return in;
}

std::filesystem::path track_view_path(const std::filesystem::path& bvh) {
  std::filesystem::path p = bvh;
  p.replace_extension(".view.html");
  return p;
}

}  // namespace priortrack
