// libFuzzer target: the model file reader (gp/model_file.h envelope, the CBOR payload reader of
// every model type, and io/model_context.h's layout and skeleton JSON) must never crash, and only
// priortrack::Error may escape it.
//
// Random bytes rarely carry the right FNV-1a checksum, so each input is read twice: as it is
// (the envelope checks), and, when it is a CBOR map, with its checksum field recomputed, so that
// the fuzzer reaches the payload and the metadata behind the checksum.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "gp/payload.h"
#include "priortrack/core/error.h"
#include "priortrack/gp/model_file.h"
#include "priortrack/io/model_context.h"

namespace {

using nlohmann::json;

template <class F>
void expect_only_priortrack_errors(F&& f) {
  try {
    f();
  } catch (const priortrack::Error&) {
  }
}

// Reads what the model loaders read: the context, and payload fields of every kind.
void read_contents(const priortrack::gp::ModelEnvelope& e) {
  expect_only_priortrack_errors([&] { (void)priortrack::decode_model_context(e.metadata.layout, e.metadata.skeleton, "fuzz.model"); });
  expect_only_priortrack_errors([&] {
    const priortrack::gp::detail::PayloadReader r(e.payload, "fuzz.model");
    expect_only_priortrack_errors([&] { (void)r.matrix("X"); });
    expect_only_priortrack_errors([&] { (void)r.matrix("Y", 3, -1); });
    expect_only_priortrack_errors([&] { (void)r.vector("mean"); });
    expect_only_priortrack_errors([&] { (void)r.ints("sequence_lengths"); });
    expect_only_priortrack_errors([&] { (void)r.number("dynamics_weight"); });
    expect_only_priortrack_errors([&] { (void)r.integer("latent_dim"); });
    expect_only_priortrack_errors([&] { (void)r.boolean("balanced"); });
    expect_only_priortrack_errors([&] { (void)r.string("kernel"); });
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  expect_only_priortrack_errors([&] { read_contents(priortrack::gp::decode_model_envelope(bytes, "fuzz.model")); });

  json j;
  try {
    j = json::from_cbor(bytes.begin(), bytes.end(), /*strict=*/true, /*allow_exceptions=*/true);
  } catch (const json::exception&) {
    return 0;
  }
  if (!j.is_object()) return 0;
  priortrack::gp::ModelEnvelope e;
  const auto text = [&](const char* key, std::string& out) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_string()) return false;
    out = it->get<std::string>();
    return true;
  };
  const auto payload = j.find("payload");
  if (!text("model_type", e.model_type) || !text("layout", e.metadata.layout) || !text("skeleton", e.metadata.skeleton) ||
      payload == j.end() || !payload->is_binary())
    return 0;
  e.payload = payload->get_binary();
  j["checksum"] = priortrack::gp::model_checksum(e);
  const std::vector<std::uint8_t> fixed = json::to_cbor(j);
  expect_only_priortrack_errors([&] { read_contents(priortrack::gp::decode_model_envelope(fixed, "fuzz.model")); });
  return 0;
}
