// Plausibility: inputs and results that cannot be a probe are refused, with
// the likely cause (docs/plausibility.md).
//
// The input. Every scale reading s of a sphere scan is an undeflected tip
// center less the deflection, s = c + (R + r) n - A p - offset[k]
// (docs/method.md M1, M4): the s of one head orientation lie near a sphere of
// radius about R + r - |p|, and pushing each s back outward by |p| (the
// deflection is mostly along the normal; the gains are near 1) puts it on a
// sphere of radius R + r. That radius, fitted (sphere_fit.h) to the
// orientation with the most points, and the largest |p| are compared with
// what a probe can give:
//  - |p| <= kMaxPlausibleDeflection;
//  - R + r in [kMinScaleSphereRatio, kMaxScaleSphereRatio] times R.
// A file in micrometres puts both a thousand times too far out, swapped s
// and p columns give an s cloud of the size of the deflections and
// deflections of the size of the machine's coordinates, a file in inches an
// s cloud 25.4 times too small: each is named in the message.
//
// The result. The calibration must describe a probe and a stylus:
//  - every gain |A e_j| in [kMinPlausibleGain, kMaxPlausibleGain];
//  - the tip radius at most the reference sphere's radius R;
//  - every head offset at most kMaxPlausibleOffset long;
//  - the quadratic model's terms at most kMaxPlausibleNonLinearity of the
//    largest deflection (bounded by |Q|_F max |p|).
#ifndef PROBECAL_SRC_CALIBRATION_PLAUSIBILITY_H_
#define PROBECAL_SRC_CALIBRATION_PLAUSIBILITY_H_

#include <cstddef>

#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal::internal {

// Analog scanning probes deflect up to 0.5 mm (the smallest scanning heads)
// to about 3 mm (the largest ranges made); 5 mm leaves a margin above every
// one of them, and is still 4 to 60 times below what a file in micrometres
// (deflections of 20-300 um read as 20-300 mm) or swapped columns (machine
// coordinates read as deflections) give.
inline constexpr double kMaxPlausibleDeflection = 5.0;  // mm

// R + r from the s cloud, as a multiple of R. A tip radius is positive and at
// most R (result rule below), so R + r is in (1, 2] R; the band adds a factor
// of 2 below and 1.5 above for the fit of a small cap, whose radius is the
// least determined quantity of a sphere fit. Micrometres give ~1000 to 2000,
// inches ~0.04 to 0.08, swapped columns the deflection over R (< 0.2 for
// R >= 25 mm and 5 mm deflections): all far outside.
inline constexpr double kMinScaleSphereRatio = 0.5;
inline constexpr double kMaxScaleSphereRatio = 3.0;

// A probe reading in mm reads its deflection to within a few percent (the
// maker's scaling; stylus bending adds a few percent more on long styli):
// gains outside [1/2, 2] are a wrong unit or a solve that slid along the
// gain-tip radius valley of single-depth data (docs/physics.md P1).
inline constexpr double kMinPlausibleGain = 0.5;
inline constexpr double kMaxPlausibleGain = 2.0;

// An articulating head moves the tip center by at most twice its reach (head,
// extension bars, probe and stylus: about 0.6 m at most): an offset beyond
// 2 m between two orientations of one head is not a head.
inline constexpr double kMaxPlausibleOffset = 2000.0;  // mm
inline constexpr double kMaxPlausibleNonLinearity = 0.2;

// The sphere that the scale readings of one orientation lie on.
struct ScaleSphere {
  int orientation = -1;
  std::size_t count = 0;  // points of the orientation
  // The free sphere fit of the s points succeeded: `radius` is its radius
  // (R + r - |p| for a probe), `tip_center_radius` that of the s pushed
  // outward by |p| (R + r). Otherwise `radius` is the RMS distance of the s
  // points from their mean (the size of the cloud) and tip_center_radius -1.
  bool fitted = false;
  double radius = -1.0;             // mm
  double tip_center_radius = -1.0;  // mm
};

// The ScaleSphere of the orientation with the most points (the lowest id on
// a tie), from at most 4096 of its points spread over it. The dataset must
// pass the structural checks of
// ValidateCalibrationInput (non-empty, finite, ids >= 0).
ScaleSphere FitScaleSphere(const Dataset& dataset);

// The input rules above; kInvalidArgument with the numbers and the likely
// cause.
Status CheckInputPlausibility(const Dataset& dataset,
                              const CalibrationOptions& options);

// The result rules above, on a solved calibration; kNumericalError (the
// solve produced something that is not a probe) with the numbers and the
// likely cause.
Status CheckResultPlausibility(const CalibrationResult& result);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_PLAUSIBILITY_H_
