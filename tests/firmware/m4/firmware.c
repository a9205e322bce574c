/* A C99 controller firmware as a CMM maker would write it: the calibration
 * comes from a header made by `probecal export --format c-header`
 * (probe_cal.h), readings come from the scales and the probe, and each
 * reading is corrected with the C API, per reading and in batches. Built
 * twice (m4_image.cmake): with FIRMWARE_FLOAT_ONLY, the float functions
 * alone (the struct converted once at start); without it, double and float.
 * The volatile buffers stand for the hardware registers and the output
 * queue, so that nothing is optimised away. */
#include <stddef.h>

#include "probe_cal.h"
#include "probecal/core/c_api.h"

enum { kBatch = 8 };

volatile float g_scale_registers[kBatch][3];
volatile float g_probe_registers[kBatch][3];
volatile float g_surface_queue[kBatch][3];
volatile int g_status;
#ifndef FIRMWARE_FLOAT_ONLY
volatile double g_surface_queue_d[kBatch][3];
#endif

static probecal_calibration_f g_cal_f;

static void Halt(void) {
  for (;;) {
  }
}

static void ConvertCalibration(void) {
  int i, k;
  probecal_calibration_init_f(&g_cal_f);
  g_cal_f.calibration_id = PROBECAL_CALIBRATION.calibration_id;
  for (i = 0; i < 9; ++i) {
    g_cal_f.machine_from_probe[i] =
        (float)PROBECAL_CALIBRATION.machine_from_probe[i];
  }
  g_cal_f.tip_radius = (float)PROBECAL_CALIBRATION.tip_radius;
  g_cal_f.num_orientations = PROBECAL_CALIBRATION.num_orientations;
  for (k = 0; k < PROBECAL_C_MAX_ORIENTATIONS; ++k) {
    for (i = 0; i < 3; ++i) {
      g_cal_f.offset_in_machine[k][i] =
          (float)PROBECAL_CALIBRATION.offset_in_machine[k][i];
    }
  }
}

static void ServiceFloat(int orientation) {
  float scale[kBatch][3], probe[kBatch][3], surface[kBatch][3], tip[3];
  unsigned char defined[kBatch];
  int i, k, first_invalid;
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) {
      scale[i][k] = g_scale_registers[i][k];
      probe[i][k] = g_probe_registers[i][k];
    }
  }
  g_status = probecal_surface_point_f(&g_cal_f, scale[0], probe[0],
                                      orientation, 1e-3f, surface[0], tip);
  g_status = probecal_tip_center_f(&g_cal_f, scale[1], probe[1], orientation,
                                   tip);
  g_status = probecal_tip_centers_f(&g_cal_f, &scale[0][0], &probe[0][0],
                                    kBatch, orientation, &surface[0][0],
                                    &first_invalid);
  g_status = probecal_surface_points_f(
      &g_cal_f, &scale[0][0], &probe[0][0], kBatch, orientation, 1e-3f,
      &surface[0][0], NULL, defined, &first_invalid);
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) g_surface_queue[i][k] = surface[i][k];
  }
}

#ifndef FIRMWARE_FLOAT_ONLY
static void ServiceDouble(int orientation) {
  double scale[kBatch][3], probe[kBatch][3], surface[kBatch][3], tip[3];
  int i, k, first_invalid;
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) {
      scale[i][k] = g_scale_registers[i][k];
      probe[i][k] = g_probe_registers[i][k];
    }
  }
  g_status = probecal_surface_point(&PROBECAL_CALIBRATION, scale[0], probe[0],
                                    orientation, 1e-3, surface[0], tip);
  g_status = probecal_tip_center(&PROBECAL_CALIBRATION, scale[1], probe[1],
                                 orientation, tip);
  g_status = probecal_tip_centers(&PROBECAL_CALIBRATION, &scale[0][0],
                                  &probe[0][0], kBatch, orientation,
                                  &surface[0][0], &first_invalid);
  g_status = probecal_surface_points(&PROBECAL_CALIBRATION, &scale[0][0],
                                     &probe[0][0], kBatch, orientation, 1e-3,
                                     &surface[0][0], NULL, NULL,
                                     &first_invalid);
  for (i = 0; i < kBatch; ++i) {
    for (k = 0; k < 3; ++k) g_surface_queue_d[i][k] = surface[i][k];
  }
}
#endif

int main(void) {
  int orientation = 0;
  ConvertCalibration();
  /* Once after loading: a calibration that fails the check is not used. */
  if (probecal_check_calibration_f(&g_cal_f) != PROBECAL_OK) Halt();
#ifndef FIRMWARE_FLOAT_ONLY
  if (probecal_check_calibration(&PROBECAL_CALIBRATION) != PROBECAL_OK) Halt();
#endif
  for (;;) {
    ServiceFloat(orientation);
#ifndef FIRMWARE_FLOAT_ONLY
    ServiceDouble(orientation);
#endif
    orientation = (orientation + 1) % PROBECAL_CALIBRATION.num_orientations;
  }
}
