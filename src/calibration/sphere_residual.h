// The sphere-radius residual as a Ceres autodiff cost functor.
//
// Residual (docs/method.md M3, M4), for a batch of points of one head
// orientation:
//
//   e_i = | s_i + A(theta) p_i + offset - c | - (R + r)
//
// and, for the quadratic model, A p_i + Q m(p_i) in place of A p_i (Q the
// model parameters after A, m(p) = core::QuadraticTermsOf(p)). The frame,
// tip radius and offset blocks are orientation k's (shared or its own: the
// functor does not know which).
// A(theta) comes from the core's templated model (core/probe_model.h): the
// one implementation of the transform builder, also used by apply, the
// simulator and firmware. The geometric (orthogonal-distance) residual is
// chosen over the algebraic |.|^2 - (R + r)^2 because its noise is the
// measurement noise itself, so the covariance at the solution is the
// Cramer-Rao form sigma^2 (J^T J)^-1 (docs/physics.md P2).
//
// With the measurement noise given (NoiseOptions), each residual is divided
// by its predicted standard deviation (errors in variables, as in Deming
// regression):
//
//   w_i = e_i / sigma_i,  sigma_i^2 = scale^2 + probe^2 |A^T u_i|^2,
//
// u_i = v_i / |v_i| the unit vector from the sphere center to the tip center
// v_i. The probe noise n_p enters e_i as u_i^T A n_p, so its share grows with
// A: unweighted, minimising sum e_i^2 also minimises sum probe^2 |A^T u_i|^2
// and shrinks A. sigma_i depends on the unknowns and stays inside the
// autodiff, so the weighted cost's expectation no longer depends on A. The
// same functor also gives |A^T u_i| itself (kNormalGain), whose gradient
// predicts that shrinkage when the noise is not given (probe_noise_bias.h).
//
// Points are batched (up to kMaxBatch per residual block) so that Ceres
// handles hundreds, not hundreds of thousands, of blocks; with a robust loss
// the batch is one point, because Ceres applies the loss per block.
#ifndef PROBECAL_SRC_CALIBRATION_SPHERE_RESIDUAL_H_
#define PROBECAL_SRC_CALIBRATION_SPHERE_RESIDUAL_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <type_traits>

#include "probecal/core/apply.h"
#include "probecal/core/probe_model.h"

namespace probecal::internal {

// What the functor returns per point.
enum class ResidualKind {
  kPlain,          // e_i, mm
  kNoiseWeighted,  // e_i / sigma_i, dimensionless
  kNormalGain,     // |A^T u_i|, dimensionless
};

// The noise variances of the weights (kNoiseWeighted), mm^2 per axis.
struct NoiseVariances {
  double scale = 0.0;
  double probe = 0.0;
};

template <typename Model, bool kHasOffset,
          ResidualKind kKind = ResidualKind::kPlain>
class SphereRadiusResidual {
 public:
  // Ceres' own work per residual block falls with the batch, little past 256
  // (docs/performance.md). 256 keeps a block's Jets (28 KB) on the stack and
  // leaves 40 blocks at 10,000 points for Ceres' threads to share.
  static constexpr int kMaxBatch = 256;

  SphereRadiusResidual(const Eigen::Vector3d* scale_in_machine,
                       const Eigen::Vector3d* deflection_in_probe, int count,
                       double sphere_radius, NoiseVariances noise = {})
      : scale_(scale_in_machine),
        deflection_(deflection_in_probe),
        count_(count),
        sphere_radius_(sphere_radius),
        noise_(noise) {}

  template <typename T>
  bool operator()(const T* model_parameters, const T* center,
                  const T* tip_radius, T* residuals) const {
    static_assert(!kHasOffset, "reference orientation: no offset block");
    return Evaluate(model_parameters, center, tip_radius,
                    static_cast<const T*>(nullptr), residuals);
  }

  template <typename T>
  bool operator()(const T* model_parameters, const T* center,
                  const T* tip_radius, const T* offset, T* residuals) const {
    static_assert(kHasOffset, "orientation k >= 1: offset block");
    return Evaluate(model_parameters, center, tip_radius, offset, residuals);
  }

  // Autodiff cost function for `count` points starting at the pointers.
  static ceres::CostFunction* Create(const Eigen::Vector3d* scale_in_machine,
                                     const Eigen::Vector3d* deflection_in_probe,
                                     int count, double sphere_radius,
                                     NoiseVariances noise = {}) {
    auto* functor = new SphereRadiusResidual(
        scale_in_machine, deflection_in_probe, count, sphere_radius, noise);
    // Full batches have a compile-time residual count: Ceres then keeps the
    // batch's Jets on the stack instead of allocating them per evaluation.
    if (count == kMaxBatch) return Make<kMaxBatch>(functor, count);
    return Make<ceres::DYNAMIC>(functor, count);
  }

 private:
  template <int kNumResiduals>
  static ceres::CostFunction* Make(SphereRadiusResidual* functor, int count) {
    using Cost = std::conditional_t<
        kHasOffset,
        ceres::AutoDiffCostFunction<SphereRadiusResidual, kNumResiduals,
                                    Model::kNumParameters, 3, 1, 3>,
        ceres::AutoDiffCostFunction<SphereRadiusResidual, kNumResiduals,
                                    Model::kNumParameters, 3, 1>>;
    if constexpr (kNumResiduals == ceres::DYNAMIC) {
      return new Cost(functor, count);
    } else {
      return new Cost(functor);
    }
  }

  template <typename T>
  bool Evaluate(const T* model_parameters, const T* center_ptr,
                const T* tip_radius, const T* offset_ptr, T* residuals) const {
    core::Matrix3<T> machine_from_probe;
    if (Model::MatrixFromParameters(model_parameters, &machine_from_probe) !=
        core::CoreStatus::kOk) {
      return false;  // e.g. paper5 at Xi ~ 0: Ceres rejects the step.
    }
    core::Vector3<T> shift(-center_ptr[0], -center_ptr[1], -center_ptr[2]);
    if (offset_ptr != nullptr) {
      shift += core::Vector3<T>(offset_ptr[0], offset_ptr[1], offset_ptr[2]);
    }
    constexpr bool kQuadratic = core::HasQuadratic(Model::kType);
    core::QuadraticMatrix<T> quadratic;
    if constexpr (kQuadratic) {
      if (core::QuadraticModel::QuadraticFromParameters(
              model_parameters, &quadratic) != core::CoreStatus::kOk) {
        return false;
      }
    }
    const T radius = T(sphere_radius_) + tip_radius[0];
    using std::sqrt;
    for (int i = 0; i < count_; ++i) {
      // Tip center relative to the sphere center. s - c is formed first: s
      // and c are both far from the origin (metres, on a large machine) and
      // nearly cancel exactly, so only the small remainder carries rounding.
      // The readings stay double: Jet x double products carry one
      // derivative multiply per term where Jet x Jet would carry two.
      // Written out rather than through Eigen's product (the expression
      // core::TipInMachine evaluates, in its order): with Jets Eigen
      // evaluated it in a non-inlined kernel with Jet temporaries.
      const Eigen::Vector3d& s = scale_[i];
      const Eigen::Vector3d& p = deflection_[i];
      T v[3];
      T squared_norm = T(0.0);
      for (int r = 0; r < 3; ++r) {
        v[r] = (shift(r) + s(r)) + (machine_from_probe(r, 0) * p(0) +
                                    machine_from_probe(r, 1) * p(1) +
                                    machine_from_probe(r, 2) * p(2));
      }
      if constexpr (kQuadratic) {
        const core::QuadraticTerms<double> m =
            core::QuadraticTermsOf<double>(p);
        for (int r = 0; r < 3; ++r) {
          T second_order = quadratic(r, 0) * m(0);
          for (int j = 1; j < 6; ++j) second_order += quadratic(r, j) * m(j);
          v[r] += second_order;
        }
      }
      for (int r = 0; r < 3; ++r) squared_norm += v[r] * v[r];
      if constexpr (kKind == ResidualKind::kPlain) {
        residuals[i] = sqrt(squared_norm) - radius;
      } else {
        // |A^T u|^2 = |A^T v|^2 / |v|^2.
        T gain_squared = T(0.0);
        for (int c = 0; c < 3; ++c) {
          const T w = machine_from_probe(0, c) * v[0] +
                      machine_from_probe(1, c) * v[1] +
                      machine_from_probe(2, c) * v[2];
          gain_squared += w * w;
        }
        gain_squared /= squared_norm;
        if constexpr (kKind == ResidualKind::kNormalGain) {
          residuals[i] = sqrt(gain_squared);
        } else {
          residuals[i] = (sqrt(squared_norm) - radius) /
                         sqrt(noise_.scale + noise_.probe * gain_squared);
        }
      }
    }
    return true;
  }

  const Eigen::Vector3d* scale_;
  const Eigen::Vector3d* deflection_;
  int count_;
  double sphere_radius_;
  NoiseVariances noise_;
};

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_SPHERE_RESIDUAL_H_
