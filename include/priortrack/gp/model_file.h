// priortrack/gp/model_file.h — the envelope every learned prior model is stored in.
//
// A model file is one CBOR map (RFC 8949):
//
//   { "format": "priortrack-model",
//     "format_version": 1,
//     "model_type": "sgplvm" | "gpdm" | "bgpdm" | "pca-motion" (pca/motion_pca.h),
//     "checksum": FNV-1a 64 of model_type, payload, layout and skeleton bytes, in that order,
//     "payload": binary (the model's own CBOR document),
//     "layout": string (opaque JSON, filled by the pose-layout owner; "" when absent),
//     "skeleton": string (opaque JSON, filled by the skeleton owner; "" when absent) }
//
// The envelope knows nothing about models: each model type encodes its payload (matrices as
// little-endian float64 byte strings, so values round-trip bit-exactly) and checks it on
// load. Reading rejects, with a ParseError naming the file, anything that is not such a map
// (truncated or corrupt CBOR), a different "format", a format_version newer than this
// library's (or < 1), a checksum mismatch, and a model_type the caller did not ask for.
// Files are written atomically (core/atomic_file.h).
//
//   gp::ModelEnvelope env{"gpdm", gp::kModelFormatVersion, payload_bytes, {layout_json, ""}};
//   gp::write_model_file("walk.model", env);
//   const gp::ModelEnvelope back = gp::read_model_file("walk.model", {"gpdm", "bgpdm"});
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace priortrack::gp {

inline constexpr int kModelFormatVersion = 1;
inline constexpr const char* kModelFormatName = "priortrack-model";

/// Opaque JSON documents that travel with a model, owned by other modules.
struct ModelMetadata {
  std::string layout;    ///< pose-vector layout (which DOFs, parameterisation, removed columns)
  std::string skeleton;  ///< the skeleton the poses refer to
};

struct ModelEnvelope {
  std::string model_type;
  int format_version = kModelFormatVersion;
  std::vector<std::uint8_t> payload;
  ModelMetadata metadata;
};

/// FNV-1a 64-bit hash of `bytes`, continuing from `state` (the offset basis by default).
std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes, std::uint64_t state = 14695981039346656037ull);

/// The checksum stored in the envelope.
std::uint64_t model_checksum(const ModelEnvelope& envelope);

/// CBOR bytes of the envelope.
std::vector<std::uint8_t> encode_model_envelope(const ModelEnvelope& envelope);
/// Parses and checks envelope bytes; `source` names the file in error messages. An empty
/// `accepted_types` accepts any model type.
ModelEnvelope decode_model_envelope(std::span<const std::uint8_t> bytes, const std::string& source,
                                    const std::vector<std::string>& accepted_types = {});

void write_model_file(const std::filesystem::path& path, const ModelEnvelope& envelope);
ModelEnvelope read_model_file(const std::filesystem::path& path, const std::vector<std::string>& accepted_types = {});

/// The model_type of a model file (after the same checks as read_model_file).
std::string model_file_type(const std::filesystem::path& path);

}  // namespace priortrack::gp
