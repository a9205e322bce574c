/* rot90_float.h: a probe calibration as constants for the probecal C API
 * (probecal/core/c_api.h, PROBECAL_C_API_VERSION 3), written by
 * `probecal export --format c-header`. It is C99 (designated
 * initialisers), not C++: include it from a C file.
 * Do not edit: export the calibration file again instead.
 *
 *   source        rot90_cal.json
 *   id            0x2e6a170d48922318 (FNV-1a 64 of the file's bytes)
 *   date          not recorded
 *   model         linear
 *   determined    yes
 *   adequate      yes
 *   sphere radius 12.5 mm
 *   residuals     4 points, rms 0.0001 mm
 *   solver        ceres, CONVERGENCE
 *   orientations  2 (orientation model offset: one frame and tip radius, shared)
 *   precision     float
 *
 * tip = scale + A deflection + offset[k] (mm), k the orientation, with
 * probecal_tip_center_f() and probecal_surface_point_f(); link
 * probecal::core_c.
 * Rounding: float. Below 2048 mm a float's spacing is 2^-13 mm
 * (0.12 um), so each rounding of a machine coordinate errs by up
 * to 0.06 um; the all-float functions (probecal_tip_center_f(),
 * probecal_surface_point_f()) were measured off by up to 0.15 um
 * (tip) and 0.21 um (surface) at 1000 mm, 0.32 and 0.45 um at
 * 2000 mm. For 0.1 um work keep the scale reading in double:
 * probecal_tip_center_mixed() and probecal_surface_point_mixed()
 * take it with this float calibration (within 0.081 um with
 * offsets up to 300 mm, see probecal/core/c_api.h).
 */
#ifndef PROBECAL_ROT90_FLOAT_H_
#define PROBECAL_ROT90_FLOAT_H_

#ifdef __cplusplus
#error "rot90_float.h is C99 (designated initialisers), not C++: include it from a C file"
#endif

#include <stdint.h>

#include "probecal/core/c_api.h"

#if !defined(PROBECAL_C_API_VERSION) || PROBECAL_C_API_VERSION != 3
#error "rot90_float.h was exported for the probecal C API version 3; this probecal/core/c_api.h defines another PROBECAL_C_API_VERSION or none: export the calibration again with the probecal whose c_api.h you build with (probecal export CAL.json --format c-header)"
#endif
#if PROBECAL_C_MAX_ORIENTATIONS < 2
#error "rot90_float.h holds 2 head orientations; PROBECAL_C_MAX_ORIENTATIONS is smaller: build with -DPROBECAL_C_MAX_ORIENTATIONS=2 or more"
#endif

#define PROBECAL_CALIBRATION_ID UINT64_C(0x2e6a170d48922318)
#define PROBECAL_CALIBRATION_MODEL "linear"
#define PROBECAL_CALIBRATION_CALIBRATED_AT "" /* "": not recorded */

static const probecal_calibration_f PROBECAL_CALIBRATION = {
    .struct_size = sizeof(probecal_calibration_f),
    .api_version = PROBECAL_C_API_VERSION,
    .max_orientations = PROBECAL_C_MAX_ORIENTATIONS,
    .flags = 0,
    .num_orientations = 2,
    .calibration_id = UINT64_C(0x2e6a170d48922318),
    /* A, row-major; [0] serves every orientation */
    .machine_from_probe = {[0] = {0.0f, -1.0f, 0.0f,
                                  1.0f, 0.0f, 0.0f,
                                  0.0f, 0.0f, 1.0f}},
    .tip_radius = {[0] = 2.5f}, /* mm */
    /* mm; [0], the reference orientation's, is zero */
    .offset_in_machine = {[0] = {0.0f, 0.0f, 0.0f},
                          [1] = {0.5f, -0.25f, 2.0f}}};

#endif /* PROBECAL_ROT90_FLOAT_H_ */
