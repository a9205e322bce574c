/* Two exported calibrations in one C file, as a controller with two styli
 * holds them: headers of different names (--name STYLUS_A, --name STYLUS_B,
 * the second in float) compile, link and run side by side.
 *
 *   two_styli    exits 0 when each stylus's tip center is its own
 *                calibration's s + A p + o, 1 when not.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "stylus_a.h"
#include "stylus_b.h"

/* s + A p + o in double from the struct's values. Against the C API's
 * double (stylus A): rounding of |s| + |A p| + |o| < 20 mm, below 1e-12 mm.
 * Against its float (stylus B): at most 7 roundings of 2^-24 relative to
 * that sum (check_point.c's bound), below 1e-4 mm for a sum under 120 mm
 * (offset[2] of three_orientations_cal.json is 101 mm off). */
static int Check(const char* name, const double expected[3],
                 const double got[3], double tolerance) {
  int i, ok = 1;
  for (i = 0; i < 3; ++i) {
    if (!(fabs(expected[i] - got[i]) <= tolerance)) ok = 0;
  }
  printf("%s: %.17g %.17g %.17g (expected %.17g %.17g %.17g) %s\n", name,
         got[0], got[1], got[2], expected[0], expected[1], expected[2],
         ok ? "ok" : "DIFFER");
  return ok;
}

int main(void) {
  const double scale[3] = {10.0, -5.0, 2.5};
  const double deflection[3] = {0.25, 0.5, -0.125};
  const float scale_f[3] = {10.0f, -5.0f, 2.5f};
  const float deflection_f[3] = {0.25f, 0.5f, -0.125f};
  double tip_a[3], expected_a[3], tip_b[3], expected_b[3];
  float tip_f[3];
  int i, j, ok = 1;
  if (probecal_tip_center(&STYLUS_A, scale, deflection, 1, tip_a) !=
          PROBECAL_OK ||
      probecal_tip_center_f(&STYLUS_B, scale_f, deflection_f, 2, tip_f) !=
          PROBECAL_OK) {
    printf("a tip center failed\n");
    return 1;
  }
  for (i = 0; i < 3; ++i) {
    expected_a[i] = scale[i] + STYLUS_A.offset_in_machine[1][i];
    expected_b[i] = scale[i] + STYLUS_B.offset_in_machine[2][i];
    for (j = 0; j < 3; ++j) {
      expected_a[i] +=
          STYLUS_A.machine_from_probe[0][3 * i + j] * deflection[j];
      expected_b[i] +=
          (double)STYLUS_B.machine_from_probe[0][3 * i + j] * deflection[j];
    }
    tip_b[i] = tip_f[i];
  }
  ok = Check("STYLUS_A", expected_a, tip_a, 1e-12) && ok;
  ok = Check("STYLUS_B", expected_b, tip_b, 1e-4) && ok;
  if (STYLUS_A_ID == STYLUS_B_ID || STYLUS_A.calibration_id != STYLUS_A_ID ||
      STYLUS_B.calibration_id != STYLUS_B_ID) {
    printf("the ids are not each calibration's own\n");
    ok = 0;
  }
  if (ok) printf("two styli in one translation unit\n");
  return ok ? 0 : 1;
}
