#include "priortrack/motion/root_velocity.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "priortrack/body/kinematics.h"
#include "priortrack/core/error.h"

namespace priortrack {

bool RootVelocityStatistics::directed(double ratio) const {
  const double speed = mean.norm();
  if (!(speed > 0) || samples < 2) return false;
  const Eigen::Vector3d d = mean / speed;
  const double sd = std::sqrt(std::max(0.0, d.dot(covariance * d)));
  return speed >= ratio * sd;
}

std::optional<RootVelocityStatistics> root_velocity_statistics(const std::vector<Motion>& motions) {
  if (motions.empty()) return std::nullopt;
  const Joint& root = motions.front().skeleton.joint(0);
  bool translates = false;
  for (Channel c : root.channels)
    translates = translates || c == Channel::Xposition || c == Channel::Yposition || c == Channel::Zposition;
  if (!translates) return std::nullopt;
  std::vector<Eigen::Vector3d> u;
  for (const Motion& m : motions) {
    if (!m.frames.allFinite()) throw InvalidArgument("root_velocity_statistics: non-finite DOFs in " + m.source);
    Kinematics kin(m.skeleton);
    std::vector<Eigen::Isometry3d> frames;
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    for (int f = 0; f < m.num_frames(); ++f) {
      kin.forward(m.frames.row(f).transpose(), &frames);
      const Eigen::Vector3d p = frames[0].translation();
      if (f > 0) u.push_back(frames[0].linear().transpose() * (p - previous));
      previous = p;
    }
  }
  if (u.size() < 2) return std::nullopt;
  RootVelocityStatistics s;
  s.samples = static_cast<int>(u.size());
  for (const Eigen::Vector3d& x : u) s.mean += x;
  s.mean /= static_cast<double>(u.size());
  for (const Eigen::Vector3d& x : u) s.covariance += (x - s.mean) * (x - s.mean).transpose();
  s.covariance /= static_cast<double>(u.size() - 1);
  return s;
}

std::string root_velocity_json(const RootVelocityStatistics& s) {
  nlohmann::json j;
  j["mean"] = {s.mean.x(), s.mean.y(), s.mean.z()};
  nlohmann::json cov = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) cov.push_back({s.covariance(r, 0), s.covariance(r, 1), s.covariance(r, 2)});
  j["covariance"] = cov;
  j["samples"] = s.samples;
  return j.dump();
}

std::optional<RootVelocityStatistics> parse_root_velocity(const std::string& extra_json, const std::string& source) {
  const nlohmann::json extra = nlohmann::json::parse(extra_json.empty() ? "{}" : extra_json, nullptr, false);
  if (extra.is_discarded() || !extra.is_object() || !extra.contains("root_velocity")) return std::nullopt;
  const nlohmann::json& j = extra["root_velocity"];
  const std::string expected = "extra.root_velocity {\"mean\": [3 numbers], \"covariance\": [3 x 3 numbers], \"samples\": n >= 2}";
  auto number = [&](const nlohmann::json& v) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) throw ParseError(source, 0, expected, v.dump());
    return v.get<double>();
  };
  if (!j.is_object() || !j.contains("mean") || !j.contains("covariance") || !j.contains("samples") ||
      !j["mean"].is_array() || j["mean"].size() != 3 || !j["covariance"].is_array() || j["covariance"].size() != 3 ||
      !j["samples"].is_number_integer())
    throw ParseError(source, 0, expected, j.dump());
  RootVelocityStatistics s;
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
