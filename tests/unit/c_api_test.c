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
  memcpy(cal.machine_from_probe[0], a, sizeof a);
  cal.tip_radius[0] = 2.0;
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
  for (int i = 0; i < 9; ++i) calf.machine_from_probe[0][i] = (float)a[i];
  calf.tip_radius[0] = 2.0f;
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
    CHECK(c.machine_from_probe[0][0] == 1 && c.machine_from_probe[0][1] == 0 &&
          c.machine_from_probe[0][4] == 1 && c.machine_from_probe[0][8] == 1);
    CHECK(cf.machine_from_probe[0][8] == 1 && cf.machine_from_probe[0][7] == 0);
    CHECK(c.tip_radius[0] == 0 && cf.tip_radius[0] == 0);
    CHECK(c.offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS - 1][2] == 0 &&
          cf.offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS - 1][2] == 0);
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
    c.tip_radius[0] = 1.0;
    CHECK(probecal_check_calibration(&c) == PROBECAL_OK);
    CHECK(probecal_check_calibration(NULL) == PROBECAL_INVALID_ARGUMENT);
    CHECK(probecal_check_calibration_f(&cf) == PROBECAL_INVALID_CALIBRATION);
    cf.tip_radius[0] = 1.0f;
    CHECK(probecal_check_calibration_f(&cf) == PROBECAL_OK);
  }

  /* A struct this library was not built for: VERSION_MISMATCH from every
   * call, before anything else is looked at. */
  {
    probecal_calibration c = cal;
    double out[3];
    c.struct_size -= 8;
    CHECK(probecal_check_calibration(&c) == PROBECAL_VERSION_MISMATCH);
    CHECK(probecal_tip_center(&c, s, p, 0, out) == PROBECAL_VERSION_MISMATCH);
    c = cal;
    c.api_version = PROBECAL_C_API_VERSION + 1;
    CHECK(probecal_surface_point(&c, s, p, 0, 1e-3, out, NULL) ==
          PROBECAL_VERSION_MISMATCH);
    c = cal;
    c.max_orientations = PROBECAL_C_MAX_ORIENTATIONS - 1;
    CHECK(probecal_tip_centers(&c, s, p, 1, 0, out, NULL) ==
          PROBECAL_VERSION_MISMATCH);
    c = cal;
    c.flags = 1u << 2; /* a feature this library does not know */
    CHECK(probecal_surface_points(&c, s, p, 1, 0, 1e-3, out, NULL, NULL,
                                  NULL) == PROBECAL_VERSION_MISMATCH);
    c.flags = PROBECAL_CALIBRATION_KNOWN_FLAGS | (1u << 31);
    CHECK(probecal_check_calibration(&c) == PROBECAL_VERSION_MISMATCH);
    /* A version 2 struct (one matrix and tip radius) is refused, not
     * misread as the version 3 layout. */
    c = cal;
    c.api_version = 2;
    CHECK(probecal_check_calibration(&c) == PROBECAL_VERSION_MISMATCH);
    CHECK(probecal_tip_center(&c, s, p, 0, out) == PROBECAL_VERSION_MISMATCH);
  }

  /* Version 3: a frame per orientation and second-order terms. Orientation 1
   * with A_1 = 2 I, r_1 = 0.5 and Q_1 with q_00 = 0.5 (the px^2 term) and
   * q_25 = -0.25 (py pz into z): d = A_1 p + Q_1 m(p). */
  {
    probecal_calibration c = cal;
    const double p1[3] = {0.1, 0.2, 0.4};
    double tip[3], surface[3], expected_d[3];
    int i;
    /* Without PER_ORIENTATION_FRAME entries 1.. are not read; without
     * QUADRATIC neither is Q. */
    c.machine_from_probe[1][0] = NAN;
    c.tip_radius[1] = NAN;
    c.quadratic[0][0] = NAN;
    CHECK(probecal_check_calibration(&c) == PROBECAL_OK);
    CHECK(probecal_tip_center(&c, s, p, 1, tip) == PROBECAL_OK);
    c.flags = PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME;
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
    CHECK(probecal_tip_center(&c, s, p, 0, tip) == PROBECAL_OK);
    CHECK(probecal_tip_center(&c, s, p, 1, tip) ==
          PROBECAL_INVALID_CALIBRATION);
    for (i = 0; i < 9; ++i) c.machine_from_probe[1][i] = i % 4 == 0 ? 2.0 : 0.0;
    c.tip_radius[1] = 0.5;
    CHECK(probecal_check_calibration(&c) == PROBECAL_OK);
    c.flags |= PROBECAL_CALIBRATION_QUADRATIC;
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
    c.quadratic[0][0] = 0.0;
    c.quadratic[1][0] = 0.5;
    c.quadratic[1][2 * 6 + 5] = -0.25;
    CHECK(probecal_check_calibration(&c) == PROBECAL_OK);
    expected_d[0] = 2 * 0.1 + 0.5 * 0.1 * 0.1;
    expected_d[1] = 2 * 0.2;
    expected_d[2] = 2 * 0.4 - 0.25 * 0.2 * 0.4;
    CHECK(probecal_surface_point(&c, s, p1, 1, 1e-3, surface, tip) ==
          PROBECAL_OK);
    {
      const double norm = sqrt(expected_d[0] * expected_d[0] +
                               expected_d[1] * expected_d[1] +
                               expected_d[2] * expected_d[2]);
      for (i = 0; i < 3; ++i) {
        const double want = s[i] + expected_d[i] + c.offset_in_machine[1][i];
        /* two ulps of the 300 mm coordinates */
        CHECK(fabs(tip[i] - want) < 1e-13);
        CHECK(fabs(surface[i] - (want - 0.5 * expected_d[i] / norm)) < 1e-13);
      }
    }
    /* Orientation 0 keeps its own frame (and Q_0 = 0). */
    {
      double tip0[3], tip_cal[3];
      CHECK(probecal_tip_center(&c, s, p1, 0, tip0) == PROBECAL_OK);
      CHECK(probecal_tip_center(&cal, s, p1, 0, tip_cal) == PROBECAL_OK);
      CHECK(memcmp(tip0, tip_cal, sizeof tip0) == 0);
    }
    /* A NaN in Q_1 with QUADRATIC: refused for orientation 1 only. */
    c.quadratic[1][7] = NAN;
    CHECK(probecal_surface_point(&c, s, p1, 1, 1e-3, surface, tip) ==
          PROBECAL_INVALID_CALIBRATION);
    CHECK(probecal_surface_point(&c, s, p1, 0, 1e-3, surface, tip) ==
          PROBECAL_OK);
  }

  /* A calibration that cannot be applied: INVALID_CALIBRATION; results that
   * are not finite: NON_FINITE, never OK. */
  {
    probecal_calibration c = cal;
    double out[3], out_tip[3];
    const double huge_s[3] = {1e308, 0, 0};
    CHECK(probecal_check_calibration(&c) == PROBECAL_OK);
    c.tip_radius[0] = NAN;
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
    CHECK(probecal_surface_point(&c, s2, p2, 0, 1e-3, out, NULL) ==
          PROBECAL_INVALID_CALIBRATION);
    CHECK(probecal_tip_center(&c, s2, p2, 0, out) ==
          PROBECAL_INVALID_CALIBRATION);
    c.tip_radius[0] = -2.0;
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
    CHECK(probecal_surface_points(&c, s2, p2, 1, 0, 1e-3, out, NULL, NULL,
                                  NULL) == PROBECAL_INVALID_CALIBRATION);
    /* Huge but finite: the check passes, the surface point overflows. */
    c.tip_radius[0] = DBL_MAX;
    CHECK(probecal_check_calibration(&c) == PROBECAL_OK);
    CHECK(probecal_surface_point(&c, s2, p2, 0, 1e-3, out, out_tip) ==
          PROBECAL_NON_FINITE);
    {
      int first = 99;
      CHECK(probecal_surface_points(&c, s2, p2, 1, 0, 1e-3, out, NULL, NULL,
                                    &first) == PROBECAL_NON_FINITE);
      CHECK(first == 0);
    }
    /* A finite calibration, a finite reading, a tip that overflows. */
    c = cal;
    c.offset_in_machine[1][0] = 1e308;
    CHECK(probecal_tip_center(&c, huge_s, p, 1, out) == PROBECAL_NON_FINITE);
    /* The matrix and the used offset, per call; every offset and the
     * determinant in the full check only. */
    c = cal;
    c.machine_from_probe[0][5] = INFINITY;
    CHECK(probecal_tip_center(&c, s, p, 0, out) ==
          PROBECAL_INVALID_CALIBRATION);
    c = cal;
    c.offset_in_machine[1][2] = NAN;
    CHECK(probecal_tip_center(&c, s, p, 0, out) == PROBECAL_OK);
    CHECK(probecal_tip_center(&c, s, p, 1, out) ==
          PROBECAL_INVALID_CALIBRATION);
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
    c = cal;
    c.machine_from_probe[0][6] = c.machine_from_probe[0][3]; /* row 3 = row 2 */
    c.machine_from_probe[0][7] = c.machine_from_probe[0][4];
    c.machine_from_probe[0][8] = c.machine_from_probe[0][5];
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
    c = cal;
    c.num_orientations = 0;
    CHECK(probecal_check_calibration(&c) == PROBECAL_INVALID_CALIBRATION);
  }

  /* Mixed precision: double scale, float calibration; the results are the
   * scale plus the corrections, statuses as the per-reading calls. */
  {
    probecal_calibration_f c;
    float correction[3], surface_correction[3];
    const float pm[3] = {0.03f, 0.04f, 0.05f};
    const double sm[3] = {1500.0001, -1999.9999, 800.00005};
    double tip_m[3], surface_m[3];
    int i;
    probecal_calibration_init_f(&c);
    for (i = 0; i < 9; ++i) c.machine_from_probe[0][i] = (float)a[i];
    c.tip_radius[0] = 2.0f;
    c.num_orientations = 2;
    c.offset_in_machine[1][0] = 10;
    c.offset_in_machine[1][1] = 20;
    c.offset_in_machine[1][2] = 30;
    CHECK(probecal_check_calibration_f(&c) == PROBECAL_OK);
    CHECK(probecal_tip_correction_f(&c, pm, 1, correction) == PROBECAL_OK);
    CHECK(probecal_surface_correction_f(&c, pm, 1, 1e-3f,
                                        surface_correction) == PROBECAL_OK);
    CHECK(probecal_tip_center_mixed(&c, sm, pm, 1, tip_m) == PROBECAL_OK);
    CHECK(probecal_surface_point_mixed(&c, sm, pm, 1, 1e-3f, surface_m,
                                       NULL) == PROBECAL_OK);
    for (i = 0; i < 3; ++i) {
      CHECK(tip_m[i] == sm[i] + (double)correction[i]);
      CHECK(surface_m[i] == sm[i] + (double)surface_correction[i]);
    }
    /* A p = (-0.04, 0.03, 0.10) + offset (10, 20, 30), in float. */
    CHECK(fabs(tip_m[0] - (1500.0001 + 9.96)) <= 64 * FLT_EPSILON * 30);
    CHECK(fabs(tip_m[2] - (800.00005 + 30.10)) <= 64 * FLT_EPSILON * 30);
    {
      const double nan_sm[3] = {0, NAN, 0};
      const float tiny_p[3] = {1e-5f, 0, 0};
      CHECK(probecal_tip_center_mixed(&c, nan_sm, pm, 0, tip_m) ==
            PROBECAL_NON_FINITE);
      CHECK(probecal_surface_point_mixed(&c, sm, tiny_p, 0, 1e-3f, surface_m,
                                         tip_m) ==
            PROBECAL_UNDEFINED_DIRECTION);
      CHECK(tip_m[0] == sm[0] && tip_m[1] == sm[1] + 1e-5f); /* A p */
      CHECK(probecal_surface_correction_f(&c, tiny_p, 0, 1e-3f,
                                          surface_correction) ==
            PROBECAL_UNDEFINED_DIRECTION);
    }
    CHECK(probecal_tip_center_mixed(&c, sm, pm, 2, tip_m) ==
          PROBECAL_BAD_ORIENTATION);
    CHECK(probecal_tip_correction_f(&c, pm, 0, NULL) ==
          PROBECAL_INVALID_ARGUMENT);
    c.tip_radius[0] = -1.0f;
    CHECK(probecal_surface_point_mixed(&c, sm, pm, 0, 1e-3f, surface_m,
                                       NULL) == PROBECAL_INVALID_CALIBRATION);
    c.tip_radius[0] = 2.0f;
    c.struct_size = (uint32_t)sizeof(probecal_calibration);
    CHECK(probecal_tip_correction_f(&c, pm, 0, correction) ==
          PROBECAL_VERSION_MISMATCH);
  }

  CHECK(strcmp(probecal_status_string(PROBECAL_OK), "ok") == 0);
  CHECK(strcmp(probecal_status_string(PROBECAL_VERSION_MISMATCH),
               "calibration struct of another size, version or capacity") ==
        0);
  CHECK(strcmp(probecal_status_string(99), "unknown status") == 0);

  if (failures == 0) printf("c_api_test: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
