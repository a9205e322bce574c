/* Checks one point of `probecal apply` against the C API and an exported
 * calibration header, as a firmware build would use them (C99, no JSON).
 *
 *   check_point ORIENTATION SX SY SZ PX PY PZ MIN_DEFLECTION X Y Z [QX QY QZ]
 *
 * X Y Z (and QX QY QZ; "none" where apply left them empty) are apply's
 * output for the reading. Prints both results with %.17g and exits 0 when
 * they agree to kToleranceMm, 1 when not, 2 on bad arguments.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "probe_cal.h"

/* Both sides run the same core templates on the same doubles (the header's
 * 17 digits read back exactly); only the compilers' evaluation order may
 * differ. A femtometre is rounding and nothing else. */
static const double kToleranceMm = 1e-12;

static int ParseDouble(const char* text, double* value) {
  char* end = NULL;
  *value = strtod(text, &end);
  return end != text && *end == '\0';
}

static int Compare(const char* what, const double c[3], const double apply[3]) {
  int i, ok = 1, identical = 1;
  for (i = 0; i < 3; ++i) {
    if (!(fabs(c[i] - apply[i]) <= kToleranceMm)) ok = 0;
    if (memcmp(&c[i], &apply[i], sizeof(double)) != 0) identical = 0;
  }
  printf("%s  C API %.17g %.17g %.17g\n", what, c[0], c[1], c[2]);
  printf("%s  apply %.17g %.17g %.17g  (%s)\n", what, apply[0], apply[1],
         apply[2],
         identical ? "bit-identical" : (ok ? "within tolerance" : "DIFFER"));
  return ok;
}

int main(int argc, char** argv) {
  double scale[3], deflection[3], tip_apply[3], surface_apply[3];
  double tip[3], surface[3], min_deflection;
  int orientation, i, status, ok;
  const int with_surface = argc == 15;
  if (argc != 12 && argc != 15) {
    fprintf(stderr, "usage: %s K SX SY SZ PX PY PZ MIN X Y Z [QX QY QZ]\n",
            argv[0]);
    return 2;
  }
  orientation = atoi(argv[1]);
  for (i = 0; i < 3; ++i) {
    if (!ParseDouble(argv[2 + i], &scale[i]) ||
        !ParseDouble(argv[5 + i], &deflection[i]) ||
        !ParseDouble(argv[9 + i], &tip_apply[i])) {
      fprintf(stderr, "check_point: bad number\n");
      return 2;
    }
  }
  if (!ParseDouble(argv[8], &min_deflection)) return 2;

  status = probecal_tip_center(&PROBECAL_CALIBRATION, scale, deflection,
                               orientation, tip);
  if (status != PROBECAL_OK) {
    printf("probecal_tip_center: %s\n", probecal_status_string(status));
    return 1;
  }
  ok = Compare("tip    ", tip, tip_apply);
  if (with_surface) {
    const int apply_has_surface = strcmp(argv[12], "none") != 0;
    for (i = 0; apply_has_surface && i < 3; ++i) {
      if (!ParseDouble(argv[12 + i], &surface_apply[i])) return 2;
    }
    status = probecal_surface_point(&PROBECAL_CALIBRATION, scale, deflection,
                                    orientation, min_deflection, surface, NULL);
    if (status == PROBECAL_UNDEFINED_DIRECTION || !apply_has_surface) {
      printf("surface  C API: %s; apply: %s\n", probecal_status_string(status),
             apply_has_surface ? "a point" : "empty");
      ok = ok && status == PROBECAL_UNDEFINED_DIRECTION && !apply_has_surface;
    } else if (status != PROBECAL_OK) {
      printf("probecal_surface_point: %s\n", probecal_status_string(status));
      ok = 0;
    } else {
      ok = Compare("surface", surface, surface_apply) && ok;
    }
  }
  return ok ? 0 : 1;
}
