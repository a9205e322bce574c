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
 *
 * Versioning. A calibration struct starts with a 24-byte header (struct_size,
 * api_version, max_orientations, flags, num_orientations, calibration_id)
 * whose layout never changes. Every call checks it and returns
 * PROBECAL_VERSION_MISMATCH for a struct whose struct_size, api_version,
 * max_orientations or flags this library does not know; fill the header with
 * probecal_calibration_init() (or designated initialisers that set all four).
 * Version 3 will append fields after offset_in_machine (a probe frame and tip
 * radius per orientation, a quadratic term) and announce them with the
 * PROBECAL_CALIBRATION_* flag bits below; a version 2 struct stays valid.
 *
 * Layout: every field is at a multiple of its own size, the sizes add up
 * without implicit padding on any ABI (i386 and Cortex-M included) and the
 * struct size is a multiple of 8; the static assertions below check it.
 */
#ifndef PROBECAL_CORE_C_API_H_
#define PROBECAL_CORE_C_API_H_

/* C99 headers: this file is C as well as C++. */
#include <stddef.h> /* NOLINT(modernize-deprecated-headers) */
#include <stdint.h> /* NOLINT(modernize-deprecated-headers) */

#ifdef __cplusplus
extern "C" {
#endif

/* The layout and semantics of the structs below. */
#define PROBECAL_C_API_VERSION 2

/* Head orientations a struct holds: a compile-time capacity, 1..255. A
 * firmware build may define it (e.g. -DPROBECAL_C_MAX_ORIENTATIONS=4 to save
 * memory) for every translation unit, the C API's definition included: a
 * library built with another capacity refuses the struct
 * (PROBECAL_VERSION_MISMATCH). */
#ifndef PROBECAL_C_MAX_ORIENTATIONS
#define PROBECAL_C_MAX_ORIENTATIONS 16
#endif

/* Feature bits of `flags`, reserved for version 3: a version 2 struct has
 * flags == 0 and a library refuses bits it does not know. */
#define PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME (1u << 0)
#define PROBECAL_CALIBRATION_QUADRATIC (1u << 1)

enum {
  PROBECAL_OK = 0,
  PROBECAL_SINGULAR = 1,
  PROBECAL_NOT_REPRESENTABLE = 2,
  PROBECAL_UNDEFINED_DIRECTION = 3,
  PROBECAL_BAD_ORIENTATION = 4,
  PROBECAL_NON_FINITE = 5,
  PROBECAL_INVALID_ARGUMENT = 6,
  /* Non-finite matrix or offset, tip radius not positive and finite,
   * num_orientations outside 1..max_orientations, or a singular matrix. */
  PROBECAL_INVALID_CALIBRATION = 7,
  /* struct_size, api_version, max_orientations or flags not this
   * library's. */
  PROBECAL_VERSION_MISMATCH = 8
};

/* A C header: C has typedef, not alias declarations. */
/* NOLINTBEGIN(modernize-use-using) */
typedef struct probecal_calibration {
  uint32_t struct_size;      /* sizeof(probecal_calibration) */
  uint16_t api_version;      /* PROBECAL_C_API_VERSION */
  uint16_t max_orientations; /* PROBECAL_C_MAX_ORIENTATIONS built with */
  uint32_t flags;            /* PROBECAL_CALIBRATION_* bits; 0 in version 2 */
  int32_t num_orientations;  /* 1 .. max_orientations */
  uint64_t calibration_id;   /* FNV-1a 64 of the calibration JSON file's
                                bytes; 0 = none */
  double machine_from_probe[9]; /* row-major a11, a12, ..., a33 */
  double tip_radius;            /* mm, positive */
  double offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS][3]; /* [0] unused */
} probecal_calibration;

/* The same with float in place of double. With an odd capacity the offsets
 * end 4 bytes short of a multiple of 8: reserved_padding fills them. */
typedef struct probecal_calibration_f {
  uint32_t struct_size;      /* sizeof(probecal_calibration_f) */
  uint16_t api_version;      /* PROBECAL_C_API_VERSION */
  uint16_t max_orientations; /* PROBECAL_C_MAX_ORIENTATIONS built with */
  uint32_t flags;            /* PROBECAL_CALIBRATION_* bits; 0 in version 2 */
  int32_t num_orientations;  /* 1 .. max_orientations */
  uint64_t calibration_id;   /* as in probecal_calibration */
  float machine_from_probe[9];
  float tip_radius;
  float offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS][3];
#if PROBECAL_C_MAX_ORIENTATIONS % 2 != 0
  uint32_t reserved_padding; /* 0 */
#endif
} probecal_calibration_f;
/* NOLINTEND(modernize-use-using) */

/* Compile-time checks of the layout above. */
#if defined(__cplusplus)
#define PROBECAL_C_STATIC_ASSERT(cond, name) static_assert(cond, #name)
#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
#define PROBECAL_C_STATIC_ASSERT(cond, name) _Static_assert(cond, #name)
#else /* C99: a negative array size fails to compile */
#define PROBECAL_C_STATIC_ASSERT(cond, name) \
  typedef char probecal_static_assert_##name[(cond) ? 1 : -1]
#endif

PROBECAL_C_STATIC_ASSERT(PROBECAL_C_MAX_ORIENTATIONS >= 1 &&
                             PROBECAL_C_MAX_ORIENTATIONS <= 255,
                         max_orientations_in_1_to_255);
/* The 24-byte header, the same in both structs and every version. */
#define PROBECAL_C_ASSERT_HEADER(type)                                      \
  PROBECAL_C_STATIC_ASSERT(offsetof(type, struct_size) == 0 &&              \
                               offsetof(type, api_version) == 4 &&          \
                               offsetof(type, max_orientations) == 6 &&     \
                               offsetof(type, flags) == 8 &&                \
                               offsetof(type, num_orientations) == 12 &&    \
                               offsetof(type, calibration_id) == 16 &&      \
                               offsetof(type, machine_from_probe) == 24,    \
                           type##_header_layout)
PROBECAL_C_ASSERT_HEADER(probecal_calibration);
PROBECAL_C_ASSERT_HEADER(probecal_calibration_f);
#undef PROBECAL_C_ASSERT_HEADER
PROBECAL_C_STATIC_ASSERT(
    offsetof(probecal_calibration, tip_radius) == 24 + 72 &&
        offsetof(probecal_calibration, offset_in_machine) == 24 + 72 + 8 &&
        sizeof(probecal_calibration) ==
            24 + 72 + 8 + 24 * PROBECAL_C_MAX_ORIENTATIONS,
    probecal_calibration_layout);
PROBECAL_C_STATIC_ASSERT(
    offsetof(probecal_calibration_f, tip_radius) == 24 + 36 &&
        offsetof(probecal_calibration_f, offset_in_machine) == 24 + 36 + 4 &&
        sizeof(probecal_calibration_f) ==
            24 + 36 + 4 + 12 * PROBECAL_C_MAX_ORIENTATIONS +
                4 * (PROBECAL_C_MAX_ORIENTATIONS % 2) &&
        sizeof(probecal_calibration_f) % 8 == 0,
    probecal_calibration_f_layout);

/* Sets the header (struct_size, api_version, max_orientations, flags 0), an
 * identity matrix, tip radius 0 (invalid until set), one orientation, zero
 * offsets and calibration_id 0. Does nothing for NULL. */
void probecal_calibration_init(probecal_calibration* calibration);
void probecal_calibration_init_f(probecal_calibration_f* calibration);

/* The full check of a calibration, for once after loading it: NULL:
 * PROBECAL_INVALID_ARGUMENT; a header not this library's:
 * PROBECAL_VERSION_MISMATCH; num_orientations outside 1..max_orientations,
 * a non-finite matrix entry or offset (offset_in_machine[0 ..
 * num_orientations - 1]), a tip radius not positive and finite, or
 * det(A) == 0: PROBECAL_INVALID_CALIBRATION; else PROBECAL_OK. Every other
 * call checks the header, the count, the matrix, the tip radius and the
 * offset it uses (not the determinant) and returns the same statuses. */
int probecal_check_calibration(const probecal_calibration* calibration);
int probecal_check_calibration_f(const probecal_calibration_f* calibration);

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
 *   PROBECAL_INVALID_ARGUMENT     a null calibration or array (count > 0),
 *                                 count < 0: nothing written;
 *   PROBECAL_VERSION_MISMATCH,
 *   PROBECAL_INVALID_CALIBRATION  the struct fails the per-call check
 *                                 (probecal_check_calibration): nothing
 *                                 written;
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

/* Mixed precision: a float calibration (fast on float hardware, e.g. a
 * Cortex-M4F) with the scale reading in double or integer counts.
 *
 * probecal_tip_correction_f gives A p + offset[orientation] and
 * probecal_surface_correction_f A p + offset - tip_radius A p / |A p|, in
 * float: firmware adds them to its scale reading in the scale's own
 * precision. probecal_tip_center_mixed and probecal_surface_point_mixed do
 * that addition in double (tip_in_machine may be NULL). Statuses and outputs
 * as probecal_tip_center and probecal_surface_point; the correction is
 * written only on PROBECAL_OK.
 *
 * Error against applying the double calibration exactly, per coordinate i,
 * with u = 2^-24 (float rounding), c the tip correction, S_i = sum_j
 * |a_ij p_j|, and (surface) d = A p, n = d / |d|, E = (4u S_1, 4u S_2, 4u S_3):
 *   tip correction      u (|offset_i| + |c_i| + 4 S_i)
 *   surface correction  the above + u |surface correction_i|
 *                       + r (6u |n_i| + 2 |E| / |d|)
 *   mixed results       the correction's bound + 2^-53 |result_i|
 * (the double calibration rounded to float: u |offset_i| and u S_i; the
 * float products and sums of A p: 3u S_i; adding the offset: u |c_i|; the
 * surface term: r, |A p|, the division and the product, 6u r |n_i|, and the
 * direction of the rounded A p, 2 r |E| / |d|; the subtraction; the double
 * addition of the scale reading.)
 * The offset term dominates: |offset| 2^-23 is 0.036 um at 300 mm, whatever
 * the machine coordinate. The all-float functions (probecal_tip_center_f,
 * probecal_surface_point_f) also round the scale reading and the sums at its
 * magnitude, u |scale_i| each (0.061 um at 2000 mm). Measured against the
 * double calibration applied exactly (linear A with gains about 1, |p_i| <=
 * 0.5 mm, r = 2.5 mm, half the readings with an offset of (123, -288, 300)
 * mm; 20000 readings with every coordinate in [0.9 L, L]), the largest
 * |result - exact| in um:
 *                          L =   500    1000    2000 mm
 *   tip center     float       0.089   0.150   0.321
 *                  mixed       0.036   0.036   0.036
 *   surface point  float       0.112   0.211   0.445
 *                  mixed       0.053   0.054   0.055
 * and the mixed bound above stays below 0.081 um there.
 * Use the mixed path (or the corrections) for sub-micrometre work beyond a
 * few hundred mm. tests/unit/mixed_precision_test.cc checks the bound. */
int probecal_tip_correction_f(const probecal_calibration_f* calibration,
                              const float deflection_in_probe[3],
                              int orientation, float correction[3]);
int probecal_surface_correction_f(const probecal_calibration_f* calibration,
                                  const float deflection_in_probe[3],
                                  int orientation, float min_deflection,
                                  float correction[3]);
int probecal_tip_center_mixed(const probecal_calibration_f* calibration,
                              const double scale_in_machine[3],
                              const float deflection_in_probe[3],
                              int orientation, double tip_in_machine[3]);
int probecal_surface_point_mixed(const probecal_calibration_f* calibration,
                                 const double scale_in_machine[3],
                                 const float deflection_in_probe[3],
                                 int orientation, float min_deflection,
                                 double surface_in_machine[3],
                                 double tip_in_machine[3]);

/* A static string describing a status value. */
const char* probecal_status_string(int status);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* PROBECAL_CORE_C_API_H_ */
