// Probe models: the transform builder of docs/method.md M1-M2.
//
// A model maps its parameter vector to machine_from_probe (the matrix A, whose
// columns are the probe axes in machine coordinates). Four models:
//
//   Paper5Model  the paper's frame (docs/method.md M2): X = (Xi, Xj, Xk) free,
//                Y = (Yi, Yj, Yk) with Yi = -(Xj Yj + Xk Yk) / Xi so X.Y = 0,
//                Z = X x Y. A rotation plus two gains; singular at Xi = 0.
//   RigidModel   a pure rotation from a quaternion (w, x, y, z), Ceres'
//                QuaternionManifold order; the quaternion need not be unit
//                (A is the rotation of q / |q|), so no singularity but q = 0.
//   LinearModel  the full 3x3 matrix, 9 parameters, row-major a11 ... a33.
//   QuadraticModel  the linear matrix and a 3x6 matrix Q of second-order
//                terms (a non-linear probe): the deflection's effect is
//                A p + Q m(p), m(p) = (px^2, py^2, pz^2, px py, px pz, py pz);
//                27 parameters, A row-major then Q row-major.
//
// Every function is templated on the scalar, so float, double and Ceres Jets
// (autodiff cost functors, later) share this one implementation; nothing here
// allocates or throws.
#ifndef PROBECAL_CORE_PROBE_MODEL_H_
#define PROBECAL_CORE_PROBE_MODEL_H_

// First, before Eigen: it decides eigen_assert (see there).
#include "probecal/core/ensure.h"

#include <Eigen/Core>
#include <cmath>

#include "probecal/core/types.h"

namespace probecal {
namespace core {

enum class ModelType : int {
  kPaper5 = 0,
  kRigid = 1,
  kLinear = 2,
  kQuadratic = 3
};

namespace internal {

template <typename T>
inline T Abs(const T& x) noexcept {
  using std::abs;
  return abs(x);
}

template <typename T>
inline T Sqrt(const T& x) noexcept {
  using std::sqrt;
  return sqrt(x);
}

// Relative tolerance for "is this matrix of the model's form" checks: a few
// hundred ulps of the stored values (float), or 1e-9 for double and Jets (a
// matrix written with 10+ significant digits passes).
template <typename T>
struct FormTolerance {
  static constexpr double kValue = 1e-9;
};
template <>
struct FormTolerance<float> {
  static constexpr double kValue = 3e-5;
};

// Cross product and 3x3 determinant written out: no Eigen/Geometry or
// Eigen/LU module needed, same code for every scalar.
template <typename T>
inline Vector3<T> Cross(const Vector3<T>& a, const Vector3<T>& b) noexcept {
  return Vector3<T>(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2),
                    a(0) * b(1) - a(1) * b(0));
}

template <typename T>
inline T Determinant(const Matrix3<T>& m) noexcept {
  return m.col(0).dot(Cross<T>(m.col(1), m.col(2)));
}

}  // namespace internal

struct Paper5Model {
  static constexpr ModelType kType = ModelType::kPaper5;
  static constexpr int kNumParameters = 5;
  static constexpr int kDegreesOfFreedom = 5;
  static constexpr const char* kName = "paper5";
  // Below |Xi| / |X| = 1e-3 (the probe X axis within 0.06 degrees of
  // perpendicular to machine X) Yi amplifies rounding and parameter steps by
  // more than 1e3: the frame cannot represent such a probe smoothly, so it is
  // reported singular (docs/method.md M2; use RigidModel or LinearModel
  // there).
  static constexpr double kMinRelativeXi = 1e-3;

  // params = (Xi, Xj, Xk, Yj, Yk).
  template <typename T>
  static CoreStatus MatrixFromParameters(
      const T* params, Matrix3<T>* machine_from_probe) noexcept {
    const T& xi = params[0];
    const T& xj = params[1];
    const T& xk = params[2];
    const T& yj = params[3];
    const T& yk = params[4];
    const T x_norm = internal::Sqrt(xi * xi + xj * xj + xk * xk);
    if (!IsFiniteValue(x_norm) || !IsFiniteValue(yj) || !IsFiniteValue(yk)) {
      return CoreStatus::kNonFinite;
    }
    if (!(internal::Abs(xi) > T(kMinRelativeXi) * x_norm)) {
      return CoreStatus::kSingular;
    }
    const T yi = -(xj * yj + xk * yk) / xi;
    Vector3<T> x_axis(xi, xj, xk);
    Vector3<T> y_axis(yi, yj, yk);
    machine_from_probe->col(0) = x_axis;
    machine_from_probe->col(1) = y_axis;
    machine_from_probe->col(2) = internal::Cross(x_axis, y_axis);
    return CoreStatus::kOk;
  }

  // The inverse, where A is of the form [X, Y, X x Y] with X.Y = 0 (relative
  // tolerance FormTolerance) and Xi not near zero.
  template <typename T>
  static CoreStatus ParametersFromMatrix(const Matrix3<T>& machine_from_probe,
                                         T* params) noexcept {
    if (!AllFinite(machine_from_probe)) return CoreStatus::kNonFinite;
    const Vector3<T> x_axis = machine_from_probe.col(0);
    const Vector3<T> y_axis = machine_from_probe.col(1);
    const T x_norm = internal::Sqrt(x_axis.squaredNorm());
    const T y_norm = internal::Sqrt(y_axis.squaredNorm());
    const T scale = x_norm * y_norm;
    if (!(scale > T(0))) return CoreStatus::kSingular;
    const T tol = T(internal::FormTolerance<T>::kValue);
    if (internal::Abs(x_axis.dot(y_axis)) > tol * scale ||
        (machine_from_probe.col(2) - internal::Cross(x_axis, y_axis)).norm() >
            tol * scale) {
      return CoreStatus::kNotRepresentable;
    }
    if (!(internal::Abs(x_axis(0)) > T(kMinRelativeXi) * x_norm)) {
      return CoreStatus::kSingular;
    }
    params[0] = x_axis(0);
    params[1] = x_axis(1);
    params[2] = x_axis(2);
    params[3] = y_axis(1);
    params[4] = y_axis(2);
    return CoreStatus::kOk;
  }
};

struct RigidModel {
  static constexpr ModelType kType = ModelType::kRigid;
  static constexpr int kNumParameters = 4;
  static constexpr int kDegreesOfFreedom = 3;
  static constexpr const char* kName = "rigid";

  // params = quaternion (w, x, y, z), any non-zero length.
  template <typename T>
  static CoreStatus MatrixFromParameters(
      const T* q, Matrix3<T>* machine_from_probe) noexcept {
    const T& w = q[0];
    const T& x = q[1];
    const T& y = q[2];
    const T& z = q[3];
    const T n2 = w * w + x * x + y * y + z * z;
    if (!IsFiniteValue(n2)) return CoreStatus::kNonFinite;
    if (!(n2 > T(0))) return CoreStatus::kSingular;
    const T s = T(2) / n2;  // Rotation of q / |q| without a square root.
    Matrix3<T>& a = *machine_from_probe;
    a(0, 0) = T(1) - s * (y * y + z * z);
    a(0, 1) = s * (x * y - w * z);
    a(0, 2) = s * (x * z + w * y);
    a(1, 0) = s * (x * y + w * z);
    a(1, 1) = T(1) - s * (x * x + z * z);
    a(1, 2) = s * (y * z - w * x);
    a(2, 0) = s * (x * z - w * y);
    a(2, 1) = s * (y * z + w * x);
    a(2, 2) = T(1) - s * (x * x + y * y);
    return CoreStatus::kOk;
  }

  // Unit quaternion with w >= 0 from a rotation matrix (orthonormal within
  // FormTolerance, determinant +1); Shepperd's method, stable everywhere.
  template <typename T>
  static CoreStatus ParametersFromMatrix(const Matrix3<T>& r, T* q) noexcept {
    if (!AllFinite(r)) return CoreStatus::kNonFinite;
    const T tol = T(internal::FormTolerance<T>::kValue);
    const Matrix3<T> gram = r.transpose() * r - Matrix3<T>::Identity();
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) {
        if (internal::Abs(gram(i, j)) > tol) {
          return CoreStatus::kNotRepresentable;
        }
      }
    }
    if (!(internal::Determinant(r) > T(0)))
      return CoreStatus::kNotRepresentable;
    const T trace = r(0, 0) + r(1, 1) + r(2, 2);
    T w, x, y, z;
    if (trace >= r(0, 0) && trace >= r(1, 1) && trace >= r(2, 2)) {
      const T t = internal::Sqrt(T(1) + trace) * T(2);  // 4 |w|
      w = T(0.25) * t;
      x = (r(2, 1) - r(1, 2)) / t;
      y = (r(0, 2) - r(2, 0)) / t;
      z = (r(1, 0) - r(0, 1)) / t;
    } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
      const T t = internal::Sqrt(T(1) + r(0, 0) - r(1, 1) - r(2, 2)) * T(2);
      w = (r(2, 1) - r(1, 2)) / t;
      x = T(0.25) * t;
      y = (r(0, 1) + r(1, 0)) / t;
      z = (r(0, 2) + r(2, 0)) / t;
    } else if (r(1, 1) >= r(2, 2)) {
      const T t = internal::Sqrt(T(1) + r(1, 1) - r(0, 0) - r(2, 2)) * T(2);
      w = (r(0, 2) - r(2, 0)) / t;
      x = (r(0, 1) + r(1, 0)) / t;
      y = T(0.25) * t;
      z = (r(1, 2) + r(2, 1)) / t;
    } else {
      const T t = internal::Sqrt(T(1) + r(2, 2) - r(0, 0) - r(1, 1)) * T(2);
      w = (r(1, 0) - r(0, 1)) / t;
      x = (r(0, 2) + r(2, 0)) / t;
      y = (r(1, 2) + r(2, 1)) / t;
      z = T(0.25) * t;
    }
    const T sign = w < T(0) ? T(-1) : T(1);
    const T inv_norm = sign / internal::Sqrt(w * w + x * x + y * y + z * z);
    q[0] = w * inv_norm;
    q[1] = x * inv_norm;
    q[2] = y * inv_norm;
    q[3] = z * inv_norm;
    return CoreStatus::kOk;
  }
};

struct LinearModel {
  static constexpr ModelType kType = ModelType::kLinear;
  static constexpr int kNumParameters = 9;
  static constexpr int kDegreesOfFreedom = 9;
  static constexpr const char* kName = "linear";

  // params = A row-major (a11, a12, a13, a21, ..., a33).
  template <typename T>
  static CoreStatus MatrixFromParameters(
      const T* params, Matrix3<T>* machine_from_probe) noexcept {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        (*machine_from_probe)(i, j) = params[3 * i + j];
      }
    }
    return AllFinite(*machine_from_probe) ? CoreStatus::kOk
                                          : CoreStatus::kNonFinite;
  }

  template <typename T>
  static CoreStatus ParametersFromMatrix(const Matrix3<T>& machine_from_probe,
                                         T* params) noexcept {
    if (!AllFinite(machine_from_probe)) return CoreStatus::kNonFinite;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) params[3 * i + j] = machine_from_probe(i, j);
    }
    return CoreStatus::kOk;
  }
};

// The second-order monomials of a deflection, in the order of Q's columns.
template <typename T>
using QuadraticTerms = Eigen::Matrix<T, 6, 1>;
template <typename T>
using QuadraticMatrix = Eigen::Matrix<T, 3, 6>;
template <typename T>
using StoredQuadraticMatrix = Eigen::Matrix<T, 3, 6, Eigen::DontAlign>;

// m(p) = (px^2, py^2, pz^2, px py, px pz, py pz).
template <typename T, typename P>
inline QuadraticTerms<T> QuadraticTermsOf(const P& p) noexcept {
  QuadraticTerms<T> m;
  m << T(p(0) * p(0)), T(p(1) * p(1)), T(p(2) * p(2)), T(p(0) * p(1)),
      T(p(0) * p(2)), T(p(1) * p(2));
  return m;
}

struct QuadraticModel {
  static constexpr ModelType kType = ModelType::kQuadratic;
  static constexpr int kNumParameters = 27;
  static constexpr int kDegreesOfFreedom = 27;
  static constexpr int kQuadraticOffset = 9;  // Q's first parameter
  static constexpr const char* kName = "quadratic";

  // params = A row-major (9), then Q row-major (18): A is LinearModel's.
  template <typename T>
  static CoreStatus MatrixFromParameters(
      const T* params, Matrix3<T>* machine_from_probe) noexcept {
    return LinearModel::MatrixFromParameters(params, machine_from_probe);
  }

  template <typename T>
  static CoreStatus QuadraticFromParameters(
      const T* params, QuadraticMatrix<T>* quadratic) noexcept {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 6; ++j) {
        (*quadratic)(i, j) = params[kQuadraticOffset + 6 * i + j];
      }
    }
    return AllFinite(*quadratic) ? CoreStatus::kOk : CoreStatus::kNonFinite;
  }

  // A and Q = 0 (a linear probe as the start of a quadratic one).
  template <typename T>
  static CoreStatus ParametersFromMatrix(const Matrix3<T>& machine_from_probe,
                                         T* params) noexcept {
    for (int i = kQuadraticOffset; i < kNumParameters; ++i) params[i] = T(0);
    return LinearModel::ParametersFromMatrix(machine_from_probe, params);
  }

  template <typename T>
  static CoreStatus ParametersFromFrame(const Matrix3<T>& machine_from_probe,
                                        const QuadraticMatrix<T>& quadratic,
                                        T* params) noexcept {
    if (!AllFinite(quadratic)) return CoreStatus::kNonFinite;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 6; ++j) {
        params[kQuadraticOffset + 6 * i + j] = quadratic(i, j);
      }
    }
    return LinearModel::ParametersFromMatrix(machine_from_probe, params);
  }
};

// Largest parameter count of any model (for fixed-size parameter storage).
inline constexpr int kMaxModelParameters = QuadraticModel::kNumParameters;

// Whether the model has second-order terms Q.
inline constexpr bool HasQuadratic(ModelType type) noexcept {
  return type == ModelType::kQuadratic;
}

// Run-time dispatch over the models, for code that picks one from a file or an
// option. Unknown types give 0 / nullptr / kInvalidArgument.
inline constexpr int NumParameters(ModelType type) noexcept {
  switch (type) {
    case ModelType::kPaper5:
      return Paper5Model::kNumParameters;
    case ModelType::kRigid:
      return RigidModel::kNumParameters;
    case ModelType::kLinear:
      return LinearModel::kNumParameters;
    case ModelType::kQuadratic:
      return QuadraticModel::kNumParameters;
  }
  return 0;
}

inline constexpr int DegreesOfFreedom(ModelType type) noexcept {
  switch (type) {
    case ModelType::kPaper5:
      return Paper5Model::kDegreesOfFreedom;
    case ModelType::kRigid:
      return RigidModel::kDegreesOfFreedom;
    case ModelType::kLinear:
      return LinearModel::kDegreesOfFreedom;
    case ModelType::kQuadratic:
      return QuadraticModel::kDegreesOfFreedom;
  }
  return 0;
}

inline constexpr const char* ModelName(ModelType type) noexcept {
  switch (type) {
    case ModelType::kPaper5:
      return Paper5Model::kName;
    case ModelType::kRigid:
      return RigidModel::kName;
    case ModelType::kLinear:
      return LinearModel::kName;
    case ModelType::kQuadratic:
      return QuadraticModel::kName;
  }
  return nullptr;
}

template <typename T>
inline CoreStatus MatrixFromParameters(
    ModelType type, const T* params, Matrix3<T>* machine_from_probe) noexcept {
  switch (type) {
    case ModelType::kPaper5:
      return Paper5Model::MatrixFromParameters(params, machine_from_probe);
    case ModelType::kRigid:
      return RigidModel::MatrixFromParameters(params, machine_from_probe);
    case ModelType::kLinear:
      return LinearModel::MatrixFromParameters(params, machine_from_probe);
    case ModelType::kQuadratic:
      return QuadraticModel::MatrixFromParameters(params, machine_from_probe);
  }
  return CoreStatus::kInvalidArgument;
}

template <typename T>
inline CoreStatus ParametersFromMatrix(ModelType type,
                                       const Matrix3<T>& machine_from_probe,
                                       T* params) noexcept {
  switch (type) {
    case ModelType::kPaper5:
      return Paper5Model::ParametersFromMatrix(machine_from_probe, params);
    case ModelType::kRigid:
      return RigidModel::ParametersFromMatrix(machine_from_probe, params);
    case ModelType::kLinear:
      return LinearModel::ParametersFromMatrix(machine_from_probe, params);
    case ModelType::kQuadratic:
      return QuadraticModel::ParametersFromMatrix(machine_from_probe, params);
  }
  return CoreStatus::kInvalidArgument;
}

// Q of a model's parameters: zero for the models without second-order terms.
template <typename T>
inline CoreStatus QuadraticFromParameters(
    ModelType type, const T* params, QuadraticMatrix<T>* quadratic) noexcept {
  if (!HasQuadratic(type)) {
    quadratic->setZero();
    return ModelName(type) != nullptr ? CoreStatus::kOk
                                      : CoreStatus::kInvalidArgument;
  }
  return QuadraticModel::QuadraticFromParameters(params, quadratic);
}

// The parameters of a frame (A and, for the quadratic model, Q; Q must be
// zero for the others: kNotRepresentable otherwise).
template <typename T>
inline CoreStatus ParametersFromFrame(ModelType type,
                                      const Matrix3<T>& machine_from_probe,
                                      const QuadraticMatrix<T>& quadratic,
                                      T* params) noexcept {
  if (HasQuadratic(type)) {
    return QuadraticModel::ParametersFromFrame(machine_from_probe, quadratic,
                                               params);
  }
  if (!AllFinite(quadratic)) return CoreStatus::kNonFinite;
  if (!(quadratic.cwiseAbs().maxCoeff() == T(0))) {
    return CoreStatus::kNotRepresentable;
  }
  return ParametersFromMatrix(type, machine_from_probe, params);
}

// The probe's unit axes: the columns of A normalised (results are reported as
// unit vectors, docs/method.md M2). kSingular if a column has zero length.
template <typename T>
inline CoreStatus UnitAxes(const Matrix3<T>& machine_from_probe,
                           Matrix3<T>* axes_in_machine) noexcept {
  if (!AllFinite(machine_from_probe)) return CoreStatus::kNonFinite;
  for (int j = 0; j < 3; ++j) {
    const T n = internal::Sqrt(machine_from_probe.col(j).squaredNorm());
    if (!(n > T(0))) return CoreStatus::kSingular;
    axes_in_machine->col(j) = machine_from_probe.col(j) / n;
  }
  return CoreStatus::kOk;
}

}  // namespace core
}  // namespace probecal

#endif  // PROBECAL_CORE_PROBE_MODEL_H_
