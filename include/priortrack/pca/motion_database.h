// priortrack/pca/motion_database.h — the training set of the PCA motion model: motion vectors
// built from segmented, time-warped and resampled motions (thesis ch. 4.1, 4.1.2, 4.5.2).
//
// A motion vector (eq. 4.1) stacks M poses of one segment,
//
//     y = [psi_1^T, ..., psi_M^T]^T in R^(D M),    y[n D + j] = psi_n[j],
//
// where psi_n is the reduced pose vector of motion/pose_layout.h (joint angles in the chosen
// parameterisation — Euler joint angles by default, as in the thesis — with constant entries
// removed, ch. 5.1.2) at the phase mu_n = n / (M - 1) (eq. 4.3). The root's global position and
// orientation g is NOT part of y (ch. 4.1.2: "we restricted ourselves to temporal models of
// the joint angles"); it is summarised separately (RootTrajectory) so that sampled and
// generated motions can move plausibly.
//
// Segments (ch. 4.1.1: "we first manually identify a small number of key postures specific to
// each motion type. We then linearly time warp the motions so that the key postures are
// temporally aligned ... re-sampled ... using quaternion spherical interpolation"):
//   * Cyclic motions (walks, runs): each complete gait cycle from motion/cycles.h (left heel
//     strike to the next left heel strike), or consecutive pairs of user key frames;
//   * Acyclic motions (jumps, balances, golf swings): one segment per motion through all of
//     its key frames (K >= 2 key postures mapped to equally spaced phases), the whole motion
//     when none are given.
// Resampling: motion/resample.h (linear time warp + slerp), M = 33 for tracking, 100 for
// generation (ch. 4.5.2.1).
//
// Size normalisation (ch. 4.5.2.1): "We normalize the training motions by dividing the
// translation values of the humanoid root by the leg length of the captured subject." The root
// trajectory and the walking speed are stored in leg lengths (motion/normalize.h); the motion
// parameter s of ch. 4.5.3 defaults to the normalised walking speed V = v / L (1/s) of each
// segment, or is given per motion.
//
// Skeleton families: every motion of one database must have the same joints and DOFs (joint
// and DOF names; bone lengths may differ, as between CMU subjects). The bundled iClone files
// come in two root layouts (an RL_BoneRoot above CC_Base_Hip, or CC_Base_Hip as the root);
// io/convert.h canonicalize_root() brings both to one (pca/motion_sources.h applies it).
// Units: mm, radians, seconds; frame positions are 0-based source frames.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/motion/cycles.h"
#include "priortrack/motion/motion.h"
#include "priortrack/motion/normalize.h"
#include "priortrack/motion/pose_layout.h"

namespace priortrack::pca {

enum class MotionKind : unsigned char {
  Cyclic,   ///< gait cycles; the model is periodic in mu
  Acyclic,  ///< one segment between key postures; the model holds its end poses
};
std::string_view motion_kind_name(MotionKind kind) noexcept;

/// One input motion of a database (or a query motion to project).
struct MotionSource {
  Motion motion;
  std::string name;                 ///< the file argument, for reports
  std::string label;                ///< class label (CLI default: CMU subject id of the file name)
  /// Cyclic: empty = detect the gait cycles, else cycles between consecutive key frames.
  /// Acyclic: the key postures of the one segment (>= 2), empty = first and last frame.
  std::vector<double> key_frames;
  std::optional<double> parameter;  ///< motion parameter s given by the user; else normalised speed
};

struct MotionDatabaseOptions {
  int samples = 33;  ///< M (thesis: 33 for tracking, 100 for generation)
  Parameterization parameterization = Parameterization::Euler;  ///< thesis: joint angles
  MotionKind kind = MotionKind::Cyclic;
  CycleOptions cycles;  ///< gait-cycle detection settings (cyclic, no key frames)
  double constant_tolerance = kConstantTolerance;
  SpeedNormalization speed_normalization = SpeedNormalization::LegLengthsPerSecond;

  /// False (and why) for M < 3, Positions (cannot be decoded to joint angles), bad cycle options.
  bool IsValid(std::string* error) const;
};

/// Where a motion vector came from and what it measures.
struct MotionVectorInfo {
  std::string source;               ///< MotionSource::name
  std::string label;
  int source_index = 0;             ///< index into the sources
  std::vector<double> key_frames;   ///< source frame positions of the key postures
  double duration_s = 0;            ///< first to last key frame
  double leg_length_mm = 0;         ///< L of the subject's skeleton
  double speed_mm_per_s = 0;        ///< horizontal root speed over the segment
  double normalized_speed = 0;      ///< V = v / L (or Froude), motion/normalize.h
  double parameter = 0;             ///< motion parameter s: given, else normalized_speed
  bool parameter_given = false;
};

/// Mean root motion over the segments, each relative to its start and expressed in its start
/// heading frame H0 = heading_R_world(world_R_root(0), up) (motion/parameterization.h), lengths
/// in leg lengths:
///   position.row(n) = H0 (p_n - p_0) / L,   rotation.row(n) = quaternion (w, x, y, z) of H0 world_R_root_n.
/// Rotations are averaged as sign-aligned, normalised quaternion sums (they are close).
struct RootTrajectory {
  Eigen::MatrixXd position;   ///< M x 3
  Eigen::MatrixXd rotation;   ///< M x 4
  double start_height = 0;    ///< mean (p_0 . up) / L: root height above the world origin
};

struct MotionDatabase {
  PoseLayout layout;                   ///< reduced pose vector psi (D = layout.size())
  MotionDatabaseOptions options;
  Eigen::MatrixXd vectors;             ///< N x (M D), row i = y_i^T (eq. 4.1)
  std::vector<MotionVectorInfo> info;  ///< one per row
  RootTrajectory root;
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();  ///< world up of the training data
  /// Cyclic: the phases at which the legs pass each other (signed ankle separation crosses
  /// zero; thesis 4.3.4.1 uses 0.25 and 0.75), averaged over the segments; empty if unknown.
  std::vector<double> legs_together_phases;
  /// The root statistics of the training motions (motion/root_statistics.h), as a JSON object
  /// with the members "root_velocity", "root_up", "root_turn" where they exist ("{}": none), per
  /// frame of root_statistics_frame_time s: the sources that gave segments at the first such
  /// source's frame rate (rates within 1%; sources at other rates do not enter).
  std::string root_statistics = "{}";
  double root_statistics_frame_time = 0;

  int num_vectors() const noexcept { return static_cast<int>(vectors.rows()); }
  int samples() const noexcept { return options.samples; }
  int pose_size() const noexcept { return layout.size(); }
};

/// Segments of one source as key-frame lists (each with >= 2 increasing frame positions).
/// Cyclic without key frames: detect_cycles(); a motion without complete cycles gives none.
std::vector<std::vector<double>> find_segments(const MotionSource& source, MotionKind kind,
                                               const CycleOptions& cycles = {});

/// Builds the database: segments of every source, resampled to M poses, the layout fitted on
/// all resampled poses (constant entries dropped), motion vectors, parameters, root trajectory.
/// Throws InvalidArgument for invalid options, no sources, sources of different skeleton
/// structure (naming both), or no segment at all (naming the sources tried).
MotionDatabase build_motion_database(const std::vector<MotionSource>& sources, const MotionDatabaseOptions& options);

/// A query motion projected onto an existing database's layout (same joint / DOF names; the
/// layout is rebuilt for the source's own skeleton). `vectors` N x (M D), `info` one per row.
struct EncodedMotion {
  Eigen::MatrixXd vectors;
  std::vector<MotionVectorInfo> info;
};
EncodedMotion encode_motion(const MotionSource& source, const PoseLayout& layout, const MotionDatabaseOptions& options);

/// M x D pose rows of one resampled segment (key frames in source frames).
Eigen::MatrixXd encode_segment(const Motion& motion, const std::vector<double>& key_frames, const PoseLayout& layout,
                               int samples);

/// The layout `layout` for another skeleton with the same joint and DOF names (e.g. another
/// CMU subject): same entries, dropped values and mean. Throws ParseError naming the mismatch.
PoseLayout layout_for_skeleton(const PoseLayout& layout, const Skeleton& skeleton);

}  // namespace priortrack::pca
