#include "priortrack/pca/motion_pca.h"

#include "priortrack/core/thin_svd.h"
#include <algorithm>
#include <cmath>
#include <bit>
#include <cstring>
#include <sstream>
#include <nlohmann/json.hpp>

#include "priortrack/core/error.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/io/skeleton_json.h"
#include "priortrack/motion/root_statistics.h"

namespace priortrack::pca {

namespace {

using json = nlohmann::json;

}  // namespace

bool MotionPcaOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (dims < 0) return fail("dims must be >= 0 (0 = from the variance target), found " + std::to_string(dims));
  if (min_dims < 0) return fail("min_dims must be >= 0 (0 = the variance target alone), found " + std::to_string(min_dims));
  if (dims == 0 && !(variance > 0.0 && variance <= 1.0))
    return fail("variance (Q(d) target) must be in (0, 1], found " + number_text(variance));
  return true;
}

MotionPca MotionPca::learn(const MotionDatabase& db, const MotionPcaOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InvalidArgument("PCA motion model: " + why);
  const Eigen::Index n = db.vectors.rows();
  if (n < 2) throw InvalidArgument("PCA motion model: expected at least 2 motion vectors, found " + std::to_string(n));
  if (!db.vectors.allFinite()) throw InvalidArgument("PCA motion model: the motion vectors hold a non-finite value");
  Parts p;
  p.samples = db.options.samples;
  p.kind = db.options.kind;
  p.database_options = db.options;
  p.variance_target = options.variance;
  p.mean = db.vectors.colwise().mean().transpose();
  const Eigen::MatrixXd centred = db.vectors.rowwise() - p.mean.transpose();
  const ThinSvd svd = thin_svd(centred);
  const Eigen::VectorXd& s = svd.singular_values;
  const double top = s.size() ? s[0] : 0.0;
  int rank = 0;
  while (rank < s.size() && s[rank] > 1e-10 * top && s[rank] > 0) ++rank;
  if (rank == 0) throw InvalidArgument("PCA motion model: all motion vectors are identical (no variance)");
  p.eigenvalues = s.head(rank).array().square() / static_cast<double>(n - 1);
  int d = options.dims;
  if (d > rank)
    throw InvalidArgument("PCA motion model: dims " + std::to_string(d) + " requested, but the " + std::to_string(n) +
                          " motion vectors give only " + std::to_string(rank) + " non-zero eigenvalues");
  if (d == 0) {
    const double total = p.eigenvalues.sum();
    double acc = 0;
    d = rank;
    for (int i = 0; i < rank; ++i) {
      acc += p.eigenvalues[i];
      if (acc / total >= options.variance - 1e-12) {
        d = i + 1;
        break;
      }
    }
    d = std::max(d, std::min(options.min_dims, rank));
  }
  p.basis = svd.V.leftCols(d);
  for (int i = 0; i < d; ++i) {
    Eigen::Index arg = 0;
    p.basis.col(i).cwiseAbs().maxCoeff(&arg);
    if (p.basis(arg, i) < 0) p.basis.col(i) = -p.basis.col(i);
  }
  p.coefficients = centred * p.basis;
  p.info = db.info;
  p.root = db.root;
  p.up = db.up;
  p.legs_together_phases = db.legs_together_phases;
  p.root_statistics = db.root_statistics;
  p.root_statistics_frame_time = db.root_statistics_frame_time;
  // Frame time of the training data: the key-frame spacing is in source frames.
  double ft = 0;
  int count = 0;
  for (const auto& i : db.info) {
    const double frames = i.key_frames.back() - i.key_frames.front();
    if (frames > 0) ft += i.duration_s / frames, ++count;
  }
  p.frame_time = count ? ft / count : 1.0 / 120.0;
  return MotionPca(db.layout, std::move(p));
}

MotionPca::MotionPca(PoseLayout layout, Parts parts) : layout_(std::move(layout)), p_(std::move(parts)) {
  const Eigen::Index md = static_cast<Eigen::Index>(p_.samples) * layout_.size();
  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw InvalidArgument("PCA motion model: " + what);
  };
  check(p_.samples >= 3, "M must be >= 3, found " + std::to_string(p_.samples));
  check(p_.mean.size() == md, "mean motion has " + std::to_string(p_.mean.size()) + " entries, expected M D = " + std::to_string(md));
  check(p_.basis.rows() == md && p_.basis.cols() >= 1,
        "basis is " + std::to_string(p_.basis.rows()) + " x " + std::to_string(p_.basis.cols()) + ", expected " +
            std::to_string(md) + " x d (d >= 1)");
  check(p_.eigenvalues.size() >= p_.basis.cols(), "fewer eigenvalues than eigen-motions");
  check((p_.eigenvalues.array() > 0).all(), "eigenvalues must be positive");
  check(p_.coefficients.cols() == p_.basis.cols() && p_.coefficients.rows() == static_cast<Eigen::Index>(p_.info.size()),
        "training coefficients are " + std::to_string(p_.coefficients.rows()) + " x " + std::to_string(p_.coefficients.cols()) +
            ", expected " + std::to_string(p_.info.size()) + " x " + std::to_string(p_.basis.cols()));
  check(p_.root.position.rows() == p_.samples && p_.root.position.cols() == 3 && p_.root.rotation.rows() == p_.samples &&
            p_.root.rotation.cols() == 4,
        "root trajectory must be M x 3 positions and M x 4 quaternions");
  check(p_.mean.allFinite() && p_.basis.allFinite() && p_.coefficients.allFinite(), "non-finite model values");
  check(p_.frame_time > 0, "frame time must be > 0");
  build_spline();
}

void MotionPca::build_spline() {
  const int m = p_.samples, d = layout_.size(), k = dims();
  Eigen::MatrixXd stacked(m, static_cast<Eigen::Index>(d) * (k + 1));
  for (int c = 0; c <= k; ++c) {
    const Eigen::VectorXd& col = c == 0 ? p_.mean : Eigen::VectorXd(p_.basis.col(c - 1));
    for (int n = 0; n < m; ++n)
      stacked.row(n).segment(static_cast<Eigen::Index>(c) * d, d) = col.segment(static_cast<Eigen::Index>(n) * d, d).transpose();
  }
  spline_ = PhaseSpline(stacked, p_.kind == MotionKind::Cyclic ? PhaseBoundary::Periodic : PhaseBoundary::Natural);
}

double MotionPca::q_of_d(int d) const {
  if (d <= 0) return 0.0;
  if (d >= p_.eigenvalues.size()) return 1.0;
  return p_.eigenvalues.head(d).sum() / p_.eigenvalues.sum();
}

Eigen::VectorXd MotionPca::q_curve() const {
  Eigen::VectorXd q(p_.eigenvalues.size());
  double acc = 0;
  const double total = p_.eigenvalues.sum();
  for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = (acc += p_.eigenvalues[i]) / total;
  return q;
}

double MotionPca::mean_duration_s() const {
  if (p_.info.empty()) return 1.0;
  double s = 0;
  for (const auto& i : p_.info) s += i.duration_s;
  return s / static_cast<double>(p_.info.size());
}

Eigen::VectorXd MotionPca::project(const Eigen::VectorXd& y) const {
  if (y.size() != p_.mean.size())
    throw InvalidArgument("PCA motion model: motion vector has " + std::to_string(y.size()) + " entries, expected " +
                          std::to_string(p_.mean.size()));
  return p_.basis.transpose() * (y - p_.mean);
}

Eigen::VectorXd MotionPca::reconstruct(const Eigen::VectorXd& x) const {
  if (x.size() != dims())
    throw InvalidArgument("PCA motion model: " + std::to_string(x.size()) + " coefficients, expected " + std::to_string(dims()));
  return p_.mean + p_.basis * x;
}

double MotionPca::distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  if (a.size() != dims() || b.size() != dims())
    throw InvalidArgument("PCA motion model: distance between coefficient vectors of sizes " + std::to_string(a.size()) +
                          " and " + std::to_string(b.size()) + ", expected " + std::to_string(dims()));
  const Eigen::VectorXd l = retained_eigenvalues();
  return std::sqrt((l.array() * (a - b).array().square()).sum() / l.sum());
}

void MotionPca::components_at(double mu, Eigen::MatrixXd* values, Eigen::MatrixXd* derivatives) const {
  const int d = pose_size(), k = dims();
  Eigen::VectorXd v(static_cast<Eigen::Index>(d) * (k + 1)), dv;
  spline_.evaluate_columns(mu, 0, static_cast<int>(v.size()), v, derivatives ? &dv : nullptr);
  *values = Eigen::Map<const Eigen::MatrixXd>(v.data(), d, k + 1);
  if (derivatives) *derivatives = Eigen::Map<const Eigen::MatrixXd>(dv.data(), d, k + 1);
}

void MotionPca::pose_at(double mu, const Eigen::VectorXd& x, Eigen::VectorXd* pose, Eigen::VectorXd* dpose_dmu,
                        Eigen::MatrixXd* dpose_dx) const {
  if (x.size() != dims())
    throw InvalidArgument("PCA motion model: " + std::to_string(x.size()) + " coefficients, expected " + std::to_string(dims()));
  Eigen::MatrixXd c, dc;
  components_at(mu, &c, dpose_dmu ? &dc : nullptr);
  const int k = dims();
  *pose = c.col(0) + c.rightCols(k) * x;
  if (dpose_dmu) *dpose_dmu = dc.col(0) + dc.rightCols(k) * x;
  if (dpose_dx) *dpose_dx = c.rightCols(k);
}

Eigen::VectorXd MotionPca::sample_coefficients(std::mt19937_64& rng, double sigma) const {
  if (!(sigma >= 0) || !std::isfinite(sigma))
    throw InvalidArgument("PCA motion model: sampling radius sigma must be finite and >= 0, found " + number_text(sigma));
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd u(dims());
  do {
    for (Eigen::Index i = 0; i < u.size(); ++i) u[i] = normal(rng);
  } while (u.norm() < 1e-12);
  return sigma * (retained_eigenvalues().array().sqrt() * (u / u.norm()).array()).matrix();
}

// ---- model files ------------------------------------------------------------------------------

namespace {

json encode_matrix(const Eigen::MatrixXd& m) {
  std::vector<std::uint8_t> bytes(static_cast<size_t>(m.size()) * sizeof(double));
  // Little-endian hosts only (checked at compile time below), column-major, bit-exact.
  static_assert(std::endian::native == std::endian::little, "model files store little-endian doubles");
  if (!bytes.empty()) std::memcpy(bytes.data(), m.data(), bytes.size());
  return {{"rows", m.rows()}, {"cols", m.cols()}, {"data", json::binary(std::move(bytes))}};
}

class Reader {
 public:
  Reader(const json& j, std::string source, std::string prefix = {}) : j_(j), source_(std::move(source)), prefix_(std::move(prefix)) {}
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& found) const {
    throw ParseError(source_, 0, "payload field '" + prefix_ + key + "' " + expected, found);
  }
  const json& field(const std::string& key) const {
    if (!j_.is_object()) fail(key, "in an object", std::string("a ") + j_.type_name());
    const auto it = j_.find(key);
    if (it == j_.end()) fail(key, "present", "no such field");
    return *it;
  }
  double number(const std::string& key) const {
    const json& f = field(key);
    if (!f.is_number()) fail(key, "a number", std::string("a ") + f.type_name());
    return f.get<double>();
  }
  int integer(const std::string& key) const {
    const json& f = field(key);
    if (!f.is_number_integer()) fail(key, "an integer", std::string("a ") + f.type_name());
    return f.get<int>();
  }
  bool boolean(const std::string& key) const {
    const json& f = field(key);
    if (!f.is_boolean()) fail(key, "a boolean", std::string("a ") + f.type_name());
    return f.get<bool>();
  }
  std::string string(const std::string& key) const {
    const json& f = field(key);
    if (!f.is_string()) fail(key, "a string", std::string("a ") + f.type_name());
    return f.get<std::string>();
  }
  std::vector<double> numbers(const std::string& key) const {
    const json& f = field(key);
    if (!f.is_array()) fail(key, "an array of numbers", std::string("a ") + f.type_name());
    std::vector<double> v;
    for (const json& e : f) {
      if (!e.is_number()) fail(key, "an array of numbers", std::string("an array holding a ") + e.type_name());
      v.push_back(e.get<double>());
    }
    return v;
  }
  Eigen::MatrixXd matrix(const std::string& key, Eigen::Index rows = -1, Eigen::Index cols = -1) const {
    const Reader m(field(key), source_, prefix_ + key + ".");
    const Eigen::Index r = m.integer("rows"), c = m.integer("cols");
    if (r < 0 || c < 0 || (rows >= 0 && r != rows) || (cols >= 0 && c != cols))
      fail(key, "of size " + (rows >= 0 ? std::to_string(rows) : std::string("any")) + " x " +
                    (cols >= 0 ? std::to_string(cols) : std::string("any")),
           std::to_string(r) + " x " + std::to_string(c));
    const json& data = m.field("data");
    if (!data.is_binary()) fail(key + ".data", "a byte string", std::string("a ") + data.type_name());
    const auto& bytes = data.get_binary();
    if (bytes.size() != static_cast<size_t>(r * c) * sizeof(double))
      fail(key + ".data", std::to_string(r * c * 8) + " bytes", std::to_string(bytes.size()) + " bytes");
    Eigen::MatrixXd out(r, c);
    if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
    if (!out.allFinite()) fail(key, "finite", "a non-finite value");
    return out;
  }
  Reader sub(const json& j, const std::string& name) const { return Reader(j, source_, prefix_ + name + "."); }

 private:
  const json& j_;
  std::string source_;
  std::string prefix_;
};

}  // namespace

std::vector<std::uint8_t> encode_motion_pca_payload(const MotionPca& model) {
  const MotionPca::Parts p = model.parts();
  json j;
  j["payload_version"] = 1;
  j["samples"] = p.samples;
  j["kind"] = std::string(motion_kind_name(p.kind));
  j["parameterization"] = std::string(parameterization_name(p.database_options.parameterization));
  j["speed_normalization"] = p.database_options.speed_normalization == SpeedNormalization::Froude ? "froude" : "leg-lengths-per-second";
  j["variance_target"] = p.variance_target;
  j["mean"] = encode_matrix(p.mean);
  j["basis"] = encode_matrix(p.basis);
  j["eigenvalues"] = encode_matrix(p.eigenvalues);
  j["coefficients"] = encode_matrix(p.coefficients);
  json info = json::array();
  for (const MotionVectorInfo& i : p.info)
    info.push_back({{"source", i.source},
                    {"label", i.label},
                    {"source_index", i.source_index},
                    {"key_frames", i.key_frames},
                    {"duration_s", i.duration_s},
                    {"leg_length_mm", i.leg_length_mm},
                    {"speed_mm_per_s", i.speed_mm_per_s},
                    {"normalized_speed", i.normalized_speed},
                    {"parameter", i.parameter},
                    {"parameter_given", i.parameter_given}});
  j["vectors"] = info;
  j["root_position"] = encode_matrix(p.root.position);
  j["root_rotation"] = encode_matrix(p.root.rotation);
  j["root_start_height"] = p.root.start_height;
  j["up"] = {p.up.x(), p.up.y(), p.up.z()};
  j["legs_together_phases"] = p.legs_together_phases;
  j["frame_time"] = p.frame_time;
  j["root_statistics"] = json::parse(p.root_statistics);
  j["root_statistics_frame_time"] = p.root_statistics_frame_time;
  return json::to_cbor(j);
}

MotionPca decode_motion_pca(const std::vector<std::uint8_t>& payload, const std::string& layout_json,
                            const std::string& skeleton_json, const std::string& source) {
  json j;
  try {
    j = json::from_cbor(payload.begin(), payload.end(), true, true);
  } catch (const json::exception& e) {
    throw ParseError(source, 0, "a CBOR pca-motion payload", std::string("invalid CBOR (") + e.what() + ")");
  }
  const Reader r(j, source);
  if (const int v = r.integer("payload_version"); v != 1) r.fail("payload_version", "1", std::to_string(v));
  if (skeleton_json.empty()) throw ParseError(source, 0, "a skeleton in the model envelope", "an empty skeleton slot");
  if (layout_json.empty()) throw ParseError(source, 0, "a pose layout in the model envelope", "an empty layout slot");
  const Skeleton skeleton = skeleton_from_json(skeleton_json, source);
  PoseLayout layout = PoseLayout::from_json_string(layout_json, skeleton, source);
  MotionPca::Parts p;
  p.samples = r.integer("samples");
  if (p.samples < 3) r.fail("samples", ">= 3", std::to_string(p.samples));
  const std::string kind = r.string("kind");
  if (kind != "cyclic" && kind != "acyclic") r.fail("kind", "'cyclic' or 'acyclic'", quoted(kind));
  p.kind = kind == "cyclic" ? MotionKind::Cyclic : MotionKind::Acyclic;
  p.database_options.samples = p.samples;
  p.database_options.kind = p.kind;
  try {
    p.database_options.parameterization = parse_parameterization(r.string("parameterization"));
  } catch (const InvalidArgument& e) {
    r.fail("parameterization", "a parameterization name", e.what());
  }
  if (p.database_options.parameterization != layout.parameterization())
    r.fail("parameterization", "that of the layout", std::string(parameterization_name(p.database_options.parameterization)));
  const std::string sn = r.string("speed_normalization");
  if (sn != "froude" && sn != "leg-lengths-per-second") r.fail("speed_normalization", "'froude' or 'leg-lengths-per-second'", quoted(sn));
  p.database_options.speed_normalization = sn == "froude" ? SpeedNormalization::Froude : SpeedNormalization::LegLengthsPerSecond;
  p.variance_target = r.number("variance_target");
  const Eigen::Index md = static_cast<Eigen::Index>(p.samples) * layout.size();
  p.mean = r.matrix("mean", md, 1);
  p.basis = r.matrix("basis", md, -1);
  p.eigenvalues = r.matrix("eigenvalues", -1, 1);
  p.coefficients = r.matrix("coefficients", -1, p.basis.cols());
  const json& vectors = r.field("vectors");
  if (!vectors.is_array() || vectors.size() != static_cast<size_t>(p.coefficients.rows()))
    r.fail("vectors", "an array of " + std::to_string(p.coefficients.rows()) + " entries",
           vectors.is_array() ? std::to_string(vectors.size()) + " entries" : std::string("a ") + vectors.type_name());
  for (size_t i = 0; i < vectors.size(); ++i) {
    const Reader v = r.sub(vectors[i], "vectors[" + std::to_string(i) + "]");
    MotionVectorInfo info;
    info.source = v.string("source");
    info.label = v.string("label");
    info.source_index = v.integer("source_index");
    info.key_frames = v.numbers("key_frames");
    info.duration_s = v.number("duration_s");
    info.leg_length_mm = v.number("leg_length_mm");
    info.speed_mm_per_s = v.number("speed_mm_per_s");
    info.normalized_speed = v.number("normalized_speed");
    info.parameter = v.number("parameter");
    info.parameter_given = v.boolean("parameter_given");
    p.info.push_back(std::move(info));
  }
  p.root.position = r.matrix("root_position", p.samples, 3);
  p.root.rotation = r.matrix("root_rotation", p.samples, 4);
  p.root.start_height = r.number("root_start_height");
  const std::vector<double> up = r.numbers("up");
  if (up.size() != 3) r.fail("up", "3 numbers", std::to_string(up.size()) + " numbers");
  p.up = Eigen::Vector3d(up[0], up[1], up[2]);
  p.legs_together_phases = r.numbers("legs_together_phases");
  p.frame_time = r.number("frame_time");
  // Optional (files learned before the root terms have neither).
  if (j.contains("root_statistics")) {
    if (!j["root_statistics"].is_object()) r.fail("root_statistics", "an object", j["root_statistics"].type_name());
    p.root_statistics = j["root_statistics"].dump();
    p.root_statistics_frame_time = r.number("root_statistics_frame_time");
    if (!(p.root_statistics_frame_time > 0)) r.fail("root_statistics_frame_time", "> 0", std::to_string(p.root_statistics_frame_time));
    for (const char* key : {"root_velocity", "root_up", "root_turn"}) parse_root_statistics(p.root_statistics, key, source);
  }
  try {
    return MotionPca(std::move(layout), std::move(p));
  } catch (const InvalidArgument& e) {
    throw ParseError(source, 0, "a consistent pca-motion model", e.what());
  }
}

void write_motion_pca(const std::filesystem::path& path, const MotionPca& model) {
  gp::ModelEnvelope e;
  e.model_type = kPcaModelType;
  e.payload = encode_motion_pca_payload(model);
  e.metadata.layout = model.layout().to_json_string();
  e.metadata.skeleton = skeleton_to_json(model.skeleton());
  gp::write_model_file(path, e);
}

MotionPca read_motion_pca(const std::filesystem::path& path) {
  const gp::ModelEnvelope e = gp::read_model_file(path, {kPcaModelType});
  return decode_motion_pca(e.payload, e.metadata.layout, e.metadata.skeleton, path.string());
}

}  // namespace priortrack::pca
