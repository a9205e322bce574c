#include "io/json_schema_reader.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace probecal::internal {

using nlohmann::json;

std::string Quoted(const std::string& s) {
  constexpr std::size_t kMax = 40;
  return "'" + (s.size() <= kMax ? s : s.substr(0, kMax) + "...") + "'";
}

std::string Describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    case json::value_t::string:
      return "the string " + Quoted(v.get<std::string>());
    case json::value_t::array:
      return "an array of " + std::to_string(v.size()) +
             (v.size() == 1 ? " element" : " elements");
    case json::value_t::object:
      return "an object";
    default:
      return "the number " + v.dump();
  }
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

bool JsonSchemaReader::Fail(const std::string& path,
                            const std::string& message) {
  status_ = Status::ParseError(std::string(source_) + ": key '" + path +
                               "': " + message);
  return false;
}
bool JsonSchemaReader::FailDocument(const std::string& message) {
  status_ = Status::ParseError(std::string(source_) + ": " + message);
  return false;
}

bool JsonSchemaReader::Object(const json& v, const std::string& path,
                              std::initializer_list<const char*> keys) {
  return Object(v, path, keys, {});
}

bool JsonSchemaReader::Object(const json& v, const std::string& path,
                              std::initializer_list<const char*> keys,
                              std::initializer_list<const char*> optional) {
  if (!v.is_object()) {
    return Fail(path, "expected an object, got " + Describe(v));
  }
  auto known = [&](const std::string& key) {
    auto is = [&](const char* k) { return key == k; };
    return std::any_of(keys.begin(), keys.end(), is) ||
           std::any_of(optional.begin(), optional.end(), is);
  };
  std::string unknown;
  for (const auto& item : v.items()) {
    if (!known(item.key())) {
      unknown = item.key();
      break;
    }
  }
  for (const char* k : keys) {
    if (!v.contains(k)) {
      return FailDocument("missing key '" + Join(path, k) + "'" +
                          (unknown.empty() ? ""
                                           : " (found unknown key '" +
                                                 Join(path, unknown) + "')"));
    }
  }
  if (!unknown.empty()) {
    std::string expected;
    for (const auto& list : {keys, optional}) {
      for (const char* k : list)
        expected += (expected.empty() ? "" : ", ") + std::string(k);
    }
    return FailDocument("unknown key '" + Join(path, unknown) +
                        "'; expected only " + expected);
  }
  return true;
}

bool JsonSchemaReader::Number(const json& v, const std::string& path,
                              Nullable nullable, double* out) {
  if (v.is_null() && nullable == Nullable::kYes) {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (!v.is_number()) {
    return Fail(path, std::string(nullable == Nullable::kYes
                                      ? "expected a number or null"
                                      : "expected a finite number") +
                          ", got " + Describe(v));
  }
  *out = v.get<double>();
  if (!std::isfinite(*out)) {
    return Fail(path, "expected a finite number, got " + v.dump());
  }
  return true;
}

bool JsonSchemaReader::Positive(const json& v, const std::string& path,
                                double* out) {
  if (!Number(v, path, Nullable::kNo, out)) return false;
  if (!(*out > 0.0)) {
    return Fail(path, "must be positive (mm), got " + v.dump());
  }
  return true;
}

bool JsonSchemaReader::Bool(const json& v, const std::string& path, bool* out) {
  if (!v.is_boolean()) {
    return Fail(path, "expected true or false, got " + Describe(v));
  }
  *out = v.get<bool>();
  return true;
}

bool JsonSchemaReader::String(const json& v, const std::string& path,
                              std::string* out) {
  if (!v.is_string()) {
    return Fail(path, "expected a string, got " + Describe(v));
  }
  *out = v.get<std::string>();
  return true;
}

bool JsonSchemaReader::Array(const json& v, const std::string& path) {
  if (!v.is_array()) {
    return Fail(path, "expected an array, got " + Describe(v));
  }
  return true;
}

bool JsonSchemaReader::Vector(const json& v, const std::string& path,
                              Nullable nullable, Eigen::Vector3d* out) {
  if (!v.is_array() || v.size() != 3) {
    return Fail(path, "expected an array of 3 numbers, got " + Describe(v));
  }
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    if (!Number(v[i], Index(path, i), nullable, &value(i))) return false;
  }
  *out = value;
  return true;
}

bool JsonSchemaReader::Matrix(const json& v, const std::string& path,
                              Nullable nullable, Eigen::Matrix3d* out) {
  if (!v.is_array() || v.size() != 3) {
    return Fail(path, "expected 3 rows of 3 numbers, got " + Describe(v));
  }
  Eigen::Matrix3d value;
  for (int r = 0; r < 3; ++r) {
    Eigen::Vector3d row = Eigen::Vector3d::Zero();
    if (!Vector(v[r], Index(path, r), nullable, &row)) return false;
    value.row(r) = row.transpose();
  }
  *out = value;
  return true;
}

bool JsonSchemaReader::Quadratic(const json& v, const std::string& path,
                                 Nullable nullable,
                                 Eigen::Matrix<double, 3, 6>* out) {
  const auto wrong = [&](const json& what) {
    return Fail(path, "expected 3 rows of 6 numbers, got " + Describe(what));
  };
  if (!v.is_array() || v.size() != 3) return wrong(v);
  Eigen::Matrix<double, 3, 6> value;
  for (std::size_t r = 0; r < 3; ++r) {
    const json& row = v[r];
    if (!row.is_array() || row.size() != 6) {
      return Fail(Index(path, r),
                  "expected an array of 6 numbers, got " + Describe(row));
    }
    for (std::size_t c = 0; c < 6; ++c) {
      double x = 0.0;
      if (!Number(row[c], Index(Index(path, r), c), nullable, &x)) {
        return false;
      }
      value(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = x;
    }
  }
  *out = value;
  return true;
}

bool JsonSchemaReader::Axes(const json& v, const std::string& path,
                            Nullable nullable, Eigen::Matrix3d* out) {
  if (!Object(v, path, {"x", "y", "z"})) return false;
  Eigen::Matrix3d value;
  const char* names[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d column = Eigen::Vector3d::Zero();
    if (!Vector(v[names[c]], Join(path, names[c]), nullable, &column)) {
      return false;
    }
    value.col(c) = column;
  }
  *out = value;
  return true;
}

bool JsonSchemaReader::Vectors(const json& v, const std::string& path,
                               Nullable nullable,
                               std::vector<Eigen::Vector3d>* out) {
  if (!Array(v, path)) return false;
  std::vector<Eigen::Vector3d> values(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!Vector(v[i], Index(path, i), nullable, &values[i])) return false;
  }
  *out = std::move(values);
  return true;
}

}  // namespace probecal::internal
