/* probecal C API: the apply path of the firmware-safe core, for C firmware.
 *
 * Fixed-size structs, an int status (the values of probecal::core::CoreStatus),
 * no allocation. Link probecal::core_c, or compile
 * probecal/core/c_api_impl.h into one C++ translation unit of your own.
 *
 * For head orientation (or stylus tip) k, with its frame f = k when the
 * flags have PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME, else f = 0 (one
 * frame shared by every orientation):
 *
 *   d       = A_f p + Q_f m(p)    (Q_f only with the QUADRATIC flag)
 *   tip     = scale + d + offset[k]                          (offset[0] = 0)
 *   surface = tip - tip_radius[f] * d / |d|
 *
 * p is the deflection in probe coordinates, m(p) = (px^2, py^2, pz^2, px py,
 * px pz, py pz), d the deflection's displacement in machine coordinates. A_f
 * (machine_from_probe[f]) is stored row-major, Q_f (quadratic[f], 3 rows of
 * 6 in the order of m(p)) row-major; units are mm.
 *
 * Versioning. A calibration struct starts with a 24-byte header (struct_size,
 * api_version, max_orientations, flags, num_orientations, calibration_id)
 * whose layout never changes. Every call checks it and returns
 * PROBECAL_VERSION_MISMATCH for a struct whose struct_size, api_version,
 * max_orientations or flags this library does not know; fill the header with
 * probecal_calibration_init() (or designated initialisers that set all four).
 * Version 3 holds a matrix, tip radius, offset and Q per orientation; its
 * layout differs from version 2's after the header, so a version 2 struct
 * (api_version 2, or flags with unknown bits) is refused, never misread.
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
#define PROBECAL_C_API_VERSION 3

/* Head orientations a struct holds: a compile-time capacity, 1..255. A
 * firmware build may define it (e.g. -DPROBECAL_C_MAX_ORIENTATIONS=4 to save
 * memory) for every translation unit, the C API's definition included: a
 * library built with another capacity refuses the struct
 * (PROBECAL_VERSION_MISMATCH). */
#ifndef PROBECAL_C_MAX_ORIENTATIONS
#define PROBECAL_C_MAX_ORIENTATIONS 16
#endif

/* Feature bits of `flags` (a library refuses bits it does not know):
 *   PER_ORIENTATION_FRAME  orientation k uses machine_from_probe[k],
 *                          tip_radius[k] and quadratic[k]; without it every
 *                          orientation uses entry 0 and entries 1.. are not
 *                          read (the offset mode: one frame, an offset per
 *                          orientation);
 *   QUADRATIC              the quadratic model: d includes Q m(p); without it
 *                          quadratic[] is not read. */
#define PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME (1u << 0)
#define PROBECAL_CALIBRATION_QUADRATIC (1u << 1)
#define PROBECAL_CALIBRATION_KNOWN_FLAGS       \
  (PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME | \
   PROBECAL_CALIBRATION_QUADRATIC)

enum {
  PROBECAL_OK = 0,
  PROBECAL_SINGULAR = 1,
  PROBECAL_NOT_REPRESENTABLE = 2,
  PROBECAL_UNDEFINED_DIRECTION = 3,
  PROBECAL_BAD_ORIENTATION = 4,
  PROBECAL_NON_FINITE = 5,
  PROBECAL_INVALID_ARGUMENT = 6,
  /* Non-finite matrix, Q or offset, tip radius not positive and finite,
   * num_orientations outside 1..max_orientations, or a singular matrix. */
  PROBECAL_INVALID_CALIBRATION = 7,
  /* struct_size, api_version, max_orientations or flags not this
   * library's. */
  PROBECAL_VERSION_MISMATCH = 8
};

/* A C header: C has typedef, not alias declarations. */
/* NOLINTBEGIN(modernize-use-using) */
/* 24 + 248 * PROBECAL_C_MAX_ORIENTATIONS bytes (3992 at 16). */
typedef struct probecal_calibration {
  uint32_t struct_size;      /* sizeof(probecal_calibration) */
  uint16_t api_version;      /* PROBECAL_C_API_VERSION */
  uint16_t max_orientations; /* PROBECAL_C_MAX_ORIENTATIONS built with */
  uint32_t flags;            /* PROBECAL_CALIBRATION_* bits */
  int32_t num_orientations;  /* 1 .. max_orientations */
  uint64_t calibration_id;   /* FNV-1a 64 of the calibration JSON file's
                                bytes; 0 = none */
  /* Per orientation (only [0] without PER_ORIENTATION_FRAME): */
  double machine_from_probe[PROBECAL_C_MAX_ORIENTATIONS][9]; /* row-major
                                                   a11, a12, ..., a33 */
  double tip_radius[PROBECAL_C_MAX_ORIENTATIONS];            /* mm, > 0 */
  double offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS][3];  /* [0] unused */
  double quadratic[PROBECAL_C_MAX_ORIENTATIONS][18]; /* Q row-major, with
                                                        QUADRATIC only */
} probecal_calibration;

/* The same with float in place of double: 24 + 124 * capacity bytes (2008
 * at 16). With an odd capacity the arrays end 4 bytes short of a multiple of
 * 8: reserved_padding fills them. */
typedef struct probecal_calibration_f {
  uint32_t struct_size;      /* sizeof(probecal_calibration_f) */
  uint16_t api_version;      /* PROBECAL_C_API_VERSION */
  uint16_t max_orientations; /* PROBECAL_C_MAX_ORIENTATIONS built with */
  uint32_t flags;            /* PROBECAL_CALIBRATION_* bits */
  int32_t num_orientations;  /* 1 .. max_orientations */
  uint64_t calibration_id;   /* as in probecal_calibration */
  float machine_from_probe[PROBECAL_C_MAX_ORIENTATIONS][9];
  float tip_radius[PROBECAL_C_MAX_ORIENTATIONS];
  float offset_in_machine[PROBECAL_C_MAX_ORIENTATIONS][3];
  float quadratic[PROBECAL_C_MAX_ORIENTATIONS][18];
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
#define PROBECAL_C_N PROBECAL_C_MAX_ORIENTATIONS
PROBECAL_C_STATIC_ASSERT(
    offsetof(probecal_calibration, tip_radius) == 24 + 72 * PROBECAL_C_N &&
        offsetof(probecal_calibration, offset_in_machine) ==
            24 + 80 * PROBECAL_C_N &&
        offsetof(probecal_calibration, quadratic) == 24 + 104 * PROBECAL_C_N &&
        sizeof(probecal_calibration) == 24 + 248 * PROBECAL_C_N,
    probecal_calibration_layout);
PROBECAL_C_STATIC_ASSERT(
    offsetof(probecal_calibration_f, tip_radius) == 24 + 36 * PROBECAL_C_N &&
        offsetof(probecal_calibration_f, offset_in_machine) ==
            24 + 40 * PROBECAL_C_N &&
        offsetof(probecal_calibration_f, quadratic) ==
            24 + 52 * PROBECAL_C_N &&
        sizeof(probecal_calibration_f) ==
            24 + 124 * PROBECAL_C_N + 4 * (PROBECAL_C_N % 2) &&
        sizeof(probecal_calibration_f) % 8 == 0,
    probecal_calibration_f_layout);
#undef PROBECAL_C_N

/* Sets the header (struct_size, api_version, max_orientations, flags 0),
 * identity matrices, tip radii 0 (invalid until set), one orientation, zero
 * offsets and Q, calibration_id 0. Does nothing for NULL. */
void probecal_calibration_init(probecal_calibration* calibration);
void probecal_calibration_init_f(probecal_calibration_f* calibration);

/* The full check of a calibration, for once after loading it: NULL:
 * PROBECAL_INVALID_ARGUMENT; a header not this library's:
 * PROBECAL_VERSION_MISMATCH; num_orientations outside 1..max_orientations,
 * or, for a frame in use (entry 0, or with PER_ORIENTATION_FRAME entries
 * 0 .. num_orientations - 1), a non-finite matrix entry or (QUADRATIC) Q
 * entry, a tip radius not positive and finite or det(A) == 0, or a
 * non-finite offset (offset_in_machine[1 .. num_orientations - 1]):
 * PROBECAL_INVALID_CALIBRATION; else PROBECAL_OK. Every other call checks
 * the header, the count, the orientation (PROBECAL_BAD_ORIENTATION), then the
 * matrix, Q, tip radius and offset it uses (not the determinant) and returns
 * the same statuses. */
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
 * PROBECAL_UNDEFINED_DIRECTION when |d| < min_deflection (mm); the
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
 *   PROBECAL_VERSION_MISMATCH     the header is not this library's;
 *   PROBECAL_INVALID_CALIBRATION  num_orientations out of range;
 *   PROBECAL_BAD_ORIENTATION      orientation not in 0..num_orientations-1;
 *   PROBECAL_INVALID_CALIBRATION  the orientation's frame or offset fails
 *                                 the per-call check
 *                                 (probecal_check_calibration); nothing
 *                                 written in all these cases;
 *   PROBECAL_NON_FINITE           some result is not finite; *first_invalid
 *                                 is the lowest such index (those readings'
 *                                 outputs are unspecified, the others' valid);
 *   PROBECAL_UNDEFINED_DIRECTION  (surface points) all finite, but some
 *                                 |d| < min_deflection;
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
 * probecal_tip_correction_f gives d + offset[orientation] and
 * probecal_surface_correction_f d + offset - tip_radius d / |d|, in
 * float: firmware adds them to its scale reading in the scale's own
 * precision. probecal_tip_center_mixed and probecal_surface_point_mixed do
 * that addition in double (tip_in_machine may be NULL). Statuses and outputs
 * as probecal_tip_center and probecal_surface_point; the correction is
 * written only on PROBECAL_OK.
 *
 * Error against applying the double calibration exactly, per coordinate i,
 * with u = 2^-24 (float rounding), c the tip correction, S_i = sum_j
 * |a_ij p_j| (with QUADRATIC plus 2 sum_j |q_ij m_j(p)|), K = 4 (5 with
 * QUADRATIC), and (surface) n = d / |d|, E = (K u S_1, K u S_2, K u S_3):
 *   tip correction      u (|offset_i| + |c_i| + K S_i)
 *   surface correction  the above + u |surface correction_i|
 *                       + r (6u |n_i| + 2 |E| / |d|)
 *   mixed results       the correction's bound + 2^-53 |result_i|
 * (the double calibration rounded to float: u |offset_i| and u S_i; the
 * float products and sums of A p: 3u S_i; with Q, its rounding, m_j(p)'s
 * and the products, and the longer sums: 5u sum_j |a_ij p_j| and 9u sum_j
 * |q_ij m_j|; adding the offset: u |c_i|; the surface term: r, |d|, the
 * division and the product, 6u r |n_i|, and the direction of the rounded d,
 * 2 r |E| / |d|; the subtraction; the double addition of the scale
 * reading.)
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
 * and the mixed bound above stays below 0.081 um there (and with its own
 * frame per orientation and Q terms of up to 2.5 um at 0.5 mm, at 1000 mm).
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
