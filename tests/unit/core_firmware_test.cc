// The firmware-safe core as firmware builds it: this translation unit is
// compiled with -fno-exceptions -fno-rtti (tests/unit/CMakeLists.txt), and
// checks at run time that applying a calibration allocates nothing, through
// Eigen (EIGEN_RUNTIME_NO_MALLOC) or through operator new (counted here).
// It also compiles the C API definitions into itself, as a firmware build
// without probecal::core_c would. A plain program: exit 0 on success.
#include <cstdio>
#include <cstdlib>
#include <new>

static int g_failures = 0;
static int g_eigen_mallocs = 0;
static long g_new_calls = 0;

// Eigen reports a disallowed allocation through eigen_assert (also in release
// builds, because we define it).
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)          \
  do {                           \
    if (!(x)) ++g_eigen_mallocs; \
  } while (false)

#define PROBECAL_ENABLE_ENSURE
static int g_ensure_failures = 0;
extern "C" void probecal_ensure_failed(const char*, int, const char*) {
  ++g_ensure_failures;
}

#include "probecal/core/c_api_impl.h"
#include "probecal/core/core.h"

// c_api_impl.h makes this a firmware build, and the core decided eigen_assert
// (here: kept ours) before Eigen was included.
#if !defined(PROBECAL_FIRMWARE) || !defined(PROBECAL_CORE_EIGEN_ASSERT_ROUTED)
#error "c_api_impl.h did not set up the firmware configuration"
#endif

void* operator new(std::size_t size) {
  ++g_new_calls;
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) std::abort();
  return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

#define CHECK(cond)                                                         \
  do {                                                                      \
    if (!(cond)) {                                                          \
      std::fprintf(stderr, "%s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, \
                   #cond);                                                  \
      ++g_failures;                                                         \
    }                                                                       \
  } while (false)

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#error "this test must be compiled with -fno-exceptions"
#endif
#if defined(__GXX_RTTI) || defined(__cpp_rtti)
#error "this test must be compiled with -fno-rtti"
#endif

namespace pc = probecal::core;

template <typename T>
static T ApplyAllModels() {
  // Every model and both apply paths, for one scalar type.
  T sum = T(0);
  pc::Matrix3<T> a;
  const T p5[5] = {T(0.998), T(0.02), T(0.059), T(1), T(-0.034)};
  CHECK(pc::Paper5Model::MatrixFromParameters(p5, &a) == pc::CoreStatus::kOk);
  T q[4];
  const T q0[4] = {T(0.9), T(0.1), T(-0.2), T(0.3)};
  CHECK(pc::RigidModel::MatrixFromParameters(q0, &a) == pc::CoreStatus::kOk);
  CHECK(pc::RigidModel::ParametersFromMatrix(a, q) == pc::CoreStatus::kOk);
  T l[9];
  CHECK(pc::LinearModel::ParametersFromMatrix(a, l) == pc::CoreStatus::kOk);
  pc::Matrix3<T> axes;
  CHECK(pc::UnitAxes(a, &axes) == pc::CoreStatus::kOk);

  pc::ProbeCalibration<T> cal;
  cal.SetIdentity();
  cal.SetSharedFrame(a, T(2.5));
  cal.num_orientations = 3;
  cal.offset_in_machine[2] = pc::StoredVector3<T>(T(1), T(2), T(3));
  for (int i = 0; i < 1000; ++i) {
    const pc::Vector3<T> s(T(i), T(-i), T(0.5) * T(i));
    const pc::Vector3<T> p(T(0.05), T(0.01) * T(i % 7), T(-0.02));
    pc::Vector3<T> tip, surface;
    CHECK(cal.TipCenter(s, p, i % 3, &tip) == pc::CoreStatus::kOk);
    CHECK(cal.SurfacePoint(s, p, i % 3, T(1e-3), &surface, &tip) ==
          pc::CoreStatus::kOk);
    sum += surface.sum() + tip.sum();
  }

  // The batched forms, on fixed arrays (as firmware keeps its buffers).
  constexpr int kCount = 37;
  T scale[kCount][3], deflection[kCount][3], tips[kCount][3],
      surfaces[kCount][3];
  unsigned char defined[kCount];
  for (int i = 0; i < kCount; ++i) {
    scale[i][0] = T(i);
    scale[i][1] = T(-i);
    scale[i][2] = T(0.5) * T(i);
    deflection[i][0] = T(0.05);
    deflection[i][1] = T(0.01) * T(i % 7);
    deflection[i][2] = T(-0.02);
  }
  pc::BatchReport report;
  CHECK(cal.TipCenters(scale[0], deflection[0], kCount, 2, tips[0], &report) ==
        pc::CoreStatus::kOk);
  CHECK(cal.SurfacePoints(scale[0], deflection[0], kCount, 1, T(1e-3),
                          surfaces[0], tips[0], defined,
                          &report) == pc::CoreStatus::kOk);
  CHECK(report.first_non_finite == -1 && report.num_undefined == 0);
  for (int i = 0; i < kCount; ++i) {
    CHECK(defined[i] == 1);
    sum += surfaces[i][0] + tips[i][2];
  }
  return sum;
}

int main() {
  Eigen::internal::set_is_malloc_allowed(false);
  const long new_before = g_new_calls;
  const double sum_d = ApplyAllModels<double>();
  const float sum_f = ApplyAllModels<float>();

  probecal_calibration cal;
  probecal_calibration_init(&cal);
  cal.tip_radius[0] = 2.0;
  const double s[3] = {1, 2, 3}, p[3] = {0.05, 0, 0};
  double surface[3], tip[3];
  CHECK(probecal_surface_point(&cal, s, p, 0, 1e-3, surface, tip) ==
        PROBECAL_OK);
  const double s2[2][3] = {{1, 2, 3}, {4, 5, 6}};
  const double p2[2][3] = {{0.05, 0, 0}, {0, 0, 1e-5}};
  double surface2[2][3], tip2[2][3];
  unsigned char defined2[2];
  int first_invalid = 7;
  CHECK(probecal_surface_points(&cal, s2[0], p2[0], 2, 0, 1e-3, surface2[0],
                                tip2[0], defined2, &first_invalid) ==
        PROBECAL_UNDEFINED_DIRECTION);
  CHECK(first_invalid == 1 && defined2[0] == 1 && defined2[1] == 0);
  CHECK(probecal_tip_centers(&cal, s2[0], p2[0], 2, 0, tip2[0], nullptr) ==
        PROBECAL_OK);
  const long new_calls = g_new_calls - new_before;
  Eigen::internal::set_is_malloc_allowed(true);

  CHECK(g_eigen_mallocs == 0);
  CHECK(new_calls == 0);

  // PROBECAL_ENSURE reaches the firmware's handler on a corrupted struct.
  pc::ProbeCalibration<double> corrupt;
  corrupt.SetIdentity();
  corrupt.num_orientations = 99;
  CHECK(!corrupt.HasOrientation(0));
  CHECK(g_ensure_failures == 1);

  // Sanity: the eigen_assert hook does fire when Eigen allocates.
  Eigen::internal::set_is_malloc_allowed(false);
  {
    Eigen::MatrixXd heap(4, 4);
    heap.setZero();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(g_eigen_mallocs > 0);

  if (g_failures == 0) {
    std::printf("core_firmware_test: no allocation (sums %g %g)\n", sum_d,
                static_cast<double>(sum_f));
  }
  return g_failures == 0 ? 0 : 1;
}
