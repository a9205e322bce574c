// Least-squares sphere fits on Eigen alone.
//
// The geometric (orthogonal-distance, Gaussian) fit minimises
//
//     sum_i ( |x_i - c| - rho )^2
//
// over the centre c and, for the free fit, the radius rho. It is the fit that
// ISO 10360-6 and the NIST Algorithm Testing System define as the reference,
// and the residual of docs/method.md M3 with the probe frame fixed. It is solved by
// Levenberg-Marquardt (Gauss-Newton while steps are accepted), started from
// the algebraic fit, on fixed-size 4x4 (3x3 for a fixed radius) normal
// equations built in one pass over the points per iteration; a whole fit is
// about iterations + 4 passes (validation, moments, start, final residuals).
// Nothing is allocated on success: these fits run thousands of times inside
// the calibration's optimizer loop.
//
// Conditioning. All sums are taken on the points less their mean, so that
// data sitting ~1000 mm from the origin with a ~4 mm radius (the NIST sets)
// lose no digits to cancellation, and the centre is returned as mean + offset.
//
// Degenerate data are refused with kInvalidArgument before any solve: fewer
// points than unknowns, non-finite coordinates (or so large that their
// squares overflow), and point sets whose centred scatter matrix (eigenvalues
// l1 >= l2 >= l3) shows them to be coincident, collinear or, for the free
// fit, coplanar. See kSphereFitMinRelativeSpread.
//
// On a non-OK status the output fit is left untouched, except when the
// iteration limit is reached: then the status is kNumericalError, and the fit
// holds the last iterate with converged == false.
#ifndef PROBECAL_SPHERE_FIT_H_
#define PROBECAL_SPHERE_FIT_H_

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "probecal/status.h"

namespace probecal {

// Points whose spread across their best-fit line or plane is below this
// fraction of their spread along it are collinear or coplanar. The measure is
// tau = sqrt(l2 / l1) for lines and sqrt(l3 / l1) for planes: the RMS distance
// from the best line or plane over the RMS extent. Why 1e-3:
//  - Numerics: for a uniformly covered cap of half-angle t, tau ~ 0.28 t and
//    the Gauss-Newton normal matrix has condition ~ 1.2 / tau^4 (the centre
//    moving along the cap's axis trades against the radius at second order;
//    sphere_fit_moments_test ThinCapAtThresholdIsStillExact checks it). At
//    1e-3 that is ~1e12: the solve keeps ~4 digits, ample for the iteration,
//    whose fixed point comes from the residuals. At 1e-4 it is ~1e16,
//    singular in double.
//  - Physics: 1e-3 is a cap of 0.2 degrees half-angle, 0.18 mm across on a
//    25 mm reference sphere: no scan that can calibrate a probe is that
//    small, so the threshold refuses only data that cannot determine a sphere.
inline constexpr double kSphereFitMinRelativeSpread = 1e-3;

// Points whose RMS distance from their mean is below sqrt(epsilon) times the
// largest coordinate magnitude coincide: fewer than half the digits of their
// coordinates describe the shape, so no radius can be read from them.
inline constexpr double kSphereFitMinAbsoluteSpread = 1.4901161193847656e-8;

struct SphereFitOptions {
  // Iterations of Levenberg-Marquardt (each one solve and one pass over the
  // points). From the algebraic start exact data converge in 1-2, 1 um noise
  // on a 25 mm sphere in 2-4, the NIST sets in 2-6; a fit that reaches the
  // limit returns kNumericalError.
  int max_iterations = 100;

  // Converged when an undamped step's largest component is at most
  // parameter_tolerance * (the largest |coordinate| of the points), or is
  // below the step's own rounding floor (~4 epsilon * radius / sqrt(rcond of
  // J^T J)), whichever is larger; the final step is applied. The coordinates
  // are themselves known only to half an ulp of that magnitude, and Gauss-
  // Newton contracts the error quadratically on exact data (by ~1e-2 a step on
  // the noisy NIST sets), so what remains after a 64-ulp step is at the ulp
  // level. Larger values stop sooner, e.g. 1e-9 for a start value.
  double parameter_tolerance = 64.0 * std::numeric_limits<double>::epsilon();

  // True if the options can be used; otherwise says why in *error (if
  // non-null).
  bool IsValid(std::string* error) const;
};

// The result of a fit. Sentinel values (radius < 0) mean "not computed".
struct SphereFit {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // mm
  double radius = -1.0;            // mm; the fixed radius for fixed fits
  double rms = -1.0;               // sqrt(mean r_i^2), r_i = |x_i - c| - radius
  double max_abs_residual = -1.0;  // max |r_i|, mm
  int iterations = 0;              // LM iterations; 0 for the algebraic fit
  bool converged = false;          // step fell below the tolerance

  // One line: centre, radius, residuals, iterations.
  std::string BriefReport() const;
};

// The algebraic (linear least-squares) fit: with y_i = x_i - mean, solve
//     |y_i|^2 = 2 c' . y_i + d,    d = rho^2 - |c'|^2,
// in least squares for (c', d); then c = mean + c'. Exact for points exactly
// on a sphere, biased for noisy partial caps. rms and max_abs_residual are the
// geometric residuals of the result (one more pass). Needs >= 4 points, not
// coplanar. iterations = 0, converged = true.
Status AlgebraicSphereFit(const Eigen::Vector3d* points, std::size_t count,
                          SphereFit* fit);
Status AlgebraicSphereFit(const std::vector<Eigen::Vector3d>& points,
                          SphereFit* fit);

// The geometric fit, centre and radius free, started from the algebraic fit.
// Needs >= 4 points, not coplanar.
Status FitSphere(const Eigen::Vector3d* points, std::size_t count,
                 const SphereFitOptions& options, SphereFit* fit);
Status FitSphere(const std::vector<Eigen::Vector3d>& points,
                 const SphereFitOptions& options, SphereFit* fit);

// The geometric fit, centre and radius free, started from the sphere in *fit
// (its centre and radius, e.g. the fit of nearby points) instead of the
// algebraic fit: for fits repeated on slowly changing points (an optimizer's
// trial frames), where a warm start saves the moments, the shape checks and
// most iterations. The same iteration and convergence test as FitSphere
// (the solve centred on the start's centre), so on the same points both
// reach the same minimum, to the rounding the tolerance allows. The shape is
// not checked: the caller vouches that the points determine a sphere (e.g.
// FitSphere accepted them or points like them); count >= 4, finite points,
// a finite start with radius > 0 are. rms and max_abs_residual are not
// computed (-1): one pass fewer. Nothing is allocated on success.
Status RefineSphere(const Eigen::Vector3d* points, std::size_t count,
                    const SphereFitOptions& options, SphereFit* fit);

// RefineSphere on coordinate arrays x[i], y[i], z[i] (structure of arrays):
// the same iteration and tests, its passes four points at a time (vectorised
// square roots and divisions), so its sums, and the fit, differ from the
// overload above only by the rounding of the summation order.
Status RefineSphere(const double* x, const double* y, const double* z,
                    std::size_t count, const SphereFitOptions& options,
                    SphereFit* fit);

// The geometric fit of the centre with the radius fixed (> 0, finite),
// started from the algebraic fit's centre. That start needs >= 4 points, not
// coplanar: coplanar points (one scanned circle) leave two mirror-image
// centres, one either side of their plane, and only the caller knows which
// side the sphere is on; use the overload with an initial centre for them.
Status FitSphereFixedRadius(const Eigen::Vector3d* points, std::size_t count,
                            double radius, const SphereFitOptions& options,
                            SphereFit* fit);
Status FitSphereFixedRadius(const std::vector<Eigen::Vector3d>& points,
                            double radius, const SphereFitOptions& options,
                            SphereFit* fit);

// As above, started from `initial_center`: needs >= 3 points, not collinear.
// For coplanar points the fit converges to the centre on initial_center's
// side of their plane. An initial centre in their plane gives singular normal
// equations and kNumericalError.
Status FitSphereFixedRadius(const Eigen::Vector3d* points, std::size_t count,
                            double radius,
                            const Eigen::Vector3d& initial_center,
                            const SphereFitOptions& options, SphereFit* fit);
Status FitSphereFixedRadius(const std::vector<Eigen::Vector3d>& points,
                            double radius,
                            const Eigen::Vector3d& initial_center,
                            const SphereFitOptions& options, SphereFit* fit);

}  // namespace probecal

#endif  // PROBECAL_SPHERE_FIT_H_
