#include "gp/payload.h"

#include <bit>
#include <cstring>

#include "priortrack/core/error.h"

namespace priortrack::gp::detail {

using json = nlohmann::json;

namespace {
std::uint64_t byteswap64(std::uint64_t v) {
  std::uint64_t r = 0;
  for (int i = 0; i < 8; ++i) r |= ((v >> (8 * i)) & 0xffu) << (8 * (7 - i));
  return r;
}
}  // namespace

json encode_matrix(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.size()) * 8);
  std::size_t k = 0;
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r, k += 8) {
      std::uint64_t bits = std::bit_cast<std::uint64_t>(m(r, c));
      if constexpr (std::endian::native == std::endian::big) bits = byteswap64(bits);
      std::memcpy(bytes.data() + k, &bits, 8);
    }
  return json{{"rows", m.rows()}, {"cols", m.cols()}, {"data", json::binary(std::move(bytes))}};
}

json encode_ints(const std::vector<int>& v) { return json(v); }

PayloadReader::PayloadReader(const std::vector<std::uint8_t>& cbor, std::string source) : source_(std::move(source)) {
  try {
    j_ = json::from_cbor(cbor.begin(), cbor.end(), true, true);
  } catch (const json::exception& ex) {
    fail("a CBOR model payload", std::string("invalid CBOR (") + ex.what() + ")");
  }
  if (!j_.is_object()) fail("a CBOR map as model payload", std::string("a ") + j_.type_name());
}

void PayloadReader::fail(const std::string& expected, const std::string& found) const {
  throw ParseError(source_, 0, expected, found);
}

bool PayloadReader::has(const char* key) const { return j_.contains(key); }

const json& PayloadReader::field(const char* key) const {
  const auto it = j_.find(key);
  if (it == j_.end()) fail(std::string("payload field '") + key + "'", "none");
  return *it;
}

Eigen::MatrixXd PayloadReader::matrix(const char* key, Eigen::Index rows, Eigen::Index cols) const {
  const json& f = field(key);
  const std::string name = std::string("payload matrix '") + key + "'";
  if (!f.is_object() || !f.contains("rows") || !f.contains("cols") || !f.contains("data") ||
      !f["rows"].is_number_unsigned() || !f["cols"].is_number_unsigned() || !f["data"].is_binary())
    fail(name + " as {rows, cols, data}", f.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 60));
  const auto r = f["rows"].get<Eigen::Index>(), c = f["cols"].get<Eigen::Index>();
  if ((rows >= 0 && r != rows) || (cols >= 0 && c != cols))
    fail(name + " of size " + (rows >= 0 ? std::to_string(rows) : std::string("*")) + "x" +
             (cols >= 0 ? std::to_string(cols) : std::string("*")),
         std::to_string(r) + "x" + std::to_string(c));
  const auto& bytes = f["data"].get_binary();
  if (bytes.size() != static_cast<std::size_t>(r * c) * 8)
    fail(name + " with " + std::to_string(r * c * 8) + " data bytes", std::to_string(bytes.size()));
  Eigen::MatrixXd m(r, c);
  std::size_t k = 0;
  for (Eigen::Index cc = 0; cc < c; ++cc)
    for (Eigen::Index rr = 0; rr < r; ++rr, k += 8) {
      std::uint64_t bits;
      std::memcpy(&bits, bytes.data() + k, 8);
      if constexpr (std::endian::native == std::endian::big) bits = byteswap64(bits);
      m(rr, cc) = std::bit_cast<double>(bits);
    }
  if (!m.allFinite()) fail(name + " with finite values", "NaN or infinity");
  return m;
}

Eigen::VectorXd PayloadReader::vector(const char* key, Eigen::Index size) const {
  const Eigen::MatrixXd m = matrix(key, size, 1);
  return m.col(0);
}

double PayloadReader::number(const char* key) const {
  const json& f = field(key);
  if (!f.is_number()) fail(std::string("payload number '") + key + "'", std::string("a ") + f.type_name());
  return f.get<double>();
}

int PayloadReader::integer(const char* key) const {
  const json& f = field(key);
  if (!f.is_number_integer()) fail(std::string("payload integer '") + key + "'", std::string("a ") + f.type_name());
  return f.get<int>();
}

bool PayloadReader::boolean(const char* key) const {
  const json& f = field(key);
  if (!f.is_boolean()) fail(std::string("payload boolean '") + key + "'", std::string("a ") + f.type_name());
  return f.get<bool>();
}

std::string PayloadReader::string(const char* key) const {
  const json& f = field(key);
  if (!f.is_string()) fail(std::string("payload string '") + key + "'", std::string("a ") + f.type_name());
  return f.get<std::string>();
}

std::vector<int> PayloadReader::ints(const char* key) const {
  const json& f = field(key);
  if (!f.is_array()) fail(std::string("payload integer list '") + key + "'", std::string("a ") + f.type_name());
  std::vector<int> v;
  for (const auto& e : f) {
    if (!e.is_number_integer()) fail(std::string("integers in '") + key + "'", std::string("a ") + e.type_name());
    v.push_back(e.get<int>());
  }
  return v;
}

}  // namespace priortrack::gp::detail
