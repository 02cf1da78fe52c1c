// Rows to columns and back for the fast loop's chunks (adapters.hpp, `columns`):
// elements of 3, 4 or (float64) 9 scalars, one after another, to one array per
// component.
//
// GCC vectorises the plain loop `cols[c * stride + k] = rows[k * S + c]` with
// element-wise inserts and extracts, which in the AVX2 clone cost as much as a
// memory-bound kernel's whole budget. The shuffles below move whole vectors: 4 or 8
// rows are loaded as S vectors, recombined with shuffles that stay mostly within
// 128-bit lanes, and stored as S columns. They are moves only, so results do not
// change.
//
// The shuffles are written with GCC's generic vectors, which compile for any target,
// but only the vector clones of the fast loop take them: on baseline x86-64 the 256-bit
// vectors are split into SSE halves and come out slower than the plain loop. The AVX2
// clone takes the 256-bit steps; the AVX-512 clone takes 512-bit steps for quaternions
// (wide_step) and keeps the plain loop for the rest.
#pragma once

#include <type_traits>
#include <utility>

#include "loops/layout.hpp"

namespace quatkit::loops::transpose {

// Four vectors of four lanes (any scalar type, V a generic vector of 4 lanes), as the
// rows of a 4×4 block, to the block's four columns: 2×2 blocks within each pair of
// rows, then the pairs' halves. Eight shuffles; its own inverse.
template <class V> inline __attribute__((always_inline)) void square4(V* c, const V* r) {
  const V t0 = __builtin_shufflevector(r[0], r[1], 0, 4, 2, 6), t1 = __builtin_shufflevector(r[0], r[1], 1, 5, 3, 7);
  const V t2 = __builtin_shufflevector(r[2], r[3], 0, 4, 2, 6), t3 = __builtin_shufflevector(r[2], r[3], 1, 5, 3, 7);
  c[0] = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
  c[1] = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
  c[2] = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
  c[3] = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
}

// Where the fast loop has an AVX2 clone (adapters.hpp: GCC on x86-64).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(QUATKIT_NO_CLONES) && \
    defined(__has_builtin)
#if __has_builtin(__builtin_shufflevector)
#define QUATKIT_SHUFFLED_TRANSPOSE 1
#endif
#endif

#if defined(QUATKIT_SHUFFLED_TRANSPOSE)

// True where the fast loop's AVX2 clone (x86-64-v3: AVX2 with FMA) is the one that
// runs (see adapters.hpp, QUATKIT_FAST_LOOP): the resolver's own tests. Read once at load.
inline const bool shuffles = [] {
  __builtin_cpu_init();  // static initialisers may run before libgcc's own
#if defined(QUATKIT_NO_AVX512)
  return __builtin_cpu_supports("x86-64-v3") != 0;
#else
  return __builtin_cpu_supports("x86-64-v3") && !__builtin_cpu_supports("avx512f");
#endif
}();

// True where the AVX-512 clone runs: it takes the 512-bit steps for quaternions
// (wide_step below) and the plain loop for the rest.
inline const bool wide_shuffles = [] {
  __builtin_cpu_init();
#if defined(QUATKIT_NO_AVX512)
  return false;
#else
  return __builtin_cpu_supports("avx512f") != 0;
#endif
}();

typedef double f64x4 __attribute__((vector_size(32)));
typedef float f32x8 __attribute__((vector_size(32)));
typedef double f64x8 __attribute__((vector_size(64)));
typedef float f32x16 __attribute__((vector_size(64)));

// The 256-bit vector of a scalar type.
template <class T> struct vector_of;
template <> struct vector_of<double> {
  using type = f64x4;
};
template <> struct vector_of<float> {
  using type = f32x8;
};

// For loads and stores: the vector V at its scalar's alignment, allowed to alias the
// scalar arrays it is read from and written to.
template <class V> struct memory_of {
  using scalar = std::remove_reference_t<decltype(V{}[0])>;
  typedef scalar type __attribute__((vector_size(sizeof(V)), aligned(sizeof(scalar)), may_alias));
};

// One step: `width` rows in S vectors (r) to S column vectors (c), and back.
// Shuffle indices count the first operand's lanes 0..width-1, the second's after.
template <class T, int S> struct step;

template <> struct step<double, 4> {
  static constexpr int width = 4;
  static inline __attribute__((always_inline)) void to_columns(f64x4* c, const f64x4* r) { square4(c, r); }
  static inline __attribute__((always_inline)) void to_rows(f64x4* r, const f64x4* c) { square4(r, c); }
};

template <> struct step<double, 3> {
  static constexpr int width = 4;
  // Rows r0 = [x0 y0 z0 x1], r1 = [y1 z1 x2 y2], r2 = [z2 x3 y3 z3]: each column takes
  // one lane from each row by blends, then one permutation puts them in order.
  static inline __attribute__((always_inline)) void to_columns(f64x4* c, const f64x4* r) {
    const f64x4 x = __builtin_shufflevector(__builtin_shufflevector(r[0], r[1], 0, 1, 6, 3), r[2], 0, 5, 2, 3);  // x0 x3 x2 x1
    const f64x4 y = __builtin_shufflevector(__builtin_shufflevector(r[0], r[1], 4, 1, 2, 7), r[2], 0, 1, 6, 3);  // y1 y0 y3 y2
    const f64x4 z = __builtin_shufflevector(__builtin_shufflevector(r[0], r[1], 0, 5, 2, 3), r[2], 4, 1, 2, 7);  // z2 z1 z0 z3
    c[0] = __builtin_shufflevector(x, x, 0, 3, 2, 1);
    c[1] = __builtin_shufflevector(y, y, 1, 0, 3, 2);
    c[2] = __builtin_shufflevector(z, z, 2, 1, 0, 3);
  }
  static inline __attribute__((always_inline)) void to_rows(f64x4* r, const f64x4* c) {
    const f64x4 x = c[0], y = c[1], z = c[2];
    r[0] = __builtin_shufflevector(__builtin_shufflevector(x, y, 0, 4, -1, 1), z, 0, 1, 4, 3);
    r[1] = __builtin_shufflevector(__builtin_shufflevector(x, y, 5, -1, 2, 6), z, 0, 5, 2, 3);
    r[2] = __builtin_shufflevector(__builtin_shufflevector(x, y, -1, 3, 7, -1), z, 6, 1, 2, 7);
  }
};

template <> struct step<float, 4> {
  static constexpr int width = 8;
  // Rows hold two elements each ([e0 | e1], [e2 | e3], ...): the 128-bit halves are
  // regrouped first ([e0 | e4], [e1 | e5], ...), then each half is a 4×4 transpose.
  static inline __attribute__((always_inline)) void to_columns(f32x8* c, const f32x8* r) {
    const f32x8 halves[4] = {__builtin_shufflevector(r[0], r[2], 0, 1, 2, 3, 8, 9, 10, 11),
                             __builtin_shufflevector(r[0], r[2], 4, 5, 6, 7, 12, 13, 14, 15),
                             __builtin_shufflevector(r[1], r[3], 0, 1, 2, 3, 8, 9, 10, 11),
                             __builtin_shufflevector(r[1], r[3], 4, 5, 6, 7, 12, 13, 14, 15)};
    in_halves(c, halves);
  }
  static inline __attribute__((always_inline)) void to_rows(f32x8* r, const f32x8* c) {
    f32x8 o[4];
    in_halves(o, c);  // [e0 | e4], [e1 | e5], [e2 | e6], [e3 | e7]
    r[0] = __builtin_shufflevector(o[0], o[1], 0, 1, 2, 3, 8, 9, 10, 11);
    r[1] = __builtin_shufflevector(o[2], o[3], 0, 1, 2, 3, 8, 9, 10, 11);
    r[2] = __builtin_shufflevector(o[0], o[1], 4, 5, 6, 7, 12, 13, 14, 15);
    r[3] = __builtin_shufflevector(o[2], o[3], 4, 5, 6, 7, 12, 13, 14, 15);
  }

 private:
  // A 4×4 transpose within each 128-bit half of v[0..3].
  static inline __attribute__((always_inline)) void in_halves(f32x8* out, const f32x8* v) {
    const f32x8 t0 = __builtin_shufflevector(v[0], v[1], 0, 8, 1, 9, 4, 12, 5, 13);
    const f32x8 t1 = __builtin_shufflevector(v[0], v[1], 2, 10, 3, 11, 6, 14, 7, 15);
    const f32x8 t2 = __builtin_shufflevector(v[2], v[3], 0, 8, 1, 9, 4, 12, 5, 13);
    const f32x8 t3 = __builtin_shufflevector(v[2], v[3], 2, 10, 3, 11, 6, 14, 7, 15);
    out[0] = __builtin_shufflevector(t0, t2, 0, 1, 8, 9, 4, 5, 12, 13);
    out[1] = __builtin_shufflevector(t0, t2, 2, 3, 10, 11, 6, 7, 14, 15);
    out[2] = __builtin_shufflevector(t1, t3, 0, 1, 8, 9, 4, 5, 12, 13);
    out[3] = __builtin_shufflevector(t1, t3, 2, 3, 10, 11, 6, 7, 14, 15);
  }
};

template <> struct step<float, 3> {
  static constexpr int width = 8;
  // Component c of element i is scalar 3i + c of the 24 in r0 (0..7), r1 (8..15) and
  // r2 (16..23): gathered from the first two rows, then completed from the third.
  static inline __attribute__((always_inline)) void to_columns(f32x8* c, const f32x8* r) {
    c[0] = __builtin_shufflevector(__builtin_shufflevector(r[0], r[1], 0, 3, 6, 9, 12, 15, -1, -1), r[2], 0, 1, 2, 3, 4, 5, 10, 13);
    c[1] = __builtin_shufflevector(__builtin_shufflevector(r[0], r[1], 1, 4, 7, 10, 13, -1, -1, -1), r[2], 0, 1, 2, 3, 4, 8, 11, 14);
    c[2] = __builtin_shufflevector(__builtin_shufflevector(r[0], r[1], 2, 5, 8, 11, 14, -1, -1, -1), r[2], 0, 1, 2, 3, 4, 9, 12, 15);
  }
  static inline __attribute__((always_inline)) void to_rows(f32x8* r, const f32x8* c) {
    const f32x8 x = c[0], y = c[1], z = c[2];
    r[0] = __builtin_shufflevector(__builtin_shufflevector(x, y, 0, 8, -1, 1, 9, -1, 2, 10), z, 0, 1, 8, 3, 4, 9, 6, 7);
    r[1] = __builtin_shufflevector(__builtin_shufflevector(x, y, -1, 3, 11, -1, 4, 12, -1, 5), z, 10, 1, 2, 11, 4, 5, 12, 7);
    r[2] = __builtin_shufflevector(__builtin_shufflevector(x, y, 13, -1, 6, 14, -1, 7, 15, -1), z, 0, 13, 2, 3, 14, 5, 6, 15);
  }
};

// Elements of 9 scalars, the (3, 3) matrices: each column lane (each row lane, back)
// comes from its own vector, so every output vector is gathered by a tree of two-input
// shuffles, `width` lanes deep in log2(width) levels. Where lane l of an output comes
// from: vector source<l>::vector, lane source<l>::lane, of the inputs.
template <class V, int W> struct gather;
template <class V> struct gather<V, 4> {
  template <class From> static inline __attribute__((always_inline)) void of(V& out, const V* in) {
    const V low = __builtin_shufflevector(in[From::vector(0)], in[From::vector(1)], From::lane(0), 4 + From::lane(1), -1, -1);
    const V high = __builtin_shufflevector(in[From::vector(2)], in[From::vector(3)], -1, -1, From::lane(2), 4 + From::lane(3));
    out = __builtin_shufflevector(low, high, 0, 1, 6, 7);
  }
};
template <class V> struct gather<V, 8> {
  template <class From> static inline __attribute__((always_inline)) void of(V& out, const V* in) {
    const V a = __builtin_shufflevector(in[From::vector(0)], in[From::vector(1)], From::lane(0), 8 + From::lane(1), -1, -1, -1, -1, -1, -1);
    const V b = __builtin_shufflevector(in[From::vector(2)], in[From::vector(3)], -1, -1, From::lane(2), 8 + From::lane(3), -1, -1, -1, -1);
    const V c = __builtin_shufflevector(in[From::vector(4)], in[From::vector(5)], -1, -1, -1, -1, From::lane(4), 8 + From::lane(5), -1, -1);
    const V d = __builtin_shufflevector(in[From::vector(6)], in[From::vector(7)], -1, -1, -1, -1, -1, -1, From::lane(6), 8 + From::lane(7));
    const V low = __builtin_shufflevector(a, b, 0, 1, 10, 11, -1, -1, -1, -1);
    const V high = __builtin_shufflevector(c, d, -1, -1, -1, -1, 4, 5, 14, 15);
    out = __builtin_shufflevector(low, high, 0, 1, 2, 3, 12, 13, 14, 15);
  }
};

template <class T> struct step9 {
  using V = typename vector_of<T>::type;
  static constexpr int width = sizeof(V) / sizeof(T);
  // Lane l of column c is scalar 9l + c of the rows.
  template <int c> struct column_lane {
    static constexpr int vector(int l) { return (9 * l + c) / width; }
    static constexpr int lane(int l) { return (9 * l + c) % width; }
  };
  // Lane j of row vector v is scalar width·v + j: component (width·v + j) % 9 of
  // element (width·v + j) / 9, that is lane (width·v + j) / 9 of that column.
  template <int v> struct row_lane {
    static constexpr int vector(int j) { return (width * v + j) % 9; }
    static constexpr int lane(int j) { return (width * v + j) / 9; }
  };
  template <std::size_t... I> static inline __attribute__((always_inline)) void columns(V* c, const V* r, std::index_sequence<I...>) {
    (gather<V, width>::template of<column_lane<int(I)>>(c[I], r), ...);
  }
  template <std::size_t... I> static inline __attribute__((always_inline)) void rows(V* r, const V* c, std::index_sequence<I...>) {
    (gather<V, width>::template of<row_lane<int(I)>>(r[I], c), ...);
  }
};
template <> struct step<double, 9> : step9<double> {
  static inline __attribute__((always_inline)) void to_columns(f64x4* c, const f64x4* r) { columns(c, r, std::make_index_sequence<9>{}); }
  static inline __attribute__((always_inline)) void to_rows(f64x4* r, const f64x4* c) { rows(r, c, std::make_index_sequence<9>{}); }
};

// Quaternions (S = 4) in 512-bit vectors, the AVX-512 clone's: `width` = 8 float64 or 16
// float32 rows in four vectors. Rows to columns: each pair of row vectors to its
// elements' [x | y] and [z | w], then the two pairs' halves joined; columns to rows the
// same two levels the other way. Eight two-source shuffles each way.
template <class V> struct wide_step {
  static constexpr int width = sizeof(V) / sizeof(V{}[0]);
  // (Results through a reference: the baseline clone compiles this too, where a 512-bit
  // vector returned by value would be an ABI of its own.)
  template <class Pick, std::size_t... L>
  static inline __attribute__((always_inline)) void shuffle(V& to, const V& a, const V& b, std::index_sequence<L...>) {
    to = __builtin_shufflevector(a, b, Pick::lane(int(L))...);
  }
  // Lane l: component C (first half) or C + 1 (second) of element l mod width/2 of the pair.
  template <int C> struct components {
    static constexpr int lane(int l) { return 4 * (l % (width / 2)) + C + (l >= width / 2); }
  };
  // Lane l: half H of the first vector (l < width/2), then of the second.
  template <int H> struct halves {
    static constexpr int lane(int l) { return (l < width / 2 ? 0 : width) + H * (width / 2) + l % (width / 2); }
  };
  // Lane l of a row vector: component l mod 4 of element First + l/4, from [x | y] and [z | w].
  template <int First> struct rows_of {
    static constexpr int lane(int l) { return (l % 4 < 2 ? 0 : width) + (l % 2) * (width / 2) + First + l / 4; }
  };
  static inline __attribute__((always_inline)) void to_columns(V* c, const V* r) {
    using seq = std::make_index_sequence<width>;
    V xy0, zw0, xy1, zw1;
    shuffle<components<0>>(xy0, r[0], r[1], seq{}), shuffle<components<2>>(zw0, r[0], r[1], seq{});
    shuffle<components<0>>(xy1, r[2], r[3], seq{}), shuffle<components<2>>(zw1, r[2], r[3], seq{});
    shuffle<halves<0>>(c[0], xy0, xy1, seq{}), shuffle<halves<1>>(c[1], xy0, xy1, seq{});
    shuffle<halves<0>>(c[2], zw0, zw1, seq{}), shuffle<halves<1>>(c[3], zw0, zw1, seq{});
  }
  static inline __attribute__((always_inline)) void to_rows(V* r, const V* c) {
    using seq = std::make_index_sequence<width>;
    V xy0, xy1, zw0, zw1;
    shuffle<halves<0>>(xy0, c[0], c[1], seq{}), shuffle<halves<1>>(xy1, c[0], c[1], seq{});
    shuffle<halves<0>>(zw0, c[2], c[3], seq{}), shuffle<halves<1>>(zw1, c[2], c[3], seq{});
    shuffle<rows_of<0>>(r[0], xy0, zw0, seq{}), shuffle<rows_of<width / 4>>(r[1], xy0, zw0, seq{});
    shuffle<rows_of<0>>(r[2], xy1, zw1, seq{}), shuffle<rows_of<width / 4>>(r[3], xy1, zw1, seq{});
  }
};
template <class T> using wide_vector = std::conditional_t<std::is_same_v<T, double>, f64x8, f32x16>;

// Matrices take the gathered shuffles in float64 only: in float32 they gain nothing
// over the two passes of three (matrices_to_columns).
template <class T, int S>
inline constexpr bool has_step = ((S == 3 || S == 4) && (std::is_same_v<T, double> || std::is_same_v<T, float>)) ||
                                 (S == 9 && std::is_same_v<T, double>);

// Whole steps of the shuffles, rows to columns or back; returns how many elements
// they covered. Vector i of step k lies at k·S + i·width of the rows, at i·Stride + k
// of the columns.
template <bool IntoColumns, class T, int S, index_t Stride, class V = typename vector_of<T>::type,
          class Step = step<T, S>>
inline __attribute__((always_inline)) index_t by_steps(T* __restrict to, const T* __restrict from, index_t n) {
  using M = typename memory_of<V>::type;
  constexpr index_t w = Step::width;
  constexpr auto in_rows = [](index_t k, int i) { return k * S + i * w; };
  constexpr auto in_columns = [](index_t k, int i) { return i * Stride + k; };
  index_t k = 0;
  for (; k + w <= n; k += w) {
    V a[S], b[S];
#pragma GCC unroll 9
    for (int i = 0; i < S; ++i) a[i] = *reinterpret_cast<const M*>(from + (IntoColumns ? in_rows(k, i) : in_columns(k, i)));
    if constexpr (IntoColumns)
      Step::to_columns(b, a);
    else
      Step::to_rows(b, a);
#pragma GCC unroll 9
    for (int i = 0; i < S; ++i) *reinterpret_cast<M*>(to + (IntoColumns ? in_columns(k, i) : in_rows(k, i))) = b[i];
  }
  return k;
}

#else

inline constexpr bool shuffles = false;
template <class T, int S> inline constexpr bool has_step = false;
template <bool IntoColumns, class T, int S, index_t Stride> inline index_t by_steps(T*, const T*, index_t) { return 0; }

#endif

template <class T, int S, index_t Stride> inline void to_columns(T* __restrict cols, const T* __restrict rows, index_t n);
template <class T, int S, index_t Stride> inline void to_rows(T* __restrict rows, const T* __restrict cols, index_t n);

// (3, 3) matrices where no shuffles take them: two passes of three (the rows of the
// matrices, then the matrices), since the compiler vectorises groups of three with a
// few shuffles but a group of nine only element by element. For n <= Stride:
// part[c][3k + r] is row r, column c of element k.
template <class T, index_t Stride>
inline __attribute__((always_inline)) void matrices_to_columns(T* __restrict cols, const T* __restrict rows, index_t n) {
  alignas(64) T part[9 * Stride];
  to_columns<T, 3, 3 * Stride>(part, rows, 3 * n);
  for (int c = 0; c < 3; ++c) to_columns<T, 3, 3 * Stride>(cols + c * Stride, part + c * 3 * Stride, n);
}
template <class T, index_t Stride>
inline __attribute__((always_inline)) void matrices_to_rows(T* __restrict rows, const T* __restrict cols, index_t n) {
  alignas(64) T part[9 * Stride];
  for (int c = 0; c < 3; ++c) to_rows<T, 3, 3 * Stride>(part + c * 3 * Stride, cols + c * Stride, n);
  to_rows<T, 3, 3 * Stride>(rows, part, 3 * n);
}

// n elements of S scalars each, rows[k * S + c], to cols[c * Stride + k].
template <class T, int S, index_t Stride>
inline __attribute__((always_inline)) void to_columns(T* __restrict cols, const T* __restrict rows, index_t n) {
  index_t k = 0;
  if constexpr (has_step<T, S>)
    if (shuffles) k = by_steps<true, T, S, Stride>(cols, rows, n);
#if defined(QUATKIT_SHUFFLED_TRANSPOSE)
  if constexpr (S == 4 && std::is_floating_point_v<T>)
    if (wide_shuffles) k = by_steps<true, T, S, Stride, wide_vector<T>, wide_step<wide_vector<T>>>(cols, rows, n);
#endif
  if constexpr (S == 9)
    if (k == 0) return matrices_to_columns<T, Stride>(cols, rows, n);
  for (; k < n; ++k)
    for (int c = 0; c < S; ++c) cols[c * Stride + k] = rows[k * S + c];
}

// The inverse: cols[c * Stride + k] to rows[k * S + c].
template <class T, int S, index_t Stride>
inline __attribute__((always_inline)) void to_rows(T* __restrict rows, const T* __restrict cols, index_t n) {
  index_t k = 0;
  if constexpr (has_step<T, S>)
    if (shuffles) k = by_steps<false, T, S, Stride>(rows, cols, n);
#if defined(QUATKIT_SHUFFLED_TRANSPOSE)
  if constexpr (S == 4 && std::is_floating_point_v<T>)
    if (wide_shuffles) k = by_steps<false, T, S, Stride, wide_vector<T>, wide_step<wide_vector<T>>>(rows, cols, n);
#endif
  if constexpr (S == 9)
    if (k == 0) return matrices_to_rows<T, Stride>(rows, cols, n);
  for (; k < n; ++k)
    for (int c = 0; c < S; ++c) rows[k * S + c] = cols[c * Stride + k];
}

}  // namespace quatkit::loops::transpose
