/* Checks one point of `probecal apply` against the C API and an exported
 * calibration header, as a firmware build would use them (C99, no JSON).
 *
 *   check_point ORIENTATION SX SY SZ PX PY PZ MIN_DEFLECTION X Y Z [QX QY QZ]
 *
 * X Y Z (and QX QY QZ; "none" where apply left them empty) are apply's
 * output for the reading. Prints both results with %.17g and exits 0 when
 * they agree to the tolerance below, 1 when not, 2 on bad arguments.
 * Built with -DCHECK_FLOAT, it takes a header exported with --precision
 * float and the C API's float functions.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "probe_cal.h"

#ifdef CHECK_FLOAT
typedef float real;
#define TIP_CENTER probecal_tip_center_f
#define SURFACE_POINT probecal_surface_point_f
/* Unit roundoff of float. */
#define ROUNDOFF (FLT_EPSILON / 2)
#else
typedef double real;
#define TIP_CENTER probecal_tip_center
#define SURFACE_POINT probecal_surface_point
#endif

#ifndef CHECK_FLOAT
/* Both sides run the same core templates on the same doubles (the header's
 * 17 digits read back exactly); only the compilers' evaluation order may
 * differ. A femtometre is rounding and nothing else. */
static const double kToleranceMm = 1e-12;
#endif

/* With the float header each input is rounded to float (u = 2^-24
 * relative) and the float evaluation rounds again. Component i of the tip,
 * s_i + sum_j A_ij p_j + o_i, is a sum of 5 terms whose inputs carry up to
 * 3 roundings (A, p, their product) and which 4 additions round: |error| <=
 * 7 u sum|terms| to first order. The surface point q = tip - r A p / |A p|
 * adds r times the direction's error (at most 5 u sum|A||p| / |A p| from
 * A p, 4 u from the norm, square root and division) and the subtraction's
 * u |q|. The tolerance is twice that bound, for the second-order terms and
 * the double reference's own rounding. */
static double TipTolerance(int i, const double scale[3],
                           const double deflection[3], int orientation) {
#ifdef CHECK_FLOAT
  double sum = fabs(scale[i]);
  int j;
  for (j = 0; j < 3; ++j) {
    sum += fabs((double)PROBECAL_CALIBRATION.machine_from_probe[0][3 * i + j] *
                deflection[j]);
  }
  sum += fabs((double)PROBECAL_CALIBRATION.offset_in_machine[orientation][i]);
  return 2 * 7 * ROUNDOFF * sum;
#else
  (void)i, (void)scale, (void)deflection, (void)orientation;
  return kToleranceMm;
#endif
}

static double SurfaceTolerance(int i, const double scale[3],
                               const double deflection[3], int orientation,
                               const double surface[3]) {
#ifdef CHECK_FLOAT
  double v[3], abs_sum[3], norm = 0, abs_norm = 0;
  int row, j;
  for (row = 0; row < 3; ++row) {
    v[row] = abs_sum[row] = 0;
    for (j = 0; j < 3; ++j) {
      const double a = PROBECAL_CALIBRATION.machine_from_probe[0][3 * row + j];
      v[row] += a * deflection[j];
      abs_sum[row] += fabs(a * deflection[j]);
    }
    norm += v[row] * v[row];
    abs_norm += abs_sum[row] * abs_sum[row];
  }
  return TipTolerance(i, scale, deflection, orientation) +
         2 * ROUNDOFF *
             (PROBECAL_CALIBRATION.tip_radius[0] *
                  (5 * sqrt(abs_norm / norm) + 4) +
              fabs(surface[i]));
#else
  (void)i, (void)scale, (void)deflection, (void)orientation, (void)surface;
  return kToleranceMm;
#endif
}

static int ParseDouble(const char* text, double* value) {
  char* end = NULL;
  *value = strtod(text, &end);
  return end != text && *end == '\0';
}

static int Compare(const char* what, const real c[3], const double apply[3],
                   const double tolerance[3]) {
  int i, ok = 1, identical = 1;
  for (i = 0; i < 3; ++i) {
    if (!(fabs(c[i] - apply[i]) <= tolerance[i])) ok = 0;
    if ((double)c[i] != apply[i]) identical = 0; /* -0 and 0 alike */
  }
  printf("%s  C API %.17g %.17g %.17g\n", what, c[0], c[1], c[2]);
  printf("%s  apply %.17g %.17g %.17g  (%s, tolerance %.3g %.3g %.3g)\n",
         what, apply[0], apply[1], apply[2],
         identical ? "identical" : (ok ? "within tolerance" : "DIFFER"),
         tolerance[0], tolerance[1], tolerance[2]);
  return ok;
}

int main(int argc, char** argv) {
  double scale[3], deflection[3], tip_apply[3], surface_apply[3];
  double tolerance[3], min_deflection;
  real scale_r[3], deflection_r[3], tip[3], surface[3];
  int orientation, i, status, ok;
  const int with_surface = argc == 15;
  if (argc != 12 && argc != 15) {
    fprintf(stderr, "usage: %s K SX SY SZ PX PY PZ MIN X Y Z [QX QY QZ]\n",
            argv[0]);
    return 2;
  }
  orientation = atoi(argv[1]);
  if (orientation < 0 || orientation >= PROBECAL_CALIBRATION.num_orientations) {
    fprintf(stderr, "check_point: orientation %d not in the header\n",
            orientation);
    return 2;
  }
  for (i = 0; i < 3; ++i) {
    if (!ParseDouble(argv[2 + i], &scale[i]) ||
        !ParseDouble(argv[5 + i], &deflection[i]) ||
        !ParseDouble(argv[9 + i], &tip_apply[i])) {
      fprintf(stderr, "check_point: bad number\n");
      return 2;
    }
    scale_r[i] = (real)scale[i];
    deflection_r[i] = (real)deflection[i];
  }
  if (!ParseDouble(argv[8], &min_deflection)) return 2;

  status = TIP_CENTER(&PROBECAL_CALIBRATION, scale_r, deflection_r,
                      orientation, tip);
  if (status != PROBECAL_OK) {
    printf("tip center: %s\n", probecal_status_string(status));
    return 1;
  }
  for (i = 0; i < 3; ++i) {
    tolerance[i] = TipTolerance(i, scale, deflection, orientation);
  }
  ok = Compare("tip    ", tip, tip_apply, tolerance);
  if (with_surface) {
    const int apply_has_surface = strcmp(argv[12], "none") != 0;
    for (i = 0; apply_has_surface && i < 3; ++i) {
      if (!ParseDouble(argv[12 + i], &surface_apply[i])) return 2;
    }
    status = SURFACE_POINT(&PROBECAL_CALIBRATION, scale_r, deflection_r,
                           orientation, (real)min_deflection, surface, NULL);
    if (status == PROBECAL_UNDEFINED_DIRECTION || !apply_has_surface) {
      printf("surface  C API: %s; apply: %s\n", probecal_status_string(status),
             apply_has_surface ? "a point" : "empty");
      ok = ok && status == PROBECAL_UNDEFINED_DIRECTION && !apply_has_surface;
    } else if (status != PROBECAL_OK) {
      printf("surface point: %s\n", probecal_status_string(status));
      ok = 0;
    } else {
      for (i = 0; i < 3; ++i) {
        tolerance[i] = SurfaceTolerance(i, scale, deflection, orientation,
                                        surface_apply);
      }
      ok = Compare("surface", surface, surface_apply, tolerance) && ok;
    }
  }
  return ok ? 0 : 1;
}
