/* The C API from C (compiled as C11): tip center and surface point against
 * hand-computed values, statuses for bad calls. A plain program: exit 0 on
 * success. Tolerance: rounding of O(300 mm) coordinates, 64 ulps. */
#include "probecal/core/c_api.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond)                                                            \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                              \
    }                                                                          \
  } while (0)

static int near(double a, double b, double tol) { return fabs(a - b) <= tol; }

int main(void) {
  probecal_calibration cal;
  probecal_calibration_init(&cal);
  /* A = [[0,-1,0],[1,0,0],[0,0,2]] row-major; r = 2; offset[1] = (10,20,30). */
  const double a[9] = {0, -1, 0, 1, 0, 0, 0, 0, 2};
  memcpy(cal.machine_from_probe, a, sizeof a);
  cal.tip_radius = 2.0;
  cal.num_orientations = 2;
  cal.offset_in_machine[1][0] = 10;
  cal.offset_in_machine[1][1] = 20;
  cal.offset_in_machine[1][2] = 30;

  const double tol = 64 * DBL_EPSILON * 300;
  const double s[3] = {100, 200, 300};
  const double p[3] = {0.03, 0.04, 0.05};
  double tip[3];
  CHECK(probecal_tip_center(&cal, s, p, 1, tip) == PROBECAL_OK);
  CHECK(near(tip[0], 109.96, tol));
  CHECK(near(tip[1], 220.03, tol));
  CHECK(near(tip[2], 330.10, tol));

  const double s2[3] = {0, 0, 25};
  const double p2[3] = {0.05, 0, 0};
  double surface[3];
  CHECK(probecal_surface_point(&cal, s2, p2, 0, 1e-3, surface, tip) ==
        PROBECAL_OK);
  CHECK(near(surface[1], 0.05 - 2.0, tol));
  CHECK(near(surface[2], 25.0, tol));
  CHECK(near(tip[1], 0.05, tol));

  const double tiny[3] = {1e-5, 0, 0};
  CHECK(probecal_surface_point(&cal, s2, tiny, 0, 1e-3, surface, NULL) ==
        PROBECAL_UNDEFINED_DIRECTION);
  CHECK(probecal_tip_center(&cal, s, p, 2, tip) == PROBECAL_BAD_ORIENTATION);
  CHECK(probecal_tip_center(NULL, s, p, 0, tip) == PROBECAL_INVALID_ARGUMENT);
  CHECK(probecal_tip_center(&cal, s, p, 0, NULL) == PROBECAL_INVALID_ARGUMENT);
  cal.num_orientations = PROBECAL_C_MAX_ORIENTATIONS + 1;
  CHECK(probecal_tip_center(&cal, s, p, 0, tip) ==
        PROBECAL_INVALID_CALIBRATION);
  cal.num_orientations = 2;
  const double nan_s[3] = {NAN, 0, 0};
  CHECK(probecal_tip_center(&cal, nan_s, p, 0, tip) == PROBECAL_NON_FINITE);

  /* Batched: bit for bit the per-reading results; statuses once. */
  {
    const double bs[4][3] = {{100, 200, 300}, {0, 0, 25}, {1, 2, 3}, {4, 5, 6}};
    const double bp[4][3] = {
        {0.03, 0.04, 0.05}, {0.05, 0, 0}, {1e-5, 0, 0}, {0, 0.2, 0.1}};
    double btip[4][3], bsurf[4][3], one[3], one_tip[3];
    unsigned char defined[4];
    int first = 99, i;
    CHECK(probecal_tip_centers(&cal, bs[0], bp[0], 4, 1, btip[0], &first) ==
          PROBECAL_OK);
    CHECK(first == -1);
    for (i = 0; i < 4; ++i) {
      CHECK(probecal_tip_center(&cal, bs[i], bp[i], 1, one) == PROBECAL_OK);
      CHECK(memcmp(one, btip[i], sizeof one) == 0);
    }
    CHECK(probecal_surface_points(&cal, bs[0], bp[0], 4, 0, 1e-3, bsurf[0],
                                  btip[0], defined,
                                  &first) == PROBECAL_UNDEFINED_DIRECTION);
    CHECK(first == 2);
    for (i = 0; i < 4; ++i) {
      const int status =
          probecal_surface_point(&cal, bs[i], bp[i], 0, 1e-3, one, one_tip);
      CHECK(memcmp(one_tip, btip[i], sizeof one_tip) == 0);
      if (i == 2) {
        CHECK(status == PROBECAL_UNDEFINED_DIRECTION && defined[i] == 0);
        CHECK(isnan(bsurf[i][0]));
      } else {
        CHECK(status == PROBECAL_OK && defined[i] == 1);
        CHECK(memcmp(one, bsurf[i], sizeof one) == 0);
      }
    }
    {
      double bad[4][3];
      memcpy(bad, bs, sizeof bad);
      bad[3][1] = INFINITY;
      CHECK(probecal_surface_points(&cal, bad[0], bp[0], 4, 0, 1e-3, bsurf[0],
                                    NULL, NULL, &first) == PROBECAL_NON_FINITE);
      CHECK(first == 3);
      CHECK(probecal_tip_centers(&cal, bad[0], bp[0], 4, 0, btip[0], &first) ==
            PROBECAL_NON_FINITE);
      CHECK(first == 3);
    }
    CHECK(probecal_tip_centers(&cal, bs[0], bp[0], 4, 2, btip[0], &first) ==
          PROBECAL_BAD_ORIENTATION);
    CHECK(probecal_tip_centers(&cal, NULL, bp[0], 4, 0, btip[0], NULL) ==
          PROBECAL_INVALID_ARGUMENT);
    CHECK(probecal_tip_centers(&cal, bs[0], bp[0], -1, 0, btip[0], NULL) ==
          PROBECAL_INVALID_ARGUMENT);
    CHECK(probecal_surface_points(NULL, bs[0], bp[0], 4, 0, 1e-3, bsurf[0],
                                  NULL, NULL,
                                  NULL) == PROBECAL_INVALID_ARGUMENT);
  }

  /* float flavour. */
  probecal_calibration_f calf;
  probecal_calibration_init_f(&calf);
  for (int i = 0; i < 9; ++i) calf.machine_from_probe[i] = (float)a[i];
  calf.tip_radius = 2.0f;
  calf.num_orientations = 1;
  const float sf[3] = {0, 0, 25};
  const float pf[3] = {0.05f, 0, 0};
  float surf_f[3], tip_f[3];
  CHECK(probecal_surface_point_f(&calf, sf, pf, 0, 1e-3f, surf_f, tip_f) ==
        PROBECAL_OK);
  CHECK(fabsf(surf_f[1] - (0.05f - 2.0f)) <= 64 * FLT_EPSILON * 25);
  CHECK(probecal_tip_center_f(&calf, sf, pf, 0, tip_f) == PROBECAL_OK);
  {
    float batch_surf[3], batch_tip[3];
    int first = 99;
    CHECK(probecal_surface_points_f(&calf, sf, pf, 1, 0, 1e-3f, batch_surf,
                                    batch_tip, NULL, &first) == PROBECAL_OK);
    CHECK(first == -1 && memcmp(batch_surf, surf_f, sizeof surf_f) == 0);
    CHECK(probecal_tip_centers_f(&calf, sf, pf, 1, 0, batch_tip, NULL) ==
          PROBECAL_OK);
    CHECK(memcmp(batch_tip, tip_f, sizeof tip_f) == 0);
  }

  /* probecal_calibration_init: this build's header, identity, radius 0
   * (invalid until set), one orientation, id 0. */
  {
    probecal_calibration c;
    probecal_calibration_f cf;
    memset(&c, 0xff, sizeof c);
    memset(&cf, 0xff, sizeof cf);
    probecal_calibration_init(&c);
    probecal_calibration_init_f(&cf);
    CHECK(c.struct_size == sizeof c && cf.struct_size == sizeof cf);
    CHECK(c.api_version == PROBECAL_C_API_VERSION &&
          cf.api_version == PROBECAL_C_API_VERSION);
    CHECK(c.max_orientations == PROBECAL_C_MAX_ORIENTATIONS &&
          cf.max_orientations == PROBECAL_C_MAX_ORIENTATIONS);
    CHECK(c.flags == 0 && cf.flags == 0 && c.calibration_id == 0 &&
          cf.calibration_id == 0);
    CHECK(c.num_orientations == 1 && cf.num_orientations == 1);
    CHECK(c.machine_from_probe[0] == 1 && c.machine_from_probe[1] == 0 &&
          c.machine_from_probe[4] == 1 && c.machine_from_probe[8] == 1);
    CHECK(cf.machine_from_probe[8] == 1 && cf.machine_from_probe[7] == 0);
    CHECK(c.tip_radius == 0 && cf.tip_radius == 0);
    CHECK(c.offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS - 1][2] == 0 &&
          cf.offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS - 1][2] == 0);
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
    c.tip_radius = 1.0;
    CHECK(probecal_check_calibration(&c) == PROBECAL_OK);
    CHECK(probecal_check_calibration(NULL) == PROBECAL_INVALID_ARGUMENT);
    CHECK(probecal_check_calibration_f(&cf) == PROBECAL_INVALID_CALIBRATION);
    cf.tip_radius = 1.0f;
    CHECK(probecal_check_calibration_f(&cf) == PROBECAL_OK);
  }

  CHECK(strcmp(probecal_status_string(PROBECAL_OK), "ok") == 0);
  CHECK(strcmp(probecal_status_string(PROBECAL_VERSION_MISMATCH),
               "calibration struct of another size, version or capacity") ==
        0);
  CHECK(strcmp(probecal_status_string(99), "unknown status") == 0);

  if (failures == 0) printf("c_api_test: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
