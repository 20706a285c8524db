// src/gp/payload.h — CBOR payload helpers for model files (private: keeps nlohmann out of the
// public headers).
//
// Matrices are stored as {"rows", "cols", "data": byte string of rows*cols little-endian
// IEEE-754 float64 values in column-major order}: exact, compact and fast to read. Every
// accessor of PayloadReader checks presence, type and size and throws a ParseError that names
// the file and the field.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace priortrack::gp::detail {

nlohmann::json encode_matrix(const Eigen::Ref<const Eigen::MatrixXd>& m);
nlohmann::json encode_ints(const std::vector<int>& v);

class PayloadReader {
 public:
  PayloadReader(const std::vector<std::uint8_t>& cbor, std::string source);
  /// rows/cols < 0: any.
  Eigen::MatrixXd matrix(const char* key, Eigen::Index rows = -1, Eigen::Index cols = -1) const;
  Eigen::VectorXd vector(const char* key, Eigen::Index size = -1) const;
  double number(const char* key) const;
  int integer(const char* key) const;
  bool boolean(const char* key) const;
  std::string string(const char* key) const;
  std::vector<int> ints(const char* key) const;
  bool has(const char* key) const;
  [[noreturn]] void fail(const std::string& expected, const std::string& found) const;

 private:
  const nlohmann::json& field(const char* key) const;
  nlohmann::json j_;
  std::string source_;
};

}  // namespace priortrack::gp::detail
