// Keyframe tracks, a block of queries at a time.
//
// One query alone (quatkit::track_slerp and kin) is a search for its segment and one
// interpolation; evaluated query by query, the interpolation runs as scalar code with
// the C library's scalar functions, several times slower than the vectorised loop of
// the interpolation's own ufunc. So the track ufuncs take each block of queries in
// three passes: locate every query and gather the keys around it (scalar: a search),
// interpolate the whole block through the segment ufunc's loop (adapters.hpp:
// vectorised, flags rechecked), then write each result, or the end key or NaN of a
// query that falls on no segment. A query's result is what the one-query kernel
// gives, up to the vector math's last bits, and never depends on its neighbours (the
// segment loop computes each element alike).
#pragma once

#include <algorithm>

#include "loops/adapters.hpp"
#include "loops/sequence.hpp"
#include "quatkit/interpolate.hpp"

namespace quatkit::loops {

// Sequence: the sequence_gufunc of the one-query kernel (it gives the signature, the
// operand counts and the scalar type); Segment: the interpolation kernel on the keys
// around a query and its local time, as registered for its own ufunc; Squad: whether
// it takes key, control, control, key (squad) or two keys (slerp, nlerp).
template <class Sequence, class Segment, bool Squad> struct track_gufunc : Sequence {
  using T = typename Sequence::scalar;
  static constexpr int keys_in = Squad ? 4 : 2;
  static constexpr int nargs = Squad ? 5 : 4;  // times, keys, [controls,] t, out
  static constexpr int t_arg = nargs - 2, out_arg = nargs - 1;
  // Core strides in steps[nargs:]: times (n); keys (n, 4); controls (n, 4); out (4).
  static constexpr int keys_core = 1, controls_core = 3, out_core = Squad ? 5 : 3;
  static constexpr index_t block = 256;
  static_assert(Sequence::nargs == nargs && Sequence::nout == 1);
  static_assert(gufunc<Segment>::nin == keys_in + 1 && gufunc<Segment>::nout == 1);

  // dims: outer, then n (the first core dimension of the signature "(n),(n,4),..."), 4.
  static void loop(char** args, const index_t* dims, const index_t* steps, void*) {
    const index_t n = dims[1];
    parallel_for(dims[0], block, [&](index_t begin, index_t end) {
      for (index_t k0 = begin; k0 < end; k0 += block) run_block(args, k0, std::min(block, end - k0), n, steps);
    });
  }

 private:
  static void put(T* rows, index_t j, const quat<T>& q) { layout<quat<T>>::store(rows + 4 * j, q); }

  static sequence<quat<T>> keys_of(char** args, index_t k, index_t n, const index_t* steps, int arg, int core) {
    return {args[arg] + k * steps[arg], n, steps[nargs + core], steps + nargs + core + 1};
  }

  static void run_block(char** args, index_t k0, index_t m, index_t n, const index_t* steps) {
    alignas(64) T around[keys_in][4 * block];  // the keys (and controls) around each query
    alignas(64) T local[block];
    alignas(64) T result[4 * block];
    track_position<T> at[block];

    for (index_t j = 0; j < m; ++j) {
      const index_t k = k0 + j;
      const sequence<T> times(args[0] + k * steps[0], n, steps[nargs], nullptr);
      at[j] = locate(times, n, get<T>(args[t_arg] + k * steps[t_arg]));
      if (at[j].place != track_place::segment) {
        // Placeholders the segment kernel evaluates without a flag; the result is replaced.
        for (auto& rows : around) put(rows, j, identity_quat<T>());
        local[j] = T(0);
        continue;
      }
      const index_t i = at[j].i;
      const sequence<quat<T>> keys = keys_of(args, k, n, steps, 1, keys_core);
      put(around[0], j, keys[i]);
      put(around[keys_in - 1], j, keys[i + 1]);
      if constexpr (Squad) {
        const sequence<quat<T>> controls = keys_of(args, k, n, steps, 2, controls_core);
        put(around[1], j, controls[i]);
        put(around[2], j, controls[i + 1]);
      }
      local[j] = at[j].u;
    }

    // The segment ufunc's own loop over the packed block: (4),...,(4),()->(4).
    char* segment_args[keys_in + 2];
    index_t segment_steps[2 * keys_in + 3];
    for (int a = 0; a < keys_in; ++a) {
      segment_args[a] = reinterpret_cast<char*>(around[a]);
      segment_steps[a] = 4 * sizeof(T);
      segment_steps[keys_in + 2 + a] = sizeof(T);
    }
    segment_args[keys_in] = reinterpret_cast<char*>(local), segment_steps[keys_in] = sizeof(T);
    segment_args[keys_in + 1] = reinterpret_cast<char*>(result), segment_steps[keys_in + 1] = 4 * sizeof(T);
    segment_steps[2 * keys_in + 2] = sizeof(T);
    const index_t count = m;
    gufunc<Segment>::loop(segment_args, &count, segment_steps, nullptr);

    for (index_t j = 0; j < m; ++j) {
      const index_t k = k0 + j;
      const quat<T> r = at[j].place == track_place::segment
                            ? layout<quat<T>>::load(result + 4 * j)
                            : off_segment(keys_of(args, k, n, steps, 1, keys_core), at[j]);
      item<quat<T>>::store(args[out_arg] + k * steps[out_arg], steps + nargs + out_core, r);
    }
  }
};

}  // namespace quatkit::loops
