// Whether the model fits the data (docs/adequacy.md): the residuals of a
// calibration broken down by head orientation, deflection depth and group,
// and tests of them against what the model and the noise predict.
//
// Checks (each run only where it can be: two or more parts, noise given):
//   orientation_means   the orientations' mean residuals agree within the
//                       noise (a head that rotates the probe frame);
//   depth_means         the depth bands' mean residuals agree (a non-linear
//                       probe);
//   group_means         the groups' mean residuals agree (one scan segment
//                       off: form error, dirt, a collision);
//   serial_correlation  no smooth structure along each group in path order
//                       (what the model cannot represent shows as arcs);
//   noise               the residuals do not exceed the noise given in
//                       CalibrationOptions::noise.
// A check fails when its p-value is below AdequacyOptions::alpha / (checks
// run) and its effect exceeds a floor set by what a good reference sphere and
// scan leave (docs/adequacy.md, "Effect floors"). The points flagged as
// outliers take no part.
#ifndef PROBECAL_CALIBRATION_ADEQUACY_H_
#define PROBECAL_CALIBRATION_ADEQUACY_H_

#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal {

// The effect a check must also exceed to fail (docs/adequacy.md): a part's
// mean departure and the smooth part's rms, mm (above the 0.05-0.1 um form
// error of a good reference sphere), and the residuals' rms relative to the
// expected noise (noise specifications are good to about 20%).
inline constexpr double kAdequacyEffectFloor = 1e-4;
inline constexpr double kAdequacyNoiseRatioFloor = 1.2;

// Fills `out` from `fit` (its parameters, point_residuals in dataset order,
// outliers and uncertainty.num_unknowns) on the data it was fitted to.
// kInvalidArgument, `out` untouched, when the residuals do not match the
// dataset or a point's orientation has no frame.
Status AssessAdequacy(const Dataset& dataset, const CalibrationOptions& options,
                      const CalibrationResult& fit, ModelAdequacy* out);

// The tail probabilities the checks use.
// Q(a, x) = Gamma(a, x) / Gamma(a), a > 0, x >= 0 (1 at x = 0).
double RegularizedGammaQ(double a, double x);
// P(X >= statistic) for X chi-square with `dof` > 0 degrees of freedom.
double ChiSquareUpperTail(double statistic, double dof);
// P(Z >= z) for a standard normal Z.
double NormalUpperTail(double z);

}  // namespace probecal

#endif  // PROBECAL_CALIBRATION_ADEQUACY_H_
