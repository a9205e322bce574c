/* A C99 controller firmware as a CMM maker would write it: the calibration
 * comes from headers made by `probecal export --format c-header` (probe_cal_f.h
 * with --precision float --name PROBE_CAL_F; probe_cal.h, double, --name
 * PROBE_CAL), the scales report integer counts of 0.1 um, the probe a float
 * deflection. Each reading is corrected on the precise path (double scale,
 * float calibration: probecal_surface_point_mixed) and in float batches.
 * Built twice (m4_image.cmake): with FIRMWARE_FLOAT_ONLY, float hardware
 * alone; without it, also the double API (software double on the M4F). The
 * volatile buffers stand for the hardware registers and the output queue, so
 * that nothing is optimised away. */
#include <stddef.h>
#include <stdint.h>

#include "probe_cal_f.h"
#include "probecal/core/c_api.h"
#ifndef FIRMWARE_FLOAT_ONLY
#include "probe_cal.h"
#endif

enum { kBatch = 8 };

/* Scale resolution: one count is 0.1 um. */
#define MM_PER_COUNT 1e-4

volatile int32_t g_scale_counts[kBatch][3];
volatile float g_probe_registers[kBatch][3];
volatile double g_surface_queue[kBatch][3];
volatile float g_surface_queue_f[kBatch][3];
volatile int g_status;
volatile uint64_t g_calibration_in_use;

static void Halt(void) {
  for (;;) {
  }
}

static void ServiceFloat(int orientation) {
  double scale[3], surface[3];
  float scale_f[kBatch][3], probe[kBatch][3], surface_f[kBatch][3], tip_f[3];
  float correction[3];
  unsigned char defined[kBatch];
  int i, k, first_invalid;
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) {
      scale_f[i][k] = (float)(g_scale_counts[i][k] * MM_PER_COUNT);
      probe[i][k] = g_probe_registers[i][k];
    }
  }
  /* The precise path, reading by reading: 0.1 um work on float hardware. */
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) scale[k] = g_scale_counts[i][k] * MM_PER_COUNT;
    g_status = probecal_surface_point_mixed(&PROBE_CAL_F, scale, probe[i],
                                            orientation, 1e-3f, surface,
                                            NULL);
    for (k = 0; k < 3; ++k) g_surface_queue[i][k] = surface[k];
  }
  /* Or the correction alone, added to the scale in the controller's own
   * arithmetic (here counts). */
  g_status = probecal_tip_correction_f(&PROBE_CAL_F, probe[0], orientation,
                                       correction);
  g_scale_counts[0][0] += (int32_t)(correction[0] / MM_PER_COUNT);
  /* All float, per reading and batched. */
  g_status = probecal_surface_point_f(&PROBE_CAL_F, scale_f[0], probe[0],
                                      orientation, 1e-3f, surface_f[0], tip_f);
  g_status = probecal_tip_center_f(&PROBE_CAL_F, scale_f[1], probe[1],
                                   orientation, tip_f);
  g_status = probecal_tip_centers_f(&PROBE_CAL_F, &scale_f[0][0], &probe[0][0],
                                    kBatch, orientation, &surface_f[0][0],
                                    &first_invalid);
  g_status = probecal_surface_points_f(
      &PROBE_CAL_F, &scale_f[0][0], &probe[0][0], kBatch, orientation, 1e-3f,
      &surface_f[0][0], NULL, defined, &first_invalid);
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) g_surface_queue_f[i][k] = surface_f[i][k];
  }
}

#ifndef FIRMWARE_FLOAT_ONLY
static void ServiceDouble(int orientation) {
  double scale[kBatch][3], probe[kBatch][3], surface[kBatch][3], tip[3];
  int i, k, first_invalid;
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) {
      scale[i][k] = g_scale_counts[i][k] * MM_PER_COUNT;
      probe[i][k] = g_probe_registers[i][k];
    }
  }
  g_status = probecal_surface_point(&PROBE_CAL, scale[0], probe[0],
                                    orientation, 1e-3, surface[0], tip);
  g_status =
      probecal_tip_center(&PROBE_CAL, scale[1], probe[1], orientation, tip);
  g_status = probecal_tip_centers(&PROBE_CAL, &scale[0][0], &probe[0][0],
                                  kBatch, orientation, &surface[0][0],
                                  &first_invalid);
  g_status = probecal_surface_points(&PROBE_CAL, &scale[0][0], &probe[0][0],
                                     kBatch, orientation, 1e-3, &surface[0][0],
                                     NULL, NULL, &first_invalid);
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) g_surface_queue[i][k] = surface[i][k];
  }
}
#endif

int main(void) {
  int orientation = 0;
  /* Once at start-up: a calibration that fails the check is not used. */
  if (probecal_check_calibration_f(&PROBE_CAL_F) != PROBECAL_OK) Halt();
  g_calibration_in_use = PROBE_CAL_F_ID; /* logged with every measurement */
#ifndef FIRMWARE_FLOAT_ONLY
  if (probecal_check_calibration(&PROBE_CAL) != PROBECAL_OK) Halt();
#endif
  for (;;) {
    ServiceFloat(orientation);
#ifndef FIRMWARE_FLOAT_ONLY
    ServiceDouble(orientation);
#endif
    orientation = (orientation + 1) % PROBE_CAL_F.num_orientations;
  }
}
