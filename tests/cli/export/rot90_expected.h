/* rot90.h: a probe calibration as constants for the probecal C API
 * (probecal/core/c_api.h), written by `probecal export --format c-header`.
 * Do not edit: export the calibration file again instead.
 *
 *   source        rot90_cal.json
 *   model         linear
 *   determined    yes
 *   sphere radius 12.5 mm
 *   residuals     4 points, rms 0.0001 mm
 *   solver        ceres, CONVERGENCE
 *   orientations  2
 *
 * tip = scale + A deflection + offset[orientation] (mm), with
 * probecal_tip_center() and probecal_surface_point(); link
 * probecal::core_c.
 */
#ifndef PROBECAL_ROT90_H_
#define PROBECAL_ROT90_H_

#include "probecal/core/c_api.h"

static const probecal_calibration PROBECAL_CALIBRATION = {
    /* machine_from_probe A, row-major */
    {0, -1, 0,
     1, 0, 0,
     0, 0, 1},
    /* tip_radius, mm */
    2.5,
    /* num_orientations */
    2,
    /* offset_in_machine[orientation], mm; [0] is the reference */
    {{0, 0, 0},
     {0.5, -0.25, 2}}};

#endif /* PROBECAL_ROT90_H_ */
