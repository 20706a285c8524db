#include "priortrack/motion/root_statistics.h"

#include <Eigen/SVD>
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

std::vector<std::pair<std::string, std::string>> root_statistics_members(const std::vector<Motion>& motions,
                                                                         const Eigen::Vector3d& up, const Eigen::MatrixXd& poses) {
  std::vector<std::pair<std::string, std::string>> out = root_statistics_members(motions, up);
  if (const auto m = root_up_given_pose(motions, poses, up)) out.emplace_back("root_up_given_pose", root_up_given_pose_json(*m));
  return out;
}

RootFrameStatistics RootUpGivenPose::at(const Eigen::VectorXd& y, double max_sd) const {
  if (y.size() != pose_mean.size())
    throw InvalidArgument("RootUpGivenPose: a pose of " + std::to_string(y.size()) + " entries, expected " +
                          std::to_string(pose_mean.size()));
  Eigen::Vector3d shift = gain * (y - pose_mean);
  const double sd2 = shift.dot((covariance + 1e-4 * Eigen::Matrix3d::Identity()).ldlt().solve(shift));
  if (max_sd > 0 && sd2 > max_sd * max_sd) shift *= max_sd / std::sqrt(sd2);
  RootFrameStatistics s;
  s.mean = mean + shift;
  s.covariance = residual_covariance;
  s.samples = samples;
  return s;
}

std::optional<RootUpGivenPose> root_up_given_pose(const std::vector<Motion>& motions, const Eigen::MatrixXd& poses,
                                                  const Eigen::Vector3d& up, int components) {
  if (components < 1) throw InvalidArgument("root_up_given_pose: components must be >= 1");
  if (!(up.norm() > 0) || !up.allFinite()) throw InvalidArgument("root_up_given_pose: the up axis must be a non-zero vector");
  const Eigen::Vector3d n = up.normalized();
  std::vector<Eigen::Vector3d> g;
  for_each_root(motions, "root_up_given_pose", [&](const Eigen::Isometry3d& T, int) { g.push_back(T.linear().transpose() * n); });
  const Eigen::Index N = poses.rows(), D = poses.cols();
  if (static_cast<Eigen::Index>(g.size()) != N || D == 0 || !poses.allFinite()) return std::nullopt;
  const int k = static_cast<int>(std::min<Eigen::Index>(components, D));
  if (N < k + 3) return std::nullopt;
  RootUpGivenPose m;
  m.pose_mean = poses.colwise().mean().transpose();
  const Eigen::MatrixXd Y = poses.rowwise() - m.pose_mean.transpose();
  Eigen::MatrixXd G(N, 3);
  for (Eigen::Index t = 0; t < N; ++t) G.row(t) = g[static_cast<size_t>(t)].transpose();
  const Eigen::RowVector3d gbar = G.colwise().mean();
  G.rowwise() -= gbar;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Y, Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv.size() > 0 && sv(0) > 0)) return std::nullopt;
  int used = 0;
  while (used < k && sv(used) > 1e-9 * sv(0)) ++used;
  const Eigen::MatrixXd V = svd.matrixV().leftCols(used);                   // D x k
  const Eigen::MatrixXd S = Y * V;                                          // N x k scores
  const Eigen::MatrixXd B = (S.transpose() * S).ldlt().solve(S.transpose() * G);  // k x 3
  m.gain = (V * B).transpose();
  m.mean = gbar.transpose();
  m.covariance = G.transpose() * G / static_cast<double>(N - 1);
  const Eigen::MatrixXd R = G - S * B;
  m.residual_covariance = R.transpose() * R / static_cast<double>(N - used - 1);
  m.samples = static_cast<int>(N);
  m.components = used;
  return m;
}

std::string root_up_given_pose_json(const RootUpGivenPose& m) {
  nlohmann::json j;
  j["pose_mean"] = std::vector<double>(m.pose_mean.data(), m.pose_mean.data() + m.pose_mean.size());
  nlohmann::json gain = nlohmann::json::array(), cov = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    std::vector<double> row(static_cast<size_t>(m.gain.cols()));
    for (Eigen::Index c = 0; c < m.gain.cols(); ++c) row[static_cast<size_t>(c)] = m.gain(r, c);
    gain.push_back(row);
    cov.push_back({m.residual_covariance(r, 0), m.residual_covariance(r, 1), m.residual_covariance(r, 2)});
  }
  j["gain"] = gain;
  j["mean"] = {m.mean.x(), m.mean.y(), m.mean.z()};
  j["residual_covariance"] = cov;
  nlohmann::json total = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) total.push_back({m.covariance(r, 0), m.covariance(r, 1), m.covariance(r, 2)});
  j["covariance"] = total;
  j["samples"] = m.samples;
  j["components"] = m.components;
  return j.dump();
}

std::optional<RootUpGivenPose> parse_root_up_given_pose(const std::string& extra_json, int pose_dim, const std::string& source) {
  const nlohmann::json extra = nlohmann::json::parse(extra_json.empty() ? "{}" : extra_json, nullptr, false);
  const std::string key = "root_up_given_pose";
  if (extra.is_discarded() || !extra.is_object() || !extra.contains(key)) return std::nullopt;
  const nlohmann::json& j = extra[key];
  const std::string expected = "extra." + key + " {\"pose_mean\": [" + std::to_string(pose_dim) + " numbers], \"gain\": [3 rows of " +
                               std::to_string(pose_dim) + "], \"mean\": [3], \"residual_covariance\": [3 x 3], \"covariance\": [3 x 3], \"samples\": n >= 2, \"components\": k >= 1}";
  auto fail = [&]() -> void { throw ParseError(source, 0, expected, j.dump().substr(0, 200)); };
  auto numbers = [&](const nlohmann::json& v, size_t count) {
    if (!v.is_array() || v.size() != count) fail();
    Eigen::VectorXd out(static_cast<Eigen::Index>(count));
    for (size_t i = 0; i < count; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) fail();
      out(static_cast<Eigen::Index>(i)) = v[i].get<double>();
    }
    return out;
  };
  if (!j.is_object()) fail();
  for (const char* member : {"pose_mean", "gain", "mean", "residual_covariance", "covariance", "samples", "components"})
    if (!j.contains(member)) fail();
  if (!j["gain"].is_array() || j["gain"].size() != 3 || !j["residual_covariance"].is_array() || j["residual_covariance"].size() != 3 ||
      !j["covariance"].is_array() || j["covariance"].size() != 3 ||
      !j["samples"].is_number_integer() || !j["components"].is_number_integer())
    fail();
  RootUpGivenPose m;
  const size_t D = static_cast<size_t>(std::max(0, pose_dim));
  m.pose_mean = numbers(j["pose_mean"], D);
  m.gain.resize(3, static_cast<Eigen::Index>(D));
  for (int r = 0; r < 3; ++r) {
    m.gain.row(r) = numbers(j["gain"][static_cast<size_t>(r)], D).transpose();
    m.residual_covariance.row(r) = numbers(j["residual_covariance"][static_cast<size_t>(r)], 3).transpose();
    m.covariance.row(r) = numbers(j["covariance"][static_cast<size_t>(r)], 3).transpose();
  }
  m.mean = numbers(j["mean"], 3);
  m.samples = j["samples"].get<int>();
  m.components = j["components"].get<int>();
  if (m.samples < 2 || m.components < 1) fail();
  return m;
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
