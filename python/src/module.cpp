// priortrack Python module (_priortrack): NumPy in and out, the library's units (mm, rad, px).
//
// Arrays: every array argument is converted to float64 and C-contiguous (copied when it is not
// already) and its shape checked; a wrong shape raises ValueError naming the argument, the
// expected and the found shape. Library errors keep their message (file, line, expected):
// priortrack::ParseError and IoError become priortrack.ParseError / priortrack.IoError
// (subclasses of priortrack.Error, itself a RuntimeError), InvalidArgument becomes ValueError.
// Learning and tracking run with the GIL released; their progress callbacks take the GIL back
// to check for signals, so Ctrl-C (KeyboardInterrupt) stops them at the next iteration / frame.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/core/allocator.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/sequences.h"
#include "priortrack/gp/sgplvm.h"
#include "priortrack/io/convert.h"
#include "priortrack/io/model_context.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/io/training_set.h"
#include "priortrack/motion/root_statistics.h"
#include "priortrack/motion/normalize.h"
#include "priortrack/pca/motion_pca.h"
#include "priortrack/pca/motion_sources.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/prior_file.h"
#include "priortrack/track/synth.h"
#include "priortrack/track/silhouettes.h"
#include "priortrack/track/stereo_clouds.h"
#include "priortrack/track/frames.h"
#include "priortrack/video/grey_frames.h"
#include "priortrack/video/stereo.h"
#include "priortrack/track/tracker.h"
#include "priortrack/track/viewer.h"

namespace py = pybind11;
using namespace priortrack;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// ---- arrays ----------------------------------------------------------------------------------

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// Checks the dimensions of `a`; -1 in `shape` accepts any size. Throws ValueError.
void check_shape(const Array& a, const std::vector<py::ssize_t>& shape, const std::string& what, const std::string& expected) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape(static_cast<py::ssize_t>(i)) == shape[i];
  if (!ok) throw py::value_error(what + ": expected an array of shape " + expected + ", found shape " + shape_text(a));
}

Array to_array(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  Array out({m.rows(), m.cols()});
  auto v = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v(i, j) = m(i, j);
  return out;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open '" + path.string() + "'");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

py::object json_to_python(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// ---- interruption ----------------------------------------------------------------------------

/// Called from library callbacks while the GIL is released: takes it, runs pending signal
/// handlers (Ctrl-C raises KeyboardInterrupt there) and the user's callback, and throws
/// py::error_already_set to unwind the C++ call when either raised.
void poll_python(const std::function<void()>& user = {}) {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  if (user) user();
}

// ---- motions ---------------------------------------------------------------------------------

std::vector<std::string> joint_names(const Skeleton& s) {
  std::vector<std::string> out;
  for (const Joint& j : s.joints()) out.push_back(j.name);
  return out;
}

std::vector<std::string> dof_names(const Skeleton& s) {
  std::vector<std::string> out(static_cast<size_t>(s.num_dofs()));
  for (const Joint& j : s.joints())
    for (int c = 0; c < j.num_dofs(); ++c)
      out[static_cast<size_t>(j.first_dof + c)] = j.name + "." + std::string(channel_name(j.channels[static_cast<size_t>(c)]));
  return out;
}

void set_dofs(Motion& m, const Array& dofs) {
  check_shape(dofs, {-1, m.skeleton.num_dofs()}, "Motion.dofs",
              "(frames, " + std::to_string(m.skeleton.num_dofs()) + ") (one column per DOF of the skeleton)");
  if (dofs.shape(0) < 1) throw py::value_error("Motion.dofs: expected at least one frame, found 0");
  FrameMatrix f(dofs.shape(0), dofs.shape(1));
  std::copy(dofs.data(), dofs.data() + dofs.size(), f.data());
  Motion copy = m;
  copy.frames = std::move(f);
  copy.validate();
  m = std::move(copy);
}

/// Joints of a joint set ("common", "thesis9", ...) or "all" (every skeleton joint, in order):
/// skeleton joint indices (-1 where the skeleton has no such joint) and names.
std::pair<std::vector<int>, std::vector<std::string>> joint_selection(const Skeleton& s, const std::string& set) {
  if (set == "all") {
    std::vector<int> idx(static_cast<size_t>(s.num_joints()));
    for (int j = 0; j < s.num_joints(); ++j) idx[static_cast<size_t>(j)] = j;
    return {idx, joint_names(s)};
  }
  const JointSet& js = joint_set_by_name(set);
  return {map_keypoints_to_joints(s, js), js.keypoint_names};
}

py::array_t<double> joint_positions(const Motion& m, const std::string& set) {
  const auto [idx, names] = joint_selection(m.skeleton, set);
  const Kinematics kin(m.skeleton);
  py::array_t<double> out({static_cast<py::ssize_t>(m.num_frames()), static_cast<py::ssize_t>(idx.size()), py::ssize_t{3}});
  auto v = out.mutable_unchecked<3>();
  for (int f = 0; f < m.num_frames(); ++f) {
    const Eigen::Matrix3Xd p = kin.positions(m.frame(f));
    for (size_t k = 0; k < idx.size(); ++k)
      for (int c = 0; c < 3; ++c) v(f, static_cast<py::ssize_t>(k), c) = idx[k] >= 0 ? p(c, idx[k]) : std::nan("");
  }
  return out;
}

// ---- observations ----------------------------------------------------------------------------

py::array_t<double> observation_points(const ObservationSequence& o) {
  py::array_t<double> out({static_cast<py::ssize_t>(o.num_frames()), static_cast<py::ssize_t>(o.num_joints()), py::ssize_t{3}});
  auto v = out.mutable_unchecked<3>();
  for (int f = 0; f < o.num_frames(); ++f)
    for (int j = 0; j < o.num_joints(); ++j) {
      v(f, j, 0) = o.u(f, j);
      v(f, j, 1) = o.v(f, j);
      v(f, j, 2) = o.confidence(f, j);
    }
  return out;
}

void set_observation_points(ObservationSequence& o, const Array& points) {
  check_shape(points, {-1, o.num_joints(), 3}, "Observations.points",
              "(frames, " + std::to_string(o.num_joints()) + ", 3) (u px, v px, confidence per joint)");
  ObservationSequence copy = o;
  const Eigen::Index n = points.shape(0), J = points.shape(1);
  copy.u.resize(n, J);
  copy.v.resize(n, J);
  copy.confidence.resize(n, J);
  auto v = points.unchecked<3>();
  for (Eigen::Index f = 0; f < n; ++f)
    for (Eigen::Index j = 0; j < J; ++j) {
      copy.u(f, j) = v(f, j, 0);
      copy.v(f, j) = v(f, j, 1);
      copy.confidence(f, j) = v(f, j, 2);
    }
  if (copy.clean_u && copy.clean_u->rows() != n) {  // the clean projections no longer match
    copy.clean_u.reset();
    copy.clean_v.reset();
  }
  copy.validate();
  o = std::move(copy);
}

ObservationSequence make_observations(const Array& points, const std::vector<std::string>& names, double fps,
                                      const std::string& joint_set, const std::string& camera_json) {
  ObservationSequence o;
  o.joint_names = names;
  o.joint_set = joint_set;
  o.fps = fps;
  o.source = "<python>";
  if (!camera_json.empty()) o.camera = parse_camera_json(camera_json, "camera");
  o.u = o.v = o.confidence = Eigen::MatrixXd::Zero(0, static_cast<Eigen::Index>(names.size()));
  set_observation_points(o, points);
  if (!(fps > 0)) throw py::value_error("Observations: fps must be > 0, found " + std::to_string(fps));
  return o;
}

// ---- priors ----------------------------------------------------------------------------------

/// A learned prior: a GP model (sgplvm, gpdm, bgpdm) with its training context and the
/// tracker's view of it, or a PCA motion model (pca-motion, thesis ch. 4.1).
struct Prior {
  std::string type;
  std::shared_ptr<const gp::Gpdm> gpdm;
  std::shared_ptr<const gp::Sgplvm> sgplvm;
  std::shared_ptr<const pca::MotionPca> pca;  ///< pca-motion: latent = coefficients of the training motion vectors
  ModelContext context;
  std::shared_ptr<const TrackingPrior> tracking;  ///< empty for models without a pose layout
  gp::LearnSummary summary;                       ///< learning summary (learn() only)

  const Eigen::MatrixXd& latent() const {
    static const Eigen::MatrixXd none;  // the `none` prior has no latent space
    return pca ? pca->training_coefficients() : gpdm ? gpdm->latent_positions() : sgplvm ? sgplvm->latent_positions() : none;
  }
  std::vector<int> sequence_lengths() const {
    if (pca) return std::vector<int>(static_cast<size_t>(pca->training_coefficients().rows()), 1);  // one vector per motion
    return gpdm ? gpdm->sequence_lengths() : sgplvm ? sgplvm->sequence_lengths() : std::vector<int>{};
  }
  int latent_dim() const { return static_cast<int>(latent().cols()); }
  int pose_dim() const {
    return pca ? pca->pose_size() : gpdm ? gpdm->pose_dim() : sgplvm ? sgplvm->pose_dim() : tracking ? tracking->pose_dim() : 0;
  }
  void save(const std::filesystem::path& path) const {
    if (!pca && !gpdm && !sgplvm) throw InvalidArgument("the 'none' prior has no model file (use --prior none --skeleton)");
    if (pca) {
      pca::write_motion_pca(path, *pca);
      return;
    }
    const gp::ModelMetadata meta{model_context_layout_json(context), model_context_skeleton_json(context)};
    if (gpdm)
      gpdm->save(path, meta);
    else
      sgplvm->save(path, meta);
  }
  const TrackingPrior& tracking_prior() const {
    if (!tracking)
      throw InvalidArgument("a '" + type + "' model without a pose layout (learned from a plain matrix?) cannot be used for tracking");
    return *tracking;
  }
};

void attach_tracking(Prior& p) {
  if (p.pca || !p.context.layout) return;
  p.tracking = std::make_shared<const TrackingPrior>(p.gpdm ? make_tracking_prior(p.context, *p.gpdm)
                                                            : make_tracking_prior(p.context, *p.sgplvm));
}

Prior load_prior(const std::filesystem::path& path) {
  Prior p;
  p.type = gp::model_file_type(path);
  gp::ModelMetadata meta;
  if (p.type == "gpdm" || p.type == "bgpdm")
    p.gpdm = std::make_shared<const gp::Gpdm>(gp::Gpdm::load(path, &meta));
  else if (p.type == "sgplvm")
    p.sgplvm = std::make_shared<const gp::Sgplvm>(gp::Sgplvm::load(path, &meta));
  else if (p.type == pca::kPcaModelType) {
    p.pca = std::make_shared<const pca::MotionPca>(pca::read_motion_pca(path));
    p.context.fps = p.pca->frame_time() > 0 ? 1.0 / p.pca->frame_time() : 0.0;
    for (const pca::MotionVectorInfo& info : p.pca->training_info())
      if (p.context.training_files.empty() || p.context.training_files.back() != info.source) p.context.training_files.push_back(info.source);
    return p;
  } else
    throw ParseError(path.string(), 0, "a prior model (sgplvm, gpdm, bgpdm or pca-motion)", "model type '" + p.type + "'");
  p.context = decode_model_context(meta.layout, meta.skeleton, path.string());
  attach_tracking(p);
  return p;
}

py::bytes prior_to_bytes(const Prior& p) {
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() /
                                    ("priortrack-pickle-" + std::to_string(std::random_device{}()) + ".model");
  p.save(tmp);
  std::string bytes = read_text(tmp);
  std::filesystem::remove(tmp);
  return py::bytes(bytes);
}

Prior prior_from_bytes(const py::bytes& data) {
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() /
                                    ("priortrack-unpickle-" + std::to_string(std::random_device{}()) + ".model");
  {
    std::ofstream out(tmp, std::ios::binary);
    const std::string s = data;
    out.write(s.data(), static_cast<std::streamsize>(s.size()));
    if (!out) throw IoError("cannot write '" + tmp.string() + "'");
  }
  try {
    Prior p = load_prior(tmp);
    std::filesystem::remove(tmp);
    return p;
  } catch (...) {
    std::filesystem::remove(tmp);
    throw;
  }
}

struct LearnArguments {
  std::string model;
  // pca-motion (thesis ch. 4.1): M poses per motion vector, d from the variance target or given
  int samples = 33;
  double variance = 0.9;
  int dims = 0;
  int min_dims = pca::MotionPcaOptions{}.min_dims;
  int latent_dim = 3;
  std::string param = "expmap";
  int subsample = 1;
  int iters = 1000;
  std::string init = "pca";
  std::string optimizer = "scg";
  int active_set = 0;
  bool replicate_first = false;
  std::string close_cycles = "auto";  ///< gp/training_data.h: auto | always | never
  bool cycles_only = false;
  int pose_dims = 0;  ///< > 0: the pose vector's pose_dims highest-variance rotation entries (io/model_context.h)
};

/// As `priortrack learn` from motion files (tools/cmd_learn.cpp): training set, encoding,
/// learning, and the model context with the same "extra" entries.
/// As `priortrack learn --model pca-motion` (tools/cmd_pca_learn.cpp): motion vectors of the
/// gait cycles (or of each whole motion when none has a cycle), PCA.
Prior learn_pca_prior(const std::vector<Motion>& motions, const std::vector<std::string>& names, const LearnArguments& a) {
  if (motions.empty()) throw InvalidArgument("learn: expected motions, found none");
  if (a.samples < 2) throw InvalidArgument("learn: samples must be >= 2, found " + std::to_string(a.samples));
  if (!(a.variance > 0 && a.variance <= 1)) throw InvalidArgument("learn: variance must be in (0, 1], found " + std::to_string(a.variance));
  if (a.dims < 0) throw InvalidArgument("learn: dims must be >= 0 (0: from the variance), found " + std::to_string(a.dims));
  if (a.min_dims < 0) throw InvalidArgument("learn: min_dims must be >= 0 (0: the variance alone), found " + std::to_string(a.min_dims));
  pca::MotionDatabaseOptions dbo;
  dbo.samples = a.samples;
  dbo.parameterization = parse_parameterization(a.param);
  pca::MotionPcaOptions po;
  po.variance = a.variance;
  po.dims = a.dims;
  po.min_dims = a.min_dims;
  Prior p;
  p.type = pca::kPcaModelType;
  {
    py::gil_scoped_release release;
    const pca::MotionDatabase db = pca::database_from_sources(pca::motion_sources_from_motions(motions, names), dbo);
    p.pca = std::make_shared<const pca::MotionPca>(pca::MotionPca::learn(db, po));
  }
  p.context.fps = p.pca->frame_time() > 0 ? 1.0 / p.pca->frame_time() : 0.0;
  for (size_t i = 0; i < motions.size(); ++i)
    p.context.training_files.push_back(i < names.size() && !names[i].empty() ? names[i] : motions[i].source);
  nlohmann::json extra;
  extra["model"] = p.type;
  extra["param"] = a.param;
  extra["samples"] = a.samples;
  extra["variance"] = a.variance;
  extra["dims"] = p.pca->dims();
  extra["kind"] = std::string(pca::motion_kind_name(p.pca->kind()));
  extra["vectors"] = p.pca->training_coefficients().rows();
  const Eigen::VectorXd q = p.pca->q_curve();
  extra["q_of_d"] = std::vector<double>(q.data(), q.data() + q.size());
  p.context.extra_json = extra.dump();
  p.summary.converged = true;  // closed form
  p.summary.message = "PCA (closed form)";
  return p;
}

Prior learn_prior(const std::vector<Motion>& motions, const std::vector<std::string>& names, const LearnArguments& a,
                  const std::function<void(int, double, double)>& progress) {
  if (a.model == pca::kPcaModelType) return learn_pca_prior(motions, names, a);
  if (a.model != "sgplvm" && a.model != "gpdm" && a.model != "bgpdm")
    throw InvalidArgument("learn: model must be sgplvm, gpdm, bgpdm or pca-motion, found '" + a.model + "'");
  if (a.latent_dim < 1) throw InvalidArgument("learn: latent_dim must be >= 1, found " + std::to_string(a.latent_dim));
  if (a.iters < 1) throw InvalidArgument("learn: iters must be >= 1, found " + std::to_string(a.iters));
  if (a.active_set < 0) throw InvalidArgument("learn: active_set must be >= 0, found " + std::to_string(a.active_set));
  if (a.model == "sgplvm" && a.replicate_first)
    throw InvalidArgument("learn: replicate_first is for gpdm / bgpdm (an sgplvm has no dynamics)");
  if (a.model != "sgplvm" && a.active_set > 0) throw InvalidArgument("learn: active_set is for sgplvm (a GPDM uses every pose)");
  const gp::OptimizerMethod method = gp::parse_optimizer_method(a.optimizer);
  const gp::LatentInit init = gp::parse_latent_init(a.init);
  const Parameterization parameterization = parse_parameterization(a.param);

  TrainingSetOptions set_options;
  set_options.subsample = a.subsample;
  set_options.cycles_only = a.cycles_only;
  const TrainingSet t = make_training_set(motions, names, set_options);
  TrainingPoses training = encode_training_motions(t.motions(), parameterization, a.pose_dims);
  Prior p;
  p.type = a.model;
  p.context = std::move(training.context);
  p.context.training_files.clear();  // as the CLI: the arguments (names), one per motion
  for (size_t i = 0; i < motions.size(); ++i)
    p.context.training_files.push_back(i < names.size() && !names[i].empty() ? names[i] : motions[i].source);

  gp::OptimizerOptions o;
  o.method = method;
  o.max_iterations = a.iters;
  o.progress = [&progress](const gp::IterationReport& r) {
    poll_python(progress ? std::function<void()>([&] { progress(r.iteration, r.objective, r.gradient_norm); })
                         : std::function<void()>());
  };
  const std::vector<int> lengths = p.context.sequence_lengths;
  {
    py::gil_scoped_release release;
    if (a.model == "sgplvm") {
      gp::SgplvmOptions so;
      so.latent_dim = a.latent_dim;
      so.init = init;
      so.active_set_size = a.active_set;
      so.optimizer = o;
      p.sgplvm = std::make_shared<const gp::Sgplvm>(gp::Sgplvm::learn(training.poses, lengths, so, &p.summary));
    } else {
      gp::GpdmOptions go;
      go.latent_dim = a.latent_dim;
      go.init = init;
      go.balanced = a.model == "bgpdm";
      go.data.replicate_first_pose = a.replicate_first;
      go.data.close_cycles = gp::parse_close_cycles(a.close_cycles);
      go.optimizer = o;
      p.gpdm = std::make_shared<const gp::Gpdm>(gp::Gpdm::learn(training.poses, lengths, go, &p.summary));
    }
  }
  p.context.sequence_lengths = lengths;
  p.context.learn_seconds = p.summary.seconds;

  const Eigen::Vector3d up = detect_up_axis(t.sequences.front().motion);
  const Eigen::Vector3d velocity = training_root_velocity(t, up);
  nlohmann::json extra, seqs = nlohmann::json::array();
  for (const TrainingSequence& s : t.sequences)
    seqs.push_back({{"file", s.file}, {"start", s.start}, {"end", s.end}, {"poses", s.motion.num_frames()}});
  extra["sequences"] = seqs;
  extra["source_fps"] = t.source_fps;
  extra["up"] = {up.x(), up.y(), up.z()};
  extra["root_velocity_mm_per_frame"] = {velocity.x(), velocity.y(), velocity.z()};
  for (const auto& [key, text] : root_statistics_members(t.motions(), up, training.poses)) extra[key] = nlohmann::json::parse(text);
  extra["transferred_files"] = t.transferred_files;
  extra["model"] = a.model;
  extra["latent_dim"] = a.latent_dim;
  extra["param"] = a.param;
  extra["init"] = a.init;
  extra["subsample"] = a.subsample;
  extra["iters"] = a.iters;
  extra["optimizer"] = a.optimizer;
  extra["replicate_first"] = a.replicate_first;
  extra["close_cycles"] = a.close_cycles;
  extra["cycles_only"] = a.cycles_only;
  extra["pose_dims"] = a.pose_dims;
  extra["active_set"] = a.active_set;
  extra["jumps"] = gp::count_jumps(p.latent(), p.sequence_lengths());
  p.context.extra_json = extra.dump();
  attach_tracking(p);
  return p;
}

// ---- tracking --------------------------------------------------------------------------------

struct TrackOutput {
  Motion motion;
  Eigen::MatrixXd latent;
  std::string report_json;
};

/// track(mode=...): true for "full", false for "mean-pose".
bool parse_mode(const py::handle& v) {
  const std::string m = v.cast<std::string>();
  if (m != "full" && m != "mean-pose" && m != "mean_pose")
    throw InvalidArgument("track: mode must be 'full' or 'mean-pose', found '" + m + "'");
  return m == "full";
}

RobustLoss parse_robust(const py::handle& v) {
  const std::string r = v.cast<std::string>();
  if (r != "none" && r != "huber" && r != "cauchy")
    throw InvalidArgument("track: robust must be 'none', 'huber' or 'cauchy', found '" + r + "'");
  return r == "huber" ? RobustLoss::Huber : r == "cauchy" ? RobustLoss::Cauchy : RobustLoss::None;
}

/// The silhouette term's sampling from its Python name.
SilhouetteSampling parse_sampling(const py::handle& v) {
  const std::string k = v.cast<std::string>();
  if (k == "thickness") return SilhouetteSampling::Thickness;
  if (k == "uniform") return SilhouetteSampling::Uniform;
  throw InvalidArgument("track: silhouette_sampling must be 'thickness' or 'uniform', found '" + k + "'");
}

/// Sets the image-term field `key` (track/image_term_options.h) of either tracker's options;
/// false when `key` is not one.
bool image_term_option(const std::string& key, const py::handle& v, ImageTermOptions* o) {
  if (key == "silhouette_weight") o->silhouette_weight = v.cast<double>();
  else if (key == "silhouette_sigma_mm") o->silhouette_sigma_mm = v.cast<double>();
  else if (key == "silhouette_samples") o->silhouette_samples = v.cast<int>();
  else if (key == "silhouette_background_samples") o->silhouette_background_samples = v.cast<int>();
  else if (key == "silhouette_sampling") o->silhouette_sampling = parse_sampling(v);
  else if (key == "stereo_weight") o->stereo_weight = v.cast<double>();
  else if (key == "stereo_sigma") o->stereo_sigma = v.cast<double>();
  else if (key == "stereo_points") o->stereo_points = v.cast<int>();
  else if (key == "stereo_sharpness") o->stereo_sharpness = v.cast<double>();
  else if (key == "stereo_gate_mm") o->stereo_gate_mm = v.cast<double>();
  else if (key == "flow_weight") o->flow_weight = v.cast<double>();
  else if (key == "flow_sigma_px") o->flow_sigma_px = v.cast<double>();
  else if (key == "flow_points") o->flow_points = v.cast<int>();
  else if (key == "flow_window_px") o->flow_window_px = v.cast<int>();
  else if (key == "flow_levels") o->flow_levels = v.cast<int>();
  else if (key == "flow_max_forward_backward_px") o->flow_max_forward_backward_px = v.cast<double>();
  else return false;
  return true;
}

TrackerOptions tracker_options(const py::kwargs& kw) {
  TrackerOptions t;
  for (const auto& item : kw) {
    const std::string key = py::str(item.first);
    const py::handle v = item.second;
    if (key == "sigma_e") t.sigma_e = v.cast<double>();
    else if (key == "sigma_e_per_view") t.sigma_e_per_view = v.cast<std::vector<double>>();
    else if (key == "window") t.window = v.cast<int>();
    else if (key == "mode") t.mode = parse_mode(v) ? TrackMode::Full : TrackMode::MeanPose;
    else if (key == "robust") t.robust = parse_robust(v);
    else if (key == "robust_scale_px") t.robust_scale_px = v.cast<double>();
    else if (key == "dynamics_lambda") t.dynamics_lambda = v.cast<double>();
    else if (key == "dynamics_step_ratio") t.dynamics_step_ratio = v.cast<double>();
    else if (key == "sigma_z") t.sigma_z = v.cast<double>();
    else if (key == "sigma_o") t.sigma_o = v.cast<double>();
    else if (key == "sigma_y") t.sigma_y = v.cast<double>();
    else if (key == "alternations") t.alternations = v.cast<int>();
    else if (key == "pose_pieces") t.pose_pieces = v.cast<bool>();
    else if (key == "max_solver_iterations") t.max_solver_iterations = v.cast<int>();
    else if (key == "function_tolerance") t.function_tolerance = v.cast<double>();
    else if (key == "joint_limits") t.joint_limits = v.cast<bool>();
    else if (key == "joint_limit_sigma") t.joint_limit_sigma = v.cast<double>();
    else if (key == "frame_step") t.frame_step = v.cast<int>();
    else if (key == "init_candidates") t.init_candidates = v.cast<int>();
    else if (key == "estimate_proportions") t.estimate_proportions = v.cast<bool>();
    else if (key == "estimate_style") t.estimate_style = v.cast<bool>();
    else if (key == "refine_focal") t.refine_focal = v.cast<bool>();
    else if (key == "robust_prior_scale") t.robust_prior_scale = v.cast<double>();
    else if (key == "root_velocity_weight") t.root_velocity_weight = v.cast<double>();
    else if (key == "root_up_weight") t.root_up_weight = v.cast<double>();
    else if (key == "root_up_given_pose") t.root_up_given_pose = v.cast<bool>();
    else if (key == "root_up_retry_ratio") t.root_up_retry_ratio = v.cast<double>();
    else if (key == "root_turn_weight") t.root_turn_weight = v.cast<double>();
    else if (key == "focal_sigma_log") t.focal_sigma_log = v.cast<double>();
    else if (key == "proportion_sigma_scale") t.proportion_sigma_scale = v.cast<double>();
    else if (key == "proportion_sigma_segment") t.proportion_sigma_segment = v.cast<double>();
    else if (key == "proportion_frames") t.proportion_frames = v.cast<int>();
    else if (key == "keypoint_offsets") {
      if (py::isinstance<py::str>(v)) {
        const std::string k = v.cast<std::string>();
        if (k != "auto" && k != "on" && k != "off")
          throw InvalidArgument("track: keypoint_offsets must be 'auto', 'on' or 'off', found '" + k + "'");
        t.keypoint_offsets = k == "auto" ? -1 : k == "on" ? 1 : 0;
      } else {
        t.keypoint_offsets = v.cast<bool>() ? 1 : 0;
      }
    } else if (key == "keypoint_offset_sigma_mm") t.keypoint_offset_sigma_mm = v.cast<double>();
    else if (image_term_option(key, v, &t)) continue;
    else if (key == "initial_motion") {
      if (!v.is_none()) t.initial_motion = v.cast<Motion>();
    } else
      throw py::type_error("track: unknown option '" + key +
                           "' (TrackerOptions fields: sigma_e, sigma_e_per_view, window, mode, robust, robust_scale_px, dynamics_lambda, "
                           "dynamics_step_ratio, sigma_z, sigma_o, sigma_y, alternations, pose_pieces, max_solver_iterations, "
                           "function_tolerance, joint_limits, frame_step, init_candidates, initial_motion, "
                           "estimate_proportions, estimate_style, refine_focal, focal_sigma_log, robust_prior_scale, root_velocity_weight, root_up_weight, root_up_given_pose, root_up_retry_ratio, root_turn_weight, proportion_sigma_scale, proportion_sigma_segment, "
                           "proportion_frames, keypoint_offsets, keypoint_offset_sigma_mm, silhouette_weight, silhouette_sigma_mm, "
                           "silhouette_samples, silhouette_background_samples, silhouette_sampling, stereo_weight, stereo_sigma, stereo_points, "
                           "stereo_gate_mm, stereo_sharpness, flow_weight, flow_sigma_px, flow_points, flow_window_px, flow_levels, "
                           "flow_max_forward_backward_px)");
  }
  std::string error;
  if (!t.IsValid(&error)) throw InvalidArgument("track: " + error);
  return t;
}

/// PcaTrackerOptions from the keyword options that mean the same for the PCA tracker.
pca::PcaTrackerOptions pca_tracker_options(const py::kwargs& kw) {
  pca::PcaTrackerOptions o;
  for (const auto& item : kw) {
    const std::string key = py::str(item.first);
    const py::handle v = item.second;
    if (key == "sigma_e") o.sigma_e = v.cast<double>();
    else if (key == "window") o.window = v.cast<int>();
    else if (key == "mode") o.fix_coefficients = !parse_mode(v);
    else if (key == "robust") o.robust = parse_robust(v);
    else if (key == "robust_scale_px") o.robust_scale_px = v.cast<double>();
    else if (key == "sigma_z") o.sigma_z = v.cast<double>();
    else if (key == "sigma_o") o.sigma_o = v.cast<double>();
    else if (key == "max_iterations" || key == "max_solver_iterations") o.max_iterations = v.cast<int>();
    else if (image_term_option(key, v, &o)) continue;
    // One view: the GP tracker's automatic weight (-1) is 1.
    else if (key == "root_up_weight") o.root_up_weight = TrackerOptions::single_view_default(v.cast<double>(), 1);
    else if (key == "root_turn_weight") o.root_turn_weight = TrackerOptions::single_view_default(v.cast<double>(), 1);
    else if (key == "root_up_given_pose") o.root_up_given_pose = v.cast<bool>();
    else if (key == "initial_motion") {
      if (!v.is_none()) o.initial_motion = v.cast<Motion>();
    } else
      throw py::type_error("track: unknown option '" + key +
                           "' for a pca-motion prior (PcaTrackerOptions fields: sigma_e, window, mode, robust, "
                           "robust_scale_px, sigma_z, sigma_o, max_iterations, initial_motion, stereo_weight, stereo_sigma, "
                           "stereo_points, stereo_gate_mm, stereo_sharpness, root_up_weight, root_up_given_pose, root_turn_weight, "
                           "silhouette_weight, silhouette_sigma_mm, silhouette_samples, silhouette_background_samples, "
                           "silhouette_sampling, flow_weight, flow_sigma_px, flow_points, flow_window_px, flow_levels, "
                           "flow_max_forward_backward_px)");
  }
  std::string error;
  if (!o.IsValid(&error)) throw InvalidArgument("track: " + error);
  return o;
}

/// As `priortrack track` with a pca-motion model: the latent path is the per-frame coefficients.
TrackOutput run_track_pca(const pca::MotionPca& model, const ObservationSequence& obs, const pca::PcaTrackerOptions& options,
                          const std::vector<SilhouetteSequence>& silhouettes, const std::vector<StereoSequence>& stereo,
                          const std::vector<GreyFrames>& frames, const std::function<void(int, int)>& progress) {
  TrackOutput out;
  pca::PcaTrackResult r;
  {
    py::gil_scoped_release release;
    ImageCues cues;
    cues.silhouettes = silhouettes;
    cues.stereo = stereo;
    cues.frames = frames;
    r = pca::track_pca(model, obs, cues, options, [&](int f, int n, const pca::PcaFrameReport&) {
      poll_python(progress ? std::function<void()>([&] { progress(f, n); }) : std::function<void()>());
    });
  }
  out.report_json = pca::pca_track_report_json(r, options);
  out.motion = std::move(r.motion);
  out.latent = std::move(r.coefficients);
  return out;
}

TrackOutput run_track(const TrackingPrior& prior, const std::vector<ObservationSequence>& views, const TrackerOptions& options,
                      const std::vector<SilhouetteSequence>& silhouettes, const std::vector<StereoSequence>& stereo,
                      const std::vector<GreyFrames>& frames, const std::function<void(int, int)>& progress) {
  TrackOutput out;
  TrackResult r;
  {
    py::gil_scoped_release release;
    ImageCues cues;
    cues.silhouettes = silhouettes;
    cues.stereo = stereo;
    cues.frames = frames;
    r = track(prior, views, cues, options, [&](int f, int n, const FrameReport&) {
      poll_python(progress ? std::function<void()>([&] { progress(f, n); }) : std::function<void()>());
    });
  }
  out.report_json = track_report_json(r, prior, options);
  out.motion = std::move(r.motion);
  out.latent = std::move(r.latent);
  return out;
}

}  // namespace

PYBIND11_MODULE(_priortrack, mod) {
  configure_allocator_for_solvers();  // as the CLI (core/allocator.h): tracking is ~3x faster with it
  mod.doc() =
      "priortrack: learned priors of human pose and motion (GPLVM, GPDM, Balanced GPDM) and 3D tracking from 2D joints.\n"
      "Units: mm, rad, px. Arrays are float64 NumPy arrays.";

  static py::exception<Error> error_type(mod, "Error", PyExc_RuntimeError);
  static py::exception<ParseError> parse_error_type(mod, "ParseError", error_type.ptr());
  static py::exception<IoError> io_error_type(mod, "IoError", error_type.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const ParseError& e) {
      parse_error_type(e.what());
    } catch (const IoError& e) {
      io_error_type(e.what());
    } catch (const Error& e) {
      error_type(e.what());
    }
  });

  // ---- Motion
  py::class_<Motion>(mod, "Motion",
                     "A motion: a skeleton and a sequence of DOF vectors (thesis ch. 4.1), rotations in radians, "
                     "translations in mm.")
      .def_property_readonly("fps", &Motion::fps, "frames per second")
      .def_property_readonly("frames", &Motion::num_frames, "number of frames")
      .def_property_readonly("duration", &Motion::duration, "seconds")
      .def_readonly("source", &Motion::source, "file the motion was read from")
      .def_property_readonly("joint_names", [](const Motion& m) { return joint_names(m.skeleton); }, "skeleton joints, in order")
      .def_property_readonly("dof_names", [](const Motion& m) { return dof_names(m.skeleton); },
                             "one name per DOF column: JOINT.CHANNEL")
      .def_property(
          "dofs", [](const Motion& m) { return to_array(m.frames); }, &set_dofs,
          "ndarray (frames, dofs): one row per frame in the skeleton's DOF order (a copy; assign to change)")
      .def("joint_positions", &joint_positions, py::arg("joints") = "common",
           "World joint positions, ndarray (frames, joints, 3) in mm. `joints`: 'common' (every common keypoint), a joint "
           "set name ('thesis9', 'coco17', 'body25', 'mediapipe33') or 'all' (every skeleton joint); NaN where the "
           "skeleton has no such joint.")
      .def("joint_position_names",
           [](const Motion& m, const std::string& set) { return joint_selection(m.skeleton, set).second; },
           py::arg("joints") = "common", "names of the joints joint_positions() returns")
      .def("slice", &Motion::slice, py::arg("start"), py::arg("end"), "frames [start, end) as a new motion")
      .def("__repr__", [](const Motion& m) {
        std::ostringstream s;
        s << "<priortrack.Motion '" << m.source << "': " << m.num_frames() << " frames at " << m.fps() << " Hz, "
          << m.skeleton.num_joints() << " joints, " << m.skeleton.num_dofs() << " dofs>";
        return s.str();
      });

  mod.def(
      "load_motion",
      [](const std::string& argument, std::optional<std::filesystem::path> asf, double bvh_unit_mm) {
        BvhReadOptions bvh;
        bvh.length_unit_mm = bvh_unit_mm;
        return load_motion(argument, asf, bvh);
      },
      py::arg("path"), py::arg("asf") = py::none(), py::arg("bvh_unit_mm") = 0.0,
      "Loads FILE or FILE:START:END (END exclusive): .amc (its ASF found as the CLI does: NN.asf beside NN_MM.amc, else "
      "the only .asf there; or `asf`) or .bvh (`bvh_unit_mm` mm per unit, 0 = guessed).");
  mod.def(
      "save_motion", [](const std::filesystem::path& path, const Motion& m) { save_motion(path, m); }, py::arg("path"),
      py::arg("motion"), "Writes .bvh or .amc (with its .asf) by extension, atomically.");

  // ---- Observations
  py::class_<ObservationSequence>(mod, "Observations",
                                  "2D joint observations (thesis ch. 5.2.1, eq. 6.21): u, v in px (top-left origin) and a "
                                  "confidence in [0, 1] per joint and frame (0 = missing).")
      .def(py::init(&make_observations), py::arg("points"), py::arg("joint_names"), py::arg("fps"),
           py::arg("joint_set") = "common", py::arg("camera_json") = "",
           "points: ndarray (frames, joints, 3) of u, v, confidence; joint names from `joint_set`; camera as "
           "docs/camera_format.md JSON text ('' = the synthetic default).")
      .def_property("points", &observation_points, &set_observation_points,
                    "ndarray (frames, joints, 3): u px, v px, confidence (a copy; assign to change)")
      .def_readonly("fps", &ObservationSequence::fps)
      .def_readonly("joint_set", &ObservationSequence::joint_set)
      .def_readonly("joint_names", &ObservationSequence::joint_names)
      .def_property_readonly("frames", &ObservationSequence::num_frames)
      .def_property_readonly("camera", [](const ObservationSequence& o) { return json_to_python(format_camera_json(o.camera)); },
                             "the camera as a dict (docs/camera_format.md)")
      .def("save", [](const ObservationSequence& o, const std::filesystem::path& p) { write_observations(p, o); }, py::arg("path"),
           "writes the observation JSON (docs/observation_format.md), atomically")
      .def("__repr__", [](const ObservationSequence& o) {
        return "<priortrack.Observations: " + std::to_string(o.num_frames()) + " frames, " + std::to_string(o.num_joints()) +
               " joints (" + o.joint_set + ")>";
      });
  mod.def(
      "read_observations", [](const std::filesystem::path& p) { return read_observations(p); }, py::arg("path"),
      "Reads observation JSON (docs/observation_format.md); errors name the file and what was expected.");
  mod.def(
      "synth",
      [](const Motion& m, const std::string& joints, double noise_px, double drop_prob, const std::vector<std::string>& occlude,
         bool no_global_motion, int subsample, std::uint64_t seed, bool with_truth) -> py::object {
        SynthOptions o;
        o.joints = joints;
        o.noise_px = noise_px;
        o.drop_prob = drop_prob;
        for (const std::string& text : occlude) o.occlusions.push_back(parse_occlusion(text));
        o.no_global_motion = no_global_motion;
        o.subsample = subsample;
        o.seed = seed;
        std::string error;
        if (!o.IsValid(&error)) throw InvalidArgument("synth: " + error);
        Motion truth;
        ObservationSequence obs = synthesize_observations(m, o, &truth);
        if (with_truth) return py::make_tuple(obs, truth);
        return py::cast(obs);
      },
      py::arg("motion"), py::arg("joints") = "all", py::arg("noise_px") = 0.0, py::arg("drop_prob") = 0.0,
      py::arg("occlude") = std::vector<std::string>{}, py::arg("no_global_motion") = false, py::arg("subsample") = 1,
      py::arg("seed") = 1, py::arg("with_truth") = false,
      "Synthetic 2D joint tracks (thesis ch. 7.2.1) as `priortrack synth`: the ch. 7.2.1 camera, Gaussian noise per "
      "coordinate (px), drop-outs, occlusions 'START:END[:JOINT,...]'. with_truth=True returns (observations, truth) "
      "with the motion that was projected (after no_global_motion and subsample).");

  // ---- priors
  py::class_<Prior>(mod, "Prior",
                    "A learned prior: a GP model (sgplvm, gpdm or bgpdm) with its training context, or a PCA motion "
                    "model (pca-motion, thesis ch. 4.1).")
      .def_readonly("type", &Prior::type, "'sgplvm', 'gpdm', 'bgpdm' or 'pca-motion'")
      .def_property_readonly("latent", [](const Prior& p) { return to_array(p.latent()); },
                             "ndarray (N, d): latent positions of the training poses (pca-motion: the coefficients of "
                             "the training motion vectors, eq. 4.17)")
      .def_property_readonly("latent_dim", &Prior::latent_dim)
      .def_property_readonly("pose_dim", &Prior::pose_dim, "D: entries of the reduced pose vector")
      .def_property_readonly("sequence_lengths", &Prior::sequence_lengths)
      .def_property_readonly("fps", [](const Prior& p) { return p.context.fps; }, "rate of the training poses, Hz")
      .def_property_readonly("training_files", [](const Prior& p) { return p.context.training_files; })
      .def_property_readonly("extra", [](const Prior& p) { return json_to_python(p.context.extra_json); },
                             "learning options and training-data details (dict)")
      .def_property_readonly("learn_summary",
                             [](const Prior& p) {
                               py::dict d;
                               d["iterations"] = p.summary.iterations;
                               d["evaluations"] = p.summary.evaluations;
                               d["initial_objective"] = p.summary.initial_objective;
                               d["objective"] = p.summary.final_objective;
                               d["gradient_norm"] = p.summary.gradient_norm;
                               d["seconds"] = p.summary.seconds;
                               d["converged"] = p.summary.converged;
                               d["message"] = p.summary.message;
                               return d;
                             },
                             "what learning did (empty figures for a loaded prior)")
      .def("save", &Prior::save, py::arg("path"), "writes the model file (as `priortrack learn --out`), atomically")
      .def(py::pickle([](const Prior& p) { return prior_to_bytes(p); }, [](const py::bytes& b) { return prior_from_bytes(b); }))
      .def("__repr__", [](const Prior& p) {
        return "<priortrack.Prior " + p.type + ": N = " + std::to_string(p.latent().rows()) + ", D = " +
               std::to_string(p.pose_dim()) + ", d = " + std::to_string(p.latent_dim()) + ">";
      });
  mod.def(
      "none_prior",
      [](const Motion& body) {
        Prior p;
        p.type = "none";
        const Motion m = canonicalize_root(body);
        if (m.num_frames() == 0) throw InvalidArgument("none_prior: the motion has no frame (its first frame starts the tracker)");
        p.tracking = std::make_shared<const TrackingPrior>(make_none_prior(m.skeleton, m.frame(0)));
        p.context.fps = 0.0;
        return p;
      },
      py::arg("body"),
      "The `none` prior of `priortrack track --prior none --skeleton`: the body's skeleton, its first frame as the "
      "initial pose, joint limits and smoothness only (no learned model).");
  mod.def("load_prior", &load_prior, py::arg("path"), "Loads an sgplvm / gpdm / bgpdm / pca-motion model file.");
  mod.def(
      "_learn",
      [](const std::string& model, const std::vector<Motion>& motions, const std::vector<std::string>& names, int latent_dim,
         const std::string& param, int subsample, int iters, const std::string& init, const std::string& optimizer,
         int active_set, bool replicate_first, bool cycles_only, int samples, double variance, int dims, int min_dims,
         const std::function<void(int, double, double)>& progress, const std::string& close_cycles, int pose_dims) {
        LearnArguments a;
        a.pose_dims = pose_dims;
        a.samples = samples;
        a.variance = variance;
        a.dims = dims;
        a.min_dims = min_dims;
        a.model = model;
        a.latent_dim = latent_dim;
        a.param = param;
        a.subsample = subsample;
        a.iters = iters;
        a.init = init;
        a.optimizer = optimizer;
        a.active_set = active_set;
        a.replicate_first = replicate_first;
        a.cycles_only = cycles_only;
        a.close_cycles = close_cycles;
        return learn_prior(motions, names, a, progress);
      },
      py::arg("model"), py::arg("motions"), py::arg("names"), py::arg("latent_dim"), py::arg("param"), py::arg("subsample"),
      py::arg("iters"), py::arg("init"), py::arg("optimizer"), py::arg("active_set"), py::arg("replicate_first"),
      py::arg("cycles_only"), py::arg("samples"), py::arg("variance"), py::arg("dims"), py::arg("min_dims"), py::arg("progress"),
      py::arg("close_cycles") = "auto", py::arg("pose_dims") = 0);

  // ---- tracking
  py::class_<TrackOutput>(mod, "TrackResult", "What track() returns: the tracked motion, its latent path and the report.")
      .def_readonly("motion", &TrackOutput::motion, "on the prior's skeleton, one frame per observation frame")
      .def_property_readonly("latent", [](const TrackOutput& r) { return to_array(r.latent); },
                             "ndarray (frames, d): tracked latent positions")
      .def_property_readonly("report", [](const TrackOutput& r) { return json_to_python(r.report_json); },
                             "dict, as REPORT.json of `priortrack track --report`");
  mod.def(
      "_track",
      [](const Prior& prior, const std::vector<ObservationSequence>& views, const std::vector<SilhouetteSequence>& silhouettes,
         const std::vector<StereoSequence>& stereo, const std::vector<GreyFrames>& frames,
         const std::function<void(int, int)>& progress, const py::kwargs& kw) {
        if (views.empty()) throw InvalidArgument("track: no observations given");
        if (prior.pca) {
          if (views.size() > 1) throw InvalidArgument("track: a pca-motion prior tracks one view; give one Observations");
          return run_track_pca(*prior.pca, views.front(), pca_tracker_options(kw), silhouettes, stereo, frames, progress);
        }
        return run_track(prior.tracking_prior(), views, tracker_options(kw), silhouettes, stereo, frames, progress);
      },
      py::arg("prior"), py::arg("views"), py::arg("silhouettes"), py::arg("stereo"), py::arg("frames"), py::arg("progress"));

  // ---- image cues
  py::class_<SilhouetteSequence>(mod, "Silhouettes",
                                 "Foreground masks of one view, one per frame (track/silhouettes.h): the evidence of the "
                                 "silhouette term.")
      .def_property_readonly("frames", &SilhouetteSequence::num_frames)
      .def_readonly("source", &SilhouetteSequence::source)
      .def(
          "mask",
          [](const SilhouetteSequence& s, int f) {
            if (f < 0 || f >= s.num_frames()) throw py::index_error("frame out of range");
            const SilhouetteMask& m = s.frames[static_cast<size_t>(f)];
            py::array_t<bool> a({m.height, m.width});
            auto v = a.mutable_unchecked<2>();
            for (int r = 0; r < m.height; ++r)
              for (int c = 0; c < m.width; ++c) v(r, c) = m.foreground(c, r);
            return a;
          },
          py::arg("frame"), "ndarray (height, width) of bool, True = foreground")
      .def("__repr__", [](const SilhouetteSequence& s) {
        return "<priortrack.Silhouettes: " + std::to_string(s.num_frames()) + " masks from " + s.source + ">";
      });
  py::class_<GreyFrames>(mod, "VideoFrames",
                         "Grey frames of one view's video, frame f = observation frame f (track/frames.h): the evidence "
                         "of the flow (correspondence) term.")
      .def_property_readonly("frames", &GreyFrames::num_frames)
      .def_readonly("source", &GreyFrames::source)
      .def(
          "frame",
          [](const GreyFrames& s, int f) {
            if (f < 0 || f >= s.num_frames()) throw py::index_error("frame out of range");
            const GreyImage& g = s.frames[static_cast<size_t>(f)];
            py::array_t<std::uint8_t> a({g.height, g.width});
            std::copy(g.pixels.begin(), g.pixels.end(), a.mutable_data());
            return a;
          },
          py::arg("frame"), "ndarray (height, width) of uint8")
      .def("__repr__", [](const GreyFrames& s) {
        return "<priortrack.VideoFrames: " + std::to_string(s.num_frames()) + " frames from " + s.source + ">";
      });
  mod.def(
      "read_video_frames",
      [](const std::filesystem::path& p, int max_frames, double folder_fps) {
        return video::read_grey_frames(p, max_frames, folder_fps);
      },
      py::arg("path"), py::arg("max_frames") = -1, py::arg("folder_fps") = 30.0,
      "Reads a video or image folder as grey frames (the first max_frames; all when < 0), e.g. render's cam.mp4.");
  mod.def(
      "read_silhouettes", [](const std::filesystem::path& p) { return read_silhouette_folder(p); }, py::arg("folder"),
      "Reads a folder of PNG masks in file-name order (what `priortrack render` writes as NAME_silhouette/).");
  py::class_<StereoSequence>(mod, "StereoClouds",
                             "3D point clouds, one per frame, world mm (track/stereo_clouds.h): the evidence of the stereo "
                             "term (thesis eq. 4.14).")
      .def(py::init([](const std::vector<Array>& frames) {
             StereoSequence s;
             s.source = "arrays";
             for (size_t f = 0; f < frames.size(); ++f) {
               check_shape(frames[f], {-1, 3}, "StereoClouds frame " + std::to_string(f), "(points, 3)");
               auto v = frames[f].unchecked<2>();
               StereoCloud c;
               for (py::ssize_t i = 0; i < v.shape(0); ++i) {
                 const Eigen::Vector3d p(v(i, 0), v(i, 1), v(i, 2));
                 if (!p.allFinite()) throw InvalidArgument("StereoClouds: a non-finite point in frame " + std::to_string(f));
                 c.points.push_back(p);
               }
               s.frames.push_back(std::move(c));
             }
             return s;
           }),
           py::arg("frames"), "frames: one ndarray (points, 3) per frame, world mm")
      .def_property_readonly("frames", &StereoSequence::num_frames)
      .def_readonly("source", &StereoSequence::source)
      .def(
          "points",
          [](const StereoSequence& s, int f) {
            if (f < 0 || f >= s.num_frames()) throw py::index_error("frame out of range");
            const auto& pts = s.frames[static_cast<size_t>(f)].points;
            Eigen::MatrixXd m(static_cast<Eigen::Index>(pts.size()), 3);
            for (size_t i = 0; i < pts.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
            return to_array(m);
          },
          py::arg("frame"), "ndarray (points, 3) of frame `frame`, world mm")
      .def("save", [](const StereoSequence& s, const std::filesystem::path& p) { write_stereo_clouds(p, s); }, py::arg("path"),
           "writes the clouds PLY (track/stereo_clouds.h), atomically")
      .def("__repr__", [](const StereoSequence& s) {
        return "<priortrack.StereoClouds: " + std::to_string(s.num_frames()) + " frames, " + std::to_string(s.num_points()) +
               " points>";
      });
  mod.def(
      "read_stereo_clouds", [](const std::filesystem::path& p) { return read_stereo_clouds(p); }, py::arg("path"),
      "Reads a clouds PLY (`priortrack stereo --out`); errors name the file and line.");
  mod.def(
      "stereo_clouds",
      [](const std::filesystem::path& left_video, const std::filesystem::path& right_video, const ObservationSequence& left,
         const ObservationSequence& right, bool region, double min_depth_mm, double max_depth_mm, int stride) {
        video::StereoOptions o;
        o.min_depth_mm = min_depth_mm;
        o.max_depth_mm = max_depth_mm;
        o.stride = stride;
        py::gil_scoped_release release;
        return video::stereo_clouds_from_videos(left_video, right_video, left.camera, right.camera, o,
                                                region ? &left : nullptr, left.num_frames());
      },
      py::arg("left_video"), py::arg("right_video"), py::arg("left"), py::arg("right"), py::arg("region") = true,
      py::arg("min_depth_mm") = video::StereoOptions{}.min_depth_mm, py::arg("max_depth_mm") = video::StereoOptions{}.max_depth_mm,
      py::arg("stride") = video::StereoOptions{}.stride,
      "3D clouds of two synchronised videos of the observations' (pinhole) cameras, one per frame of `left`, as "
      "`priortrack stereo` (video/stereo.h: rectification, StereoSGBM; `region`: the left view's joints' box).");

  // ---- evaluation
  mod.def(
      "evaluate",
      [](const Motion& truth, const Motion& result, std::optional<ObservationSequence> obs) {
        EvaluationOptions o;
        if (obs) o.observations = &*obs;
        return json_to_python(evaluation_json(evaluate_motion(truth, result, o)));
      },
      py::arg("truth"), py::arg("result"), py::arg("observations") = py::none(),
      "Tracking errors as `priortrack eval --json` (thesis ch. 7.2): mpjpe_mm, median_mm, min_mm, max_mm, reproj_px "
      "(with observations), angle_rad, frames, joints, per_joint_mm, world_mpjpe_mm, procrustes_mm, depth_mm and "
      "image_plane_mm (along and across the camera's lines of sight; with observations).");

  // ---- viewer
  mod.def(
      "write_viewer",
      [](const std::filesystem::path& out, const std::vector<Motion>& motions, const std::vector<std::string>& labels,
         std::optional<ObservationSequence> obs, std::optional<Prior> prior, std::optional<Array> latent, const std::string& video,
         int truth) {
        ViewerInput in;
        for (size_t i = 0; i < motions.size(); ++i)
          in.motions.push_back({i < labels.size() ? labels[i] : motions[i].source, motions[i], ""});
        in.truth_index = truth;
        in.observations = std::move(obs);
        if (prior) {
          in.training_latent = prior->latent();
          in.training_sequence_lengths = prior->sequence_lengths();
        }
        if (latent) {
          check_shape(*latent, {-1, -1}, "write_viewer latent", "(frames, d)");
          Eigen::MatrixXd m(latent->shape(0), latent->shape(1));
          auto v = latent->unchecked<2>();
          for (Eigen::Index i = 0; i < m.rows(); ++i)
            for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = v(i, j);
          in.tracked_latent = m;
        }
        in.video = video;
        write_viewer_html(out, in);
      },
      py::arg("path"), py::arg("motions"), py::arg("labels") = std::vector<std::string>{}, py::arg("observations") = py::none(),
      py::arg("prior") = py::none(), py::arg("latent") = py::none(), py::arg("video") = "", py::arg("truth") = -1,
      "Writes the self-contained 3D viewer page (as `priortrack view`). `truth`: index of the motion the others are "
      "compared with (-1: none).");
  mod.def("viewer_available", &viewer_available, "True when three.js was vendored into this build (npm ci in viewer/)");
}
