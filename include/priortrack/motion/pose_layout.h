// priortrack/motion/pose_layout.h — the pose vector y of the learned models: which skeleton
// DOF / joint / component every entry is, constant-entry removal, the training mean, and
// encoding / decoding between Motions (DOF vectors) and pose vectors.
//
// Thesis: a pose y is the vector of joint angles psi without the global position and
// orientation g of the root (ch. 4.1 "psi_t ... along with the global position and
// orientation of the root g_t"; ch. 5.2 tracks g separately), in one of the parameterisations
// of ch. 7.1.1 (motion/parameterization.h); "We remove the joint angles from the training data
// that appear irrelevant (i.e., do not vary) in order to prevent the weighting matrix to
// becoming degenerate" (ch. 5.1.2).
//
// Layout. The FULL pose vector lists, joint by joint in skeleton order (the root only when
// options.include_root), the joint's rotation parameters (JointRotationCodec, composition
// order) followed by its translation channels (native mm, file order). Entry names:
//   Euler       "lfemur.Xrotation"           (= Skeleton::dof_name of that DOF)
//   CosSin      "lfemur.Xrotation.cos", "lfemur.Xrotation.sin"
//   Quaternion  "lfemur.qw" "lfemur.qx" "lfemur.qy" "lfemur.qz"
//   ExpMap      "lfemur.ex" "lfemur.ey" "lfemur.ez"
//   translation "Neck.Xposition"             (translation channels below the root, and the
//                                             root's when include_root)
//   Positions   "ltibia.px" "ltibia.py" "ltibia.pz" for every joint but the root (end sites
//               included), relative to the root and, with options.heading_frame, expressed in
//               the root's heading frame (heading_R_world); with include_root, the world
//               positions of every joint, root included.
// The REDUCED pose vector (size()) is the full one without the dropped entries; models see
// the reduced vector. Dropped entries decode to their stored value.
//
// Continuity: encoding a Motion passes each frame's parameters as `previous` to the next
// frame (Euler angles unwrapped by 2 pi, quaternion hemispheres, exp-map 2 pi k shells); the
// first frame is in canonical form. Decoding a sequence uses the previous decoded frame as
// the reference for the Euler solution.
//
// Jacobian for the tracker: decode_with_jacobian() gives every joint's R_j and t_j and the
// generators (body/kinematics.h) of each reduced entry — the DOF-frame angular velocity (or
// translation rate) it induces — so Kinematics::positions_and_jacobian(states, generators,
// size(), ...) returns d joint positions / d y directly (thesis eq. 4.9). The states are those
// of decode(): for Quaternion / ExpMap entries of 1- and 2-DOF joints, a pose vector off the
// joint's family (a GP mean need not stay on it) is projected onto what the joint's channels
// can express (JointRotationCodec::projected_rotation), and the generators differentiate that
// projection.
//
// Serialization: to_json_string() / from_json_string() (nlohmann stays out of this header)
// store options, a skeleton signature (joint and DOF names), the full entry names, dropped
// entries with values, and the mean, so that model files can embed the layout.
//
// Example:
//   PoseLayout layout(motion.skeleton, {.parameterization = Parameterization::ExpMap});
//   layout.fit(layout.encode_full(motion));          // drop constants, store the mean
//   Eigen::MatrixXd Y = layout.encode(motion);       // N x D, D = layout.size()
//   Eigen::VectorXd dofs = layout.decode(Y.row(5).transpose(), motion.frame(5));
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "priortrack/body/kinematics.h"
#include "priortrack/body/skeleton.h"
#include "priortrack/motion/motion.h"
#include "priortrack/motion/parameterization.h"

namespace priortrack {

/// Default tolerance of constant detection: an entry whose range (max - min) over the
/// training rows is at most this is constant. In the entry's units (radians for Euler / exp-map
/// angles, unitless for quaternion and cos-sin components, mm for translations and positions);
/// CMU AMC files store 6 significant digits, so genuinely varying channels exceed it.
inline constexpr double kConstantTolerance = 1e-6;

struct PoseLayoutOptions {
  Parameterization parameterization = Parameterization::ExpMap;
  /// Include the root's channels (the global pose g) in the pose vector; off by default (ch. 5.2).
  bool include_root = false;
  /// Positions only: express root-relative positions in the root's heading frame. Needs
  /// include_root = false.
  bool heading_frame = false;
  /// World up axis, for heading_frame (CMU ASF: +Y).
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();

  bool IsValid(std::string* error) const;
};

enum class EntryKind : unsigned char {
  Rotation,     ///< a parameter of the joint's JointRotationCodec
  Translation,  ///< a native translation channel value (mm)
  Position,     ///< a joint-position coordinate (mm)
};

struct PoseEntry {
  std::string name;
  int joint = -1;
  EntryKind kind = EntryKind::Rotation;
  /// Rotation: parameter index in the joint's codec; Translation: channel index in the joint;
  /// Position: 0, 1, 2 for x, y, z.
  int component = 0;
  /// The skeleton DOF whose native value this entry is (Euler angles, translations), else -1.
  int dof = -1;
};

class PoseLayout {
 public:
  /// Copies the skeleton. Throws InvalidArgument on invalid options, or when an angular
  /// parameterisation meets a joint with more than 3 rotation channels.
  explicit PoseLayout(const Skeleton& skeleton, const PoseLayoutOptions& options = {});

  const Skeleton& skeleton() const noexcept { return skeleton_; }
  /// This layout on another skeleton of the same structure (same joints, parents and
  /// channels; offsets may differ, e.g. body/proportions.h). Throws InvalidArgument otherwise.
  PoseLayout with_skeleton(const Skeleton& skeleton) const;
  const PoseLayoutOptions& options() const noexcept { return options_; }
  Parameterization parameterization() const noexcept { return options_.parameterization; }

  // ---- entries ---------------------------------------------------------------------------
  int full_size() const noexcept { return static_cast<int>(entries_.size()); }
  const std::vector<PoseEntry>& full_entries() const noexcept { return entries_; }
  /// Reduced size D (entries not dropped).
  int size() const noexcept { return static_cast<int>(kept_.size()); }
  /// Reduced entry i.
  const PoseEntry& entry(int i) const { return entries_.at(static_cast<size_t>(kept_.at(static_cast<size_t>(i)))); }
  /// Names of the reduced entries, in order.
  std::vector<std::string> names() const;
  /// Reduced index of the entry with this name, -1 if absent or dropped.
  int find(std::string_view name) const noexcept;
  /// Full index of the entry with this name, -1 if absent.
  int find_full(std::string_view name) const noexcept;
  /// Full index of each reduced entry.
  const std::vector<int>& kept() const noexcept { return kept_; }
  /// Value a dropped full entry decodes to; nullopt for kept entries.
  std::optional<double> dropped_value(int full_index) const;
  /// The codec of a joint's rotation parameters, null for joints without any in the layout.
  const JointRotationCodec* codec(int joint) const;

  // ---- dropping constant or unwanted entries (ch. 5.1.2) ----------------------------------
  /// Full indices whose range over the rows of `full_training` (N x full_size()) is <= tolerance.
  std::vector<int> find_constant_entries(const Eigen::MatrixXd& full_training, double tolerance = kConstantTolerance) const;
  /// Drops one entry (by full index or name); it decodes to `value` from now on. Clears the mean.
  void drop(int full_index, double value);
  void drop(std::string_view name, double value);
  /// Puts a dropped entry back into the reduced vector. Clears the mean.
  void restore(std::string_view name);
  /// Drops every constant entry of `full_training`, each at its column mean; returns how many.
  int drop_constant_entries(const Eigen::MatrixXd& full_training, double tolerance = kConstantTolerance);
  /// drop_constant_entries() then set_mean() of the kept columns.
  void fit(const Eigen::MatrixXd& full_training, double tolerance = kConstantTolerance);

  /// Full vector -> reduced vector (drops entries) and back (restores dropped values).
  Eigen::VectorXd reduce(const Eigen::VectorXd& full) const;
  Eigen::VectorXd expand(const Eigen::VectorXd& reduced) const;
  Eigen::MatrixXd reduce_rows(const Eigen::MatrixXd& full_rows) const;

  // ---- mean --------------------------------------------------------------------------------
  /// The training mean of the reduced vector (size()); empty until set.
  const Eigen::VectorXd& mean() const noexcept { return mean_; }
  bool has_mean() const noexcept { return mean_.size() > 0; }
  void set_mean(const Eigen::VectorXd& reduced_mean);

  // ---- encoding ----------------------------------------------------------------------------
  /// Full pose vector of one DOF vector; `previous_full` (optional) for cross-frame continuity.
  Eigen::VectorXd encode_full(const Eigen::VectorXd& dofs, const Eigen::VectorXd* previous_full = nullptr) const;
  /// Full pose vectors of every frame (N x full_size()), continuous across frames.
  Eigen::MatrixXd encode_full(const Motion& motion) const;
  /// Reduced pose vectors of every frame (N x size()), not centred.
  Eigen::MatrixXd encode(const Motion& motion) const;
  /// Reduced pose vector of one DOF vector; `previous_reduced` (optional) for continuity.
  Eigen::VectorXd encode(const Eigen::VectorXd& dofs, const Eigen::VectorXd* previous_reduced) const;

  // ---- decoding (angular parameterisations; Positions throws InvalidArgument) -------------
  /// DOF vector of a reduced pose vector: channels outside the layout (the root's by default)
  /// come from `template_dofs`, which is also the reference for the nearest Euler solution.
  Eigen::VectorXd decode(const Eigen::VectorXd& reduced, const Eigen::VectorXd& template_dofs) const;
  /// Decodes rows (N x size()); frame t uses frame t-1's result as reference (frame 0 the
  /// template). Channels outside the layout are the template's in every frame.
  FrameMatrix decode_rows(const Eigen::MatrixXd& reduced_rows, const Eigen::VectorXd& template_dofs) const;
  /// Every joint's R_j and t_j (`states`, one per joint) of decode(reduced, template_dofs) —
  /// joints outside the layout from `template_dofs` — and one generator per reduced entry
  /// (param = reduced index): Rotation entries give omega (DOF frame), Translation entries a
  /// unit velocity. Reuses the vectors' capacity: no allocation once they have grown.
  /// `only` (one flag per joint, or null for all): decode only the flagged joints; the states
  /// and generators of the others are left out (for kinematics that evaluate a few chains).
  void decode_with_jacobian(const Eigen::VectorXd& reduced, const Eigen::VectorXd& template_dofs,
                            std::vector<JointState>* states, std::vector<JointGenerator>* generators,
                            const std::vector<unsigned char>* only = nullptr) const;

  // ---- serialization -----------------------------------------------------------------------
  std::string to_json_string() const;
  /// Rebuilds a layout written by to_json_string() for `skeleton`; throws ParseError (naming
  /// `source` and the key) when the text is malformed or the skeleton's joints / DOFs or the
  /// entry names differ from the stored ones.
  static PoseLayout from_json_string(std::string_view text, const Skeleton& skeleton, const std::string& source);

 private:
  struct JointSlots {
    int joint = -1;
    std::optional<JointRotationCodec> codec;
    std::vector<int> rotation_channels;  ///< channel index of each codec angle (composition order)
    int rotation_begin = -1;             ///< full index of the first rotation parameter
    std::vector<std::pair<int, int>> translations;  ///< (full index, channel index)
  };

  void check_dofs(Eigen::Index size, const char* what) const;
  void rebuild_reduced_index();
  double full_value(const Eigen::VectorXd& reduced, int full_index) const {
    const int r = full_to_reduced_[static_cast<size_t>(full_index)];
    return r >= 0 ? reduced[r] : fixed_[static_cast<size_t>(full_index)];
  }
  void encode_positions(const Eigen::VectorXd& dofs, Eigen::VectorXd* full) const;

  Skeleton skeleton_;
  PoseLayoutOptions options_;
  std::vector<PoseEntry> entries_;
  std::vector<JointSlots> slots_;          ///< joints that have entries (angular layouts)
  std::vector<int> slot_of_joint_;         ///< joint -> slot index or -1
  std::vector<int> position_joints_;       ///< Positions: joint of each 3-entry block
  std::vector<unsigned char> dropped_;     ///< per full entry
  std::vector<double> fixed_;              ///< per full entry: decode value when dropped
  std::vector<int> kept_;                  ///< reduced -> full
  std::vector<int> full_to_reduced_;       ///< full -> reduced or -1
  Eigen::VectorXd mean_;
};

}  // namespace priortrack
