// JSON forms of the numbers, vectors and matrices the project writes (units
// mm, matrices row-major), shared by the calibration and truth writers.
#ifndef PROBECAL_SRC_IO_JSON_VALUES_H_
#define PROBECAL_SRC_IO_JSON_VALUES_H_

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

namespace probecal::internal {

// Non-finite numbers have no JSON form: they are written as null (a
// calibration never holds one on success, but a standard deviation may be
// infinite in principle).
inline nlohmann::json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

inline nlohmann::json JsonVector(const Eigen::Vector3d& v) {
  return nlohmann::json::array(
      {JsonNumber(v(0)), JsonNumber(v(1)), JsonNumber(v(2))});
}

inline nlohmann::json JsonMatrix(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(JsonVector(m.row(r).transpose()));
  return rows;
}

// {"x", "y", "z"}: the columns of `columns`.
inline nlohmann::json JsonAxes(const Eigen::Matrix3d& columns) {
  return nlohmann::json{{"x", JsonVector(columns.col(0))},
                        {"y", JsonVector(columns.col(1))},
                        {"z", JsonVector(columns.col(2))}};
}

inline nlohmann::json JsonNumbers(const std::vector<double>& values) {
  nlohmann::json list = nlohmann::json::array();
  for (const double v : values) list.push_back(JsonNumber(v));
  return list;
}

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_JSON_VALUES_H_
