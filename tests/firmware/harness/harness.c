/* Computes a fixed set of tip centers and surface points with the C API, in
 * double and float, per reading and batched, for scale readings at 0-2000 mm
 * in three orientations, with one shared frame and (lines prefixed "own_")
 * with a frame and second-order terms per orientation, and the statuses of
 * bad calls; prints each value as
 * its sign and magnitude bit pattern in hex (compare_targets.cmake reads
 * them). The readings are made with integer arithmetic and correctly rounded
 * conversions only, so every target starts from the same bits. */
#include <stdint.h>
#include <string.h>

#include "harness.h"
#include "probecal/core/c_api.h"

enum { kReadings = 60, kOrientations = 3 };

static void Print(const char* text) { harness_write(text, (int)strlen(text)); }

/* Printed before every result line's name: "" or "own_". */
static const char* g_prefix = "";

static void PrintHex(uint64_t value, int digits) {
  char text[17];
  int i;
  for (i = digits - 1; i >= 0; --i) {
    text[i] = "0123456789abcdef"[value & 15u];
    value >>= 4;
  }
  harness_write(text, digits);
}

static void PrintInt(int value) {
  char text[12];
  int n = 0;
  unsigned magnitude = value < 0 ? 0u - (unsigned)value : (unsigned)value;
  do {
    text[11 - n++] = (char)('0' + magnitude % 10u);
    magnitude /= 10u;
  } while (magnitude != 0u);
  if (value < 0) text[11 - n++] = '-';
  harness_write(text + 12 - n, n);
}

static void PrintDouble(double value) {
  uint64_t bits;
  memcpy(&bits, &value, sizeof bits);
  Print(bits >> 63 ? " -" : " +");
  PrintHex(bits & ~(UINT64_C(1) << 63), 16);
}

static void PrintFloat(float value) {
  uint32_t bits;
  memcpy(&bits, &value, sizeof bits);
  Print(bits >> 31 ? " -" : " +");
  PrintHex(bits & ~(UINT32_C(1) << 31), 8);
}

/* "<name> <index> <status>" and the values of one result. */
static void Line(const char* name, int index, int status, const double* d,
                 const float* f) {
  int i;
  Print(g_prefix);
  Print(name);
  Print(" ");
  PrintInt(index);
  Print(" ");
  PrintInt(status);
  for (i = 0; i < 3; ++i) {
    if (d != NULL) PrintDouble(d[i]);
    if (f != NULL) PrintFloat(f[i]);
  }
  Print("\n");
}

/* "<name> <orientation> <status> <first_invalid>" of a batched call. */
static void BatchLine(const char* name, int orientation, int status,
                      int first_invalid) {
  Print(g_prefix);
  Print(name);
  Print(" ");
  PrintInt(orientation);
  Print(" ");
  PrintInt(status);
  Print(" ");
  PrintInt(first_invalid);
  Print("\n");
}

/* A deterministic sequence (a 32-bit LCG). */
static uint32_t g_state = 12345u;
static int32_t Next(int32_t modulus) {
  g_state = g_state * 1664525u + 1013904223u;
  return (int32_t)((g_state >> 8) % (uint32_t)modulus);
}

/* The shared-frame calibration, the one with a frame and Q per orientation,
 * and the one in use. */
static probecal_calibration g_shared, g_own;
static probecal_calibration_f g_shared_f, g_own_f;
static probecal_calibration g_cal;
static probecal_calibration_f g_cal_f;
static double g_scale[kReadings][3], g_deflection[kReadings][3];
static float g_scale_f[kReadings][3], g_deflection_f[kReadings][3];

static void MakeInputs(void) {
  /* A near-identity matrix with cross terms, a 1.5 mm tip, two offsets. */
  static const double kA[9] = {1.000123, -0.003125, 0.000731,  0.002917, 0.999871,
                               -0.001234, -0.000517, 0.001409, 1.000207};
  static const double kOffsets[kOrientations][3] = {
      {0, 0, 0}, {12.3456, -0.7654, -85.4321}, {-40.1234, 3.2109, -120.5}};
  int i, k;
  probecal_calibration_init(&g_cal);
  probecal_calibration_init_f(&g_cal_f);
  for (i = 0; i < 9; ++i) {
    g_cal.machine_from_probe[0][i] = kA[i];
    g_cal_f.machine_from_probe[0][i] = (float)kA[i];
  }
  g_cal.tip_radius[0] = 1.49995;
  g_cal_f.tip_radius[0] = (float)g_cal.tip_radius[0];
  g_cal.num_orientations = g_cal_f.num_orientations = kOrientations;
  for (k = 0; k < kOrientations; ++k) {
    for (i = 0; i < 3; ++i) {
      g_cal.offset_in_machine[k][i] = kOffsets[k][i];
      g_cal_f.offset_in_machine[k][i] = (float)kOffsets[k][i];
    }
  }
  g_shared = g_cal;
  g_shared_f = g_cal_f;
  /* Per orientation k: the rows of A permuted k times (a head turned 90
   * degrees about a diagonal), a radius of 1.5 + k/4 mm and Q entries of up
   * to 0.02 / mm (8 um at 0.5 mm; dyadic, so float holds them exactly). */
  g_own = g_cal;
  g_own_f = g_cal_f;
  g_own.flags = g_own_f.flags = PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME |
                                PROBECAL_CALIBRATION_QUADRATIC;
  for (k = 0; k < kOrientations; ++k) {
    for (i = 0; i < 9; ++i) {
      const int row = (i / 3 + k) % 3;
      g_own.machine_from_probe[k][i] = kA[3 * row + i % 3];
      g_own_f.machine_from_probe[k][i] = (float)kA[3 * row + i % 3];
    }
    g_own.tip_radius[k] = 1.5 + 0.25 * k;
    g_own_f.tip_radius[k] = (float)g_own.tip_radius[k];
    for (i = 0; i < 18; ++i) {
      g_own.quadratic[k][i] = (double)((i * 7 + k * 5) % 11 - 5) / 256.0;
      g_own_f.quadratic[k][i] = (float)g_own.quadratic[k][i];
    }
  }
  /* Scale readings on a micrometre grid over 0-2000 mm (the first at 0),
   * deflections of up to 0.5 mm per axis on a 0.1 um grid. */
  for (i = 0; i < kReadings; ++i) {
    for (k = 0; k < 3; ++k) {
      g_scale[i][k] = i == 0 ? 0.0 : (double)Next(2000000001) * 1e-6;
      g_deflection[i][k] = (double)(Next(10001) - 5000) * 1e-4;
      g_scale_f[i][k] = (float)g_scale[i][k];
      g_deflection_f[i][k] = (float)g_deflection[i][k];
    }
  }
}

static void PerReading(int orientation) {
  int i;
  for (i = 0; i < kReadings; ++i) {
    double tip[3], surface[3];
    float tip_f[3], surface_f[3];
    int status = probecal_tip_center(&g_cal, g_scale[i], g_deflection[i],
                                     orientation, tip);
    Line("tip", orientation * kReadings + i, status, tip, NULL);
    status = probecal_surface_point(&g_cal, g_scale[i], g_deflection[i],
                                    orientation, 1e-3, surface, NULL);
    Line("surface", orientation * kReadings + i, status, surface, NULL);
    status = probecal_tip_center_f(&g_cal_f, g_scale_f[i], g_deflection_f[i],
                                   orientation, tip_f);
    Line("tip_f", orientation * kReadings + i, status, NULL, tip_f);
    status = probecal_surface_point_f(&g_cal_f, g_scale_f[i],
                                      g_deflection_f[i], orientation, 1e-3f,
                                      surface_f, NULL);
    Line("surface_f", orientation * kReadings + i, status, NULL, surface_f);
    /* The float corrections of the precise (mixed) path: what it adds, in
     * double, to the scale reading. */
    status = probecal_tip_correction_f(&g_cal_f, g_deflection_f[i],
                                       orientation, tip_f);
    Line("tip_correction_f", orientation * kReadings + i, status, NULL, tip_f);
    status = probecal_surface_correction_f(&g_cal_f, g_deflection_f[i],
                                           orientation, 1e-3f, surface_f);
    Line("surface_correction_f", orientation * kReadings + i, status, NULL,
         surface_f);
  }
}

/* The batched forms: their status and first invalid index, and whether
 * every reading's bits equal the per-reading function's (1) or not (0), in
 * double and float. Returns whether both do (c_api.h promises it). */
static int Batched(int orientation) {
  static double tips[kReadings][3], surfaces[kReadings][3];
  static float tips_f[kReadings][3], surfaces_f[kReadings][3];
  int i, first, status, same_d = 1, same_f = 1;
  status = probecal_tip_centers(&g_cal, &g_scale[0][0], &g_deflection[0][0],
                                kReadings, orientation, &tips[0][0], &first);
  BatchLine("tip_centers", orientation, status, first);
  status = probecal_surface_points(&g_cal, &g_scale[0][0],
                                   &g_deflection[0][0], kReadings, orientation,
                                   1e-3, &surfaces[0][0], NULL, NULL, &first);
  BatchLine("surface_points", orientation, status, first);
  status = probecal_tip_centers_f(&g_cal_f, &g_scale_f[0][0],
                                  &g_deflection_f[0][0], kReadings, orientation,
                                  &tips_f[0][0], &first);
  BatchLine("tip_centers_f", orientation, status, first);
  status = probecal_surface_points_f(
      &g_cal_f, &g_scale_f[0][0], &g_deflection_f[0][0], kReadings,
      orientation, 1e-3f, &surfaces_f[0][0], NULL, NULL, &first);
  BatchLine("surface_points_f", orientation, status, first);
  for (i = 0; i < kReadings; ++i) {
    double tip[3], surface[3];
    float tip_f[3], surface_f[3];
    probecal_tip_center(&g_cal, g_scale[i], g_deflection[i], orientation, tip);
    probecal_surface_point(&g_cal, g_scale[i], g_deflection[i], orientation,
                           1e-3, surface, NULL);
    probecal_tip_center_f(&g_cal_f, g_scale_f[i], g_deflection_f[i],
                          orientation, tip_f);
    probecal_surface_point_f(&g_cal_f, g_scale_f[i], g_deflection_f[i],
                             orientation, 1e-3f, surface_f, NULL);
    same_d = same_d && memcmp(tip, tips[i], sizeof tip) == 0 &&
             memcmp(surface, surfaces[i], sizeof surface) == 0;
    same_f = same_f && memcmp(tip_f, tips_f[i], sizeof tip_f) == 0 &&
             memcmp(surface_f, surfaces_f[i], sizeof surface_f) == 0;
  }
  BatchLine("batch_equals_per_reading", orientation, same_d, same_f);
  return same_d && same_f;
}

/* Bad calls: their statuses. */
static void BadCalls(void) {
  const double zero = 0.0;
  const double nan = zero / zero, inf = 1.0 / zero;
  double s[3], p[3], out[3], tiny[3] = {1e-5, 0, 0};
  float s_f[3], p_f[3], out_f[3];
  probecal_calibration bad = g_cal;
  int first = 0, status;
  memcpy(s, g_scale[1], sizeof s);
  memcpy(p, g_deflection[1], sizeof p);
  memcpy(s_f, g_scale_f[1], sizeof s_f);
  memcpy(p_f, g_deflection_f[1], sizeof p_f);

  Line("bad_null_calibration", 0, probecal_tip_center(NULL, s, p, 0, out),
       NULL, NULL);
  Line("bad_null_output", 0, probecal_tip_center(&g_cal, s, p, 0, NULL), NULL,
       NULL);
  Line("bad_orientation", -1, probecal_tip_center(&g_cal, s, p, -1, out), NULL,
       NULL);
  Line("bad_orientation", kOrientations,
       probecal_surface_point_f(&g_cal_f, s_f, p_f, kOrientations, 1e-3f, out_f,
                                NULL),
       NULL, NULL);
  Line("check_calibration", 0, probecal_check_calibration(&g_cal), NULL, NULL);
  Line("check_calibration_f", 0, probecal_check_calibration_f(&g_cal_f), NULL,
       NULL);
  bad.tip_radius[0] = nan;
  Line("nan_tip_radius", 0,
       probecal_surface_point(&bad, s, p, 0, 1e-3, out, NULL), NULL, NULL);
  bad.tip_radius[0] = -1.5;
  Line("negative_tip_radius", 0, probecal_check_calibration(&bad), NULL, NULL);
  bad.tip_radius[0] = 1e308;
  Line("huge_tip_radius", 0,
       probecal_surface_point(&bad, s, p, 0, 1e-3, out, NULL), NULL, NULL);
  bad = g_cal;
  bad.machine_from_probe[0][4] = inf;
  Line("inf_matrix", 0, probecal_tip_center(&bad, s, p, 0, out), NULL, NULL);
  bad = g_cal;
  bad.struct_size -= 8;
  Line("bad_struct_size", 0, probecal_tip_center(&bad, s, p, 0, out), NULL,
       NULL);
  bad = g_cal;
  bad.num_orientations = 0;
  Line("bad_num_orientations", 0, probecal_tip_center(&bad, s, p, 0, out),
       NULL, NULL);
  bad.num_orientations = PROBECAL_C_MAX_ORIENTATIONS + 1;
  Line("bad_num_orientations", bad.num_orientations,
       probecal_tip_center(&bad, s, p, 0, out), NULL, NULL);
  Line("undefined_direction", 0,
       probecal_surface_point(&g_cal, s, tiny, 0, 1e-3, out, NULL), NULL,
       NULL);
  s[1] = nan;
  Line("nan_scale", 0, probecal_tip_center(&g_cal, s, p, 0, out), NULL, NULL);
  Line("nan_scale_surface", 0,
       probecal_surface_point(&g_cal, s, p, 0, 1e-3, out, NULL), NULL, NULL);
  s[1] = g_scale[1][1];
  p[2] = inf;
  Line("inf_deflection", 0, probecal_tip_center(&g_cal, s, p, 0, out), NULL,
       NULL);
  p_f[0] = (float)nan;
  Line("nan_deflection_f", 0,
       probecal_surface_point_f(&g_cal_f, s_f, p_f, 0, 1e-3f, out_f, NULL),
       NULL, NULL);
  status = probecal_tip_centers(&g_cal, s, p, -1, 0, out, &first);
  BatchLine("batch_negative_count", 0, status, first);
  /* A non-finite result in the middle of a batch: its index. */
  {
    static double tips[kReadings][3];
    g_scale[7][0] = inf;
    status = probecal_tip_centers(&g_cal, &g_scale[0][0], &g_deflection[0][0],
                                  kReadings, 0, &tips[0][0], &first);
    BatchLine("batch_non_finite", 0, status, first);
    g_scale[7][0] = g_scale[8][0];
  }
}

/* The version 3 fields' refusals: an orientation's own NaN matrix or Q,
 * refused for it alone, and a version 2 struct. */
static void BadOwnFrames(void) {
  const double zero = 0.0;
  const double nan = zero / zero;
  double out[3];
  probecal_calibration bad = g_own;
  bad.quadratic[2][4] = nan;
  Line("nan_quadratic", 2, probecal_tip_center(&bad, g_scale[1],
                                               g_deflection[1], 2, out),
       NULL, NULL);
  Line("nan_quadratic_other_orientation", 1,
       probecal_tip_center(&bad, g_scale[1], g_deflection[1], 1, out), NULL,
       NULL);
  Line("nan_quadratic_check", 0, probecal_check_calibration(&bad), NULL, NULL);
  bad = g_own;
  bad.machine_from_probe[1][0] = nan;
  Line("nan_own_matrix", 1,
       probecal_surface_point(&bad, g_scale[1], g_deflection[1], 1, 1e-3, out,
                              NULL),
       NULL, NULL);
  bad = g_own;
  bad.api_version = 2;
  Line("version_2", 0, probecal_check_calibration(&bad), NULL, NULL);
}

int harness_main(void) {
  int k, batches_equal = 1;
  MakeInputs();
  for (k = 0; k < kOrientations; ++k) PerReading(k);
  for (k = 0; k < kOrientations; ++k) batches_equal &= Batched(k);
  BadCalls();
  g_prefix = "own_";
  g_cal = g_own;
  g_cal_f = g_own_f;
  for (k = 0; k < kOrientations; ++k) PerReading(k);
  for (k = 0; k < kOrientations; ++k) batches_equal &= Batched(k);
  BadOwnFrames();
  g_cal = g_shared;
  g_cal_f = g_shared_f;
  return batches_equal ? 0 : 1;
}
