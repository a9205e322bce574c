// Checking a parsed JSON document against a fixed schema, value by value,
// with messages that name the source and the key path of the offending value
// (e.g. "cal.json: key 'std_dev.matrix[2][0]': expected a number or null,
// got the string 'x'"). The first failure is kept as a Status.
#ifndef PROBECAL_SRC_IO_JSON_SCHEMA_READER_H_
#define PROBECAL_SRC_IO_JSON_SCHEMA_READER_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "probecal/status.h"

namespace probecal::internal {

// `s` in single quotes, cut to 40 characters and "...".
std::string Quoted(const std::string& s);

// What `v` is, for a message: "null", "the string 'x'", "an array of 2
// elements", "the number 1.5", ...
std::string Describe(const nlohmann::json& v);

// Key paths: Join("a", "b") is "a.b" (and Join("", "b") is "b"), Index("a",
// 2) is "a[2]".
std::string Join(const std::string& path, const std::string& key);
std::string Index(const std::string& path, std::size_t i);

// Whether a number may be null (read as NaN).
enum class Nullable { kNo, kYes };

// Each check returns true and sets its output if `v` (found at key path
// `path`) has the expected form; otherwise it records the failure in
// status() and returns false, leaving the output alone.
class JsonSchemaReader {
 public:
  // `source` (e.g. the file name) starts every message; it must outlive the
  // reader.
  explicit JsonSchemaReader(std::string_view source) : source_(source) {}

  const Status& status() const { return status_; }

  // Records "<source>: key '<path>': <message>".
  bool Fail(const std::string& path, const std::string& message);
  // Records "<source>: <message>".
  bool FailDocument(const std::string& message);

  // `v` is an object with exactly `keys`.
  bool Object(const nlohmann::json& v, const std::string& path,
              std::initializer_list<const char*> keys);
  // `v` is an object with every one of `keys`, any of `optional` and no
  // other key.
  bool Object(const nlohmann::json& v, const std::string& path,
              std::initializer_list<const char*> keys,
              std::initializer_list<const char*> optional);
  // A finite number (or null, as NaN, if `nullable`).
  bool Number(const nlohmann::json& v, const std::string& path,
              Nullable nullable, double* out);
  // A finite number > 0.
  bool Positive(const nlohmann::json& v, const std::string& path, double* out);
  // An integer from `min` to Int's maximum.
  template <typename Int>
  bool Integer(const nlohmann::json& v, const std::string& path, Int min,
               Int* out);
  bool Bool(const nlohmann::json& v, const std::string& path, bool* out);
  bool String(const nlohmann::json& v, const std::string& path,
              std::string* out);
  bool Array(const nlohmann::json& v, const std::string& path);
  // [3] numbers.
  bool Vector(const nlohmann::json& v, const std::string& path,
              Nullable nullable, Eigen::Vector3d* out);
  // [[3],[3],[3]], row-major.
  bool Matrix(const nlohmann::json& v, const std::string& path,
              Nullable nullable, Eigen::Matrix3d* out);
  // [[6],[6],[6]], row-major (a quadratic probe's Q).
  bool Quadratic(const nlohmann::json& v, const std::string& path,
                 Nullable nullable, Eigen::Matrix<double, 3, 6>* out);
  // {"x": [3], "y": [3], "z": [3]}: the columns of `out`.
  bool Axes(const nlohmann::json& v, const std::string& path, Nullable nullable,
            Eigen::Matrix3d* out);
  // [[3], ...], any number of vectors.
  bool Vectors(const nlohmann::json& v, const std::string& path,
               Nullable nullable, std::vector<Eigen::Vector3d>* out);

 private:
  std::string_view source_;
  Status status_;
};

template <typename Int>
bool JsonSchemaReader::Integer(const nlohmann::json& v, const std::string& path,
                               Int min, Int* out) {
  constexpr Int kMax = std::numeric_limits<Int>::max();
  if (!v.is_number_integer()) {
    return Fail(path, "expected an integer, got " + Describe(v));
  }
  bool in_range = false;
  if (v.is_number_unsigned()) {
    const std::uint64_t u = v.get<std::uint64_t>();
    in_range = u <= static_cast<std::uint64_t>(kMax) &&
               (min <= 0 || u >= static_cast<std::uint64_t>(min));
  } else {
    const std::int64_t i = v.get<std::int64_t>();
    in_range = i >= static_cast<std::int64_t>(min) &&
               (i < 0 || static_cast<std::uint64_t>(i) <=
                             static_cast<std::uint64_t>(kMax));
  }
  if (!in_range) {
    return Fail(path, "integer " + v.dump() + " is out of range (" +
                          std::to_string(min) + " to " + std::to_string(kMax) +
                          ")");
  }
  *out = v.is_number_unsigned() ? static_cast<Int>(v.get<std::uint64_t>())
                                : static_cast<Int>(v.get<std::int64_t>());
  return true;
}

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_JSON_SCHEMA_READER_H_
