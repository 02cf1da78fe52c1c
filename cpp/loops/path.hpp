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
#include <memory>
#include <new>

#include "loops/adapters.hpp"
#include "loops/fp_flags.hpp"
#include "loops/pool.hpp"
#include "loops/sequence.hpp"
#include "loops/transpose.hpp"
#include "quatkit/motion.hpp"

namespace quatkit::loops {

template <class T, bool Body>
struct path_gufunc : sequence_signature<void (*)(quat<T>, sequence<vec3<T>>, sequence<T>, sequence_out<quat<T>>)> {
  using base = sequence_signature<void (*)(quat<T>, sequence<vec3<T>>, sequence<T>, sequence_out<quat<T>>)>;
  using scalar = T;
  // Paths per group: two to four vectors of each of AVX-512 and AVX2, enough independent
  // products to hide one product's latency; a call of few paths takes groups of one
  // AVX2 vector instead (the lanes of an empty path cost as much as a path's). Steps per
  // chunk: the buffers fit in L1.
  static constexpr index_t lanes = 128 / sizeof(T), narrow_lanes = 32 / sizeof(T);
  static constexpr index_t chunk = 16, prefetch_chunks = 4;
  static_assert(narrow_lanes % 4 == 0 && chunk % 4 == 0);

  // The ufunc's arguments: q0 (4), omega (n, 3), dt (n), states (n, 4); outer strides,
  // then the core strides q0: 4; omega: n, 3; dt: n; states: n, 4.
  struct operands {
    char* const* args;
    const index_t* outer;
    const index_t* core;
    index_t n;
    bool stream;  // states written past the cache (a large output, packed)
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
    const index_t paths = dims[0], n = dims[n_index];
    operands ops{args, steps, steps + base::nargs, n, false};
    ops.stream = ops.packed_states() && paths * n * index_t(4 * sizeof(T)) > stream_threshold_bytes;
    parallel_for(paths, 64, [&](index_t begin, index_t end) {
      for (index_t p = begin; p < end;) {
        const index_t m = std::min(lanes, end - p);
        if (2 * m > lanes) {
          run_group<lanes>(ops, p, m);
        } else {
          run_group<narrow_lanes>(ops, p, std::min(narrow_lanes, m));
        }
        p += 2 * m > lanes ? m : std::min(narrow_lanes, m);
      }
      if (ops.stream) stream_fence();
    });
  }

 private:
  template <index_t L> static void run_group(const operands& ops, index_t p0, index_t m) {
    const int before = fp_flags_raised();
    if (before) fp_flags_clear();
    group<L>::fast(ops, p0, m);
    const int raised = fp_flags_raised() ? recheck(ops, p0, m) : 0;
    if (before | raised) fp_flags_raise(before | raised);
  }

  // Each path of the group through the exact loop; the states of those that raise a
  // flag there replace the vectorised ones. Returns the flags raised, and leaves none.
  static int recheck(const operands& ops, index_t p0, index_t m) {
    if (ops.stream) stream_fence();  // the streamed states land before they are replaced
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

  // Four rows of four paths' scalars to four lanes of four rows, and back (transpose.hpp).
  // Loaded and stored as whole vectors at the scalar's alignment (quad_memory), never
  // through a copy on the stack: a vector read back from two half-width stores (as the
  // AVX2 clone's tuning splits unaligned copies) waits on a failed store forwarding.
  typedef T quad __attribute__((vector_size(4 * sizeof(T))));
  typedef T quad_memory __attribute__((vector_size(4 * sizeof(T)), aligned(sizeof(T)), may_alias));

  // a ⊗ b as GLM's operator* computes it (algebra.hpp's multiply, the exact loop's),
  // term for term in the same order, so the same bits; written out because GCC leaves
  // GLM's float product out of line in the vectorised loop.
  static inline __attribute__((always_inline)) quat<T> product(const quat<T>& a, const quat<T>& b) {
    return make_quat(a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z,
                     a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z);
  }

  // A group of L paths. Its buffers hold one array per component, step k of lane g at
  // k L + g: the factors' loop runs over them flat, so that a clone computes every
  // element with one vector width (libmvec's variants differ in the last bits).
  template <index_t L> struct group {
    static constexpr index_t size = chunk * L;
    using column = T[size];
    // Row r of scalars of C components a step (r = C k + c): component c, step k.
    template <int C> static T* row(column* a, index_t r) { return a[r % C] + (r / C) * L; }
    template <int C> static const T* row(const column* a, index_t r) { return a[r % C] + (r / C) * L; }

    QUATKIT_FAST_LOOP static void fast(const operands& ops, index_t p0, index_t m) {
      alignas(64) column h[3];  // ω, then h = ω dt / 2
      alignas(64) column d[1];  // dt
      alignas(64) column s[4];  // the factors, then the states
      alignas(64) T q[4][L];    // the state before the chunk
      for (index_t g = 0; g < L; ++g) {
        const quat<T> q0 = g < m ? ops.q0(p0 + g) : identity_quat<T>();
        q[0][g] = q0.x, q[1][g] = q0.y, q[2][g] = q0.z, q[3][g] = q0.w;
      }
      for (index_t k0 = 0; k0 < ops.n; k0 += chunk) {
        const index_t kc = std::min(chunk, ops.n - k0);
        gather(ops, p0, m, k0, kc, h, d);
        factors(h, d[0], s);
        advance(s, q, kc);
        scatter(ops, p0, m, k0, kc, s);
      }
    }

    static inline __attribute__((always_inline)) void factors(column* h, const column& d, column* s) {
      alignas(64) column h2;
      unsigned long_steps = 0;
      for (index_t i = 0; i < size; ++i) {
        const T half = T(0.5) * d[i];
        const vec3<T> hi(h[0][i] * half, h[1][i] * half, h[2][i] * half);
        h[0][i] = hi.x, h[1][i] = hi.y, h[2][i] = hi.z;
        h2[i] = path_factor<T>::square_of(hi);
        long_steps |= unsigned(!path_factor<T>::short_step(hi, h2[i]));
      }
      if (long_steps)
        each_factor<true>(h, h2, s);
      else
        each_factor<false>(h, h2, s);
    }

    template <bool Mixed>
    static inline __attribute__((always_inline)) void each_factor(const column* h, const column& h2, column* s) {
      for (index_t i = 0; i < size; ++i) {
        const vec3<T> hi(h[0][i], h[1][i], h[2][i]);
        quat<T> f;
        if constexpr (Mixed)
          f = path_factor<T>::mixed(hi);
        else
          f = path_factor<T>::series(hi, h2[i]);
        s[0][i] = f.x, s[1][i] = f.y, s[2][i] = f.z, s[3][i] = f.w;
      }
    }

    // The products of steps 0 .. kc − 1, in place of their factors; q becomes the last.
    static inline __attribute__((always_inline)) void advance(column* s, T (*q)[L], index_t kc) {
      for (index_t k = 0; k < kc; ++k)
        for (index_t g = 0; g < L; ++g) {
          const index_t i = k * L + g;
          const quat<T> f = make_quat(s[0][i], s[1][i], s[2][i], s[3][i]);
          const quat<T> before = make_quat(q[0][g], q[1][g], q[2][g], q[3][g]);
          const quat<T> after = Body ? product(before, f) : product(f, before);
          s[0][i] = q[0][g] = after.x, s[1][i] = q[1][g] = after.y;
          s[2][i] = q[2][g] = after.z, s[3][i] = q[3][g] = after.w;
        }
    }

    // count scalars (a multiple of 4) of paths g0 .. g0 + 3, from[i] the first of path i,
    // to lanes g0 .. g0 + 3 of rows 0 .. count − 1 of `to` (C components a step), and back.
    template <int C>
    static inline __attribute__((always_inline)) void into_lanes(column* to, index_t g0, const char* const* from, index_t count) {
      for (index_t r = 0; r < count; r += 4) {
        quad in[4], out[4];
        for (int i = 0; i < 4; ++i) in[i] = *reinterpret_cast<const quad_memory*>(from[i] + r * index_t(sizeof(T)));
        transpose::square4(out, in);
        for (int i = 0; i < 4; ++i) *reinterpret_cast<quad_memory*>(row<C>(to, r + i) + g0) = out[i];
      }
    }
    template <int C>
    static inline __attribute__((always_inline)) void out_of_lanes(char* const* to, const column* from, index_t g0, index_t count) {
      for (index_t r = 0; r < count; r += 4) {
        quad in[4], out[4];
        for (int i = 0; i < 4; ++i) in[i] = *reinterpret_cast<const quad_memory*>(row<C>(from, r + i) + g0);
        transpose::square4(out, in);
        for (int i = 0; i < 4; ++i) *reinterpret_cast<quad_memory*>(to[i] + r * index_t(sizeof(T))) = out[i];
      }
    }

    // ω and dt of steps k0 .. k0 + kc − 1; lanes past m and steps past kc are 0 (a factor of 1).
    static inline __attribute__((always_inline)) void gather(const operands& ops, index_t p0, index_t m, index_t k0,
                                                             index_t kc, column* h, column* d) {
      index_t g = 0;
      if (kc == chunk && ops.packed_omega()) {
        for (; g + 4 <= m; g += 4) {
          const char* from[4];
          for (int i = 0; i < 4; ++i) from[i] = ops.args[1] + (p0 + g + i) * ops.outer[1] + k0 * ops.core[1];
          into_lanes<3>(h, g, from, 3 * chunk);
          // The group reads as many streams as it has paths, more than the hardware
          // prefetchers follow: each path's ω a few chunks ahead is asked for here.
          if (k0 + (prefetch_chunks + 1) * chunk <= ops.n)
            for (int i = 0; i < 4; ++i)
              for (index_t b = 0; b < index_t(3 * chunk * sizeof(T)); b += 64)
                __builtin_prefetch(from[i] + prefetch_chunks * chunk * ops.core[1] + b);
        }
      }
      for (index_t lane = g; lane < L; ++lane) {
        const sequence<vec3<T>> omega = ops.omega(lane < m ? p0 + lane : p0);
        for (index_t k = 0; k < chunk; ++k) {
          const vec3<T> w = lane < m && k < kc ? omega[k0 + k] : vec3<T>(T(0));
          h[0][k * L + lane] = w.x, h[1][k * L + lane] = w.y, h[2][k * L + lane] = w.z;
        }
      }
      if (ops.outer[2] == 0) {  // one dt for every path (a shared or a scalar step)
        const sequence<T> dt = ops.dt(p0);
        for (index_t k = 0; k < chunk; ++k) {
          const T step = k < kc ? dt[k0 + k] : T(0);
          for (index_t lane = 0; lane < L; ++lane) d[0][k * L + lane] = lane < m ? step : T(0);
        }
        return;
      }
      g = 0;
      if (kc == chunk && ops.core[3] == index_t(sizeof(T))) {
        for (; g + 4 <= m; g += 4) {
          const char* from[4];
          for (int i = 0; i < 4; ++i) from[i] = ops.args[2] + (p0 + g + i) * ops.outer[2] + k0 * ops.core[3];
          into_lanes<1>(d, g, from, chunk);
        }
      }
      for (index_t lane = g; lane < L; ++lane) {
        const sequence<T> dt = ops.dt(lane < m ? p0 + lane : p0);
        for (index_t k = 0; k < chunk; ++k) d[0][k * L + lane] = lane < m && k < kc ? dt[k0 + k] : T(0);
      }
    }

    static inline __attribute__((always_inline)) void scatter(const operands& ops, index_t p0, index_t m, index_t k0,
                                                              index_t kc, const column* s) {
      index_t g = 0;
      if (kc == chunk && ops.packed_states()) {
        for (; g + 4 <= m; g += 4) {
          char* to[4];
          for (int i = 0; i < 4; ++i) to[i] = ops.args[3] + (p0 + g + i) * ops.outer[3] + k0 * ops.core[4];
          if (!ops.stream) {
            out_of_lanes<4>(to, s, g, 4 * chunk);
            continue;
          }
          alignas(64) T rows[4][4 * chunk];  // the four paths' states, then streamed to theirs
          char* const rows_of[4] = {reinterpret_cast<char*>(rows[0]), reinterpret_cast<char*>(rows[1]),
                                    reinterpret_cast<char*>(rows[2]), reinterpret_cast<char*>(rows[3])};
          out_of_lanes<4>(rows_of, s, g, 4 * chunk);
          for (int i = 0; i < 4; ++i) stream_copy(reinterpret_cast<T*>(to[i]), rows[i], 4 * chunk);
        }
      }
      for (; g < m; ++g) {
        const sequence_out<quat<T>> states = ops.states(p0 + g);
        for (index_t k = 0; k < kc; ++k) {
          const index_t i = k * L + g;
          states.set(k0 + k, make_quat(s[0][i], s[1][i], s[2][i], s[3][i]));
        }
      }
    }
  };
};

}  // namespace quatkit::loops
