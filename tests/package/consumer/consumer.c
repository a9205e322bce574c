/* Uses the installed C API, as C firmware would. */
#include <stdio.h>

#include "probecal/core/c_api.h"

int main(void) {
  probecal_calibration cal;
  probecal_calibration_init(&cal); /* header, identity, one orientation */
  cal.tip_radius[0] = 2.0;
  const double s[3] = {0, 0, 25}, p[3] = {0, 0, 0.05};
  double tip[3];
  const int status = probecal_tip_center(&cal, s, p, 0, tip);
  printf("consumer_c: %s, z = %.17g\n", probecal_status_string(status), tip[2]);
  return status == PROBECAL_OK && tip[2] > 25.05 - 1e-12 &&
                 tip[2] < 25.05 + 1e-12
             ? 0
             : 1;
}
