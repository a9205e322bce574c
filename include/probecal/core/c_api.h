/* probecal C API: the apply path of the firmware-safe core, for C firmware.
 *
 * Fixed-size structs, an int status (the values of probecal::core::CoreStatus),
 * no allocation. Link probecal::core_c, or compile
 * probecal/core/c_api_impl.h into one C++ translation unit of your own.
 *
 *   tip     = scale + A * deflection + offset[orientation]   (offset[0] = 0)
 *   surface = tip - tip_radius * (A deflection) / |A deflection|
 *
 * A (machine_from_probe) is stored row-major; units are mm.
 */
#ifndef PROBECAL_CORE_C_API_H_
#define PROBECAL_CORE_C_API_H_

#ifdef __cplusplus
extern "C" {
#endif

#define PROBECAL_C_MAX_ORIENTATIONS 16

enum {
  PROBECAL_OK = 0,
  PROBECAL_SINGULAR = 1,
  PROBECAL_NOT_REPRESENTABLE = 2,
  PROBECAL_UNDEFINED_DIRECTION = 3,
  PROBECAL_BAD_ORIENTATION = 4,
  PROBECAL_NON_FINITE = 5,
  PROBECAL_INVALID_ARGUMENT = 6
};

/* A C header: C has typedef, not alias declarations. */
/* NOLINTBEGIN(modernize-use-using) */
typedef struct probecal_calibration {
  double machine_from_probe[9]; /* row-major a11, a12, ..., a33 */
  double tip_radius;
  int num_orientations; /* 1 .. PROBECAL_C_MAX_ORIENTATIONS */
  double offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS][3]; /* [0] unused */
} probecal_calibration;

typedef struct probecal_calibration_f {
  float machine_from_probe[9];
  float tip_radius;
  int num_orientations;
  float offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS][3];
} probecal_calibration_f;
/* NOLINTEND(modernize-use-using) */

/* Tip center in machine coordinates. */
int probecal_tip_center(const probecal_calibration* calibration,
                        const double scale_in_machine[3],
                        const double deflection_in_probe[3], int orientation,
                        double tip_in_machine[3]);
int probecal_tip_center_f(const probecal_calibration_f* calibration,
                          const float scale_in_machine[3],
                          const float deflection_in_probe[3], int orientation,
                          float tip_in_machine[3]);

/* Surface contact point; tip_in_machine may be NULL. Returns
 * PROBECAL_UNDEFINED_DIRECTION when |A deflection| < min_deflection (mm); the
 * tip center is still written then. */
int probecal_surface_point(const probecal_calibration* calibration,
                           const double scale_in_machine[3],
                           const double deflection_in_probe[3], int orientation,
                           double min_deflection, double surface_in_machine[3],
                           double tip_in_machine[3]);
int probecal_surface_point_f(const probecal_calibration_f* calibration,
                             const float scale_in_machine[3],
                             const float deflection_in_probe[3],
                             int orientation, float min_deflection,
                             float surface_in_machine[3],
                             float tip_in_machine[3]);

/* Batched forms for `count` readings of one orientation: arrays of
 * 3 * count values, x, y, z per reading (e.g. double[count][3]); reading i's
 * results go to [3i .. 3i+2] of the outputs. The orientation is checked once
 * and every reading is computed. The status is, by precedence:
 *   PROBECAL_INVALID_ARGUMENT     a null array (count > 0), count < 0, a bad
 *                                 calibration struct: nothing written;
 *   PROBECAL_BAD_ORIENTATION      nothing written;
 *   PROBECAL_NON_FINITE           some result is not finite; *first_invalid
 *                                 is the lowest such index (those readings'
 *                                 outputs are unspecified, the others' valid);
 *   PROBECAL_UNDEFINED_DIRECTION  (surface points) all finite, but some
 *                                 |A deflection| < min_deflection;
 *                                 *first_invalid is the first of them; their
 *                                 surface outputs are NaN and defined[i] = 0;
 *   PROBECAL_OK                   *first_invalid = -1.
 * first_invalid, defined and (surface points) tip_in_machine may be NULL.
 * probecal_tip_centers may write in place (tip_in_machine equal to an input);
 * the surface outputs must not overlap the inputs. Each reading's results
 * are bit for bit those of the per-reading functions above. */
int probecal_tip_centers(const probecal_calibration* calibration,
                         const double* scale_in_machine,
                         const double* deflection_in_probe, int count,
                         int orientation, double* tip_in_machine,
                         int* first_invalid);
int probecal_tip_centers_f(const probecal_calibration_f* calibration,
                           const float* scale_in_machine,
                           const float* deflection_in_probe, int count,
                           int orientation, float* tip_in_machine,
                           int* first_invalid);
int probecal_surface_points(const probecal_calibration* calibration,
                            const double* scale_in_machine,
                            const double* deflection_in_probe, int count,
                            int orientation, double min_deflection,
                            double* surface_in_machine, double* tip_in_machine,
                            unsigned char* defined, int* first_invalid);
int probecal_surface_points_f(const probecal_calibration_f* calibration,
                              const float* scale_in_machine,
                              const float* deflection_in_probe, int count,
                              int orientation, float min_deflection,
                              float* surface_in_machine, float* tip_in_machine,
                              unsigned char* defined, int* first_invalid);

/* A static string describing a status value. */
const char* probecal_status_string(int status);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* PROBECAL_CORE_C_API_H_ */
