#include "priortrack/body/camera.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"

namespace priortrack {

using nlohmann::json;

// ---- projection ---------------------------------------------------------------------------

Eigen::Matrix3d PinholeCamera::intrinsics() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Vector2d PinholeCamera::project_camera(const Eigen::Vector3d& x, Eigen::Matrix<double, 2, 3>* J) const {
  const double inv_z = 1.0 / x.z();
  const double a = x.x() * inv_z, b = x.y() * inv_z;
  if (J) {
    *J << fx * inv_z, 0.0, -fx * a * inv_z,  //
        0.0, fy * inv_z, -fy * b * inv_z;
  }
  return Eigen::Vector2d(fx * a + cx, fy * b + cy);
}

Eigen::Vector2d PinholeCamera::project(const Eigen::Vector3d& world_point, Eigen::Matrix<double, 2, 3>* J) const {
  if (!J) return project_camera(to_camera(world_point), nullptr);
  Eigen::Matrix<double, 2, 3> J_cam;
  const Eigen::Vector2d px = project_camera(to_camera(world_point), &J_cam);
  *J = J_cam * camera_R_world;
  return px;
}

Eigen::Matrix2Xd PinholeCamera::project_all(const Eigen::Matrix3Xd& world_points) const {
  Eigen::Matrix2Xd out(2, world_points.cols());
  for (Eigen::Index i = 0; i < world_points.cols(); ++i) out.col(i) = project(world_points.col(i));
  return out;
}

bool PinholeCamera::in_front(const Eigen::Vector3d& world_point, double min_depth_mm) const {
  return to_camera(world_point).z() > min_depth_mm;
}

bool PinholeCamera::in_image(const Eigen::Vector2d& pixel, double margin_px) const {
  return pixel.x() >= margin_px && pixel.x() <= width - margin_px && pixel.y() >= margin_px &&
         pixel.y() <= height - margin_px;
}

namespace {

// The first invalid field of a camera: the key as spelled in camera files, what was expected
// and what was found. Shared by IsValid() and the file reader, whose ParseError names the key.
struct CameraProblem {
  std::string key, expected, found;
};

std::optional<CameraProblem> find_problem(const PinholeCamera& c) {
  for (auto [name, value] : {std::pair{"fx", c.fx}, std::pair{"fy", c.fy}})
    if (!std::isfinite(value) || value <= 0) return CameraProblem{name, "a positive focal length in pixels", std::to_string(value)};
  for (auto [name, value] : {std::pair{"cx", c.cx}, std::pair{"cy", c.cy}})
    if (!std::isfinite(value)) return CameraProblem{name, "a finite principal point in pixels", std::to_string(value)};
  if (c.width <= 0) return CameraProblem{"width", "a positive image width", std::to_string(c.width)};
  if (c.height <= 0) return CameraProblem{"height", "a positive image height", std::to_string(c.height)};
  if (!c.camera_R_world.allFinite()) return CameraProblem{"camera_R_world", "finite entries", "a non-finite entry"};
  const double orth = (c.camera_R_world * c.camera_R_world.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-6)
    return CameraProblem{"camera_R_world", "an orthonormal rotation (|R R^T - I| <= 1e-6)", "deviation " + std::to_string(orth)};
  if (c.camera_R_world.determinant() < 0)
    return CameraProblem{"camera_R_world", "a rotation (determinant +1)", "a reflection (determinant -1)"};
  if (!c.camera_t_world.allFinite()) return CameraProblem{"camera_t_world", "finite entries", "a non-finite entry"};
  return std::nullopt;
}

}  // namespace

bool PinholeCamera::IsValid(std::string* error) const {
  const auto problem = find_problem(*this);
  if (problem && error) *error = "key '" + problem->key + "': expected " + problem->expected + ", found " + problem->found;
  return !problem;
}

// ---- JSON ---------------------------------------------------------------------------------

namespace {

constexpr const char* kFormatName = "priortrack.camera";

std::string shown(const json& value) { return quoted(value.dump()); }

class CameraReader {
 public:
  CameraReader(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& found) const {
    throw ParseError(source_, key.empty() ? 0 : line_of_key(text_, key),
                     key.empty() ? expected : "key '" + key + "': " + expected, found);
  }

  const json& require(const json& obj, const std::string& key) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(key, "the key to be present", "no such key");
    return *it;
  }

  double number(const json& obj, const std::string& key) const {
    const json& v = require(obj, key);
    if (!v.is_number()) fail(key, "a number", shown(v));
    return v.get<double>();
  }

  int integer(const json& obj, const std::string& key) const {
    const json& v = require(obj, key);
    if (!v.is_number_integer()) fail(key, "an integer", shown(v));
    const auto value = v.get<long long>();
    if (value <= 0 || value > 1000000) fail(key, "a positive pixel count", shown(v));
    return static_cast<int>(value);
  }

  Eigen::Vector3d vector3(const json& v, const std::string& key) const {
    if (!v.is_array() || v.size() != 3) fail(key, "an array of 3 numbers", shown(v));
    Eigen::Vector3d out;
    for (size_t i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail(key, "an array of 3 numbers", shown(v));
      out[static_cast<Eigen::Index>(i)] = v[i].get<double>();
    }
    return out;
  }

  Eigen::Matrix3d matrix3(const json& obj, const std::string& key) const {
    const json& v = require(obj, key);
    if (!v.is_array() || v.size() != 3) fail(key, "3 rows of 3 numbers (row-major)", shown(v));
    Eigen::Matrix3d out;
    for (size_t r = 0; r < 3; ++r) {
      if (!v[r].is_array() || v[r].size() != 3) fail(key, "3 rows of 3 numbers (row-major)", shown(v));
      out.row(static_cast<Eigen::Index>(r)) = vector3(v[r], key).transpose();
    }
    return out;
  }

  PinholeCamera read() const {
    json j;
    try {
      j = json::parse(text_.begin(), text_.end());
    } catch (const json::exception& e) {
      throw json_parse_error(text_, source_, e);
    }
    if (!j.is_object()) fail("", "a JSON object holding a camera", shown(j));
    static const char* kKeys[] = {"format", "version", "name", "width", "height", "fx", "fy",
                                  "cx", "cy", "camera_R_world", "camera_t_world"};
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (std::find_if(std::begin(kKeys), std::end(kKeys), [&](const char* k) { return it.key() == k; }) == std::end(kKeys))
        fail(it.key(), "one of format, version, name, width, height, fx, fy, cx, cy, camera_R_world, camera_t_world",
             "an unknown key");
    }
    if (auto it = j.find("format"); it != j.end() && (!it->is_string() || it->get<std::string>() != kFormatName))
      fail("format", std::string("\"") + kFormatName + "\"", shown(*it));
    if (auto it = j.find("version"); it != j.end() && (!it->is_number_integer() || it->get<int>() != 1))
      fail("version", "1", shown(*it));
    if (auto it = j.find("name"); it != j.end() && !it->is_string()) fail("name", "a string", shown(*it));

    PinholeCamera cam;
    cam.width = integer(j, "width");
    cam.height = integer(j, "height");
    cam.fx = number(j, "fx");
    cam.fy = number(j, "fy");
    cam.cx = number(j, "cx");
    cam.cy = number(j, "cy");
    cam.camera_R_world = matrix3(j, "camera_R_world");
    cam.camera_t_world = vector3(require(j, "camera_t_world"), "camera_t_world");
    if (const auto problem = find_problem(cam)) fail(problem->key, problem->expected, problem->found);
    return cam;
  }

 private:
  std::string_view text_;
  const std::string& source_;
};

std::string json_number(double v) { return json(v).dump(); }

}  // namespace

PinholeCamera parse_camera_json(std::string_view text, const std::string& source) {
  return CameraReader(text, source).read();
}

std::string format_camera_json(const PinholeCamera& c) {
  std::ostringstream out;
  out << "{\n  \"format\": \"" << kFormatName << "\",\n  \"version\": 1,\n";
  out << "  \"width\": " << c.width << ",\n  \"height\": " << c.height << ",\n";
  out << "  \"fx\": " << json_number(c.fx) << ",\n  \"fy\": " << json_number(c.fy) << ",\n";
  out << "  \"cx\": " << json_number(c.cx) << ",\n  \"cy\": " << json_number(c.cy) << ",\n";
  out << "  \"camera_R_world\": [\n";
  for (int r = 0; r < 3; ++r) {
    out << "    [" << json_number(c.camera_R_world(r, 0)) << ", " << json_number(c.camera_R_world(r, 1)) << ", "
        << json_number(c.camera_R_world(r, 2)) << "]" << (r < 2 ? ",\n" : "\n");
  }
  out << "  ],\n  \"camera_t_world\": [" << json_number(c.camera_t_world.x()) << ", "
      << json_number(c.camera_t_world.y()) << ", " << json_number(c.camera_t_world.z()) << "]\n}\n";
  return out.str();
}

PinholeCamera read_camera(const std::filesystem::path& path) { return parse_camera_json(read_file(path), path.string()); }

void write_camera(const std::filesystem::path& path, const PinholeCamera& camera) {
  std::string why;
  if (!camera.IsValid(&why)) throw InvalidArgument("cannot write camera '" + path.string() + "': " + why);
  write_file_atomic(path, format_camera_json(camera));
}

// ---- up axis and facing -------------------------------------------------------------------

Eigen::Vector3d estimate_up_axis(const Skeleton& skeleton, const Eigen::VectorXd* pose) {
  const SkeletonKeypoints kp = resolve_keypoints(skeleton);
  if (!kp.has(Keypoint::Head))
    throw InvalidArgument("cannot estimate the up axis of skeleton '" + skeleton.name +
                          "': no head joint found (pass the up axis explicitly)");
  std::vector<int> feet;
  for (Keypoint k : {Keypoint::LeftAnkle, Keypoint::RightAnkle, Keypoint::LeftToe, Keypoint::RightToe})
    if (kp.has(k)) feet.push_back(kp[k]);
  if (feet.empty())
    throw InvalidArgument("cannot estimate the up axis of skeleton '" + skeleton.name +
                          "': no ankle or toe joint found (pass the up axis explicitly)");
  const Kinematics fk(skeleton);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(skeleton.num_dofs());
  const Eigen::Matrix3Xd p = fk.positions(pose ? *pose : zero);
  Eigen::Vector3d feet_mean = Eigen::Vector3d::Zero();
  for (int f : feet) feet_mean += p.col(f);
  feet_mean /= static_cast<double>(feet.size());
  const Eigen::Vector3d d = p.col(kp[Keypoint::Head]) - feet_mean;
  if (d.norm() < 1e-6)
    throw InvalidArgument("cannot estimate the up axis of skeleton '" + skeleton.name + "': head and feet coincide in the given pose");
  Eigen::Index axis = 0;
  d.cwiseAbs().maxCoeff(&axis);
  return Eigen::Vector3d::Unit(axis) * (d[axis] > 0 ? 1.0 : -1.0);
}

std::optional<Eigen::Vector3d> estimate_facing(const Skeleton& skeleton, const Eigen::Matrix3Xd& joint_positions,
                                               const Eigen::Vector3d& up_in) {
  if (joint_positions.cols() != skeleton.num_joints())
    throw InvalidArgument("estimate_facing: expected " + std::to_string(skeleton.num_joints()) + " joint positions, found " +
                          std::to_string(joint_positions.cols()));
  if (up_in.norm() < 1e-12) throw InvalidArgument("estimate_facing: zero up vector");
  const Eigen::Vector3d up = up_in.normalized();
  const SkeletonKeypoints kp = resolve_keypoints(skeleton);
  for (auto [l, r] : {std::pair{Keypoint::LeftHip, Keypoint::RightHip}, std::pair{Keypoint::LeftShoulder, Keypoint::RightShoulder}}) {
    if (!kp.has(l) || !kp.has(r)) continue;
    const Eigen::Vector3d left = joint_positions.col(kp[l]) - joint_positions.col(kp[r]);
    Eigen::Vector3d f = left.cross(up);
    f -= f.dot(up) * up;
    if (f.norm() < 1e-6 * std::max(1.0, left.norm())) continue;
    return f.normalized();
  }
  return std::nullopt;
}

// ---- synthetic camera ---------------------------------------------------------------------

bool SyntheticCameraOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (width <= 0 || height <= 0) return fail("width and height must be positive, found " + std::to_string(width) + "x" + std::to_string(height));
  if (!(margin_px >= 0) || 2 * margin_px >= std::min(width, height))
    return fail("margin_px must be in [0, min(width, height) / 2), found " + std::to_string(margin_px));
  if (!up.allFinite() || up.norm() < 1e-12) return fail("up must be a finite non-zero vector");
  if (!(distance_mm >= 0) || !std::isfinite(distance_mm)) return fail("distance_mm must be >= 0 (0 = automatic), found " + std::to_string(distance_mm));
  if (!(min_distance_mm > 0) || !std::isfinite(min_distance_mm)) return fail("min_distance_mm must be positive, found " + std::to_string(min_distance_mm));
  if (!(min_travel_mm >= 0)) return fail("min_travel_mm must be >= 0, found " + std::to_string(min_travel_mm));
  if (facing && !facing->allFinite()) return fail("facing must be finite");
  return true;
}

namespace {

// Unit principal direction (largest variance) of horizontal vectors given as 2D coordinates in
// the plane basis (e1, e2); returns the 3D direction. Degenerate spreads give e1.
Eigen::Vector3d principal_horizontal(const Eigen::Matrix2Xd& coords, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2) {
  if (coords.cols() == 0) return e1;
  const Eigen::Vector2d mean = coords.rowwise().mean();
  const Eigen::Matrix2Xd centred = coords.colwise() - mean;
  const Eigen::Matrix2d cov = centred * centred.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d v = eig.eigenvectors().col(1);  // eigenvalues ascending
  if (!(eig.eigenvalues()[1] > 0)) return e1;
  return (v.x() * e1 + v.y() * e2).normalized();
}

}  // namespace

PinholeCamera synthetic_camera(const Eigen::Matrix3Xd& points, int joints_per_frame, const Eigen::Vector3d& root_frame0,
                               const SyntheticCameraOptions& options, SyntheticCameraSummary* summary) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("synthetic_camera: " + why);
  if (joints_per_frame <= 0 || points.cols() == 0 || points.cols() % joints_per_frame != 0)
    throw InvalidArgument("synthetic_camera: expected a positive multiple of joints_per_frame = " + std::to_string(joints_per_frame) +
                          " joint positions, found " + std::to_string(points.cols()));
  if (!points.allFinite() || !root_frame0.allFinite()) throw InvalidArgument("synthetic_camera: non-finite joint position");

  const Eigen::Vector3d up = options.up.normalized();
  // Orthonormal basis of the horizontal plane.
  Eigen::Index least = 0;
  up.cwiseAbs().minCoeff(&least);
  const Eigen::Vector3d e1 = (Eigen::Vector3d::Unit(least) - up[least] * up).normalized();
  const Eigen::Vector3d e2 = up.cross(e1);
  auto plane = [&](const Eigen::Vector3d& v) { return Eigen::Vector2d(v.dot(e1), v.dot(e2)); };

  const Eigen::Index frames = points.cols() / joints_per_frame;
  Eigen::Matrix3Xd centroids(3, frames);
  for (Eigen::Index t = 0; t < frames; ++t)
    centroids.col(t) = points.middleCols(t * joints_per_frame, joints_per_frame).rowwise().mean();
  Eigen::Matrix2Xd centroid_coords(2, frames);
  for (Eigen::Index t = 0; t < frames; ++t) centroid_coords.col(t) = plane(centroids.col(t));

  SyntheticCameraSummary s;
  Eigen::Vector3d side = principal_horizontal(centroid_coords, e1, e2);
  {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (Eigen::Index t = 0; t < frames; ++t) {
      const double x = centroids.col(t).dot(side);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    s.travel_mm = hi - lo;
  }
  if (s.travel_mm >= options.min_travel_mm && s.travel_mm > 0) {
    s.basis = SyntheticCameraSummary::Basis::Travel;
    if ((centroids.col(frames - 1) - centroids.col(0)).dot(side) < 0) side = -side;
  } else if (options.facing) {
    s.basis = SyntheticCameraSummary::Basis::Facing;
    Eigen::Vector3d f = *options.facing - options.facing->dot(up) * up;
    if (f.norm() < 1e-9 * std::max(1.0, options.facing->norm()))
      throw InvalidArgument("synthetic_camera: the facing direction is vertical; it must have a horizontal component");
    side = f.normalized();
  } else {
    s.basis = SyntheticCameraSummary::Basis::JointSpread;
    Eigen::Matrix2Xd spread(2, points.cols());
    for (Eigen::Index i = 0; i < points.cols(); ++i) spread.col(i) = plane(points.col(i) - centroids.col(i / joints_per_frame));
    side = principal_horizontal(spread, e1, e2);
    // An eigenvector's sign is arbitrary: fix it so the result is reproducible.
    Eigen::Index big = 0;
    side.cwiseAbs().maxCoeff(&big);
    if (side[big] < 0) side = -side;
  }
  const Eigen::Vector3d view = up.cross(side);

  PinholeCamera cam;
  cam.width = options.width;
  cam.height = options.height;
  cam.cx = 0.5 * options.width;
  cam.cy = 0.5 * options.height;
  cam.camera_R_world.row(0) = side.transpose();
  cam.camera_R_world.row(1) = -up.transpose();
  cam.camera_R_world.row(2) = view.transpose();

  double reach = 0;
  for (Eigen::Index i = 0; i < points.cols(); ++i) reach = std::max(reach, (points.col(i) - root_frame0).norm());
  const double distance = options.distance_mm > 0 ? options.distance_mm : std::max(options.min_distance_mm, 2.5 * reach);
  const Eigen::Vector3d centre = root_frame0 - distance * view;
  cam.camera_t_world = -cam.camera_R_world * centre;

  const double half_w = 0.5 * options.width - options.margin_px, half_h = 0.5 * options.height - options.margin_px;
  double focal = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d x = cam.camera_R_world * (points.col(i) - centre);
    if (x.z() <= 1e-6 * distance)
      throw InvalidArgument("synthetic_camera: joint " + std::to_string(i % joints_per_frame) + " of frame " +
                            std::to_string(i / joints_per_frame) + " is not in front of a camera at distance " +
                            std::to_string(distance) + " mm; increase distance_mm");
    if (std::abs(x.x()) > 0) focal = std::min(focal, half_w * x.z() / std::abs(x.x()));
    if (std::abs(x.y()) > 0) focal = std::min(focal, half_h * x.z() / std::abs(x.y()));
  }
  // Every joint on the optical axis (a single point): any focal length fits; use the image width.
  if (!std::isfinite(focal)) focal = options.width;
  cam.fx = cam.fy = focal;

  s.side_direction = side;
  s.view_direction = view;
  s.distance_mm = distance;
  s.focal_px = focal;
  s.min_margin_px = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector2d px = cam.project(points.col(i));
    s.min_margin_px = std::min({s.min_margin_px, px.x(), options.width - px.x(), px.y(), options.height - px.y()});
  }
  if (summary) *summary = s;
  return cam;
}

}  // namespace priortrack
