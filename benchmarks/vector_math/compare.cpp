// glibc's libmvec against SLEEF's vector functions, side by side: sin, cos, exp, log and
// atan2 in both precisions, at the AVX2 and the AVX-512 width. For each, the median
// thread-CPU time per element over interleaved repeats (other load on the machine
// stretches wall time, not this), and the largest error in ulp against the long double
// libm on the same inputs. Built and run by benchmarks/vector_math/run.py.
#include <dlfcn.h>
#include <immintrin.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

extern "C" {
__m256d Sleef_sind4_u10avx2(__m256d);
__m256d Sleef_cosd4_u10avx2(__m256d);
__m256d Sleef_expd4_u10avx2(__m256d);
__m256d Sleef_logd4_u10avx2(__m256d);
__m256d Sleef_atan2d4_u10avx2(__m256d, __m256d);
__m256d Sleef_sind4_u35avx2(__m256d);
__m256d Sleef_cosd4_u35avx2(__m256d);
__m256d Sleef_atan2d4_u35avx2(__m256d, __m256d);
__m512d Sleef_sind8_u10avx512f(__m512d);
__m512d Sleef_cosd8_u10avx512f(__m512d);
__m512d Sleef_expd8_u10avx512f(__m512d);
__m512d Sleef_logd8_u10avx512f(__m512d);
__m512d Sleef_atan2d8_u10avx512f(__m512d, __m512d);
__m512d Sleef_sind8_u35avx512f(__m512d);
__m512d Sleef_cosd8_u35avx512f(__m512d);
__m512d Sleef_atan2d8_u35avx512f(__m512d, __m512d);
__m256 Sleef_sinf8_u10avx2(__m256);
__m256 Sleef_cosf8_u10avx2(__m256);
__m256 Sleef_expf8_u10avx2(__m256);
__m256 Sleef_logf8_u10avx2(__m256);
__m256 Sleef_atan2f8_u10avx2(__m256, __m256);
__m512 Sleef_sinf16_u10avx512f(__m512);
__m512 Sleef_cosf16_u10avx512f(__m512);
__m512 Sleef_expf16_u10avx512f(__m512);
__m512 Sleef_logf16_u10avx512f(__m512);
__m512 Sleef_atan2f16_u10avx512f(__m512, __m512);
}

namespace {

constexpr int n = 4096;  // in L1: the functions' own cost, not memory's

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

template <class T> double ulp_error(T got, long double want) {
  if (std::isnan(got) && std::isnan(want)) return 0;
  const long double u = std::ldexp((long double)1, std::ilogb((T)want) - (std::is_same_v<T, float> ? 23 : 52));
  return double(std::fabs((long double)got - want) / u);
}

struct Row {
  std::string name, lib;
  std::function<void()> run;
  std::function<double()> error;
  std::vector<double> samples;
};

// A vector function applied over the arrays, `lanes` elements per call.
template <class T, class V, int lanes, class F> std::function<void()> unary(F f, const T* x, T* y) {
  return [=] {
    for (int i = 0; i < n; i += lanes) {
      V v;
      std::memcpy(&v, x + i, sizeof v);
      V r = f(v);
      std::memcpy(y + i, &r, sizeof r);
    }
  };
}
template <class T, class V, int lanes, class F> std::function<void()> binary(F f, const T* a, const T* b, T* y) {
  return [=] {
    for (int i = 0; i < n; i += lanes) {
      V u, v;
      std::memcpy(&u, a + i, sizeof u);
      std::memcpy(&v, b + i, sizeof v);
      V r = f(u, v);
      std::memcpy(y + i, &r, sizeof r);
    }
  };
}

template <class T> std::function<double()> max_error(const T* y, std::function<long double(int)> want) {
  return [=] {
    double worst = 0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, ulp_error<T>(y[i], want(i)));
    return worst;
  };
}

}  // namespace

int main() {
  void* mvec = dlopen("libmvec.so.1", RTLD_NOW);
  if (!mvec) {
    std::fprintf(stderr, "libmvec.so.1 not found\n");
    return 1;
  }
  auto sym = [&](const char* name) {
    void* p = dlsym(mvec, name);
    if (!p) std::fprintf(stderr, "libmvec has no %s\n", name);
    return p;
  };
  std::mt19937_64 rng(1);
  // The kernels' arguments: angles in [−π, π], exponents in [−5, 5], logs of [0.1, 10],
  // atan2 of Gaussian pairs.
  auto fill = [&](auto* a, double lo, double hi) {
    std::uniform_real_distribution<double> d(lo, hi);
    for (int i = 0; i < n; ++i) a[i] = d(rng);
  };
  static double angle[n], expo[n], pos[n], gy[n], gx[n], out_d[64][n];  // an output array per row
  static float anglef[n], expof[n], posf[n], gyf[n], gxf[n], out_f[64][n];
  fill(angle, -M_PI, M_PI), fill(expo, -5, 5), fill(pos, 0.1, 10);
  std::normal_distribution<double> g;
  for (int i = 0; i < n; ++i) gy[i] = g(rng), gx[i] = g(rng);
  for (int i = 0; i < n; ++i) anglef[i] = angle[i], expof[i] = expo[i], posf[i] = pos[i], gyf[i] = gy[i], gxf[i] = gx[i];

  std::vector<Row> rows;
  int slot = 0;
  auto add_d = [&](const char* fn, const char* lib, auto make, std::function<long double(int)> want) {
    double* y = out_d[slot++];
    rows.push_back({fn, lib, make(y), max_error<double>(y, want), {}});
  };
  auto add_f = [&](const char* fn, const char* lib, auto make, std::function<long double(int)> want) {
    float* y = out_f[slot++];
    rows.push_back({fn, lib, make(y), max_error<float>(y, want), {}});
  };
  using d4 = __m256d;
  using d8 = __m512d;
  using f8 = __m256;
  using f16 = __m512;
  auto sin_d = [&](int i) { return sinl(angle[i]); };
  auto cos_d = [&](int i) { return cosl(angle[i]); };
  auto exp_d = [&](int i) { return expl(expo[i]); };
  auto log_d = [&](int i) { return logl(pos[i]); };
  auto atan2_d = [&](int i) { return atan2l(gy[i], gx[i]); };
  auto sin_f = [&](int i) { return sinl(anglef[i]); };
  auto cos_f = [&](int i) { return cosl(anglef[i]); };
  auto exp_f = [&](int i) { return expl(expof[i]); };
  auto log_f = [&](int i) { return logl(posf[i]); };
  auto atan2_f = [&](int i) { return atan2l(gyf[i], gxf[i]); };

#define MVEC1(T, V, L, name) reinterpret_cast<V (*)(V)>(sym(name))
#define MVEC2(T, V, L, name) reinterpret_cast<V (*)(V, V)>(sym(name))
#define PAIR1(fn, T, V, L, isa, x, want, mvec_name, sleef_fn)                                                      \
  add_##T(fn " " isa, "libmvec", [&](auto* y) { return unary<decltype(*y + 0), V, L>(MVEC1(T, V, L, mvec_name), x, y); }, want); \
  add_##T(fn " " isa, "sleef u10", [&](auto* y) { return unary<decltype(*y + 0), V, L>(sleef_fn, x, y); }, want);
#define U35_1(fn, T, V, L, isa, x, want, sleef_fn) \
  add_##T(fn " " isa, "sleef u35", [&](auto* y) { return unary<decltype(*y + 0), V, L>(sleef_fn, x, y); }, want);
#define U35_2(fn, T, V, L, isa, a, b, want, sleef_fn) \
  add_##T(fn " " isa, "sleef u35", [&](auto* y) { return binary<decltype(*y + 0), V, L>(sleef_fn, a, b, y); }, want);
#define PAIR2(fn, T, V, L, isa, a, b, want, mvec_name, sleef_fn)                                                   \
  add_##T(fn " " isa, "libmvec", [&](auto* y) { return binary<decltype(*y + 0), V, L>(MVEC2(T, V, L, mvec_name), a, b, y); }, want); \
  add_##T(fn " " isa, "sleef u10", [&](auto* y) { return binary<decltype(*y + 0), V, L>(sleef_fn, a, b, y); }, want);

  PAIR1("sin f64", d, d4, 4, "avx2", angle, sin_d, "_ZGVdN4v_sin", Sleef_sind4_u10avx2)
  PAIR1("cos f64", d, d4, 4, "avx2", angle, cos_d, "_ZGVdN4v_cos", Sleef_cosd4_u10avx2)
  PAIR1("exp f64", d, d4, 4, "avx2", expo, exp_d, "_ZGVdN4v_exp", Sleef_expd4_u10avx2)
  PAIR1("log f64", d, d4, 4, "avx2", pos, log_d, "_ZGVdN4v_log", Sleef_logd4_u10avx2)
  PAIR2("atan2 f64", d, d4, 4, "avx2", gy, gx, atan2_d, "_ZGVdN4vv_atan2", Sleef_atan2d4_u10avx2)
  PAIR1("sin f64", d, d8, 8, "avx512", angle, sin_d, "_ZGVeN8v_sin", Sleef_sind8_u10avx512f)
  PAIR1("cos f64", d, d8, 8, "avx512", angle, cos_d, "_ZGVeN8v_cos", Sleef_cosd8_u10avx512f)
  PAIR1("exp f64", d, d8, 8, "avx512", expo, exp_d, "_ZGVeN8v_exp", Sleef_expd8_u10avx512f)
  PAIR1("log f64", d, d8, 8, "avx512", pos, log_d, "_ZGVeN8v_log", Sleef_logd8_u10avx512f)
  PAIR2("atan2 f64", d, d8, 8, "avx512", gy, gx, atan2_d, "_ZGVeN8vv_atan2", Sleef_atan2d8_u10avx512f)
  U35_1("sin f64", d, d4, 4, "avx2", angle, sin_d, Sleef_sind4_u35avx2)
  U35_1("cos f64", d, d4, 4, "avx2", angle, cos_d, Sleef_cosd4_u35avx2)
  U35_2("atan2 f64", d, d4, 4, "avx2", gy, gx, atan2_d, Sleef_atan2d4_u35avx2)
  U35_1("sin f64", d, d8, 8, "avx512", angle, sin_d, Sleef_sind8_u35avx512f)
  U35_1("cos f64", d, d8, 8, "avx512", angle, cos_d, Sleef_cosd8_u35avx512f)
  U35_2("atan2 f64", d, d8, 8, "avx512", gy, gx, atan2_d, Sleef_atan2d8_u35avx512f)
  PAIR1("sin f32", f, f8, 8, "avx2", anglef, sin_f, "_ZGVdN8v_sinf", Sleef_sinf8_u10avx2)
  PAIR1("cos f32", f, f8, 8, "avx2", anglef, cos_f, "_ZGVdN8v_cosf", Sleef_cosf8_u10avx2)
  PAIR1("exp f32", f, f8, 8, "avx2", expof, exp_f, "_ZGVdN8v_expf", Sleef_expf8_u10avx2)
  PAIR1("log f32", f, f8, 8, "avx2", posf, log_f, "_ZGVdN8v_logf", Sleef_logf8_u10avx2)
  PAIR2("atan2 f32", f, f8, 8, "avx2", gyf, gxf, atan2_f, "_ZGVdN8vv_atan2f", Sleef_atan2f8_u10avx2)
  PAIR1("sin f32", f, f16, 16, "avx512", anglef, sin_f, "_ZGVeN16v_sinf", Sleef_sinf16_u10avx512f)
  PAIR1("cos f32", f, f16, 16, "avx512", anglef, cos_f, "_ZGVeN16v_cosf", Sleef_cosf16_u10avx512f)
  PAIR1("exp f32", f, f16, 16, "avx512", expof, exp_f, "_ZGVeN16v_expf", Sleef_expf16_u10avx512f)
  PAIR1("log f32", f, f16, 16, "avx512", posf, log_f, "_ZGVeN16v_logf", Sleef_logf16_u10avx512f)
  PAIR2("atan2 f32", f, f16, 16, "avx512", gyf, gxf, atan2_f, "_ZGVeN16vv_atan2f", Sleef_atan2f16_u10avx512f)

  const bool avx512 = __builtin_cpu_supports("avx512f");
  for (int round = 0; round < 15; ++round)
    for (auto& r : rows) {
      if (!avx512 && r.name.find("avx512") != std::string::npos) continue;
      const double t0 = cpu_seconds();
      for (int k = 0; k < 20; ++k) r.run();
      r.samples.push_back((cpu_seconds() - t0) / (20.0 * n) * 1e9);
    }
  std::printf("%-18s %-10s %8s %9s\n", "function", "library", "ns/elt", "max ulp");
  for (auto& r : rows) {
    if (r.samples.empty()) continue;
    std::sort(r.samples.begin(), r.samples.end());
    std::printf("%-18s %-10s %8.3f %9.2f\n", r.name.c_str(), r.lib.c_str(), r.samples[r.samples.size() / 2], r.error());
  }
}
