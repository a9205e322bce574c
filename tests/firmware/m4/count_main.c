/* CALLS calls of probecal_surface_point_f (or, with COUNT_DOUBLE,
 * probecal_surface_point) on readings at 500-1800 mm, as a Linux EABI program
 * (linux_start.c). m4_image.cmake counts the instructions qemu-arm executes
 * for two values of CALLS: the difference over the calls is the cost of one. */
#include "../harness/harness.h"
#include "probecal/core/c_api.h"

#ifdef COUNT_DOUBLE
typedef double Real; /* NOLINT(modernize-use-using) */
typedef probecal_calibration Calibration; /* NOLINT(modernize-use-using) */
#define SURFACE_POINT probecal_surface_point
#define CALIBRATION_INIT probecal_calibration_init
#else
typedef float Real; /* NOLINT(modernize-use-using) */
typedef probecal_calibration_f Calibration; /* NOLINT(modernize-use-using) */
#define SURFACE_POINT probecal_surface_point_f
#define CALIBRATION_INIT probecal_calibration_init_f
#endif

static const Real kA[9] = {1.000123f, -0.003125f, 0.000731f,
                           0.002917f, 0.999871f,  -0.001234f,
                           -0.000517f, 0.001409f, 1.000207f};
static const Real kOffset[3] = {12.3456f, -0.7654f, -85.4321f};

static const Real kScale[4][3] = {{512.25f, 1033.5f, 1799.75f},
                                  {1200.125f, 640.5f, 980.25f},
                                  {1750.5f, 1500.25f, 720.125f},
                                  {880.75f, 1320.5f, 1640.25f}};
static const Real kProbe[4][3] = {{0.125f, -0.25f, 0.0625f},
                                  {-0.3125f, 0.0625f, 0.125f},
                                  {0.0625f, 0.375f, -0.25f},
                                  {0.25f, 0.125f, 0.3125f}};


/* The calibration is set up in both programs alike: it cancels in the
 * difference. */
int harness_main(void) {
  volatile Real sink;
  Real surface[3];
  Calibration cal;
  int i, status = 0;
  CALIBRATION_INIT(&cal);
  for (i = 0; i < 9; ++i) cal.machine_from_probe[0][i] = kA[i];
  cal.tip_radius[0] = (Real)1.49995f;
  cal.num_orientations = 2;
  for (i = 0; i < 3; ++i) cal.offset_in_machine[1][i] = kOffset[i];
  for (i = 0; i < CALLS; ++i) {
    status |= SURFACE_POINT(&cal, kScale[i & 3], kProbe[i & 3], i & 1,
                            (Real)1e-3, surface, 0);
    sink = surface[0] + surface[1] + surface[2];
  }
  (void)sink;
  return status;
}
