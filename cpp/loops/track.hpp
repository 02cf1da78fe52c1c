// Keyframe tracks, a block of queries at a time.
//
// One query is a search for its segment (quatkit/track_search.hpp) and one
// interpolation on it; evaluated query by query, the interpolation would run as scalar
// code with the C library's scalar functions, several times slower than the
// vectorised loop of the interpolation's own ufunc. So the track ufuncs take each
// block of queries in three passes: locate every query and gather the keys around it
// (scalar: a search), interpolate the whole block through the segment ufunc's loop
// (adapters.hpp: vectorised, flags rechecked), then write each result, or the end key
// or NaN of a query that falls on no segment. A query's result is what the segment
// ufunc gives for its keys and local time, and never depends on its neighbours (the
// segment loop computes each element alike).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <type_traits>

#include "loops/adapters.hpp"
#include "loops/fp_flags.hpp"
#include "loops/sequence.hpp"
#include "quatkit/algebra.hpp"
#include "quatkit/track_search.hpp"

namespace quatkit::loops {

// Many queries into one track (interpolate's usual call: the times broadcast over the
// queries). There each query's own search for its segment costs more than its
// interpolation, mostly in mispredicted branches, so the loop first cuts the track's
// span into B equal buckets,
//   bucket_of(t) = min(⌊(t − t0) · scale⌋, B),  scale = B / (times[n − 1] − t0),
// and records for each bucket b first[b], the last key whose bucket is below b
// (clamped into [0, n − 2]). bucket_of is non-decreasing in t whatever its rounding (a
// rounded subtraction, a product with a positive number, truncation and the clamp all
// keep order), so the keys in buckets below t's come before t and those in buckets
// above it after t: t's segment lies in [first[b], first[b + 1]], a bracket of a key
// or two on a smoothly spaced track (find_segment_between). It is the segment
// find_segment finds, so u and the result are the same, bit for bit. One table per
// call, built before the queries are split over threads and only read by them.
//
// Built only over finite, strictly increasing times whose span and scale are finite
// (checked in the same pass); otherwise, or when memory is short, every query searches
// alone (search_alone). The build's arithmetic leaves no floating-point flag behind. A
// query's bucket_of can raise underflow alone (numpy ignores it by default), and only
// when (t − t0) · scale is below the smallest normal number, which makes the one-query
// search's fraction (t − t0) / span smaller still.

// The search through a built table: a few words, passed by value to the loops so that
// they stay in registers.
template <class T> struct table_search {
  // Locate a block's queries in a pass of their own, then gather their keys: with
  // nothing else in the loop, more of the searches' cache misses overlap.
  static constexpr bool apart = true;
  const std::uint32_t* first;
  T t0, scale;
  index_t buckets;

  // For t in [t0, times[n − 1]], where the product stays within rounding of B.
  index_t bucket_of(T t) const { return std::min(index_t((t - t0) * scale), buckets); }
  // bucket_of(t) for a t strictly inside the track, 0 for any other (NaN included).
  index_t bucket_inside(T t, T last) const { return std::isgreater(t, t0) && std::isless(t, last) ? bucket_of(t) : 0; }

  // The segment of a t with times[0] < t < times[n − 1], in bucket b = bucket_of(t).
  index_t find_in(const sequence<T>& times, T t, index_t b) const {
    return find_segment_between(times, t, first[b], first[b + 1]);
  }
  index_t find(const sequence<T>& times, T t) const { return find_in(times, t, bucket_of(t)); }
};

template <class T> class segment_table {
 public:
  segment_table(const sequence<T>& times, index_t n) {
    if (n < 2 || n >= max_keys) return;
    const T t0 = times[0], last = times[n - 1];
    if (!std::isfinite(t0) || !std::isfinite(last) || !std::isless(t0, last)) return;
    const int flags = fp_flags_raised();
    build(times, n, t0, last);
    fp_flags_clear(), fp_flags_raise(flags);
  }

  explicit operator bool() const { return first_ != nullptr; }
  table_search<T> search() const { return search_; }

 private:
  static constexpr index_t max_keys = index_t(1) << 31;  // first[] holds uint32
  // 16 MB at most: a longer track shares buckets between keys (and float32's product,
  // of 24 bits, would not tell many more buckets apart).
  static constexpr index_t max_buckets = index_t(1) << 22;

  void build(const sequence<T>& times, index_t n, T t0, T last) {
    const index_t buckets = std::min(n, max_buckets);
    const T span = last - t0, scale = T(buckets) / span;
    if (!std::isfinite(span) || !std::isfinite(scale) || !std::isgreater(scale, T(0))) return;
    std::unique_ptr<std::uint32_t[]> first(new (std::nothrow) std::uint32_t[buckets + 2]());
    if (!first) return;
    const table_search<T> search{first.get(), t0, scale, buckets};
    // Counts the keys of each bucket c in first[c + 1], then sums the counts up: first[b]
    // is then the number of keys in buckets below b, less one for the index of the last.
    // (Rather than filling the entries from key to key: no branch on the gaps.)
    ++first[1];  // key 0, in bucket 0
    T previous = t0;
    for (index_t i = 1; i < n; ++i) {
      const T t = times[i];
      if (!std::isless(previous, t) || !std::islessequal(t, last)) return;  // also NaN
      previous = t;
      ++first[search.bucket_of(t) + 1];
    }
    index_t below = 0;
    for (index_t b = 0; b <= buckets + 1; ++b) {
      below += first[b];
      first[b] = std::uint32_t(std::clamp<index_t>(below - 1, 0, n - 2));
    }
    first_ = std::move(first);
    search_ = search;
  }

  std::unique_ptr<std::uint32_t[]> first_;
  table_search<T> search_{};
};

// Each query searched alone, located and gathered in one pass (where each query has a
// track of its own, its keys follow its times).
template <class T> struct search_alone {
  static constexpr bool apart = false;
  index_t find(const sequence<T>& times, T t) const { return find_segment(times, t); }
};

// A table costs a pass over the keys and saves each query most of its search (a
// random query more than a sorted one, whose branches the one-query search
// predicts): it pays from n / 2 queries on a large track and from about 64 on a
// small one, which the one-query search crosses quickly. Below 16 keys that search
// takes a step or two from its guess and a table gains nothing (docs/performance.md).
inline bool worth_a_table(index_t queries, index_t n) { return n >= 16 && queries >= 64 && 2 * queries >= n; }

// The track's search for a call: through a table when one pays and can be built
// (one per call, shared by the threads), else each query alone; run(search) then
// evaluates every query with it.
template <class T, class Run> void with_track_search(char** args, const index_t* dims, const index_t* steps, int nargs, Run run) {
  const index_t n = dims[1];
  if (steps[0] == 0 && worth_a_table(dims[0], n)) {
    const segment_table<T> table(sequence<T>(args[0], n, steps[nargs], nullptr), n);
    if (table) return run(table.search());
  }
  run(search_alone<T>());
}

// The signature of a track ufunc, as a sequence kernel's: times, keys, for squad the
// control points, and the query time, to one quaternion. (n),(n,4),()->(4), or
// (n),(n,4),(n,4),()->(4).
template <class T, bool Squad>
using track_signature = std::conditional_t<Squad, quat<T> (*)(sequence<T>, sequence<quat<T>>, sequence<quat<T>>, T),
                                           quat<T> (*)(sequence<T>, sequence<quat<T>>, T)>;

// Segment: the interpolation kernel on the keys around a query and its local time, as
// registered for its own ufunc; Squad: whether it takes key, control, control, key
// (squad) or two keys (slerp, nlerp); EndKey: the result of a query held at an end of
// the track, from the key it holds (the unit rotation of that key). The base gives the
// signature, the operand counts and the scalar type.
template <class Segment, bool Squad, auto EndKey>
struct track_gufunc : sequence_signature<track_signature<typename gufunc<Segment>::scalar, Squad>> {
  using Sequence = sequence_signature<track_signature<typename gufunc<Segment>::scalar, Squad>>;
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
    with_track_search<T>(args, dims, steps, nargs, [&](auto search) { run(args, dims, steps, search); });
  }

 private:
  template <class Search> static void run(char** args, const index_t* dims, const index_t* steps, Search search) {
    const index_t n = dims[1];
    parallel_for(dims[0], block, [&](index_t begin, index_t end) {
      for (index_t k0 = begin; k0 < end; k0 += block) run_block(args, k0, std::min(block, end - k0), n, steps, search);
    });
  }

  // The result of a query that falls on no segment: NaN, or the end key it holds.
  static quat<T> off_segment(const sequence<quat<T>>& keys, track_place place, index_t i) {
    return place == track_place::none ? nan_quat<T>() : EndKey(keys[i]);
  }

  static sequence<quat<T>> keys_of(char** args, index_t k, index_t n, const index_t* steps, int arg, int core) {
    return {args[arg] + k * steps[arg], n, steps[nargs + core], steps + nargs + core + 1};
  }

  // Keys (n, 4) whose rows are packed quaternions, the usual layout: a row is then one
  // 4-scalar copy rather than four strided loads.
  static bool packed_rows(const index_t* steps, int core) {
    return steps[nargs + core] == index_t(4 * sizeof(T)) && steps[nargs + core + 1] == index_t(sizeof(T));
  }
  // The keys, and for squad the controls, all as packed rows.
  static bool packed_keys(const index_t* steps) {
    return packed_rows(steps, keys_core) && (!Squad || packed_rows(steps, controls_core));
  }

  // Where each query of a block falls, as three arrays: place, key (the segment, or
  // the end key held), and local[j], the segment's local time u (0 off a segment).
  struct positions {
    track_place place[block];
    index_t key[block];
    alignas(64) T local[block];
  };

  // Each query searched alone: its own track's times (a call with one track per query).
  template <class Search>
  static void locate_alone(char** args, index_t k0, index_t m, index_t n, const index_t* steps, const Search& search,
                           positions& at) {
    const char* t_at = args[t_arg] + k0 * steps[t_arg];
    for (index_t j = 0; j < m; ++j) {
      const sequence<T> times(args[0] + (k0 + j) * steps[0], n, steps[nargs], nullptr);
      const track_position<T> p =
          locate(times, n, get<T>(t_at + j * steps[t_arg]), [&](T t) { return search.find(times, t); });
      at.place[j] = p.place, at.key[j] = p.i, at.local[j] = p.u;
    }
  }

  // One track shared by the block's queries (steps[0] == 0), read from memory in
  // dependent steps: the table entry of each query's bucket, then the times of its
  // bracket, then the keys of its segment. Each pass prefetches what the next one
  // reads, so the block's cache misses overlap instead of following one another.
  // A query strictly inside the track gets its segment i = find_in and
  //   u = (t − times[i]) / (times[i + 1] − times[i]),
  // locate's place, segment and u, bit for bit; the quotients are taken in a pass of
  // their own (a vector loop), the others' as 0 / 1, which raises no flag.
  template <class Search>
  static void locate_shared(char** args, index_t k0, index_t m, index_t n, const index_t* steps, const Search& search,
                            positions& at) {
    const sequence<T> times(args[0], n, steps[nargs], nullptr);
    const T first_time = times[0], last_time = times[n - 1];
    const char* t_at = args[t_arg] + k0 * steps[t_arg];
    alignas(64) T when[block], since[block], span[block];
    index_t bucket[block];
    for (index_t j = 0; j < m; ++j) {
      when[j] = get<T>(t_at + j * steps[t_arg]);
      bucket[j] = search.bucket_inside(when[j], last_time);
      __builtin_prefetch(search.first + bucket[j]);
    }
    for (index_t j = 0; j < m; ++j) __builtin_prefetch(times.address(search.first[bucket[j]]));
    const bool packed = packed_keys(steps);
    for (index_t j = 0; j < m; ++j) {
      const T t = when[j];
      if (std::isgreater(t, first_time) && std::isless(t, last_time)) {
        const index_t i = search.find_in(times, t, bucket[j]);
        const T t0 = times[i];
        at.place[j] = track_place::segment, at.key[j] = i;
        since[j] = t - t0, span[j] = times[i + 1] - t0;
        if (packed) {
          // Rows i and i + 1: 8 scalars from the first, on a line or two.
          const char* row = keys_of(args, k0 + j, n, steps, 1, keys_core).address(i);
          __builtin_prefetch(row), __builtin_prefetch(row + 8 * sizeof(T) - 1);
          if constexpr (Squad) {
            const char* control = keys_of(args, k0 + j, n, steps, 2, controls_core).address(i);
            __builtin_prefetch(control), __builtin_prefetch(control + 8 * sizeof(T) - 1);
          }
        }
      } else {  // locate's place and key off the track (no search)
        const track_position<T> p = locate(times, n, t, [](T) { return index_t(0); });
        at.place[j] = p.place, at.key[j] = p.i;
        since[j] = T(0), span[j] = T(1);
      }
    }
    for (index_t j = 0; j < m; ++j) at.local[j] = since[j] / span[j];
  }

  // The keys (and controls) around each query as packed rows, for the segment loop:
  // around[0] = keys[i], around[keys_in − 1] = keys[i + 1], for squad around[1] =
  // controls[i], around[2] = controls[i + 1]. A query off a segment gets unit
  // quaternions there, which the segment kernel evaluates without a flag, and its own
  // result in held (row j), read now: before the block's results are written (an out=
  // over the keys themselves).
  static void gather(char** args, index_t k0, index_t m, index_t n, const index_t* steps, const positions& at,
                     T (&around)[keys_in][4 * block], T* held) {
    constexpr index_t row = 4 * sizeof(T);
    const bool packed = packed_keys(steps);
    for (index_t j = 0; j < m; ++j) {
      const index_t k = k0 + j, i = at.key[j];
      if (at.place[j] != track_place::segment) {
        for (auto& rows : around) layout<quat<T>>::store(rows + 4 * j, identity_quat<T>());
        layout<quat<T>>::store(held + 4 * j, off_segment(keys_of(args, k, n, steps, 1, keys_core), at.place[j], i));
      } else if (packed) {
        const char* key = keys_of(args, k, n, steps, 1, keys_core).address(i);
        std::memcpy(around[0] + 4 * j, key, row), std::memcpy(around[keys_in - 1] + 4 * j, key + row, row);
        if constexpr (Squad) {
          const char* control = keys_of(args, k, n, steps, 2, controls_core).address(i);
          std::memcpy(around[1] + 4 * j, control, row), std::memcpy(around[2] + 4 * j, control + row, row);
        }
      } else {
        const sequence<quat<T>> keys = keys_of(args, k, n, steps, 1, keys_core);
        layout<quat<T>>::store(around[0] + 4 * j, keys[i]);
        layout<quat<T>>::store(around[keys_in - 1] + 4 * j, keys[i + 1]);
        if constexpr (Squad) {
          const sequence<quat<T>> controls = keys_of(args, k, n, steps, 2, controls_core);
          layout<quat<T>>::store(around[1] + 4 * j, controls[i]);
          layout<quat<T>>::store(around[2] + 4 * j, controls[i + 1]);
        }
      }
    }
  }

  template <class Search>
  static void run_block(char** args, index_t k0, index_t m, index_t n, const index_t* steps, Search search) {
    alignas(64) T around[keys_in][4 * block];  // the keys (and controls) around each query
    alignas(64) T result[4 * block];
    alignas(64) T held[4 * block];  // the results of the queries off a segment
    positions at;
    if constexpr (Search::apart)
      locate_shared(args, k0, m, n, steps, search, at);
    else
      locate_alone(args, k0, m, n, steps, search, at);
    gather(args, k0, m, n, steps, at, around, held);

    // The segment ufunc's own loop over the packed block: (4),...,(4),()->(4), written
    // straight into a packed output (else into `result`, then stored row by row), after
    // which the queries off a segment get theirs (held).
    char* const out = args[out_arg] + k0 * steps[out_arg];
    const index_t out_step = steps[out_arg], out_inner = steps[nargs + out_core];
    const bool direct = out_step == index_t(4 * sizeof(T)) && out_inner == index_t(sizeof(T)) &&
                        reinterpret_cast<std::uintptr_t>(out) % sizeof(T) == 0;
    char* segment_args[keys_in + 2];
    index_t segment_steps[2 * keys_in + 3];
    for (int a = 0; a < keys_in; ++a) {
      segment_args[a] = reinterpret_cast<char*>(around[a]);
      segment_steps[a] = 4 * sizeof(T);
      segment_steps[keys_in + 2 + a] = sizeof(T);
    }
    segment_args[keys_in] = reinterpret_cast<char*>(at.local), segment_steps[keys_in] = sizeof(T);
    segment_args[keys_in + 1] = direct ? out : reinterpret_cast<char*>(result);
    segment_steps[keys_in + 1] = 4 * sizeof(T);
    segment_steps[2 * keys_in + 2] = sizeof(T);
    const index_t count = m;
    gufunc<Segment>::loop(segment_args, &count, segment_steps, nullptr);

    for (index_t j = 0; j < m; ++j) {
      const bool on_segment = at.place[j] == track_place::segment;
      if (direct && on_segment) continue;
      const quat<T> r = layout<quat<T>>::load((on_segment ? result : held) + 4 * j);
      strided<quat<T>>::store(out + j * out_step, steps + nargs + out_core, r);
    }
  }
};

// A keyframe track of poses: times (n), rotation keys (n, 4) and translation keys
// (n, 3), and the query time, to a pose: "(n),(n,4),(n,3),()->(4),(3)". track_gufunc's
// passes for a pose segment kernel (sclerp, slerp_and_lerp: (4),(3),(4),(3),()->(4),(3)):
// each block of queries located by the same search and table (locate), the keys
// around each gathered, the block evaluated through the segment ufunc's own loop, and
// each pose written, or for a query held at an end the key's unit rotation and its
// translation, for a NaN query or an empty track NaN. A query's result is what the
// segment ufunc gives for its keys and local time.
template <class Segment> struct pose_track_gufunc {
  using T = typename gufunc<Segment>::scalar;
  using scalar = T;
  static constexpr int nin = 4, nout = 2, nargs = 6;
  // Core strides in steps[nargs:]: times (n); q keys (n, 4); t keys (n, 3); q out (4); t out (3).
  static constexpr int q_core = 1, t_core = 3, q_out_core = 5, t_out_core = 6;
  static constexpr index_t block = 256;
  static_assert(gufunc<Segment>::nin == 5 && gufunc<Segment>::nout == 2);
  static std::string signature() { return "(n),(n,4),(n,3),()->(4),(3)"; }

  static void loop(char** args, const index_t* dims, const index_t* steps, void*) {
    with_track_search<T>(args, dims, steps, nargs, [&](auto search) {
      const index_t n = dims[1];
      parallel_for(dims[0], block, [&](index_t begin, index_t end) {
        for (index_t k0 = begin; k0 < end; k0 += block) run_block(args, k0, std::min(block, end - k0), n, steps, search);
      });
    });
  }

 private:
  template <class V> static sequence<V> keys_of(char** args, index_t k, index_t n, const index_t* steps, int arg, int core) {
    return {args[arg] + k * steps[arg], n, steps[nargs + core], steps + nargs + core + 1};
  }

  template <class Search>
  static void run_block(char** args, index_t k0, index_t m, index_t n, const index_t* steps, Search search) {
    alignas(64) T q_around[2][4 * block];  // the keys around each query: q[i], q[i + 1]; t[i], t[i + 1]
    alignas(64) T t_around[2][3 * block];
    alignas(64) T local[block];
    alignas(64) T q_result[4 * block];
    alignas(64) T t_result[3 * block];
    track_position<T> at[block];

    for (index_t j = 0; j < m; ++j) {
      const index_t k = k0 + j;
      const sequence<T> times(args[0] + k * steps[0], n, steps[nargs], nullptr);
      at[j] = locate(times, n, get<T>(args[3] + k * steps[3]), [&](T u) { return search.find(times, u); });
    }
    for (index_t j = 0; j < m; ++j) {
      const index_t k = k0 + j;
      const bool on_segment = at[j].place == track_place::segment;
      // Off a segment: placeholders the segment kernel evaluates without a flag; the result is replaced.
      const sequence<quat<T>> q = keys_of<quat<T>>(args, k, n, steps, 1, q_core);
      const sequence<vec3<T>> t = keys_of<vec3<T>>(args, k, n, steps, 2, t_core);
      for (int side = 0; side < 2; ++side) {
        layout<quat<T>>::store(q_around[side] + 4 * j, on_segment ? q[at[j].i + side] : identity_quat<T>());
        layout<vec3<T>>::store(t_around[side] + 3 * j, on_segment ? t[at[j].i + side] : vec3<T>(T(0)));
      }
      local[j] = on_segment ? at[j].u : T(0);
    }

    // The segment ufunc's own loop over the packed block: (4),(3),(4),(3),()->(4),(3).
    char* segment_args[7] = {reinterpret_cast<char*>(q_around[0]), reinterpret_cast<char*>(t_around[0]),
                             reinterpret_cast<char*>(q_around[1]), reinterpret_cast<char*>(t_around[1]),
                             reinterpret_cast<char*>(local),       reinterpret_cast<char*>(q_result),
                             reinterpret_cast<char*>(t_result)};
    constexpr index_t e = sizeof(T);
    // Outer strides of the 7 operands, then the core stride of each core dimension (none for u).
    const index_t segment_steps[13] = {4 * e, 3 * e, 4 * e, 3 * e, e, 4 * e, 3 * e, e, e, e, e, e, e};
    const index_t count = m;
    gufunc<Segment>::loop(segment_args, &count, segment_steps, nullptr);

    for (index_t j = 0; j < m; ++j) {
      const index_t k = k0 + j;
      quat<T> rq = layout<quat<T>>::load(q_result + 4 * j);
      vec3<T> rt = layout<vec3<T>>::load(t_result + 3 * j);
      if (at[j].place == track_place::none) {
        rq = nan_quat<T>(), rt = nan_vec3<T>();
      } else if (at[j].place != track_place::segment) {
        rq = normalize(keys_of<quat<T>>(args, k, n, steps, 1, q_core)[at[j].i]);
        rt = keys_of<vec3<T>>(args, k, n, steps, 2, t_core)[at[j].i];
      }
      strided<quat<T>>::store(args[4] + k * steps[4], steps + nargs + q_out_core, rq);
      strided<vec3<T>>::store(args[5] + k * steps[5], steps + nargs + t_out_core, rt);
    }
  }
};

}  // namespace quatkit::loops
