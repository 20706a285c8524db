#include "priortrack/calibration/calibration.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack {

namespace {
using Json = nlohmann::ordered_json;
}

Eigen::Vector2d LensDistortion::distort(const Eigen::Vector2d& n) const noexcept {
  const double x = n.x(), y = n.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d LensDistortion::undistort(const Eigen::Vector2d& d) const noexcept {
  if (is_zero()) return d;
  Eigen::Vector2d n = d;
  for (int it = 0; it < 100; ++it) {
    const double x = n.x(), y = n.y(), r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    if (!(std::abs(radial) > 1e-9)) break;
    const Eigen::Vector2d delta(2 * p1 * x * y + p2 * (r2 + 2 * x * x), p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
    const Eigen::Vector2d next = (d - delta) / radial;
    const double change = (next - n).norm();
    n = next;
    if (change < 1e-12) break;
  }
  return n;
}

Eigen::Vector2d CalibratedCamera::undistort_pixel(const Eigen::Vector2d& px) const noexcept {
  if (distortion.is_zero()) return px;
  const Eigen::Vector2d d((px.x() - camera.cx) / camera.fx, (px.y() - camera.cy) / camera.fy);
  const Eigen::Vector2d n = distortion.undistort(d);
  return {camera.fx * n.x() + camera.cx, camera.fy * n.y() + camera.cy};
}

Eigen::Vector2d CalibratedCamera::distort_pixel(const Eigen::Vector2d& px) const noexcept {
  if (distortion.is_zero()) return px;
  const Eigen::Vector2d n((px.x() - camera.cx) / camera.fx, (px.y() - camera.cy) / camera.fy);
  const Eigen::Vector2d d = distortion.distort(n);
  return {camera.fx * d.x() + camera.cx, camera.fy * d.y() + camera.cy};
}

Eigen::Matrix3d rotation_from_rodrigues(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
}

PinholeCamera guess_camera_from_image_size(int width, int height, double diagonal_fov_deg) {
  if (width <= 0 || height <= 0)
    throw InvalidArgument("image size must be positive, found " + std::to_string(width) + "x" + std::to_string(height));
  if (!(diagonal_fov_deg > 1 && diagonal_fov_deg < 179))
    throw InvalidArgument("diagonal field of view must lie in (1, 179) degrees, found " + std::to_string(diagonal_fov_deg));
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.cx = width / 2.0;
  c.cy = height / 2.0;
  c.fx = c.fy = 0.5 * std::hypot(width, height) / std::tan(0.5 * diagonal_fov_deg * M_PI / 180.0);
  return c;
}

// ---- TOML (the subset calibration files use) ---------------------------------------------

namespace {

class TomlReader {
 public:
  TomlReader(const std::string& text, std::string source) : s_(text), source_(std::move(source)) {}

  /// Sections as a JSON object of objects (top-level keys under "").
  Json parse(std::map<std::string, int>* key_lines) {
    Json root = Json::object();
    std::string section;
    root[section] = Json::object();
    while (true) {
      skip_space_and_comments(true);
      if (at_end()) break;
      if (s_[i_] == '[') {
        ++i_;
        const size_t start = i_;
        while (!at_end() && s_[i_] != ']' && s_[i_] != '\n') ++i_;
        if (at_end() || s_[i_] != ']') fail("']' closing the section name", "end of line");
        section = trim(s_.substr(start, i_ - start));
        if (section.size() >= 2 && section.front() == '"' && section.back() == '"') section = section.substr(1, section.size() - 2);
        ++i_;
        if (root.contains(section) && !root[section].empty()) fail("each section once", "[" + section + "] again");
        root[section] = Json::object();
        end_of_line();
        continue;
      }
      const std::string key = parse_key();
      skip_inline_space();
      if (at_end() || s_[i_] != '=') fail("'=' after key " + key, peek_token());
      ++i_;
      skip_inline_space();
      const int line = line_;
      Json value = parse_value();
      if (root[section].contains(key)) fail("each key once in [" + section + "]", key + " again");
      root[section][key] = std::move(value);
      if (key_lines) (*key_lines)[section + "." + key] = line;
      end_of_line();
    }
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& expected, const std::string& found) const {
    throw ParseError(source_, line_, expected, found);
  }
  bool at_end() const { return i_ >= s_.size(); }
  static std::string trim(const std::string& t) {
    const size_t a = t.find_first_not_of(" \t\r"), b = t.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  }
  std::string peek_token() const {
    if (at_end()) return "<end of file>";
    size_t e = i_;
    while (e < s_.size() && s_[e] != '\n' && e - i_ < 20) ++e;
    return priortrack::quoted(s_.substr(i_, e - i_));
  }
  void skip_inline_space() {
    while (!at_end() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  void skip_space_and_comments(bool newlines) {
    while (!at_end()) {
      const char c = s_[i_];
      if (c == ' ' || c == '\t' || c == '\r') ++i_;
      else if (c == '\n' && newlines) ++i_, ++line_;
      else if (c == '#') while (!at_end() && s_[i_] != '\n') ++i_;
      else break;
    }
  }
  void end_of_line() {
    skip_inline_space();
    if (!at_end() && s_[i_] == '#') while (!at_end() && s_[i_] != '\n') ++i_;
    if (at_end()) return;
    if (s_[i_] != '\n') fail("end of line", peek_token());
  }
  std::string parse_key() {
    if (s_[i_] == '"') return parse_string();
    const size_t start = i_;
    while (!at_end() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' || s_[i_] == '-' || s_[i_] == '.')) ++i_;
    if (i_ == start) fail("a key", peek_token());
    return s_.substr(start, i_ - start);
  }
  std::string parse_string() {
    const char q = s_[i_++];
    std::string out;
    while (!at_end() && s_[i_] != q) {
      if (s_[i_] == '\n') fail("closing quote", "end of line");
      if (s_[i_] == '\\' && q == '"' && i_ + 1 < s_.size()) ++i_;
      out += s_[i_++];
    }
    if (at_end()) fail("closing quote", "<end of file>");
    ++i_;
    return out;
  }
  Json parse_value() {
    if (at_end()) fail("a value", "<end of file>");
    const char c = s_[i_];
    if (c == '"' || c == '\'') return parse_string();
    if (c == '[') {
      ++i_;
      Json arr = Json::array();
      while (true) {
        skip_space_and_comments(true);
        if (at_end()) fail("']' closing the array", "<end of file>");
        if (s_[i_] == ']') {
          ++i_;
          return arr;
        }
        arr.push_back(parse_value());
        skip_space_and_comments(true);
        if (!at_end() && s_[i_] == ',') ++i_;
        else if (!at_end() && s_[i_] != ']') fail("',' or ']' in the array", peek_token());
      }
    }
    const size_t start = i_;
    while (!at_end() && s_[i_] != ',' && s_[i_] != ']' && s_[i_] != '\n' && s_[i_] != '#' && s_[i_] != ' ' && s_[i_] != '\t' && s_[i_] != '\r') ++i_;
    const std::string tok = s_.substr(start, i_ - start);
    if (tok == "true") return true;
    if (tok == "false") return false;
    std::string t = tok;
    t.erase(std::remove(t.begin(), t.end(), '_'), t.end());
    try {
      size_t used = 0;
      const double x = std::stod(t, &used);
      if (used == t.size() && !t.empty()) return x;
    } catch (const std::exception&) {
    }
    fail("a number, string, boolean or array", priortrack::quoted(tok));
  }

  const std::string& s_;
  std::string source_;
  size_t i_ = 0;
  int line_ = 1;
};

std::vector<double> numbers(const Json& j, const std::string& source, int line, const std::string& key, size_t min_n, size_t max_n) {
  std::vector<double> out;
  std::function<void(const Json&)> flat = [&](const Json& x) {
    if (x.is_array()) for (const auto& e : x) flat(e);
    else if (x.is_number()) out.push_back(x.get<double>());
    else throw ParseError(source, line, "numbers in " + key, priortrack::quoted(x.dump()));
  };
  flat(j);
  if (out.size() < min_n || out.size() > max_n)
    throw ParseError(source, line, (min_n == max_n ? std::to_string(min_n) : std::to_string(min_n) + " to " + std::to_string(max_n)) +
                                       " numbers in " + key, std::to_string(out.size()));
  for (double x : out)
    if (!std::isfinite(x)) throw ParseError(source, line, "finite numbers in " + key, priortrack::quoted(j.dump()));
  return out;
}

void check_camera(const CalibratedCamera& c, const std::string& source, int line) {
  std::string error;
  if (!c.camera.IsValid(&error)) throw ParseError(source, line, "a valid camera " + c.name, error);
}

LensDistortion distortion_from(const std::vector<double>& d) {
  LensDistortion l;
  if (d.size() > 0) l.k1 = d[0];
  if (d.size() > 1) l.k2 = d[1];
  if (d.size() > 2) l.p1 = d[2];
  if (d.size() > 3) l.p2 = d[3];
  if (d.size() > 4) l.k3 = d[4];
  return l;
}

std::vector<CalibratedCamera> read_opencv_calibration(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string text = read_file(path);  // IoError when unreadable
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY |
                      (path.extension() == ".xml" ? cv::FileStorage::FORMAT_XML : cv::FileStorage::FORMAT_YAML));
  } catch (const cv::Exception& e) {
    throw ParseError(source, 0, "an OpenCV YAML/XML calibration", e.what());
  }
  if (!fs.isOpened()) throw ParseError(source, 0, "an OpenCV YAML/XML calibration", "a file OpenCV cannot parse");
  auto node = [&](std::initializer_list<const char*> names) {
    for (const char* n : names) {
      cv::FileNode f = fs[n];
      if (!f.empty()) return f;
    }
    return cv::FileNode();
  };
  auto mat = [&](const cv::FileNode& f, const std::string& key) {
    cv::Mat m;
    try {
      if (f.isMap()) f >> m;
      else if (f.isSeq()) {
        std::vector<double> v;
        f >> v;
        m = cv::Mat(v, true);
      } else if (f.isReal() || f.isInt()) m = cv::Mat(1, 1, CV_64F, cv::Scalar(static_cast<double>(f)));
    } catch (const cv::Exception& e) {
      throw ParseError(source, 0, "a matrix for " + key, e.what());
    }
    if (m.empty()) throw ParseError(source, 0, "a matrix for " + key, "an empty or unreadable node");
    m.convertTo(m, CV_64F);
    return std::vector<double>(m.begin<double>(), m.end<double>());
  };
  CalibratedCamera c;
  const cv::FileNode K = node({"camera_matrix", "cameraMatrix", "K", "intrinsics"});
  if (K.empty()) throw ParseError(source, 0, "key camera_matrix (or cameraMatrix, K)", "none");
  const auto k = mat(K, "camera_matrix");
  if (k.size() != 9) throw ParseError(source, 0, "9 values in camera_matrix", std::to_string(k.size()));
  c.camera.fx = k[0];
  c.camera.cx = k[2];
  c.camera.fy = k[4];
  c.camera.cy = k[5];
  const cv::FileNode D = node({"distortion_coefficients", "distCoeffs", "dist_coeffs", "D"});
  if (!D.empty()) {
    const auto d = mat(D, "distortion_coefficients");
    if (d.size() < 4) throw ParseError(source, 0, "at least 4 distortion coefficients", std::to_string(d.size()));
    c.distortion = distortion_from(d);
  }
  const cv::FileNode W = node({"image_width"}), H = node({"image_height"}), S = node({"image_size", "size"});
  if (!W.empty() && !H.empty()) {
    c.camera.width = static_cast<int>(W);
    c.camera.height = static_cast<int>(H);
  } else if (!S.empty()) {
    const auto s = mat(S, "image_size");
    if (s.size() != 2) throw ParseError(source, 0, "image_size [width, height]", std::to_string(s.size()) + " values");
    c.camera.width = static_cast<int>(s[0]);
    c.camera.height = static_cast<int>(s[1]);
  } else {
    throw ParseError(source, 0, "image_width and image_height (or image_size)", "none");
  }
  const cv::FileNode R = node({"rvec", "rotation", "R"}), T = node({"tvec", "translation", "T"});
  if (!R.empty()) {
    const auto r = mat(R, "rotation");
    if (r.size() == 3) c.camera.camera_R_world = rotation_from_rodrigues({r[0], r[1], r[2]});
    else if (r.size() == 9) c.camera.camera_R_world = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
    else throw ParseError(source, 0, "a Rodrigues vector (3) or a 3x3 rotation", std::to_string(r.size()) + " values");
  }
  if (!T.empty()) {
    const auto t = mat(T, "translation");
    if (t.size() != 3) throw ParseError(source, 0, "3 values in tvec", std::to_string(t.size()));
    std::string unit = "mm";
    if (!fs["translation_unit"].empty()) unit = static_cast<std::string>(fs["translation_unit"]);
    if (unit != "mm" && unit != "m") throw ParseError(source, 0, "translation_unit \"mm\" or \"m\"", priortrack::quoted(unit));
    c.camera.camera_t_world = Eigen::Vector3d(t[0], t[1], t[2]) * (unit == "m" ? 1000.0 : 1.0);
  }
  if (!fs["name"].empty() && fs["name"].isString()) c.name = static_cast<std::string>(fs["name"]);
  else c.name = path.stem().string();
  check_camera(c, source, 0);
  return {c};
}

}  // namespace

std::vector<CalibratedCamera> parse_pose2sim_toml(const std::string& text, const std::string& source) {
  std::map<std::string, int> lines;
  const Json root = TomlReader(text, source).parse(&lines);
  std::vector<CalibratedCamera> cams;
  for (const auto& [section, body] : root.items()) {
    if (!body.is_object() || !body.contains("matrix")) continue;
    auto line = [&](const std::string& key) {
      const auto it = lines.find(section + "." + key);
      return it == lines.end() ? 0 : it->second;
    };
    auto need = [&](const std::string& key) -> const Json& {
      if (!body.contains(key)) throw ParseError(source, line("matrix"), "key " + key + " in [" + section + "]", "none");
      return body[key];
    };
    CalibratedCamera c;
    c.name = body.contains("name") && body["name"].is_string() ? body["name"].get<std::string>() : section;
    if (body.contains("fisheye") && body["fisheye"].is_boolean() && body["fisheye"].get<bool>())
      throw InvalidArgument(source + ":" + std::to_string(line("fisheye")) + ": camera " + c.name +
                            " has a fisheye lens, which priortrack does not undistort (only the OpenCV k1 k2 p1 p2 k3 model)");
    const auto size = numbers(need("size"), source, line("size"), "size of [" + section + "]", 2, 2);
    c.camera.width = static_cast<int>(std::lround(size[0]));
    c.camera.height = static_cast<int>(std::lround(size[1]));
    const auto k = numbers(need("matrix"), source, line("matrix"), "matrix of [" + section + "]", 9, 9);
    if (k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
      throw ParseError(source, line("matrix"), "matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] in [" + section + "]", priortrack::quoted(need("matrix").dump()));
    c.camera.fx = k[0];
    c.camera.cx = k[2];
    c.camera.fy = k[4];
    c.camera.cy = k[5];
    if (body.contains("distortions"))
      c.distortion = distortion_from(numbers(body["distortions"], source, line("distortions"), "distortions of [" + section + "]", 4, 5));
    const auto r = numbers(need("rotation"), source, line("rotation"), "rotation (Rodrigues) of [" + section + "]", 3, 3);
    const auto t = numbers(need("translation"), source, line("translation"), "translation (m) of [" + section + "]", 3, 3);
    c.camera.camera_R_world = rotation_from_rodrigues({r[0], r[1], r[2]});
    c.camera.camera_t_world = Eigen::Vector3d(t[0], t[1], t[2]) * 1000.0;  // m -> mm
    check_camera(c, source, line("matrix"));
    cams.push_back(std::move(c));
  }
  if (cams.empty()) throw ParseError(source, 1, "at least one camera section with a matrix", "none");
  return cams;
}

std::vector<CalibratedCamera> read_calibration(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".toml") return parse_pose2sim_toml(read_file(path), path.string());
  if (ext == ".yml" || ext == ".yaml" || ext == ".xml") return read_opencv_calibration(path);
  if (ext == ".json") {
    CalibratedCamera c;
    c.camera = read_camera(path);
    c.name = path.stem().string();
    return {c};
  }
  throw InvalidArgument("'" + path.string() + "': unknown calibration format '" + ext +
                        "': expected .toml (Pose2Sim / AniPose), .yml / .yaml / .xml (OpenCV) or .json (priortrack camera)");
}

CalibratedCamera read_calibrated_camera(const std::filesystem::path& path, const std::string& camera_name) {
  const std::vector<CalibratedCamera> cams = read_calibration(path);
  if (camera_name.empty()) return cams.front();
  std::string names;
  for (const auto& c : cams) {
    if (c.name == camera_name) return c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw InvalidArgument("'" + path.string() + "' has no camera named '" + camera_name + "': it holds " + names);
}

}  // namespace priortrack
