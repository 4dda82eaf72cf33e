// Reading fields of a JSON document (a recording's manifest or one of its lines) so that every
// error names the file and line it came from.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "brickkit/errors.hpp"

namespace brickkit {

struct JsonPlace {
  std::string file;
  int line = 0;  // 0: the whole file

  std::string str() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(str() + ": " + what); }

  const nlohmann::json& Field(const nlohmann::json& j, const char* key) const {
    if (!j.is_object() || !j.contains(key)) Fail(std::string("missing field '") + key + "'");
    return j.at(key);
  }
  double Number(const nlohmann::json& j, const char* key) const {
    const nlohmann::json& v = Field(j, key);
    if (!v.is_number()) Fail(std::string("field '") + key + "' is not a number");
    return v.get<double>();
  }
  std::string String(const nlohmann::json& j, const char* key) const {
    const nlohmann::json& v = Field(j, key);
    if (!v.is_string()) Fail(std::string("field '") + key + "' is not a string");
    return v.get<std::string>();
  }
  // `n` numbers.
  Eigen::VectorXd Vector(const nlohmann::json& j, const char* key, int n) const {
    const nlohmann::json& v = Field(j, key);
    if (!v.is_array() || static_cast<int>(v.size()) != n)
      Fail(std::string("field '") + key + "' is not " + std::to_string(n) + " numbers");
    Eigen::VectorXd out(n);
    for (int i = 0; i < n; ++i) {
      if (!v[i].is_number()) Fail(std::string("field '") + key + "' is not numbers");
      out[i] = v[i].get<double>();
    }
    return out;
  }
};

}  // namespace brickkit
