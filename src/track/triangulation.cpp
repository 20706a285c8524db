// Linear multi-view triangulation with RANSAC over views (track/triangulation.h).
#include "priortrack/track/triangulation.h"

#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "views.h"

namespace priortrack {

bool TriangulationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(inlier_px > 0) || !std::isfinite(inlier_px)) return fail("inlier_px must be > 0, found " + std::to_string(inlier_px));
  if (min_views < 2) return fail("min_views must be >= 2, found " + std::to_string(min_views));
  return true;
}

bool triangulate_point(std::span<const PinholeCamera* const> cameras, std::span<const Eigen::Vector2d> pixels,
                       std::span<const double> weights, Eigen::Vector3d* point) {
  const size_t n = cameras.size();
  if (n < 2 || pixels.size() != n || weights.size() != n) return false;
  Eigen::MatrixXd A(2 * static_cast<Eigen::Index>(n), 4);
  for (size_t i = 0; i < n; ++i) {
    const PinholeCamera& c = *cameras[i];
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = c.intrinsics() * c.camera_R_world;
    P.col(3) = c.intrinsics() * c.camera_t_world;
    // Rows in pixels per unit of the homogeneous depth: divide by the focal length so that
    // the algebraic error of every view is on the same (pixel) scale.
    const double w = std::sqrt(std::max(weights[i], 0.0)) / (0.5 * (c.fx + c.fy));
    const Eigen::Index r = 2 * static_cast<Eigen::Index>(i);
    A.row(r) = w * (pixels[i].x() * P.row(2) - P.row(0));
    A.row(r + 1) = w * (pixels[i].y() * P.row(2) - P.row(1));
  }
  // Condition the unknown: world points are ~1e3-1e4 mm; scale the homogeneous coordinate.
  constexpr double kScale = 1000.0;
  A.col(3) /= kScale;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (!h.allFinite() || std::abs(h[3]) < 1e-12) return false;
  // h = (X, Y, Z, W kScale) for the world point (X, Y, Z) / W.
  const Eigen::Vector3d p = h.head<3>() * (kScale / h[3]);
  if (!p.allFinite()) return false;
  *point = p;
  return true;
}

double Triangulation::coverage() const {
  size_t have = 0, all = 0;
  for (const Eigen::Matrix3Xd& p : points) {
    all += static_cast<size_t>(p.cols());
    for (Eigen::Index k = 0; k < p.cols(); ++k) have += p.col(k).allFinite();
  }
  return all ? static_cast<double>(have) / static_cast<double>(all) : 0.0;
}

namespace {

struct Sample {
  const PinholeCamera* camera;
  Eigen::Vector2d pixel;
  double weight;
  int view;
};

double reprojection_px(const Sample& s, const Eigen::Vector3d& p) {
  if (!s.camera->in_front(p, 1.0)) return std::numeric_limits<double>::infinity();
  return (s.camera->project(p) - s.pixel).norm();
}

bool solve(const std::vector<const Sample*>& use, Eigen::Vector3d* p) {
  std::vector<const PinholeCamera*> cams;
  std::vector<Eigen::Vector2d> px;
  std::vector<double> w;
  for (const Sample* s : use) {
    cams.push_back(s->camera);
    px.push_back(s->pixel);
    w.push_back(s->weight);
  }
  return triangulate_point(cams, px, w, p);
}

/// The point of one keypoint in one frame (NaN when it cannot be had) and its inlier count.
std::pair<Eigen::Vector3d, int> point_of(const std::vector<Sample>& samples, const TriangulationOptions& o) {
  const Eigen::Vector3d none = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  if (static_cast<int>(samples.size()) < o.min_views) return {none, 0};
  std::vector<const Sample*> inliers;
  if (!o.ransac || samples.size() == 2) {
    for (const Sample& s : samples) inliers.push_back(&s);
  } else {
    int best_count = 0;
    double best_error = std::numeric_limits<double>::infinity();
    for (size_t a = 0; a < samples.size(); ++a)
      for (size_t b = a + 1; b < samples.size(); ++b) {
        Eigen::Vector3d p;
        if (!solve({&samples[a], &samples[b]}, &p)) continue;
        std::vector<const Sample*> in;
        double error = 0;
        for (const Sample& s : samples) {
          const double e = reprojection_px(s, p);
          if (e < o.inlier_px) {
            in.push_back(&s);
            error += e;
          }
        }
        const int count = static_cast<int>(in.size());
        if (count > best_count || (count == best_count && error < best_error)) {
          best_count = count;
          best_error = error;
          inliers = std::move(in);
        }
      }
  }
  if (static_cast<int>(inliers.size()) < o.min_views) return {none, 0};
  Eigen::Vector3d p;
  if (!solve(inliers, &p)) return {none, 0};
  for (const Sample* s : inliers)
    if (!s->camera->in_front(p, 1.0)) return {none, 0};
  if (o.ransac && samples.size() == 2)
    for (const Sample* s : inliers)
      if (reprojection_px(*s, p) >= o.inlier_px) return {none, 0};
  return {p, static_cast<int>(inliers.size())};
}

}  // namespace

Triangulation triangulate(std::span<const ObservationSequence> views, const TriangulationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("triangulate: " + why);
  if (views.size() < 2) throw InvalidArgument("triangulate: expected at least 2 views, found " + std::to_string(views.size()));
  detail::validate_views(views, "triangulate");
  const ObservationSequence& first = views.front();
  // Column of every keypoint in every view (-1: not observed there).
  std::vector<std::array<int, kNumKeypoints>> column(views.size());
  std::array<int, kNumKeypoints> seen{};
  for (size_t v = 0; v < views.size(); ++v) {
    column[v].fill(-1);
    const auto keys = views[v].keypoints();
    for (size_t c = 0; c < keys.size(); ++c)
      if (keys[c] && column[v][static_cast<size_t>(*keys[c])] < 0) {
        column[v][static_cast<size_t>(*keys[c])] = static_cast<int>(c);
        ++seen[static_cast<size_t>(*keys[c])];
      }
  }
  Triangulation t;
  t.fps = first.fps;
  for (Keypoint k : all_keypoints())
    if (seen[static_cast<size_t>(k)] >= 2) {
      t.keypoints.push_back(k);
      t.names.emplace_back(keypoint_name(k));
    }
  if (t.keypoints.empty())
    throw InvalidArgument("triangulate: no keypoint is observed in two views (joint sets: " + first.joint_set + ", ...)");
  const int F = first.num_frames(), K = static_cast<int>(t.keypoints.size());
  t.points.assign(static_cast<size_t>(F), Eigen::Matrix3Xd(3, K));
  t.inlier_views = Eigen::MatrixXi::Zero(F, K);
  std::vector<double> error_sum(views.size(), 0.0);
  t.view_points.assign(views.size(), 0);
  for (int f = 0; f < F; ++f) {
    for (int k = 0; k < K; ++k) {
      std::vector<Sample> samples;
      for (size_t v = 0; v < views.size(); ++v) {
        const int c = column[v][static_cast<size_t>(t.keypoints[static_cast<size_t>(k)])];
        if (c < 0 || !views[v].observed(f, c)) continue;
        samples.push_back({&views[v].camera, Eigen::Vector2d(views[v].u(f, c), views[v].v(f, c)), views[v].confidence(f, c),
                           static_cast<int>(v)});
      }
      const auto [p, inliers] = point_of(samples, options);
      t.points[static_cast<size_t>(f)].col(k) = p;
      t.inlier_views(f, k) = inliers;
      if (!p.allFinite()) continue;
      for (const Sample& s : samples) {
        const double e = reprojection_px(s, p);
        if (!std::isfinite(e)) continue;
        error_sum[static_cast<size_t>(s.view)] += e;
        ++t.view_points[static_cast<size_t>(s.view)];
      }
    }
  }
  for (size_t v = 0; v < views.size(); ++v)
    t.view_reprojection_px.push_back(t.view_points[v] ? error_sum[v] / t.view_points[v] : 0.0);
  return t;
}

void write_triangulation_csv(const std::string& path, const Triangulation& t) {
  write_file_atomic(path, [&](std::ostream& out) {
    out << "frame,time_s";
    for (const std::string& n : t.names) out << "," << n << "_x," << n << "_y," << n << "_z";
    out << "\n" << std::setprecision(10);
    for (int f = 0; f < t.num_frames(); ++f) {
      out << f << "," << (t.fps > 0 ? f / t.fps : 0.0);
      const Eigen::Matrix3Xd& p = t.points[static_cast<size_t>(f)];
      for (Eigen::Index k = 0; k < p.cols(); ++k)
        for (int c = 0; c < 3; ++c) {
          out << ",";
          if (std::isfinite(p(c, k))) out << p(c, k);
        }
      out << "\n";
    }
  });
}

}  // namespace priortrack
