// integrate_path's loop: the paths of a call a group at a time, the recurrence of each
// path vectorised across the group.
//
// A path is a sequential recurrence, q_i = f_i ⊗ q_{i−1} (world) or q_{i−1} ⊗ f_i (body),
// f_i = exp([ω_i dt_i / 2, 0]) (quatkit::integrate_path_in, motion.hpp). Computed one
// path at a time it is scalar code, latency-bound on the product and on the factor's
// sine and cosine. Here `lanes` paths go together, a `chunk` of steps at a time: their
// ω and dt are transposed into one row per step and component with a lane per path,
// the factors of the chunk computed in one vectorised pass (path_factor: the series,
// unless a step of the chunk is long), then the products step by step, each a vector
// operation across the lanes, and the states transposed back. A lane computes what the
// scalar recurrence computes, operation for operation, so a path's states are the same
// bits whatever its group, the thread count and the layout (lanes without a path
// compute the identity and are dropped).
//
// Floating-point flags are rechecked as in adapters.hpp, a group at a time: when any
// came up, each path of the group is recomputed by the exact loop (scalar, the C
// library's functions), and a path that raises a flag there takes the exact states.
#pragma once

#include <algorithm>
#include <cstring>
#include <memory>
#include <new>

#include "loops/adapters.hpp"
#include "loops/fp_flags.hpp"
#include "loops/pool.hpp"
#include "loops/sequence.hpp"
#include "quatkit/motion.hpp"

namespace quatkit::loops {

template <class T, bool Body>
struct path_gufunc : sequence_signature<void (*)(quat<T>, sequence<vec3<T>>, sequence<T>, sequence_out<quat<T>>)> {
  using base = sequence_signature<void (*)(quat<T>, sequence<vec3<T>>, sequence<T>, sequence_out<quat<T>>)>;
  using scalar = T;
  // Paths per group: two to four vectors of each of AVX-512 and AVX2, enough independent
  // products to hide one product's latency. Steps per chunk: the buffers fit in L1.
  static constexpr index_t lanes = 128 / sizeof(T);
  static constexpr index_t chunk = 16;
  static_assert(lanes % 4 == 0 && chunk % 4 == 0);

  // The ufunc's arguments: q0 (4), omega (n, 3), dt (n), states (n, 4); outer strides,
  // then the core strides q0: 4; omega: n, 3; dt: n; states: n, 4.
  struct operands {
    char* const* args;
    const index_t* outer;
    const index_t* core;
    index_t n;
    quat<T> q0(index_t p) const { return strided<quat<T>>::load(args[0] + p * outer[0], core); }
    sequence<vec3<T>> omega(index_t p) const { return {args[1] + p * outer[1], n, core[1], core + 2}; }
    sequence<T> dt(index_t p) const { return {args[2] + p * outer[2], n, core[3], nullptr}; }
    sequence_out<quat<T>> states(index_t p) const { return {args[3] + p * outer[3], n, core[4], core + 5}; }
    // Where scalars of one path lie one after another: omega's (n, 3) and the states' (n, 4).
    bool packed_omega() const { return core[1] == index_t(3 * sizeof(T)) && core[2] == index_t(sizeof(T)); }
    bool packed_states() const { return core[4] == index_t(4 * sizeof(T)) && core[5] == index_t(sizeof(T)); }
  };

  static void loop(char** args, const index_t* dims, const index_t* steps, void*) {
    static const int n_index = 1 + base::position_of_n(base::signature());
    const operands ops{args, steps, steps + base::nargs, dims[n_index]};
    parallel_for(dims[0], 64, [&](index_t begin, index_t end) {
      for (index_t p = begin; p < end; p += lanes) run_group(ops, p, std::min(lanes, end - p));
    });
  }

 private:
  // Rows of a chunk: row r of lane g at [r][g].
  using rows = T[lanes];

  static void run_group(const operands& ops, index_t p0, index_t m) {
    const int before = fp_flags_raised();
    if (before) fp_flags_clear();
    group_fast(ops, p0, m);
    const int raised = fp_flags_raised() ? recheck(ops, p0, m) : 0;
    if (before | raised) fp_flags_raise(before | raised);
  }

  // Each path of the group through the exact loop; the states of those that raise a
  // flag there replace the vectorised ones. Returns the flags raised, and leaves none.
  static int recheck(const operands& ops, index_t p0, index_t m) {
    int raised = 0;
    std::unique_ptr<T[]> scratch(new (std::nothrow) T[4 * std::max<index_t>(ops.n, 1)]);
    const index_t packed[1] = {sizeof(T)};
    for (index_t g = 0; g < m; ++g) {
      const index_t p = p0 + g;
      fp_flags_clear();
      if (!scratch) {  // no memory for a copy: the exact states in place
        path_exact(ops.q0(p), ops.omega(p), ops.dt(p), ops.states(p));
        raised |= fp_flags_raised();
        continue;
      }
      const sequence_out<quat<T>> copy(reinterpret_cast<char*>(scratch.get()), ops.n, 4 * sizeof(T), packed);
      path_exact(ops.q0(p), ops.omega(p), ops.dt(p), copy);
      if (const int flags = fp_flags_raised()) {
        raised |= flags;
        const sequence_out<quat<T>> states = ops.states(p);
        for (index_t i = 0; i < ops.n; ++i) states.set(i, layout<quat<T>>::load(scratch.get() + 4 * i));
      }
    }
    fp_flags_clear();
    return raised;
  }

  QUATKIT_EXACT_LOOP static void path_exact(quat<T> q0, sequence<vec3<T>> omega, sequence<T> dt,
                                            sequence_out<quat<T>> states) {
    integrate_path_in<T, Body>(q0, omega, dt, states);
  }

  QUATKIT_FAST_LOOP static void group_fast(const operands& ops, index_t p0, index_t m) {
    alignas(64) rows h[3 * chunk];  // ω, then h = ω dt / 2: step k, component c at row 3k + c
    alignas(64) rows d[chunk];      // dt
    alignas(64) rows s[4 * chunk];  // the factors, then the states: row 4k + c
    alignas(64) rows q[4];          // the state before the chunk
    for (index_t g = 0; g < lanes; ++g) {
      const quat<T> q0 = g < m ? ops.q0(p0 + g) : identity_quat<T>();
      q[0][g] = q0.x, q[1][g] = q0.y, q[2][g] = q0.z, q[3][g] = q0.w;
    }
    for (index_t k0 = 0; k0 < ops.n; k0 += chunk) {
      const index_t kc = std::min(chunk, ops.n - k0);
      gather(ops, p0, m, k0, kc, h, d);
      factors(h, d, s);
      advance(s, q, kc);
      scatter(ops, p0, m, k0, kc, s);
    }
  }

  static inline __attribute__((always_inline)) void factors(rows* h, const rows* d, rows* s) {
    unsigned long_steps = 0;
    for (index_t k = 0; k < chunk; ++k)
      for (index_t g = 0; g < lanes; ++g) {
        const T half = T(0.5) * d[k][g];
        const vec3<T> hk(h[3 * k][g] * half, h[3 * k + 1][g] * half, h[3 * k + 2][g] * half);
        h[3 * k][g] = hk.x, h[3 * k + 1][g] = hk.y, h[3 * k + 2][g] = hk.z;
        long_steps |= unsigned(!path_factor<T>::short_step(hk, path_factor<T>::square_of(hk)));
      }
    if (long_steps)
      each_factor<true>(h, s);
    else
      each_factor<false>(h, s);
  }

  template <bool Mixed> static inline __attribute__((always_inline)) void each_factor(const rows* h, rows* s) {
    for (index_t k = 0; k < chunk; ++k)
      for (index_t g = 0; g < lanes; ++g) {
        const vec3<T> hk(h[3 * k][g], h[3 * k + 1][g], h[3 * k + 2][g]);
        quat<T> f;
        if constexpr (Mixed)
          f = path_factor<T>::mixed(hk);
        else
          f = path_factor<T>::series(hk, path_factor<T>::square_of(hk));
        s[4 * k][g] = f.x, s[4 * k + 1][g] = f.y, s[4 * k + 2][g] = f.z, s[4 * k + 3][g] = f.w;
      }
  }

  // The products of steps 0 .. kc − 1, in place of their factors; q becomes the last.
  static inline __attribute__((always_inline)) void advance(rows* s, rows* q, index_t kc) {
    for (index_t k = 0; k < kc; ++k) {
      rows* e = s + 4 * k;
      for (index_t g = 0; g < lanes; ++g) {
        const quat<T> f = make_quat(e[0][g], e[1][g], e[2][g], e[3][g]);
        const quat<T> before = make_quat(q[0][g], q[1][g], q[2][g], q[3][g]);
        const quat<T> after = Body ? before * f : f * before;
        e[0][g] = q[0][g] = after.x, e[1][g] = q[1][g] = after.y;
        e[2][g] = q[2][g] = after.z, e[3][g] = q[3][g] = after.w;
      }
    }
  }

  // Four rows of four paths' scalars (src[i] the row of path i) to four lanes of four
  // rows (dst[r][0..3]), and back: a 4×4 transpose in registers.
  typedef T quad __attribute__((vector_size(4 * sizeof(T))));
  static inline __attribute__((always_inline)) void transpose(quad* c, const quad* r) {
    const quad t0 = __builtin_shufflevector(r[0], r[1], 0, 4, 2, 6), t1 = __builtin_shufflevector(r[0], r[1], 1, 5, 3, 7);
    const quad t2 = __builtin_shufflevector(r[2], r[3], 0, 4, 2, 6), t3 = __builtin_shufflevector(r[2], r[3], 1, 5, 3, 7);
    c[0] = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
    c[1] = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
    c[2] = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
    c[3] = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
  }
  // count scalars (a multiple of 4) of paths g0 .. g0 + 3, from[i] the first of path i,
  // to rows[r][g0 .. g0 + 3].
  static inline __attribute__((always_inline)) void into_lanes(rows* to, index_t g0, const char* const* from, index_t count) {
    for (index_t r = 0; r < count; r += 4) {
      quad in[4], out[4];
      for (int i = 0; i < 4; ++i) std::memcpy(&in[i], from[i] + r * index_t(sizeof(T)), sizeof(quad));
      transpose(out, in);
      for (int i = 0; i < 4; ++i) std::memcpy(&to[r + i][g0], &out[i], sizeof(quad));
    }
  }
  static inline __attribute__((always_inline)) void out_of_lanes(char* const* to, const rows* from, index_t g0, index_t count) {
    for (index_t r = 0; r < count; r += 4) {
      quad in[4], out[4];
      for (int i = 0; i < 4; ++i) std::memcpy(&in[i], &from[r + i][g0], sizeof(quad));
      transpose(out, in);
      for (int i = 0; i < 4; ++i) std::memcpy(to[i] + r * index_t(sizeof(T)), &out[i], sizeof(quad));
    }
  }

  // ω and dt of steps k0 .. k0 + kc − 1 into rows; lanes past m and steps past kc are 0
  // (a factor of 1).
  static inline __attribute__((always_inline)) void gather(const operands& ops, index_t p0, index_t m, index_t k0,
                                                           index_t kc, rows* h, rows* d) {
    index_t g = 0;
    if (kc == chunk && ops.packed_omega()) {
      for (; g + 4 <= m; g += 4) {
        const char* from[4];
        for (int i = 0; i < 4; ++i) from[i] = ops.args[1] + (p0 + g + i) * ops.outer[1] + k0 * ops.core[1];
        into_lanes(h, g, from, 3 * chunk);
      }
    }
    for (index_t lane = g; lane < lanes; ++lane) {
      const sequence<vec3<T>> omega = ops.omega(lane < m ? p0 + lane : p0);
      for (index_t k = 0; k < chunk; ++k) {
        const vec3<T> w = lane < m && k < kc ? omega[k0 + k] : vec3<T>(T(0));
        h[3 * k][lane] = w.x, h[3 * k + 1][lane] = w.y, h[3 * k + 2][lane] = w.z;
      }
    }
    if (ops.outer[2] == 0) {  // one dt for every path (a shared or a scalar step)
      const sequence<T> dt = ops.dt(p0);
      for (index_t k = 0; k < chunk; ++k) {
        const T step = k < kc ? dt[k0 + k] : T(0);
        for (index_t lane = 0; lane < lanes; ++lane) d[k][lane] = lane < m ? step : T(0);
      }
      return;
    }
    g = 0;
    if (kc == chunk && ops.core[3] == index_t(sizeof(T))) {
      for (; g + 4 <= m; g += 4) {
        const char* from[4];
        for (int i = 0; i < 4; ++i) from[i] = ops.args[2] + (p0 + g + i) * ops.outer[2] + k0 * ops.core[3];
        into_lanes(d, g, from, chunk);
      }
    }
    for (index_t lane = g; lane < lanes; ++lane) {
      const sequence<T> dt = ops.dt(lane < m ? p0 + lane : p0);
      for (index_t k = 0; k < chunk; ++k) d[k][lane] = lane < m && k < kc ? dt[k0 + k] : T(0);
    }
  }

  static inline __attribute__((always_inline)) void scatter(const operands& ops, index_t p0, index_t m, index_t k0,
                                                            index_t kc, const rows* s) {
    index_t g = 0;
    if (kc == chunk && ops.packed_states()) {
      for (; g + 4 <= m; g += 4) {
        char* to[4];
        for (int i = 0; i < 4; ++i) to[i] = ops.args[3] + (p0 + g + i) * ops.outer[3] + k0 * ops.core[4];
        out_of_lanes(to, s, g, 4 * chunk);
      }
    }
    for (; g < m; ++g) {
      const sequence_out<quat<T>> states = ops.states(p0 + g);
      for (index_t k = 0; k < kc; ++k)
        states.set(k0 + k, make_quat(s[4 * k][g], s[4 * k + 1][g], s[4 * k + 2][g], s[4 * k + 3][g]));
    }
  }
};

}  // namespace quatkit::loops
