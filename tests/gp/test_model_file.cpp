#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "gp/gp_test_data.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/gpdm.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/gp/sgplvm.h"
#include "support/test_support.h"

namespace priortrack::gp {
namespace {

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  const std::string s = read_file(p);
  return {s.begin(), s.end()};
}
void write_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& b) {
  write_file_atomic(p, std::string_view(reinterpret_cast<const char*>(b.data()), b.size()));
}

// Expects `f` to throw a ParseError whose message names `file` and contains `fragment`.
template <class F>
void expect_parse_error(F&& f, const std::filesystem::path& file, const std::string& fragment, const char* what) {
  try {
    f();
    ADD_FAILURE() << what << ": no exception";
  } catch (const ParseError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << what << ": message does not name the file: " << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << what << ": expected '" << fragment << "' in: " << msg;
  }
}

ModelEnvelope sample_envelope() {
  ModelEnvelope e;
  e.model_type = "test-model";
  e.payload = {1, 2, 3, 250, 0, 7};
  e.metadata.layout = R"({"dofs":["a","b"]})";
  e.metadata.skeleton = R"({"joints":3})";
  return e;
}

TEST(ModelFile, EnvelopeRoundTrip) {
  const ModelEnvelope e = sample_envelope();
  const auto bytes = encode_model_envelope(e);
  const ModelEnvelope back = decode_model_envelope(bytes, "memory");
  EXPECT_EQ(back.model_type, e.model_type);
  EXPECT_EQ(back.format_version, kModelFormatVersion);
  EXPECT_EQ(back.payload, e.payload);
  EXPECT_EQ(back.metadata.layout, e.metadata.layout);
  EXPECT_EQ(back.metadata.skeleton, e.metadata.skeleton);
  const auto dir = priortrack::testing::temp_dir("model_file");
  write_model_file(dir / "m.bin", e);
  EXPECT_EQ(model_file_type(dir / "m.bin"), "test-model");
  // FNV-1a 64 reference values.
  EXPECT_EQ(fnv1a64({}), 14695981039346656037ull);
  const std::uint8_t a[] = {'a'};
  EXPECT_EQ(fnv1a64(a), 0xaf63dc4c8601ec8cull);
}

TEST(ModelFile, CorruptOrWrongFilesAreRefusedNamingTheFile) {
  const auto dir = priortrack::testing::temp_dir("model_file_bad");
  const ModelEnvelope e = sample_envelope();
  const auto good = encode_model_envelope(e);
  const auto file = dir / "model.bin";

  write_bytes(file, std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<long>(good.size() / 2)));
  expect_parse_error([&] { read_model_file(file); }, file, "truncated", "truncated file");

  write_bytes(file, {});
  expect_parse_error([&] { read_model_file(file); }, file, "empty file", "empty file");

  // Flip one byte inside the payload: the CBOR stays well-formed, the checksum does not match.
  auto flipped = good;
  const auto at = std::search(flipped.begin(), flipped.end(), e.payload.begin(), e.payload.end());
  ASSERT_NE(at, flipped.end());
  *(at + 3) ^= 0x01;
  write_bytes(file, flipped);
  expect_parse_error([&] { read_model_file(file); }, file, "checksum", "flipped payload byte");

  ModelEnvelope newer = e;
  newer.format_version = kModelFormatVersion + 1;
  write_bytes(file, encode_model_envelope(newer));
  expect_parse_error([&] { read_model_file(file); }, file, "format_version", "newer format version");

  write_model_file(file, e);
  expect_parse_error([&] { read_model_file(file, {"gpdm", "bgpdm"}); }, file, "type 'test-model'", "wrong model type");

  write_bytes(file, {'h', 'e', 'l', 'l', 'o'});
  expect_parse_error([&] { read_model_file(file); }, file, "priortrack model file", "not CBOR");

  EXPECT_THROW(read_model_file(dir / "missing.bin"), IoError);
}

Sgplvm small_sgplvm() {
  const Eigen::MatrixXd Y = testdata::periodic_motion(24, 5, 12);
  SgplvmOptions o;
  o.active_set_size = 10;
  o.active_set_rounds = 2;
  o.optimizer.max_iterations = 40;
  return Sgplvm::learn(Y, {12, 12}, o);
}

Gpdm small_gpdm(bool balanced) {
  const Eigen::MatrixXd Y = testdata::periodic_motion(24, 6, 13, 12.0);
  GpdmOptions o;
  o.balanced = balanced;
  o.data.replicate_first_pose = true;
  o.optimizer.max_iterations = 40;
  return Gpdm::learn(Y, {12, 12}, o);
}

TEST(ModelFile, SgplvmRoundTripIsBitIdentical) {
  const Sgplvm model = small_sgplvm();
  const auto dir = priortrack::testing::temp_dir("model_sgplvm");
  const ModelMetadata meta{R"({"layout":1})", R"({"skeleton":2})"};
  model.save(dir / "s.model", meta);
  EXPECT_EQ(model_file_type(dir / "s.model"), "sgplvm");
  ModelMetadata back_meta;
  const Sgplvm back = Sgplvm::load(dir / "s.model", &back_meta);
  EXPECT_EQ(back_meta.layout, meta.layout);
  EXPECT_EQ(back_meta.skeleton, meta.skeleton);
  EXPECT_EQ(back.active_set(), model.active_set());
  EXPECT_EQ(back.latent_positions(), model.latent_positions());
  EXPECT_EQ(back.sequence_lengths(), model.sequence_lengths());
  EXPECT_EQ(back.w_prior_variance(), model.w_prior_variance());
  PosePrior::Workspace wa(model.pose_prior()), wb(back.pose_prior());
  Eigen::VectorXd ya(5), yb(5), ga, gb;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector2d x = testdata::uniform(2, 1, 100 + i, -2, 2).col(0);
    EXPECT_EQ(model.pose_prior().predict(x, wa, ya), back.pose_prior().predict(x, wb, yb)) << "variance, point " << i;
    EXPECT_EQ(ya, yb) << "mean, point " << i;
    const Eigen::VectorXd y = ya + Eigen::VectorXd::Constant(5, 0.1);
    EXPECT_EQ(model.pose_prior().neg_log_likelihood(x, y, wa, &ga), back.pose_prior().neg_log_likelihood(x, y, wb, &gb));
    EXPECT_EQ(ga, gb);
  }
  EXPECT_EQ(model.learning_objective(), back.learning_objective());
  EXPECT_THROW(Gpdm::load(dir / "s.model"), ParseError) << "an SGPLVM file is not a GPDM";
}

TEST(ModelFile, GpdmRoundTripIsBitIdentical) {
  for (bool balanced : {false, true}) {
    const Gpdm model = small_gpdm(balanced);
    const auto dir = priortrack::testing::temp_dir("model_gpdm");
    model.save(dir / "g.model");
    EXPECT_EQ(model_file_type(dir / "g.model"), balanced ? "bgpdm" : "gpdm");
    const Gpdm back = Gpdm::load(dir / "g.model");
    EXPECT_EQ(back.model_type(), model.model_type());
    EXPECT_EQ(back.dynamics_weight(), model.dynamics_weight());
    EXPECT_EQ(back.replica(), model.replica());
    EXPECT_EQ(back.latent_positions(), model.latent_positions());
    PosePrior::Workspace pa(model.pose_prior()), pb(back.pose_prior());
    DynamicsPrior::Workspace da(model.dynamics()), db(back.dynamics());
    Eigen::VectorXd ya(6), yb(6), xa(3), xb(3);
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d x = testdata::uniform(3, 1, 200 + i, -1.5, 1.5).col(0);
      EXPECT_EQ(model.pose_prior().predict(x, pa, ya), back.pose_prior().predict(x, pb, yb));
      EXPECT_EQ(ya, yb);
      EXPECT_EQ(model.dynamics().predict(x, da, xa), back.dynamics().predict(x, db, xb));
      EXPECT_EQ(xa, xb);
    }
    const Eigen::MatrixXd window = model.latent_positions().middleRows(1, 2);
    const Eigen::VectorXd prev = model.latent_positions().row(0).transpose();
    EXPECT_EQ(model.dynamics().window_energy(prev, window, 0.5), back.dynamics().window_energy(prev, window, 0.5));
    EXPECT_EQ(model.dynamics().sample(prev, 5, 3, DynamicsSampling::kMarginal),
              back.dynamics().sample(prev, 5, 3, DynamicsSampling::kMarginal));
    EXPECT_EQ(model.learning_objective(), back.learning_objective());
    EXPECT_THROW(Sgplvm::load(dir / "g.model"), ParseError);
  }
}

TEST(ModelFile, InconsistentPayloadIsRefused) {
  const Gpdm model = small_gpdm(false);
  const auto dir = priortrack::testing::temp_dir("model_payload");
  model.save(dir / "g.model");
  ModelEnvelope e = read_model_file(dir / "g.model");
  // A payload that is valid CBOR but not a GPDM document, with a correct checksum.
  e.payload = {0xa1, 0x61, 'X', 0x01};  // {"X": 1}
  write_model_file(dir / "bad.model", e);
  expect_parse_error([&] { Gpdm::load(dir / "bad.model"); }, dir / "bad.model", "payload matrix 'X'", "bad payload");
}

}  // namespace
}  // namespace priortrack::gp
