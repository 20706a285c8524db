#include "priortrack/video/pose_detector.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "priortrack/core/error.h"

extern char** environ;

namespace priortrack::video {

namespace fs = std::filesystem;

fs::path default_detector_dir() {
  if (const char* d = std::getenv("PRIORTRACK_DETECTOR_DIR"); d && *d) return d;
#ifdef PRIORTRACK_DETECTOR_SOURCE_DIR
  return PRIORTRACK_DETECTOR_SOURCE_DIR;
#else
  return "detector";
#endif
}

namespace {

/// One Node process running detector/movenet.js for one model, fed over pipes.
class NodeModel {
 public:
  NodeModel(const MoveNetOptions& o, const std::string& variant) {
    const fs::path dir = o.detector_dir.empty() ? default_detector_dir() : o.detector_dir;
    const fs::path script = dir / "movenet.js";
    std::error_code ec;
    if (!fs::is_regular_file(script, ec)) throw IoError("MoveNet detector: '" + script.string() + "' not found");
    if (!fs::is_directory(dir / "node_modules" / "@tensorflow" / "tfjs-backend-wasm", ec) ||
        !fs::is_directory(dir / "node_modules" / "@vladmandic" / "human-models", ec))
      throw IoError("MoveNet detector: packages missing in '" + (dir / "node_modules").string() +
                    "': run `bash scripts/setup.sh` (npm ci in detector/)");
    std::string node = o.node;
    if (const char* n = std::getenv("PRIORTRACK_NODE"); n && *n && node == "node") node = n;
    int in_pipe[2], out_pipe[2];
    if (pipe(in_pipe) != 0 || pipe(out_pipe) != 0) throw IoError("MoveNet detector: cannot create pipes");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in_pipe[0], 0);
    posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
    posix_spawn_file_actions_addclose(&actions, in_pipe[1]);
    posix_spawn_file_actions_addclose(&actions, out_pipe[0]);
    const std::string script_s = script.string();
    std::vector<char*> argv{const_cast<char*>(node.c_str()), const_cast<char*>(script_s.c_str()),
                            const_cast<char*>(variant.c_str()), nullptr};
    const int rc = posix_spawnp(&pid_, node.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(in_pipe[0]);
    close(out_pipe[1]);
    to_ = in_pipe[1];
    from_ = out_pipe[0];
    if (rc != 0) {
      close(to_);
      close(from_);
      throw IoError("MoveNet detector: cannot start '" + node + "' (" + std::strerror(rc) + "): install Node.js (Debian package nodejs)");
    }
    fcntl(to_, F_SETFD, FD_CLOEXEC);
    fcntl(from_, F_SETFD, FD_CLOEXEC);
    std::string line;
    char c = 0;
    while (true) {
      const ssize_t n = ::read(from_, &c, 1);
      if (n <= 0) {
        stop();
        throw IoError("MoveNet detector: '" + script_s + " " + variant + "' exited before it was ready (see its message above)");
      }
      if (c == '\n') break;
      line += c;
    }
    if (line.rfind("READY ", 0) != 0) {
      stop();
      throw IoError("MoveNet detector: unexpected first line '" + line + "'");
    }
    input_size_ = std::atoi(line.substr(line.rfind(' ') + 1).c_str());
    if (input_size_ <= 0) throw IoError("MoveNet detector: bad input size in '" + line + "'");
  }
  ~NodeModel() { stop(); }
  NodeModel(const NodeModel&) = delete;
  NodeModel& operator=(const NodeModel&) = delete;

  int input_size() const { return input_size_; }

  /// Runs the model on an RGB image of input_size x input_size.
  std::vector<float> run(const cv::Mat& rgb) {
    const std::uint32_t header[2] = {static_cast<std::uint32_t>(rgb.cols), static_cast<std::uint32_t>(rgb.rows)};
    write_all(header, sizeof header);
    for (int r = 0; r < rgb.rows; ++r) write_all(rgb.ptr(r), static_cast<size_t>(rgb.cols) * 3);
    std::uint32_t n = 0;
    read_all(&n, sizeof n);
    if (n == 0 || n > 100000) throw IoError("MoveNet detector: bad reply size " + std::to_string(n));
    std::vector<float> values(n);
    read_all(values.data(), n * sizeof(float));
    return values;
  }

 private:
  void write_all(const void* data, size_t size) {
    const auto* p = static_cast<const char*>(data);
    while (size > 0) {
      const ssize_t n = ::write(to_, p, size);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw IoError("MoveNet detector: the Node process stopped reading (crashed?)");
      p += n;
      size -= static_cast<size_t>(n);
    }
  }
  void read_all(void* data, size_t size) {
    auto* p = static_cast<char*>(data);
    while (size > 0) {
      const ssize_t n = ::read(from_, p, size);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw IoError("MoveNet detector: the Node process ended without a reply (crashed?)");
      p += n;
      size -= static_cast<size_t>(n);
    }
  }
  void stop() {
    if (to_ >= 0) close(to_);
    if (from_ >= 0) close(from_);
    to_ = from_ = -1;
    if (pid_ > 0) {
      int status = 0;
      // Closing stdin ends the script; do not wait forever on a stuck process.
      for (int i = 0; i < 50; ++i) {
        if (waitpid(pid_, &status, WNOHANG) == pid_) {
          pid_ = -1;
          return;
        }
        usleep(20000);
      }
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      pid_ = -1;
    }
  }

  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  int input_size_ = 0;
};

/// Square region of the frame (may extend past the borders: padded black).
struct Crop {
  double x0 = 0, y0 = 0, side = 1;
};

cv::Mat crop_rgb(const ImageView& frame, const Crop& c, int size) {
  const cv::Mat bgr(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.bgr), frame.stride);
  // Affine map crop -> size x size: one warp does crop, pad and resize.
  const double s = size / c.side;
  const cv::Matx23d A(s, 0, -c.x0 * s, 0, s, -c.y0 * s);
  cv::Mat out;
  cv::warpAffine(bgr, out, A, cv::Size(size, size), cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  cv::cvtColor(out, out, cv::COLOR_BGR2RGB);
  return out;
}

PersonKeypoints from_normalised(const float* yxs, const Crop& c) {
  PersonKeypoints p;
  p.u.setZero(17);
  p.v.setZero(17);
  p.confidence.setZero(17);
  for (int i = 0; i < 17; ++i) {
    p.v[i] = c.y0 + yxs[3 * i] * c.side;
    p.u[i] = c.x0 + yxs[3 * i + 1] * c.side;
    p.confidence[i] = std::clamp(static_cast<double>(yxs[3 * i + 2]), 0.0, 1.0);
  }
  p.score = p.confidence.mean();
  return p;
}

class MoveNetDetector final : public PoseDetector {
 public:
  explicit MoveNetDetector(MoveNetOptions o) : o_(std::move(o)), single_(o_, o_.model) {
    if (o_.model != "thunder" && o_.model != "lightning")
      throw InvalidArgument("MoveNet model must be thunder or lightning, not '" + o_.model + "'");
  }
  std::string name() const override { return "movenet-" + o_.model; }

  std::vector<PersonKeypoints> detect(const ImageView& frame, const PersonKeypoints* previous) override {
    if (previous && previous->count(0.3) >= 4) {
      const Eigen::Vector4d b = previous->box(0.3);
      const double side = std::max({o_.crop_scale * std::max(b[2] - b[0], b[3] - b[1]),
                                    0.25 * std::min(frame.width, frame.height), 32.0});
      const Crop c{(b[0] + b[2]) / 2 - side / 2, (b[1] + b[3]) / 2 - side / 2, side};
      const std::vector<float> out = single_.run(crop_rgb(frame, c, single_.input_size()));
      if (out.size() != 51) throw IoError("MoveNet detector: expected 51 values, got " + std::to_string(out.size()));
      PersonKeypoints p = from_normalised(out.data(), c);
      if (p.score >= o_.weak_crop_confidence) return {p};
    }
    return multipose(frame);
  }

 private:
  std::vector<PersonKeypoints> multipose(const ImageView& frame) {
    if (!multi_) multi_ = std::make_unique<NodeModel>(o_, "multipose");
    const double side = std::max(frame.width, frame.height);
    const Crop whole{(frame.width - side) / 2, (frame.height - side) / 2, side};
    const std::vector<float> out = multi_->run(crop_rgb(frame, whole, multi_->input_size()));
    if (out.size() != 6 * 56) throw IoError("MoveNet detector: expected 336 MultiPose values, got " + std::to_string(out.size()));
    std::vector<PersonKeypoints> people;
    for (int k = 0; k < 6; ++k) {
      const float* row = out.data() + 56 * k;
      if (row[55] < o_.multipose_min_score) continue;
      PersonKeypoints p = from_normalised(row, whole);
      p.score = row[55];
      people.push_back(std::move(p));
    }
    // A refinement pass of the single-person model on each found person's crop: MultiPose on
    // the whole frame is coarse for people far from the camera.
    for (PersonKeypoints& p : people) {
      if (p.count(0.2) < 4) continue;
      const Eigen::Vector4d b = p.box(0.2);
      const double s = std::max({o_.crop_scale * std::max(b[2] - b[0], b[3] - b[1]), 0.25 * std::min(frame.width, frame.height), 32.0});
      const Crop c{(b[0] + b[2]) / 2 - s / 2, (b[1] + b[3]) / 2 - s / 2, s};
      const std::vector<float> refined = single_.run(crop_rgb(frame, c, single_.input_size()));
      PersonKeypoints q = from_normalised(refined.data(), c);
      if (q.score >= p.confidence.mean()) {
        q.score = p.score;
        p = std::move(q);
      }
    }
    return people;
  }

  MoveNetOptions o_;
  NodeModel single_;
  std::unique_ptr<NodeModel> multi_;
};

}  // namespace

bool MoveNetOptions::IsValid(std::string* error) const {
  if (model != "thunder" && model != "lightning")
    return invalid_option(error, "model must be 'thunder' or 'lightning', found " + quoted(model));
  if (node.empty()) return invalid_option(error, "node (the Node.js executable) must not be empty");
  if (!(crop_scale > 0) || !std::isfinite(crop_scale))
    return invalid_option(error, "crop_scale must be > 0, found " + number_text(crop_scale));
  if (!(weak_crop_confidence >= 0 && weak_crop_confidence <= 1))
    return invalid_option(error, "weak_crop_confidence must be in [0, 1], found " + number_text(weak_crop_confidence));
  if (!(multipose_min_score >= 0 && multipose_min_score <= 1))
    return invalid_option(error, "multipose_min_score must be in [0, 1], found " + number_text(multipose_min_score));
  return true;
}

std::unique_ptr<PoseDetector> make_movenet_detector(const MoveNetOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("MoveNet detector: " + why);
  return std::make_unique<MoveNetDetector>(options);
}

}  // namespace priortrack::video
