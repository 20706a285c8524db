#include "priortrack/render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <set>
#include <unistd.h>

#include "priortrack/core/error.h"
#include "priortrack/body/rotation.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/motion/resample.h"
#include "priortrack/track/observations.h"

namespace priortrack {

namespace fs = std::filesystem;

namespace {

std::uint64_t splitmix(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double lattice(std::uint64_t key, std::int64_t x, std::int64_t y, std::int64_t z) noexcept {
  std::uint64_t h = splitmix(key ^ static_cast<std::uint64_t>(x) * 0x8CB92BA72F3D8DD7ull);
  h = splitmix(h ^ static_cast<std::uint64_t>(y) * 0xD6E8FEB86659FD93ull);
  h = splitmix(h ^ static_cast<std::uint64_t>(z) * 0xA0761D6478BD642Full);
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double value_noise(const Eigen::Vector3d& p, std::uint64_t key) noexcept {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy), iz = static_cast<std::int64_t>(fz);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) c[a][b][d] = lattice(key, ix + a, iy + b, iz + d);
  auto lerp = [](double u, double v, double t) { return u + (v - u) * t; };
  const double x00 = lerp(c[0][0][0], c[1][0][0], tx), x10 = lerp(c[0][1][0], c[1][1][0], tx);
  const double x01 = lerp(c[0][0][1], c[1][0][1], tx), x11 = lerp(c[0][1][1], c[1][1][1], tx);
  return lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz);
}

std::uint8_t to_byte(double x) noexcept { return static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * x), 0L, 255L)); }

bool usable_name(const std::string& name) {
  if (name.empty() || name.front() == '.' || name.size() > 100) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

cv::Mat as_mat(RgbImage& image) { return cv::Mat(image.height, image.width, CV_8UC3, image.bgr.data()); }

}  // namespace

Eigen::Vector3d part_colour(BodyPart part) noexcept {
  switch (part) {
    case BodyPart::Head: return {0.93, 0.76, 0.62};
    case BodyPart::Torso: return {0.25, 0.45, 0.80};
    case BodyPart::Pelvis: return {0.30, 0.30, 0.45};
    case BodyPart::LeftUpperArm: return {0.90, 0.35, 0.30};
    case BodyPart::RightUpperArm: return {0.30, 0.80, 0.40};
    case BodyPart::LeftLowerArm: return {0.95, 0.55, 0.25};
    case BodyPart::RightLowerArm: return {0.45, 0.85, 0.75};
    case BodyPart::LeftHand: return {0.95, 0.80, 0.30};
    case BodyPart::RightHand: return {0.65, 0.90, 0.35};
    case BodyPart::LeftThigh: return {0.75, 0.25, 0.55};
    case BodyPart::RightThigh: return {0.25, 0.60, 0.65};
    case BodyPart::LeftShin: return {0.85, 0.45, 0.75};
    case BodyPart::RightShin: return {0.40, 0.75, 0.90};
    case BodyPart::LeftFoot: return {0.55, 0.20, 0.25};
    case BodyPart::RightFoot: return {0.20, 0.35, 0.55};
  }
  return {0.5, 0.5, 0.5};
}

RgbImage clutter_background(int width, int height, std::uint64_t seed) {
  if (width <= 0 || height <= 0) throw InvalidArgument("clutter background: size must be positive");
  std::mt19937_64 rng(seed ^ 0x5EEDBAC6ull);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RgbImage image(width, height);
  cv::Mat m = as_mat(image);
  // Coarse colour noise, blurred, then rectangles, then a little fine grain.
  const int cw = std::max(2, width / 16), ch = std::max(2, height / 16);
  cv::Mat coarse(ch, cw, CV_8UC3);
  for (int y = 0; y < ch; ++y)
    for (int x = 0; x < cw; ++x)
      for (int k = 0; k < 3; ++k) coarse.at<cv::Vec3b>(y, x)[k] = to_byte(0.25 + 0.5 * unit(rng));
  cv::resize(coarse, m, m.size(), 0, 0, cv::INTER_CUBIC);
  const int rectangles = 30 + (width * height) / 8000;
  for (int r = 0; r < rectangles; ++r) {
    const int w = 2 + static_cast<int>(unit(rng) * width * 0.25), h = 2 + static_cast<int>(unit(rng) * height * 0.25);
    const int x = static_cast<int>(unit(rng) * width) - w / 2, y = static_cast<int>(unit(rng) * height) - h / 2;
    const cv::Scalar colour(255 * unit(rng), 255 * unit(rng), 255 * unit(rng));
    cv::rectangle(m, cv::Rect(x, y, w, h), colour, unit(rng) < 0.6 ? cv::FILLED : 1 + static_cast<int>(unit(rng) * 3));
  }
  cv::GaussianBlur(m, m, cv::Size(3, 3), 0.8);
  std::normal_distribution<double> grain(0.0, 6.0);
  for (auto& b : image.bgr) b = static_cast<std::uint8_t>(std::clamp<double>(b + grain(rng), 0.0, 255.0));
  return image;
}

RgbImage load_background(const fs::path& path, int width, int height) {
  cv::Mat raw = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (raw.empty() && fs::is_regular_file(path)) {
    // A video: its first frame (a real scene behind the rendered body).
    cv::VideoCapture video(path.string());
    if (video.isOpened()) video.read(raw);
  }
  if (raw.empty()) throw IoError("'" + path.string() + "': cannot read the background (an image, or a video's first frame)");
  // The largest centred region of the output's aspect ratio, scaled: no distortion.
  const double want = static_cast<double>(width) / height, have = static_cast<double>(raw.cols) / raw.rows;
  cv::Rect crop(0, 0, raw.cols, raw.rows);
  if (have > want) {
    crop.width = std::max(1, static_cast<int>(std::lround(raw.rows * want)));
    crop.x = (raw.cols - crop.width) / 2;
  } else {
    crop.height = std::max(1, static_cast<int>(std::lround(raw.cols / want)));
    crop.y = (raw.rows - crop.height) / 2;
  }
  RgbImage image(width, height);
  cv::Mat m = as_mat(image);
  cv::resize(raw(crop), m, m.size(), 0, 0, cv::INTER_AREA);
  return image;
}

bool ShadingOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(texture_period_mm > 0) || !std::isfinite(texture_period_mm)) return fail("texture period must be > 0 mm");
  if (!(texture_amplitude >= 0 && texture_amplitude < 1)) return fail("texture amplitude must be in [0, 1)");
  if (!(ambient >= 0 && ambient <= 1)) return fail("ambient must be in [0, 1]");
  if (!light_camera.allFinite() || light_camera.norm() == 0) return fail("light direction must be finite and non-zero");
  if (!tint.allFinite() || (tint.array() < 0).any()) return fail("tint must be finite and >= 0 per channel");
  return true;
}

double texture_noise(const Eigen::Vector3d& p, int joint, std::uint64_t seed, double period_mm) noexcept {
  const std::uint64_t key = splitmix(seed * 0x2545F4914F6CDD1Dull + static_cast<std::uint64_t>(joint));
  const double coarse = value_noise(p / period_mm, key);
  const double fine = value_noise(p * (2.7 / period_mm) + Eigen::Vector3d(17.3, -5.1, 9.7), key ^ 0xF1E2D3C4B5A69788ull);
  return 0.6 * coarse + 0.4 * fine;
}

RgbImage shade_volume(const PosedVolume& volume, const VolumeImage& image, const PinholeCamera& camera,
                      const RgbImage& background, const ShadingOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("shade_volume: " + why);
  if (background.width != camera.width || background.height != camera.height || image.width != camera.width ||
      image.height != camera.height)
    throw InvalidArgument("shade_volume: background, image and camera sizes differ");
  RgbImage out = background;
  const Eigen::Matrix3d Rt = camera.camera_R_world.transpose();
  const Eigen::Vector3d light = (Rt * options.light_camera).normalized();
  std::vector<Eigen::Isometry3d> joint_T_world(volume.world_T_joint.size());
  for (size_t j = 0; j < joint_T_world.size(); ++j) joint_T_world[j] = volume.world_T_joint[j].inverse();
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const int i = image.metaball(v, u);
      if (i < 0) continue;
      const PosedMetaball& m = volume.metaballs[static_cast<size_t>(i)];
      const double z = image.depth(v, u);
      const Eigen::Vector3d x_cam(z * (u + 0.5 - camera.cx) / camera.fx, z * (v + 0.5 - camera.cy) / camera.fy, z);
      const Eigen::Vector3d x = Rt * (x_cam - camera.camera_t_world);
      Eigen::Vector3d n = m.M * (x - m.center);
      n.normalize();
      const double lambert = std::max(0.0, n.dot(light));
      double noise = 0.5;
      if (m.joint < static_cast<int>(joint_T_world.size()))
        noise = texture_noise(joint_T_world[static_cast<size_t>(m.joint)] * x, m.joint, options.seed, options.texture_period_mm);
      const double shade =
          (options.ambient + (1.0 - options.ambient) * lambert) * (1.0 + options.texture_amplitude * (2.0 * noise - 1.0));
      const Eigen::Vector3d rgb = part_colour(m.part).cwiseProduct(options.tint) * shade;
      std::uint8_t* px = out.at(u, v);
      px[0] = to_byte(rgb.z());
      px[1] = to_byte(rgb.y());
      px[2] = to_byte(rgb.x());
    }
  return out;
}

bool RenderOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  std::set<std::string> names;
  for (const NamedCamera& c : cameras) {
    if (!usable_name(c.name))
      return fail("camera name '" + c.name + "' is not usable in file names (letters, digits, '_', '-', '.'; not starting with '.')");
    if (!names.insert(c.name).second) return fail("camera name '" + c.name + "' given twice");
    std::string why;
    if (!c.camera.IsValid(&why)) return fail("camera '" + c.name + "': " + why);
  }
  if (!(stereo_baseline_mm >= 0) || !std::isfinite(stereo_baseline_mm)) return fail("stereo baseline must be >= 0 mm");
  if (stereo_baseline_mm > 0 && !cameras.empty()) return fail("a stereo baseline needs the automatic camera (no cameras given)");
  SynthOptions s = synth;
  s.camera.reset();
  std::string why;
  if (!s.IsValid(&why)) return fail(why);
  if (!shading.IsValid(&why)) return fail(why);
  for (size_t i = 0; i < others.size(); ++i) {
    const ScenePerson& p = others[i];
    const std::string who = "other person " + std::to_string(i + 1) + " ('" + p.motion.source + "')";
    if (p.motion.num_frames() == 0) return fail(who + " has no frames");
    if (p.first_frame < 0) return fail(who + ": first frame must be >= 0, found " + std::to_string(p.first_frame));
    if (!p.offset_mm.allFinite()) return fail(who + ": the offset must be finite");
    if (!std::isfinite(p.turn_deg)) return fail(who + ": the turn must be finite");
    if (!p.tint.allFinite() || (p.tint.array() < 0).any()) return fail(who + ": tint must be finite and >= 0 per channel");
    if (p.motion.skeleton.num_joints() == 0) return fail(who + " has no skeleton");
    bool translates = false;
    for (Channel ch : p.motion.skeleton.joint(0).channels) translates = translates || !is_rotation(ch);
    if (!translates) return fail(who + ": its root has no translation channels to place it in the scene");
  }
  return true;
}

namespace {

struct CameraOutput {
  NamedCamera named;
  ObservationSequence obs;
  RgbImage background;
  cv::VideoWriter writer;
};

void open_video(cv::VideoWriter* writer, const fs::path& path, double fps, int width, int height) {
  for (const int fourcc : {cv::VideoWriter::fourcc('m', 'p', '4', 'v'), cv::VideoWriter::fourcc('a', 'v', 'c', '1')})
    if (writer->open(path.string(), cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height), true) && writer->isOpened()) return;
  throw IoError("'" + path.string() + "': cannot open an mp4 video writer (" + std::to_string(width) + "x" +
                std::to_string(height) + " at " + std::to_string(fps) + " fps; OpenCV built without FFmpeg?)");
}

void write_png(const fs::path& path, const cv::Mat& m) {
  if (!cv::imwrite(path.string(), m)) throw IoError("'" + path.string() + "': cannot write the PNG");
}

std::string frame_name(int f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d.png", f);
  return buf;
}

Eigen::Vector3d root_position(const Motion& m, int f) {
  const Joint& root = m.skeleton.joint(0);
  return joint_translation(root, m.frames.row(f).data() + root.first_dof);
}

/// Adds `shift` (world, mm) to the root's translation channels in every frame.
void translate_root(Motion* m, const Eigen::Vector3d& shift) {
  const Joint& root = m->skeleton.joint(0);
  for (int c = 0; c < root.num_dofs(); ++c) {
    const Channel ch = root.channels[static_cast<size_t>(c)];
    if (!is_rotation(ch)) m->frames.col(root.first_dof + c).array() += shift[channel_axis(ch)];
  }
}

/// `m` (canonical root: position then three rotation channels) turned by `angle` about `up`
/// through its frame-0 root position.
Motion turned_about(const Motion& motion, double angle, const Eigen::Vector3d& up) {
  Motion m = canonicalize_root(motion);
  if (angle == 0.0) return m;
  const Joint& root = m.skeleton.joint(0);
  std::vector<int> axes;
  for (Channel ch : root.channels)
    if (is_rotation(ch)) axes.push_back(channel_axis(ch));
  const AxisOrder order{axes[0], axes[1], axes[2]};
  const Eigen::Matrix3d Y = Eigen::AngleAxisd(angle, up.normalized()).toRotationMatrix();
  const Eigen::Vector3d p0 = m.frames.row(0).head<3>().transpose();
  Eigen::Vector3d previous;
  for (int f = 0; f < m.num_frames(); ++f) {
    auto row = m.frames.row(f);
    const Eigen::Vector3d p = row.head<3>().transpose();
    row.head<3>() = (p0 + Y * (p - p0)).transpose();
    const Eigen::Vector3d angles = matrix_to_euler(Y * euler_to_matrix(order, row.segment<3>(3).transpose()), order, f ? &previous : nullptr);
    row.segment<3>(3) = angles.transpose();
    previous = angles;
  }
  return m;
}

/// One other person of the scene, placed and posed per output frame.
struct Other {
  Motion motion;
  int first_frame = 0;
  ShadingOptions shading;
  std::unique_ptr<VolumeKinematics> kinematics;
  bool present(int f) const { return f >= first_frame && f - first_frame < motion.num_frames(); }
};

/// The people's images of one camera composited by depth: on return each image holds only the
/// pixels where its surface is the nearest (the rest cleared to background), and `depth` holds
/// everyone's nearest surface (0: background).
void keep_nearest(std::vector<VolumeImage>& images, VolumeImage::Depth* depth) {
  const VolumeImage& first = images.front();
  depth->setZero(first.height, first.width);
  for (int v = 0; v < first.height; ++v)
    for (int u = 0; u < first.width; ++u) {
      int owner = -1;
      for (size_t k = 0; k < images.size(); ++k)
        if (images[k].metaball(v, u) >= 0 && (owner < 0 || images[k].depth(v, u) < (*depth)(v, u))) {
          owner = static_cast<int>(k);
          (*depth)(v, u) = images[k].depth(v, u);
        }
      for (size_t k = 0; k < images.size(); ++k)
        if (static_cast<int>(k) != owner && images[k].metaball(v, u) >= 0) {
          images[k].metaball(v, u) = images[k].part(v, u) = -1;
          images[k].depth(v, u) = 0;
        }
    }
}

}  // namespace

RenderSummary render_motion(const Motion& motion, const RenderOptions& options, const fs::path& out_dir,
                            const std::function<void(int, int)>& progress) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("render: " + why);
  if (out_dir.empty()) throw InvalidArgument("render: the output folder is empty");
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))
    throw IoError("render: '" + out_dir.string() + "' exists and is not a folder");
  motion.validate();
  if (motion.num_frames() == 0) throw InvalidArgument("render: motion '" + motion.source + "' has no frames");

  // The 2D joints (and, for the automatic camera, the camera) come from synth.
  std::vector<CameraOutput> outputs;
  std::vector<std::string> warnings;
  Motion truth;
  std::vector<NamedCamera> cameras = options.cameras;
  if (cameras.empty()) {
    SynthOptions s = options.synth;
    s.camera.reset();
    const PinholeCamera automatic = synthesize_observations(motion, s).camera;
    if (options.stereo_baseline_mm > 0) {
      PinholeCamera left = automatic, right = automatic;
      left.camera_t_world.x() += 0.5 * options.stereo_baseline_mm;   // centre at -B/2 along the camera's x
      right.camera_t_world.x() -= 0.5 * options.stereo_baseline_mm;  // centre at +B/2
      cameras = {{"left", left}, {"right", right}};
    } else {
      cameras = {{"cam", automatic}};
    }
  }
  for (size_t k = 0; k < cameras.size(); ++k) {
    SynthOptions s = options.synth;
    s.camera = cameras[k].camera;
    s.seed = options.synth.seed + k;
    CameraOutput o;
    o.obs = synthesize_observations(motion, s, &truth);
    o.named = NamedCamera{cameras[k].name, o.obs.camera};
    if ((o.obs.confidence.array() > 0).count() == 0)
      warnings.push_back("camera '" + o.named.name + "' sees none of the joints (check its pose and the mocap's world frame)");
    outputs.push_back(std::move(o));
  }
  // Widths measured in the first frame (the iClone retargets' zero pose is not a standing one).
  const Eigen::VectorXd frame0 = truth.frame(0);
  const BodyVolume volume = options.volume ? *options.volume : default_body_volume(truth.skeleton, {}, &frame0);
  VolumeKinematics vk(truth.skeleton, volume);
  for (size_t k = 0; k < outputs.size(); ++k) {
    const PinholeCamera& c = outputs[k].named.camera;
    outputs[k].background = options.background ? load_background(*options.background, c.width, c.height)
                                               : clutter_background(c.width, c.height, options.synth.seed + 7919 * k);
  }
  ShadingOptions shading = options.shading;
  shading.seed = options.synth.seed;
  // The other people: subsampled, placed beside the main person where they enter.
  std::vector<Other> others;
  const Eigen::Vector3d up = estimate_up_axis(truth.skeleton, &frame0);
  for (size_t i = 0; i < options.others.size(); ++i) {
    const ScenePerson& p = options.others[i];
    p.motion.validate();
    Other o;
    o.motion = subsample_motion(p.motion, options.synth.subsample);
    const Eigen::VectorXd start = o.motion.frame(0);
    o.motion = turned_about(o.motion, p.turn_deg * M_PI / 180.0, estimate_up_axis(o.motion.skeleton, &start));
    o.first_frame = p.first_frame;
    if (o.first_frame >= truth.num_frames())
      warnings.push_back("other person " + std::to_string(i + 1) + " enters at frame " + std::to_string(o.first_frame) +
                         ", after the video's last frame " + std::to_string(truth.num_frames() - 1));
    Eigen::Vector3d shift = root_position(truth, std::min(o.first_frame, truth.num_frames() - 1)) - root_position(o.motion, 0);
    shift -= up * up.dot(shift);
    translate_root(&o.motion, shift + p.offset_mm);
    o.shading = shading;
    o.shading.seed = options.synth.seed + 104729 * (i + 1);
    o.shading.tint = p.tint;
    const Eigen::VectorXd first = o.motion.frame(0);
    o.kinematics = std::make_unique<VolumeKinematics>(o.motion.skeleton, default_body_volume(o.motion.skeleton, {}, &first));
    others.push_back(std::move(o));
  }

  // Everything goes into a temporary folder inside out_dir, moved into place at the end.
  const bool created = !fs::exists(out_dir, ec);
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) throw IoError("render: cannot create the folder '" + out_dir.string() + "': " + ec.message());
  const fs::path tmp = out_dir / (".render-tmp-" + std::to_string(::getpid()) + "-" +
                                  std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  RenderSummary summary;
  try {
    if (!fs::create_directory(tmp, ec) || ec) throw IoError("render: cannot write into '" + out_dir.string() + "': " + ec.message());
    for (CameraOutput& o : outputs) {
      const PinholeCamera& c = o.named.camera;
      fs::create_directory(tmp / (o.named.name + "_silhouette"));
      fs::create_directory(tmp / (o.named.name + "_depth"));
      open_video(&o.writer, tmp / (o.named.name + ".mp4"), o.obs.fps, c.width, c.height);
    }
    const auto start = std::chrono::steady_clock::now();
    double shading_seconds = 0.0;
    const int nf = truth.num_frames();
    for (int f = 0; f < nf; ++f) {
      // Everyone in the scene this frame, posed once for all cameras; the main person last.
      std::vector<const PosedVolume*> volumes;
      std::vector<const ShadingOptions*> shadings;
      for (Other& p : others)
        if (p.present(f)) {
          volumes.push_back(&p.kinematics->update(p.motion.frame(f - p.first_frame)));
          shadings.push_back(&p.shading);
        }
      volumes.push_back(&vk.update(truth.frame(f)));
      shadings.push_back(&shading);
      for (CameraOutput& o : outputs) {
        const PinholeCamera& c = o.named.camera;
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<VolumeImage> images;
        for (const PosedVolume* v : volumes) images.push_back(project_volume(*v, c));
        VolumeImage::Depth scene;
        if (images.size() > 1) keep_nearest(images, &scene);
        const VolumeImage& img = images.back();  // the main person's visible pixels
        const VolumeImage::Depth& nearest = images.size() > 1 ? scene : img.depth;
        RgbImage frame = o.background;
        for (size_t k = 0; k < images.size(); ++k) frame = shade_volume(*volumes[k], images[k], c, frame, *shadings[k]);
        shading_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        o.writer.write(as_mat(frame));
        cv::Mat silhouette(c.height, c.width, CV_8UC1), depth(c.height, c.width, CV_16UC1);
        for (int v = 0; v < c.height; ++v)
          for (int u = 0; u < c.width; ++u) {
            const float d = nearest(v, u);
            silhouette.at<std::uint8_t>(v, u) = img.metaball(v, u) >= 0 ? 255 : 0;
            depth.at<std::uint16_t>(v, u) = d > 0 ? static_cast<std::uint16_t>(std::clamp<long>(std::lround(d), 1L, 65535L)) : 0;
          }
        write_png(tmp / (o.named.name + "_silhouette") / frame_name(f), silhouette);
        write_png(tmp / (o.named.name + "_depth") / frame_name(f), depth);
      }
      if (progress) progress(f, nf);
    }
    for (CameraOutput& o : outputs) {
      o.writer.release();
      write_observations(tmp / (o.named.name + ".obs.json"), o.obs);
      summary.cameras.push_back(o.named);
    }
    save_motion(tmp / "truth.bvh", truth);
    summary.frames = nf;
    summary.warnings = warnings;
    summary.seconds_per_frame = nf > 0 ? shading_seconds / (static_cast<double>(nf) * static_cast<double>(outputs.size())) : 0.0;
    summary.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Into place: each output replaces its earlier version (and only that).
    for (const auto& entry : fs::directory_iterator(tmp)) {
      const fs::path dest = out_dir / entry.path().filename();
      if (fs::exists(dest)) fs::remove_all(dest);
      fs::rename(entry.path(), dest);
    }
    fs::remove(tmp);
  } catch (...) {
    for (CameraOutput& o : outputs) o.writer.release();
    fs::remove_all(tmp, ec);
    if (created) fs::remove_all(out_dir, ec);
    throw;
  }
  return summary;
}

}  // namespace priortrack
