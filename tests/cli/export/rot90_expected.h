/* rot90.h: a probe calibration as constants for the probecal C API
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
 *   precision     double
 *
 * tip = scale + A deflection + offset[k] (mm), k the orientation, with
 * probecal_tip_center() and probecal_surface_point(); link
 * probecal::core_c.
 * Rounding: double. Below 2048 mm a double's spacing is 2^-42 mm
 * (0.2 pm): rounding is far below any probe's noise.
 */
#ifndef PROBECAL_ROT90_H_
#define PROBECAL_ROT90_H_

#ifdef __cplusplus
#error "rot90.h is C99 (designated initialisers), not C++: include it from a C file"
#endif

#include <stdint.h>

#include "probecal/core/c_api.h"

#if !defined(PROBECAL_C_API_VERSION) || PROBECAL_C_API_VERSION != 3
#error "rot90.h was exported for the probecal C API version 3; this probecal/core/c_api.h defines another PROBECAL_C_API_VERSION or none: export the calibration again with the probecal whose c_api.h you build with (probecal export CAL.json --format c-header)"
#endif
#if PROBECAL_C_MAX_ORIENTATIONS < 2
#error "rot90.h holds 2 head orientations; PROBECAL_C_MAX_ORIENTATIONS is smaller: build with -DPROBECAL_C_MAX_ORIENTATIONS=2 or more"
#endif

#define PROBECAL_CALIBRATION_ID UINT64_C(0x2e6a170d48922318)
#define PROBECAL_CALIBRATION_MODEL "linear"
#define PROBECAL_CALIBRATION_CALIBRATED_AT "" /* "": not recorded */

static const probecal_calibration PROBECAL_CALIBRATION = {
    .struct_size = sizeof(probecal_calibration),
    .api_version = PROBECAL_C_API_VERSION,
    .max_orientations = PROBECAL_C_MAX_ORIENTATIONS,
    .flags = 0,
    .num_orientations = 2,
    .calibration_id = UINT64_C(0x2e6a170d48922318),
    /* A, row-major; [0] serves every orientation */
    .machine_from_probe = {[0] = {0, -1, 0,
                                  1, 0, 0,
                                  0, 0, 1}},
    .tip_radius = {[0] = 2.5}, /* mm */
    /* mm; [0], the reference orientation's, is zero */
    .offset_in_machine = {[0] = {0, 0, 0},
                          [1] = {0.5, -0.25, 2}}};

#endif /* PROBECAL_ROT90_H_ */
