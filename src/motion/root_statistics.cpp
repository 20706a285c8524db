#include "priortrack/motion/root_statistics.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "priortrack/body/kinematics.h"
#include "priortrack/body/rotation.h"
#include "priortrack/core/error.h"

namespace priortrack {

bool RootFrameStatistics::directed(double ratio) const {
  const double speed = mean.norm();
  if (!(speed > 0) || samples < 2) return false;
  const Eigen::Vector3d d = mean / speed;
  const double sd = std::sqrt(std::max(0.0, d.dot(covariance * d)));
  return speed >= ratio * sd;
}

namespace {

std::optional<RootFrameStatistics> statistics_of(const std::vector<Eigen::Vector3d>& u) {
  if (u.size() < 2) return std::nullopt;
  RootFrameStatistics s;
  s.samples = static_cast<int>(u.size());
  for (const Eigen::Vector3d& x : u) s.mean += x;
  s.mean /= static_cast<double>(u.size());
  for (const Eigen::Vector3d& x : u) s.covariance += (x - s.mean) * (x - s.mean).transpose();
  s.covariance /= static_cast<double>(u.size() - 1);
  return s;
}

/// Calls f(world_T_root, frame) for every frame of every motion.
template <typename F>
void for_each_root(const std::vector<Motion>& motions, const char* what, F&& f) {
  for (const Motion& m : motions) {
    if (!m.frames.allFinite()) throw InvalidArgument(std::string(what) + ": non-finite DOFs in " + m.source);
    Kinematics kin(m.skeleton);
    std::vector<Eigen::Isometry3d> frames;
    for (int t = 0; t < m.num_frames(); ++t) {
      kin.forward(m.frames.row(t).transpose(), &frames);
      f(frames[0], t);
    }
  }
}

}  // namespace

std::optional<RootFrameStatistics> root_up_statistics(const std::vector<Motion>& motions, const Eigen::Vector3d& up) {
  if (!(up.norm() > 0) || !up.allFinite()) throw InvalidArgument("root_up_statistics: the up axis must be a non-zero vector");
  const Eigen::Vector3d n = up.normalized();
  std::vector<Eigen::Vector3d> g;
  for_each_root(motions, "root_up_statistics", [&](const Eigen::Isometry3d& T, int) { g.push_back(T.linear().transpose() * n); });
  return statistics_of(g);
}

std::optional<RootFrameStatistics> root_velocity_statistics(const std::vector<Motion>& motions) {
  if (motions.empty()) return std::nullopt;
  const Joint& root = motions.front().skeleton.joint(0);
  bool translates = false;
  for (Channel c : root.channels)
    translates = translates || c == Channel::Xposition || c == Channel::Yposition || c == Channel::Zposition;
  if (!translates) return std::nullopt;
  std::vector<Eigen::Vector3d> u;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for_each_root(motions, "root_velocity_statistics", [&](const Eigen::Isometry3d& T, int t) {
    if (t > 0) u.push_back(T.linear().transpose() * (T.translation() - previous));
    previous = T.translation();
  });
  return statistics_of(u);
}

std::string root_statistics_json(const RootFrameStatistics& s) {
  nlohmann::json j;
  j["mean"] = {s.mean.x(), s.mean.y(), s.mean.z()};
  nlohmann::json cov = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) cov.push_back({s.covariance(r, 0), s.covariance(r, 1), s.covariance(r, 2)});
  j["covariance"] = cov;
  j["samples"] = s.samples;
  return j.dump();
}

std::optional<RootFrameStatistics> root_turn_statistics(const std::vector<Motion>& motions) {
  std::vector<Eigen::Vector3d> w;
  Eigen::Matrix3d previous = Eigen::Matrix3d::Identity();
  for_each_root(motions, "root_turn_statistics", [&](const Eigen::Isometry3d& T, int t) {
    if (t > 0) w.push_back(so3_log(Eigen::Matrix3d(previous.transpose() * T.linear())));
    previous = T.linear();
  });
  return statistics_of(w);
}

std::vector<std::pair<std::string, std::string>> root_statistics_members(const std::vector<Motion>& motions,
                                                                         const Eigen::Vector3d& up) {
  std::vector<std::pair<std::string, std::string>> out;
  if (const auto v = root_velocity_statistics(motions)) out.emplace_back("root_velocity", root_statistics_json(*v));
  if (const auto g = root_up_statistics(motions, up)) out.emplace_back("root_up", root_statistics_json(*g));
  if (const auto w = root_turn_statistics(motions)) out.emplace_back("root_turn", root_statistics_json(*w));
  return out;
}

std::optional<RootFrameStatistics> parse_root_statistics(const std::string& extra_json, const std::string& key,
                                                         const std::string& source) {
  const nlohmann::json extra = nlohmann::json::parse(extra_json.empty() ? "{}" : extra_json, nullptr, false);
  if (extra.is_discarded() || !extra.is_object() || !extra.contains(key)) return std::nullopt;
  const nlohmann::json& j = extra[key];
  const std::string expected = "extra." + key + " {\"mean\": [3 numbers], \"covariance\": [3 x 3 numbers], \"samples\": n >= 2}";
  auto number = [&](const nlohmann::json& v) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) throw ParseError(source, 0, expected, v.dump());
    return v.get<double>();
  };
  if (!j.is_object() || !j.contains("mean") || !j.contains("covariance") || !j.contains("samples") ||
      !j["mean"].is_array() || j["mean"].size() != 3 || !j["covariance"].is_array() || j["covariance"].size() != 3 ||
      !j["samples"].is_number_integer())
    throw ParseError(source, 0, expected, j.dump());
  RootFrameStatistics s;
  for (int i = 0; i < 3; ++i) {
    s.mean(i) = number(j["mean"][static_cast<size_t>(i)]);
    const nlohmann::json& row = j["covariance"][static_cast<size_t>(i)];
    if (!row.is_array() || row.size() != 3) throw ParseError(source, 0, expected, j.dump());
    for (int c = 0; c < 3; ++c) s.covariance(i, c) = number(row[static_cast<size_t>(c)]);
  }
  s.samples = j["samples"].get<int>();
  if (s.samples < 2) throw ParseError(source, 0, expected, j.dump());
  return s;
}

}  // namespace priortrack
