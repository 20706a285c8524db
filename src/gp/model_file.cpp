#include "priortrack/gp/model_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"

namespace priortrack::gp {

namespace {

using json = nlohmann::json;

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " or '" : "'") + v[i] + "'";
  return s;
}

}  // namespace

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes, std::uint64_t state) {
  constexpr std::uint64_t kPrime = 1099511628211ull;
  for (std::uint8_t b : bytes) {
    state ^= b;
    state *= kPrime;
  }
  return state;
}

std::uint64_t model_checksum(const ModelEnvelope& e) {
  std::uint64_t h = fnv1a64(bytes_of(e.model_type));
  h = fnv1a64(e.payload, h);
  h = fnv1a64(bytes_of(e.metadata.layout), h);
  return fnv1a64(bytes_of(e.metadata.skeleton), h);
}

std::vector<std::uint8_t> encode_model_envelope(const ModelEnvelope& e) {
  json j;
  j["format"] = kModelFormatName;
  j["format_version"] = e.format_version;
  j["model_type"] = e.model_type;
  j["checksum"] = model_checksum(e);
  j["payload"] = json::binary(e.payload);
  j["layout"] = e.metadata.layout;
  j["skeleton"] = e.metadata.skeleton;
  return json::to_cbor(j);
}

ModelEnvelope decode_model_envelope(std::span<const std::uint8_t> bytes, const std::string& source,
                                    const std::vector<std::string>& accepted_types) {
  const std::string what = "a priortrack model file (CBOR map with format '" + std::string(kModelFormatName) + "')";
  json j;
  try {
    j = json::from_cbor(bytes.begin(), bytes.end(), /*strict=*/true, /*allow_exceptions=*/true);
  } catch (const json::exception& ex) {
    throw ParseError(source, 0, what, std::string(bytes.empty() ? "an empty file" : "invalid or truncated CBOR") + " (" +
                                          ex.what() + ")");
  }
  if (!j.is_object()) throw ParseError(source, 0, what, "a CBOR " + std::string(j.type_name()));
  auto field = [&](const char* key, json::value_t type, const char* type_name) -> const json& {
    const auto it = j.find(key);
    if (it == j.end()) throw ParseError(source, 0, std::string("field '") + key + "' in the model envelope", "none");
    const bool ok = it->type() == type || (type == json::value_t::number_unsigned && it->is_number_integer());
    if (!ok)
      throw ParseError(source, 0, std::string("field '") + key + "' of type " + type_name,
                       std::string("type ") + it->type_name());
    return *it;
  };
  const std::string format = field("format", json::value_t::string, "string").get<std::string>();
  if (format != kModelFormatName) throw ParseError(source, 0, std::string("format '") + kModelFormatName + "'", priortrack::quoted(format));
  ModelEnvelope e;
  const json& version = field("format_version", json::value_t::number_unsigned, "integer");
  e.format_version = version.get<int>();
  if (e.format_version < 1 || e.format_version > kModelFormatVersion)
    throw ParseError(source, 0, "format_version between 1 and " + std::to_string(kModelFormatVersion) +
                                    " (this build of priortrack)",
                     std::to_string(e.format_version));
  e.model_type = field("model_type", json::value_t::string, "string").get<std::string>();
  const std::uint64_t stored = field("checksum", json::value_t::number_unsigned, "unsigned integer").get<std::uint64_t>();
  e.payload = field("payload", json::value_t::binary, "byte string").get_binary();
  e.metadata.layout = field("layout", json::value_t::string, "string").get<std::string>();
  e.metadata.skeleton = field("skeleton", json::value_t::string, "string").get<std::string>();
  const std::uint64_t actual = model_checksum(e);
  if (actual != stored)
    throw ParseError(source, 0, "checksum " + std::to_string(stored) + " (the file is corrupt)",
                     "checksum " + std::to_string(actual));
  if (!accepted_types.empty() &&
      std::find(accepted_types.begin(), accepted_types.end(), e.model_type) == accepted_types.end())
    throw ParseError(source, 0, "a model of type " + join(accepted_types), "type " + priortrack::quoted(e.model_type));
  return e;
}

void write_model_file(const std::filesystem::path& path, const ModelEnvelope& envelope) {
  const std::vector<std::uint8_t> bytes = encode_model_envelope(envelope);
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

ModelEnvelope read_model_file(const std::filesystem::path& path, const std::vector<std::string>& accepted_types) {
  const std::string content = read_file(path);
  return decode_model_envelope(bytes_of(content), path.string(), accepted_types);
}

std::string model_file_type(const std::filesystem::path& path) { return read_model_file(path).model_type; }

}  // namespace priortrack::gp
