// priortrack/render/renderer.h — synthetic videos of the volumetric body with ground truth,
// for testing every image term of the tracker (issue 11; thesis ch. 4.3.2 silhouettes, 4.3.3
// optical flow, 4.4 stereo).
//
// Each frame: the posed volume (body/volume.h) is intersected per pixel (project_volume), and
// the visible surface point x of metaball i is shaded
//
//   colour = part_colour(part_i) * (ambient + (1 - ambient) max(0, n . l)) * (1 + a (2 noise(x_J / period) - 1))
//
// with n = M_i (x - c_i) / |M_i (x - c_i)| the ellipsoid's normal (Lambert), l a fixed light
// direction in the camera frame (from the upper left, behind the camera), and a fixed-seed 3D
// value noise (two octaves, smooth) of the point x_J in the frame of the metaball's joint, so
// the pattern moves with the body and optical flow can lock on. The body is drawn over a
// background: an image (resized to the camera) or a generated clutter (random rectangles and
// blurred noise, fixed seed); the background is the same in every frame (a static camera).
//
// render_motion() writes, for each camera NAME (DIR = the output folder):
//   DIR/NAME.mp4                    the shaded video (mp4v, FFmpeg), at the motion's rate after subsampling
//   DIR/NAME.obs.json               2D joints as `synth` writes them (track/synth.h), same camera
//   DIR/NAME_silhouette/%06d.png    8-bit masks, 0 background, 255 body
//   DIR/NAME_depth/%06d.png         16-bit depth along the camera's +Z in mm, 0 background
// and DIR/truth.bvh, the motion that was rendered (after subsampling). Everything is written
// into a temporary folder inside DIR and moved into place at the end, so a failed run leaves
// no partial output (and removes DIR if it created it). Frame numbers start at 0.
//
// Lens distortion of calibrated cameras is not rendered: the images are those of the ideal
// pinhole camera (calibration/calibration.h's CalibratedCamera::camera), like the 2D joints.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/body/camera.h"
#include "priortrack/body/volume.h"
#include "priortrack/motion/motion.h"
#include "priortrack/track/synth.h"

namespace priortrack {

/// 8-bit colour image, row-major, 3 bytes per pixel in B, G, R order (OpenCV's), no padding.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), bgr(static_cast<size_t>(w) * static_cast<size_t>(h) * 3, 0) {}
  std::uint8_t* at(int u, int v) { return bgr.data() + (static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u)) * 3; }
  const std::uint8_t* at(int u, int v) const {
    return bgr.data() + (static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u)) * 3;
  }
};

/// The base colour of a part (linear RGB in [0, 1]); left and right sides differ.
Eigen::Vector3d part_colour(BodyPart part) noexcept;

/// A cluttered background: blurred colour noise and random rectangles (fixed `seed`).
RgbImage clutter_background(int width, int height, std::uint64_t seed);
/// An image file, or a video file's first frame, cut to the aspect ratio of width x height
/// (centred) and resized to it. Throws IoError if unreadable.
RgbImage load_background(const std::filesystem::path& path, int width, int height);

struct ShadingOptions {
  std::uint64_t seed = 1;               ///< of the texture noise
  double texture_period_mm = 45.0;      ///< lattice spacing of the coarse octave (> 0)
  double texture_amplitude = 0.35;      ///< relative brightness variation, in [0, 1)
  double ambient = 0.3;                 ///< in [0, 1]
  Eigen::Vector3d light_camera = Eigen::Vector3d(-0.4, -0.6, -1.0);  ///< towards the light, camera frame
  /// Multiplies the part colours (per channel R, G, B; >= 0): other people look different.
  Eigen::Vector3d tint = Eigen::Vector3d::Ones();
  bool IsValid(std::string* error) const;
};

/// Texture value in [0, 1] of a point in a joint's frame (mm): smooth 3D value noise, two
/// octaves, lattice values hashed from (seed, joint, lattice cell).
double texture_noise(const Eigen::Vector3d& joint_point, int joint, std::uint64_t seed, double period_mm) noexcept;

/// Draws the visible body of `image` (project_volume of `volume` in `camera`) over `background`
/// (same size as the camera).
RgbImage shade_volume(const PosedVolume& volume, const VolumeImage& image, const PinholeCamera& camera,
                      const RgbImage& background, const ShadingOptions& options = {});

/// Another person in the scene (several people in view, people entering and leaving mid-video),
/// drawn with the same volume model (sized from its own skeleton) and a tint, occluding and
/// occluded by depth. It has no 2D joints and no truth of its own: the rendered person (the
/// motion given to render_motion) is the one tracked.
struct ScenePerson {
  Motion motion;  ///< subsampled like the main motion (RenderOptions::synth.subsample), global motion kept
  /// Output frame where the person's frame 0 is drawn; before it and after its last frame the
  /// person is not in the scene.
  int first_frame = 0;
  /// Where the person starts: its root at its frame 0 is moved to the main person's root at
  /// `first_frame` plus this offset (world, mm; the vertical component of the move is only the
  /// offset's, so each person keeps its own height above the floor).
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();
  /// Turns the whole motion about the vertical through its start (degrees; 180: it walks the
  /// other way, towards and past the main person).
  double turn_deg = 0.0;
  Eigen::Vector3d tint = Eigen::Vector3d(0.55, 0.85, 1.35);  ///< ShadingOptions::tint
};

struct NamedCamera {
  std::string name;
  PinholeCamera camera;
};

struct RenderOptions {
  /// The cameras; empty = the automatic camera of `synth` (track/synth.h, thesis 7.2.1), named "cam".
  std::vector<NamedCamera> cameras;
  /// With the automatic camera: > 0 renders a rectified stereo pair instead, "left" and "right",
  /// the automatic camera moved by -/+ half this baseline (mm) along its x axis (same K and
  /// orientation, so disparity = fx * baseline / depth).
  double stereo_baseline_mm = 0.0;
  /// 2D joints: joints, noise, subsample, seed and the automatic camera's options (its
  /// `camera` field is ignored: the cameras above are used).
  SynthOptions synth;
  std::optional<std::filesystem::path> background;  ///< default: clutter_background(seed)
  ShadingOptions shading;                           ///< its seed is replaced by synth.seed
  std::optional<BodyVolume> volume;                 ///< default: default_body_volume(skeleton, {}, &first frame)
  /// Other people in view. The outputs stay those of the main person: NAME.obs.json its joints,
  /// NAME_silhouette/ its visible pixels (without what the others hide), truth.bvh its motion;
  /// NAME.mp4 and NAME_depth/ show everyone.
  std::vector<ScenePerson> others;
  bool IsValid(std::string* error) const;
};

struct RenderSummary {
  int frames = 0;
  std::vector<NamedCamera> cameras;  ///< as rendered (the automatic one filled in)
  double seconds_per_frame = 0.0;    ///< rendering and shading per camera frame (no file writing)
  double seconds_total = 0.0;
  std::vector<std::string> warnings;  ///< e.g. a camera that sees none of the joints
};

/// Renders `motion` into `out_dir` (see the file comment). `progress` (optional) is called
/// after each frame with (frame, frames). Throws InvalidArgument on bad options or camera
/// names (empty, duplicated, or not usable as file names), IoError when the folder cannot be
/// written or the video not encoded; no partial output is left behind.
RenderSummary render_motion(const Motion& motion, const RenderOptions& options, const std::filesystem::path& out_dir,
                            const std::function<void(int, int)>& progress = {});

}  // namespace priortrack
