// The one place that turns a kernel into a numpy gufunc inner loop.
//
// A kernel is a type with a static `apply` on GLM values, e.g.
//   static vec3<T> apply(quat<T>, vec3<T>)
// (function_kernel<&f> wraps a plain function). Its argument types are the gufunc's
// inputs and its return type (or the members of a returned std::tuple) its outputs;
// layout<> maps each type to its core shape, so the signature "(4),(3)->(3)" is
// derived from the C++ signature and can never disagree with the loop.
//
// A kernel may also offer a cheaper formula for the common part of its domain:
// `on_fast_path(inputs...)` (a cheap test, true where `fast` holds) and `fast(inputs...)`,
// e.g. a rotation vector's sin and cos as series in |r|² where |r| < π, with no square
// root, division or range reduction. The fast loop takes `fast` for a vector's worth of
// elements (`lanes`) when all of them pass, and otherwise runs `apply` over them; the
// kernel's contract is that `apply` gives `fast`'s bits wherever `on_fast_path` holds, so
// an element's result never depends on its neighbours. Only the fast loop calls them; the
// exact loop (recheck) runs `apply`.
//
// A kernel may declare `any_width = true` (a plain function: function_kernel<&f, true>):
// its fast formula (its apply, where it has no fast path) is made of correctly rounded
// operations and explicit fused multiply-adds only, no vector math call, so an element's
// bits are the same computed alone as in a vector of any width. A block of one element
// of such a kernel, on its fast path, is computed alone instead of as a whole padded
// vector. (Only one: a short vector costs its formula's latency, as one element does,
// and two or more elements alone cost more.)
// That the compiled code is the plain arithmetic on both sides rests on the compiler (see
// QUATKIT_ALONE_LOOP), so the tests check each marked kernel alone against a batch.
//
// A kernel may declare `componentwise = true`: one input and one output of the same
// layout, each output scalar the same input scalar with its sign kept or changed (the
// conjugate): exact, no flag. Its rows need no columns: on a packed input and output
// below the streaming size they are computed where they lie, one row a vector (SLP
// only: GCC's loop vectoriser makes shuffles of interleaved rows), with the same bits.
//
// A kernel may also be staged: `prepare(first input)` and `finish(prepared, rest...)`
// with apply = finish(prepare(a), ...). When the first operand is broadcast (one
// pose for a whole point cloud) the loop prepares it once per call, not per element.
//
// The loop body:
//   * splits the outer loop over the thread pool (loops/pool.hpp), when large enough;
//   * works in blocks of `block` elements, reading contiguous inputs in place and
//     gathering any other stride pattern into a small buffer first; each block runs
//     the kernel chunk by chunk on columns (one array per component, transposed in
//     L1), so that the compiler vectorises it as a plain unit-stride loop (one clone
//     per instruction set, chosen at load time);
//   * writes large contiguous outputs with streaming stores (no read-for-ownership
//     of memory that is about to be overwritten: on a memory-bound kernel that read
//     is a third of the traffic).
// Every element goes through the same instructions whatever its block, part or
// stride pattern, so results are bit-identical for any thread count and layout
// (the build disables floating-point contraction for the same reason).
#pragma once

#include <algorithm>
#include <array>
#include <cfenv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "loops/fp_flags.hpp"
#include "loops/layout.hpp"
#include "loops/pool.hpp"
#include "loops/transpose.hpp"

// The fast kernel loop: one clone per instruction set (runtime dispatch, so a
// baseline x86-64 build still runs AVX2/AVX-512 code where the CPU has it), compiled
// as if floating-point operations could not trap. That lets the vectoriser evaluate
// both sides of a select and blend, which may raise flags the exact code would not
// (a quiet NaN in a compare, a division on the side not taken, a vector math
// function on an extreme argument). The loop therefore checks the flags after each
// block and, when any came up, passes each element of the block through the exact
// loop (recheck): scalar, with the C library's scalar functions, whose flags are the
// ones numpy reports. Elements that raise a flag there take the exact result; the
// others keep the fast one (the two can differ in the last ulps where vector math is
// used: within 4 ulp, vector_math.hpp).
// The AVX2 clone is x86-64-v3 (AVX2 with FMA and the rest of Haswell's set), so that
// the polynomials' multiply_add (common.hpp) is an instruction in both vector clones.
// (QUATKIT_NO_AVX512 drops the AVX-512 clone: a build for testing the AVX2 code on a
// machine that has AVX-512.)
// The alone loop (one element of an any_width kernel) is the fast loop's clones without
// basic-block (SLP) vectorisation: GCC packs a formula's alternating sums of products
// (c x + s w, c y − s z, c z + s y, c w − s x) into one vfmsubadd in the x86-64-v3 clone
// even under -ffp-contract=off, which rounds each once where the source rounds twice and
// where the vector loop (one column per component, nothing to pack) does too.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(QUATKIT_NO_CLONES)
#if defined(QUATKIT_NO_AVX512)
#define QUATKIT_CLONES target_clones("arch=x86-64-v3", "default")
#else
#define QUATKIT_CLONES target_clones("avx512f", "arch=x86-64-v3", "default")
#endif
#define QUATKIT_FAST_LOOP __attribute__((QUATKIT_CLONES, optimize("no-trapping-math"), flatten))
#define QUATKIT_ROWS_LOOP __attribute__((QUATKIT_CLONES, optimize("no-tree-loop-vectorize"), flatten))
#define QUATKIT_ALONE_LOOP __attribute__((QUATKIT_CLONES, optimize("no-trapping-math", "no-tree-slp-vectorize"), flatten))
#define QUATKIT_EXACT_LOOP __attribute__((optimize("no-tree-vectorize")))
#elif defined(__GNUC__) && !defined(__clang__)
#define QUATKIT_FAST_LOOP __attribute__((optimize("no-trapping-math")))
#define QUATKIT_ROWS_LOOP __attribute__((optimize("no-tree-loop-vectorize")))
#define QUATKIT_ALONE_LOOP __attribute__((optimize("no-trapping-math", "no-tree-slp-vectorize")))
#define QUATKIT_EXACT_LOOP __attribute__((optimize("no-tree-vectorize")))
#else
#define QUATKIT_FAST_LOOP
#define QUATKIT_ROWS_LOOP
#define QUATKIT_ALONE_LOOP
#define QUATKIT_EXACT_LOOP
#endif

namespace quatkit::loops {

template <auto F, bool AnyWidth = false> struct function_kernel;
template <class R, class... A, R (*F)(A...), bool AnyWidth> struct function_kernel<F, AnyWidth> {
  static constexpr bool any_width = AnyWidth;
  static R apply(A... a) { return F(a...); }
};

template <class R> struct as_tuple {
  using type = std::tuple<R>;
  static std::tuple<R> wrap(R r) { return std::tuple<R>(r); }
};
template <class... R> struct as_tuple<std::tuple<R...>> {
  using type = std::tuple<R...>;
  static std::tuple<R...> wrap(std::tuple<R...> r) { return r; }
};

template <class F> struct signature_of;
template <class R, class... A> struct signature_of<R (*)(A...)> {
  using inputs = std::tuple<std::decay_t<A>...>;
  using result = as_tuple<R>;
};

template <class K, class = void> struct has_fast_path : std::false_type {};
template <class K> struct has_fast_path<K, std::void_t<decltype(&K::on_fast_path), decltype(&K::fast)>> : std::true_type {};

template <class K, class = void> struct any_width : std::false_type {};
template <class K> struct any_width<K, std::void_t<decltype(K::any_width)>> : std::bool_constant<K::any_width> {};

template <class K, class = void> struct componentwise : std::false_type {};
template <class K> struct componentwise<K, std::void_t<decltype(K::componentwise)>> : std::bool_constant<K::componentwise> {};

template <class K, class = void> struct is_staged : std::false_type {};
template <class K> struct is_staged<K, std::void_t<decltype(&K::prepare), decltype(&K::finish)>> : std::true_type {};

// Above this many output bytes in one call, outputs are streamed past the cache.
inline constexpr index_t stream_threshold_bytes = index_t(16) << 20;

// Copy `count` scalars to memory that will not be read soon, bypassing the cache.
template <class T> inline void stream_copy(T* dst, const T* src, index_t count) {
#if defined(__SSE2__)
  index_t i = 0;
  while (i < count && (reinterpret_cast<std::uintptr_t>(dst + i) & 15)) dst[i] = src[i], ++i;
  constexpr index_t lanes = 16 / sizeof(T);
  for (; i + lanes <= count; i += lanes) {
    if constexpr (std::is_same_v<T, double>)
      _mm_stream_pd(dst + i, _mm_loadu_pd(src + i));
    else
      _mm_stream_ps(dst + i, _mm_loadu_ps(src + i));
  }
  for (; i < count; ++i) dst[i] = src[i];
#else
  std::copy(src, src + count, dst);
#endif
}

inline void stream_fence() {
#if defined(__SSE2__)
  _mm_sfence();
#endif
}

template <class K> struct gufunc {
  // Elements per kernel call. Blocks sit on a fixed grid of multiples of `block`
  // (parallel_for splits only there), so each element meets the same instructions
  // for any thread count, vectorised body or remainder alike.
  static constexpr index_t block = 256;
  using sig = signature_of<decltype(&K::apply)>;
  using inputs = typename sig::inputs;
  using outputs = typename sig::result::type;
  static constexpr int nin = std::tuple_size_v<inputs>;
  static constexpr int nout = std::tuple_size_v<outputs>;
  static constexpr int nargs = nin + nout;
  template <std::size_t I> using input = element<std::tuple_element_t<I, inputs>>;
  template <std::size_t O> using output = element<std::tuple_element_t<O, outputs>>;
  using scalar = typename input<0>::scalar;
  // Elements computed (and their fast path decided) together: the widest vector in
  // elements on float32 (AVX-512), two of them on float64. Blocks are multiples of it.
  static constexpr index_t lanes = 16;
  // The widest vector (AVX-512's 64 bytes) in elements, 16 float32 or 8 float64: a short
  // block (fewer than `lanes` elements) is computed in groups of it, padded to one when
  // shorter. Every clone's vector width divides it, so each element is still computed
  // in a whole vector of its clone, by the same instructions as in `lanes`.
  static constexpr index_t short_lanes = index_t(64 / sizeof(scalar));
  static_assert(lanes % short_lanes == 0);
  static constexpr bool staged = is_staged<K>::value;

  // numpy's signature string, e.g. "(4),(3)->(3)".
  static std::string signature() {
    return join<inputs>(std::make_index_sequence<nin>{}) + "->" + join<outputs>(std::make_index_sequence<nout>{});
  }

  // The ufunc inner loop: dims[0] elements; steps[0:nargs] are the outer strides,
  // steps[nargs:] the core strides of each operand in order.
  static void loop(char** args, const index_t* dims, const index_t* steps, void*) {
    if constexpr (componentwise<K>::value)
      if (by_rows(args, dims[0], steps)) return;
    const plan p(args, dims[0], steps);
    parallel_for(dims[0], block, [&p](index_t begin, index_t end) { p.run(begin, end); });
  }

 private:

  // A componentwise kernel's call whose input and output are packed and not streamed:
  // its rows computed in place (false, and nothing done, for any other call).
  static bool by_rows(char** args, index_t n, const index_t* steps) {
    using V = std::tuple_element_t<0, inputs>;
    static_assert(nin == 1 && nout == 1 && std::is_same_v<V, std::tuple_element_t<0, outputs>>,
                  "a componentwise kernel maps one value to one of its layout");
    using E = element<V>;
    const auto packed = [&](int a) {
      return steps[a] == E::bytes && reinterpret_cast<std::uintptr_t>(args[a]) % sizeof(scalar) == 0 &&
             E::core_packed(steps + nargs + a * E::core_ndim);
    };
    if (!packed(0) || !packed(1) || n * E::bytes > stream_threshold_bytes) return false;
    auto* in = reinterpret_cast<scalar*>(args[0]);
    auto* out = reinterpret_cast<scalar*>(args[1]);
    const bool apart = out + n * E::size <= in || in + n * E::size <= out;
    if (!apart && in != out) return false;  // a partial overlap: the plan's buffers
    parallel_for(n, block, [in, out, apart](index_t begin, index_t end) {
      apart ? rows_apart(in, out, begin, end) : rows_in_place(out, begin, end);
    });
    return true;
  }
  // Rows [begin, end) of a componentwise kernel, between operands that share no memory
  // (so the compiler may interleave rows), and in place (out= the input: each row read
  // whole before it is written).
  QUATKIT_ROWS_LOOP static void rows_apart(const scalar* __restrict in, scalar* __restrict out, index_t begin,
                                           index_t end) {
    using L = layout<std::tuple_element_t<0, inputs>>;
    constexpr int size = element<std::tuple_element_t<0, inputs>>::size;
    for (index_t k = begin; k < end; ++k) L::store(out + k * size, K::apply(L::load(in + k * size)));
  }
  QUATKIT_ROWS_LOOP static void rows_in_place(scalar* q, index_t begin, index_t end) {
    using L = layout<std::tuple_element_t<0, inputs>>;
    constexpr int size = element<std::tuple_element_t<0, inputs>>::size;
    for (index_t k = begin; k < end; ++k) L::store(q + k * size, K::apply(L::load(q + k * size)));
  }

  template <class Tuple, std::size_t... I> static std::string join(std::index_sequence<I...>) {
    std::string s;
    ((s += (I ? "," : ""), s += layout<std::tuple_element_t<I, Tuple>>::signature), ...);
    return s;
  }

  template <std::size_t... I> static constexpr int total_input_size(std::index_sequence<I...>) {
    return (0 + ... + input<I>::size);
  }
  template <std::size_t... O> static constexpr int total_output_size(std::index_sequence<O...>) {
    return (0 + ... + output<O>::size);
  }
  static constexpr int in_size = total_input_size(std::make_index_sequence<nin>{});
  template <std::size_t... I> static constexpr std::array<int, nin> input_size_list(std::index_sequence<I...>) {
    return {input<I>::size...};
  }
  template <std::size_t... O> static constexpr std::array<int, nout> output_size_list(std::index_sequence<O...>) {
    return {output<O>::size...};
  }
  static constexpr std::array<int, nin> input_sizes = input_size_list(std::make_index_sequence<nin>{});
  static constexpr std::array<int, nout> output_sizes = output_size_list(std::make_index_sequence<nout>{});
  static constexpr int out_size = total_output_size(std::make_index_sequence<nout>{});

  // A streamed block's memory traffic, spread over its arithmetic. Written all at once
  // after the block, a block's streaming stores outrun the core's write-combining
  // buffers and stall it; drained a vector's worth of rows after each vector's worth
  // computed, they go out while the arithmetic runs. Likewise the next block's packed
  // inputs are fetched into the cache a share per vector: the hardware prefetcher
  // runs only a few lines ahead of the loads, so without this a kernel that computes
  // for a while stalls on its next block's first lines instead of overlapping them.
  // The next block's inputs are fetched into L1 while they are 16 KB or less, a third
  // of it, and into L2 beyond: a next block as large as from_matrix's float64 matrices
  // (18 KB) would evict lines the current block still reads and writes, while smaller
  // ones (multiply's 16 KB) are best fetched all the way in.
  static constexpr bool fetch_into_l2 = block * in_size * index_t(sizeof(scalar)) > (index_t(16) << 10);

  struct drain {
    static constexpr index_t line = 64;   // bytes a prefetch brings in
    scalar* to[2] = {nullptr, nullptr};  // where each output's rows go; nullptr: not streamed
    index_t valid = 0;                    // the block's rows that are real (not padding)
    index_t done = 0;                     // rows streamed so far
    const char* fetch[nin] = {};          // the next block's input lines still to fetch
    const char* fetch_end[nin] = {};
    index_t fetch_step[nin] = {};         // lines of each a step fetches

    // The next block's `m` rows of a packed input, fetched over `steps` steps.
    void fetch_ahead(int i, const char* rows, index_t bytes, index_t steps) {
      fetch[i] = reinterpret_cast<const char*>(reinterpret_cast<std::uintptr_t>(rows) & ~std::uintptr_t(line - 1));
      fetch_end[i] = rows + bytes;
      fetch_step[i] = ((fetch_end[i] - fetch[i]) / line + steps) / steps;
    }

    // Streams rows up to `ready` (those complete in `rows`), at most `most` of them,
    // and fetches a step's share of the next block.
    inline __attribute__((always_inline)) void step(scalar* const* rows, index_t ready, index_t most) {
      for (int i = 0; i < nin; ++i)
        for (index_t l = 0; l < fetch_step[i] && fetch[i] < fetch_end[i]; ++l, fetch[i] += line)
          if constexpr (fetch_into_l2)
            __builtin_prefetch(fetch[i], 0, 1);  // prefetcht2
          else
            __builtin_prefetch(fetch[i], 0, 3);  // prefetcht0
      const index_t upto = std::min(std::min(ready, valid), done + most);
      if (upto <= done) return;
      for (int o = 0; o < nout; ++o)
        if (to[o]) stream_copy(to[o] + done * output_sizes[o], rows[o] + done * output_sizes[o], (upto - done) * output_sizes[o]);
      done = upto;
    }
  };

  // How each operand is accessed, decided once per call.
  enum class access : std::uint8_t { packed, broadcast, strided };

  struct operand {
    char* base;
    index_t outer;
    const index_t* core;
    access mode;
  };

  struct plan {
    operand in[nin];
    operand out[nout];
    bool stream = false;
    bool prepare_once = false;
    unsigned replicated = 0;  // bit i: input i is broadcast, its rows replicated (and not prepared)

    plan(char** args, index_t n, const index_t* steps) {
      classify(args, steps, steps + nargs, std::make_index_sequence<nin>{}, std::make_index_sequence<nout>{});
      stream = n * out_size * static_cast<index_t>(sizeof(scalar)) > stream_threshold_bytes;
      if constexpr (staged) prepare_once = in[0].mode == access::broadcast;
      for (int i = 0; i < nin; ++i)
        if (in[i].mode == access::broadcast && !(i == 0 && prepare_once)) replicated |= 1u << i;
    }

    template <std::size_t... I, std::size_t... O>
    void classify(char** args, const index_t* outer, const index_t* core, std::index_sequence<I...>,
                  std::index_sequence<O...>) {
      index_t offset = 0;
      ((in[I] = describe<input<I>>(args[I], outer[I], core + offset), offset += input<I>::core_ndim), ...);
      ((out[O] = describe<output<O>>(args[nin + O], outer[nin + O], core + offset),
        offset += output<O>::core_ndim),
       ...);
      // A broadcast output (stride 0) is written per element, in order, as numpy would.
      for (operand& o : out)
        if (o.mode == access::broadcast) o.mode = access::strided;
    }

    template <class E> static operand describe(char* base, index_t outer, const index_t* core) {
      const bool aligned = reinterpret_cast<std::uintptr_t>(base) % sizeof(typename E::scalar) == 0;
      access mode = access::strided;
      if (aligned && E::core_packed(core)) {
        if (outer == E::bytes) mode = access::packed;
        if (outer == 0) mode = access::broadcast;
      }
      return {base, outer, core, mode};
    }

    // After flags came up in a block: each element again through the exact loop, alone.
    // Those that raise a flag there take its result (special values: NaN, zero, huge);
    // the others keep the fast loop's, so a row's bits never depend on its neighbours.
    // Returns the flags the exact loop raised: the ones numpy is to see.
    template <class P>
    int recheck(const P& prepared, const scalar* const* src, scalar* const* dst, index_t m) const {
      int raised = 0;
      scalar result[out_size > 0 ? out_size : 1];
      scalar* into[2] = {result, result + output<0>::size};
      for (index_t k = 0; k < m; ++k) {
        const scalar* one[nin];
        for (int i = 0; i < nin; ++i) one[i] = src[i] + k * input_sizes[i];
        std::feclearexcept(reported_fp_flags);
        compute<false>(prepared, one, into, 1);
        const int flags = std::fetestexcept(reported_fp_flags);
        if (!flags) continue;
        raised |= flags;
        for (int o = 0, offset = 0; o < nout; offset += output_sizes[o], ++o)
          std::copy(result + offset, result + offset + output_sizes[o], dst[o] + k * output_sizes[o]);
      }
      std::feclearexcept(reported_fp_flags);
      return raised;
    }

    template <bool Fast, class P> void compute(const P& prepared, const scalar* const* src, scalar* const* dst,
                                                 index_t m, drain* streamed = nullptr) const {
      if constexpr (staged) {
        if (prepare_once) {
          if constexpr (Fast)
            m < lanes ? prepared_loop_fast<short_lanes>(prepared, src, dst[0], dst[1], m, streamed, replicated)
                      : prepared_loop_fast<lanes>(prepared, src, dst[0], dst[1], m, streamed, replicated);
          else
            prepared_loop_exact(prepared, src, dst[0], dst[1], m);
          return;
        }
      }
      if constexpr (Fast)
        m < lanes ? loop_fast<short_lanes>(src, dst[0], dst[1], m, streamed, replicated)
                  : loop_fast<lanes>(src, dst[0], dst[1], m, streamed, replicated);
      else
        loop_exact(src, dst[0], dst[1], m);
    }

    // Whether a block of one element is computed alone (any_width): where it is on the
    // kernel's fast path. Tested after the block's flags are cleared, since the test's
    // comparisons may raise one (NaN), which then costs the block a recheck.
    bool alone(const scalar* const* src) const {
      if constexpr (!any_width<K>::value) {
        return false;
      } else {
        if constexpr (staged)
          if (prepare_once) return true;  // finish has no fast path
        return on_fast_path_alone(src, std::make_index_sequence<nin>{});
      }
    }
    template <class P> void compute_alone(const P& prepared, const scalar* const* src, scalar* const* dst) const {
      if constexpr (staged)
        if (prepare_once) return prepared_loop_alone(prepared, src, dst[0], dst[1]);
      loop_alone(src, dst[0], dst[1]);
    }

    void run(index_t begin, index_t end) const {
      run_blocks(begin, end, std::make_index_sequence<nin>{}, std::make_index_sequence<nout>{});
    }

    template <std::size_t... I, std::size_t... O>
    void run_blocks(index_t begin, index_t end, std::index_sequence<I...>, std::index_sequence<O...>) const {
      // Buffers for operands that are not read or written in place; broadcast inputs
      // are replicated once per run, since they never change.
      alignas(64) scalar in_buf[in_size * block];
      alignas(64) scalar out_buf[out_size * block];
      scalar* in_slot[nin];
      scalar* out_slot[nout];
      {
        index_t a = 0, b = 0;
        ((in_slot[I] = in_buf + a, a += input<I>::size * block), ...);
        ((out_slot[O] = out_buf + b, b += output<O>::size * block), ...);
      }
      const index_t first = std::min(block, std::max(end - begin, short_lanes));
      ((replicated >> I & 1 ? replicate<input<I>>(in_slot[I], in[I], first) : void()), ...);
      [[maybe_unused]] const auto prepared = make_prepared();

      // One block (or the part of one) of m elements from k0.
      const auto one = [&](index_t k0, index_t m) {
        // Fewer elements than a short vector are computed padded to one (from the
        // buffers, the padding a copy of the first element), except one element of an
        // any_width kernel on its fast path, computed alone; more, in whole vectors,
        // the last ending at m over elements already computed (by_columns). So no
        // element ever takes the scalar remainder of a vectorised loop, whose math
        // functions round differently: results do not depend on where a batch is cut
        // (threads, dask chunks).
        const index_t run = std::max(m, short_lanes);
        const bool padded = run != m;
        const scalar* src[nin] = {padded ? pad<input<I>>(in[I], in_slot[I], k0, m)
                                         : source<input<I>>(in[I], in_slot[I], k0, m)...};
        scalar* dst[2] = {nullptr, nullptr};
        ((dst[O] = padded ? out_slot[O] : target<output<O>>(out[O], out_slot[O], k0, m, src)), ...);
        // A streamed block's packed outputs are drained into memory by the fast loop as
        // it goes (see drain); what the recheck changed is streamed again below. Not an
        // output written in place over this block's inputs (out= the input): the later
        // chunks and the recheck still read those; it is committed after the block.
        drain streamed;
        if (stream) {
          ((streamed.to[O] = in_place<output<O>>(out[O], k0, m, src)), ...);
          streamed.valid = m;
          const index_t next = k0 + block, next_m = std::min(block, end - next);
          for (int i = 0; i < nin; ++i)
            if (next < end && in[i].mode == access::packed)
              streamed.fetch_ahead(i, in[i].base + next * in[i].outer, next_m * in[i].outer, (run + lanes - 1) / lanes);
        }
        const int before = fp_flags_raised();
        if (before) fp_flags_clear();
        if (m == 1 && alone(src))
          compute_alone(prepared, src, dst);
        else
          compute<true>(prepared, src, dst, run, stream ? &streamed : nullptr);
        const int raised = fp_flags_raised() ? recheck(prepared, src, dst, m) : 0;
        if (before | raised) fp_flags_raise(before | raised);
        ((raised || !streamed.to[O] ? commit<output<O>>(out[O], dst[O], k0, m) : void()), ...);
      };
      for (index_t k0 = begin; k0 < end; k0 += block) one(k0, std::min(block, end - k0));
      if (stream) stream_fence();
    }

    auto make_prepared() const {
      if constexpr (staged) {
        using first = input<0>;
        if (prepare_once) {
          scalar tmp[first::size];
          first::gather(tmp, in[0].base, in[0].core);
          return K::prepare(layout<std::tuple_element_t<0, inputs>>::load(tmp));
        }
        return decltype(K::prepare(std::declval<std::tuple_element_t<0, inputs>>())){};
      } else {
        return 0;
      }
    }

    template <class E> static void replicate(typename E::scalar* slot, const operand& op, index_t count) {
      E::gather(slot, op.base, op.core);
      for (index_t k = 1; k < count; ++k) std::copy(slot, slot + E::size, slot + k * E::size);
    }

    template <class E>
    static const typename E::scalar* source(const operand& op, typename E::scalar* slot, index_t k0, index_t m) {
      switch (op.mode) {
        case access::packed:
          return reinterpret_cast<const typename E::scalar*>(op.base + k0 * op.outer);
        case access::broadcast:
          return slot;
        case access::strided:
          break;
      }
      for (index_t k = 0; k < m; ++k) E::gather(slot + k * E::size, op.base + (k0 + k) * op.outer, op.core);
      return slot;
    }

    // A short block's m < short_lanes elements in the operand's buffer, followed by copies
    // of the first up to a short vector. One move per scalar (element k < m or element 0),
    // a fixed count: no library call on the one-element calls this serves most.
    template <class E>
    static const typename E::scalar* pad(const operand& op, typename E::scalar* slot, index_t k0, index_t m) {
      const typename E::scalar* from = source<E>(op, slot, k0, m);
      if (op.mode == access::broadcast) return slot;  // replicated for a whole padded block already
      for (index_t k = 0; k < short_lanes; ++k) {
        const typename E::scalar* row = from + (k < m ? k : 0) * E::size;
        for (int c = 0; c < E::size; ++c) slot[k * E::size + c] = row[c];
      }
      return slot;
    }

    // Where the kernel writes: in place when the output is packed, not streamed and
    // shares no memory with this block's inputs (out= aliasing an input is computed
    // into the buffer first), else the buffer, committed afterwards. So the kernel's
    // outputs never alias its inputs, which is what lets it be vectorised.
    template <class E>
    typename E::scalar* target(const operand& op, typename E::scalar* slot, index_t k0, index_t m,
                               const scalar* const* src) const {
      if (stream) return slot;
      scalar* direct = in_place<E>(op, k0, m, src);
      return direct ? direct : slot;
    }

    // This block's rows of a packed output, where they may be written before the block's
    // inputs are all read: nullptr for other layouts and where they overlap an input.
    template <class E>
    static scalar* in_place(const operand& op, index_t k0, index_t m, const scalar* const* src) {
      if (op.mode != access::packed) return nullptr;
      auto* direct = reinterpret_cast<scalar*>(op.base + k0 * op.outer);
      return overlaps_input(direct, direct + m * E::size, src, m, std::make_index_sequence<nin>{}) ? nullptr : direct;
    }

    template <std::size_t... I>
    static bool overlaps_input(const scalar* lo, const scalar* hi, const scalar* const* src, index_t m,
                               std::index_sequence<I...>) {
      const auto apart = [lo, hi](const scalar* a, const scalar* b) {
        const auto l = reinterpret_cast<std::uintptr_t>(lo), h = reinterpret_cast<std::uintptr_t>(hi);
        return reinterpret_cast<std::uintptr_t>(b) <= l || h <= reinterpret_cast<std::uintptr_t>(a);
      };
      return (... || !apart(src[I], src[I] + m * input<I>::size));
    }

    template <class E> void commit(const operand& op, const typename E::scalar* slot, index_t k0, index_t m) const {
      if (op.mode == access::packed) {
        auto* direct = reinterpret_cast<typename E::scalar*>(op.base + k0 * op.outer);
        if (stream) {
          stream_copy(direct, slot, m * E::size);
        } else if (direct != slot && m < short_lanes) {  // a padded short block: moves, as in pad()
          for (index_t k = 0; k < short_lanes; ++k)
            if (k < m)
              for (int c = 0; c < E::size; ++c) direct[k * E::size + c] = slot[k * E::size + c];
        } else if (direct != slot) {  // redirected: the output overlaps an input
          std::copy(slot, slot + m * E::size, direct);
        }
        return;
      }
      for (index_t k = 0; k < m; ++k) E::scatter(op.base + (k0 + k) * op.outer, slot + k * E::size, op.core);
    }
  };

  static_assert(nout <= 2, "kernels have one or two outputs");

  // The fast loop works on columns: each chunk of a block is first transposed into
  // one array per scalar component (x of every element, then y, ...), the kernel runs
  // over those with unit stride, and its results are transposed back. A kernel on an
  // interleaved [x, y, z, w] row (or a 9-scalar matrix) vectorises only through
  // shuffles the compiler mostly gives up on; on columns every kernel is a plain loop
  // of vector arithmetic. The transposes are a few moves per scalar in L1
  // (transpose.hpp: whole-vector shuffles in the vector clones). The arithmetic per
  // element is the same either way, so the exact loop keeps rows.
  static constexpr index_t chunk = 64;
  static_assert(block % chunk == 0 && chunk % lanes == 0);

  template <class V> struct columns {
    using E = element<V>;
    using L = layout<V>;
    static inline __attribute__((always_inline)) V load(const scalar* p, index_t k) {
      scalar e[E::size];
      for (int c = 0; c < E::size; ++c) e[c] = p[c * chunk + k];
      return L::load(e);
    }
    static inline __attribute__((always_inline)) void store(scalar* p, index_t k, const V& v) {
      scalar e[E::size];
      L::store(e, v);
      for (int c = 0; c < E::size; ++c) p[c * chunk + k] = e[c];
    }
    static inline __attribute__((always_inline)) void from_rows(scalar* __restrict cols,
                                                                 const scalar* __restrict rows, index_t n) {
      transpose::to_columns<scalar, E::size, chunk>(cols, rows, n);
    }
    static inline __attribute__((always_inline)) void to_rows(scalar* __restrict rows,
                                                               const scalar* __restrict cols, index_t n) {
      transpose::to_rows<scalar, E::size, chunk>(rows, cols, n);
    }
  };

  // The kernel over m ≥ Group packed elements (Group: `lanes`, or `short_lanes` for a
  // short block), outputs that alias nothing (__restrict, guaranteed by target()); see
  // QUATKIT_FAST_LOOP.
  template <index_t Group>
  QUATKIT_FAST_LOOP static void loop_fast(const scalar* const* src, scalar* __restrict out0,
                                          scalar* __restrict out1, index_t m, drain* streamed, unsigned replicated) {
    by_columns<0, Group>(0, src, out0, out1, m, streamed, replicated, std::make_index_sequence<nin>{});
  }
  QUATKIT_EXACT_LOOP static void loop_exact(const scalar* const* src, scalar* __restrict out0, scalar* __restrict out1, index_t m) {
    compute_each<false>(src, out0, out1, m, std::make_index_sequence<nin>{});
  }
  // The fast formula on one row (any_width; on the fast path).
  QUATKIT_ALONE_LOOP static void loop_alone(const scalar* const* src, scalar* __restrict out0, scalar* __restrict out1) {
    compute_each<true>(src, out0, out1, 1, std::make_index_sequence<nin>{});
  }

  template <std::size_t... I> static bool on_fast_path_alone(const scalar* const* src, std::index_sequence<I...>) {
    if constexpr (has_fast_path<K>::value)
      return K::on_fast_path(layout<std::tuple_element_t<I, inputs>>::load(src[I])...);
    else
      return true;
  }

  template <bool Fast, std::size_t... I>
  static inline __attribute__((always_inline)) void compute_each(const scalar* const* src, scalar* __restrict out0,
                                                                  scalar* __restrict out1, index_t m,
                                                                  std::index_sequence<I...>) {
    const scalar* s[nin] = {src[I]...};
    for (index_t k = 0; k < m; ++k)
      store(sig::result::wrap(formula<Fast>(layout<std::tuple_element_t<I, inputs>>::load(s[I] + k * input<I>::size)...)),
            out0, out1, k);
  }
  // The fast formula where Fast and the kernel has one, else the full kernel.
  template <bool Fast, class... A> static inline __attribute__((always_inline)) auto formula(const A&... a) {
    if constexpr (Fast && has_fast_path<K>::value)
      return K::fast(a...);
    else
      return K::apply(a...);
  }

  // Chunk by chunk: transpose the inputs in, run `apply` (or `finish` on a prepared
  // first operand: First = 1) over columns, transpose the outputs out. Operands of
  // one scalar per element are their own columns and are used in place; a broadcast
  // operand's rows are all alike (`replicated`, bit per input), so its columns are
  // transposed for the first chunk only (one pose's translation cost as much to
  // transpose as the points). A streamed block drains the previous chunk's rows
  // between vectors of this one.
  template <std::size_t First, index_t Group, class P, std::size_t... I>
  static inline __attribute__((always_inline)) void by_columns(const P& pre, const scalar* const* src,
                                                              scalar* __restrict out0, scalar* __restrict out1,
                                                              index_t m, drain* streamed, unsigned replicated,
                                                              std::index_sequence<I...>) {
    [[maybe_unused]] const P local = pre;
    alignas(64) scalar in_cols[(in_size > 0 ? in_size : 1) * chunk];
    alignas(64) scalar out_cols[out_size * chunk];
    constexpr std::array<int, sizeof...(I) + 1> in_offsets = column_offsets<First>(std::index_sequence<I...>{});
    constexpr int out1_offset = output<0>::size * chunk;
    scalar* const out_rows[2] = {out0, out1};
    for (index_t c0 = 0; c0 < m; c0 += chunk) {
      // The last chunk is at least a vector and ends at m: when m is not whole vectors
      // its first vector starts back over elements already computed, which get the
      // same bits again (nothing here reads an output).
      const index_t n = std::max(std::min(chunk, m - c0), Group);
      const index_t k0 = std::min(c0, m - n);
      const scalar* cols[sizeof...(I) > 0 ? sizeof...(I) : 1] = {
          (input<First + I>::size == 1 ? src[First + I] + k0
                                       : ((k0 == 0 || !(replicated >> (First + I) & 1)
                                               ? columns<std::tuple_element_t<First + I, inputs>>::from_rows(
                                                     in_cols + in_offsets[I], src[First + I] + k0 * input<First + I>::size, n)
                                               : void()),
                                          in_cols + in_offsets[I]))...};
      scalar* oc[2] = {output<0>::size == 1 ? out0 + k0 : out_cols, out_cols + out1_offset};
      if constexpr (nout == 2)
        if (output<1>::size == 1) oc[1] = out1 + k0;
      for (index_t v = 0; v < n; v += Group) {
        const index_t g = std::min(v, n - Group);  // likewise, the chunk's last vector ends at n
        if constexpr (First == 1) {
          for (index_t k = g; k < g + Group; ++k)
            store_columns(sig::result::wrap(K::finish(local, columns<std::tuple_element_t<First + I, inputs>>::load(cols[I], k)...)), oc, k);
        } else if constexpr (has_fast_path<K>::value) {
          // One test for the vector, taken as a whole (a branch per element would not
          // vectorise): all on the fast path, or the full kernel, which gives fast's
          // bits wherever on_fast_path holds (the kernels' contract).
          int on_fast_path = 0;  // a count, not a bool array or an early exit: the test vectorises
          for (index_t k = g; k < g + Group; ++k)
            on_fast_path += K::on_fast_path(columns<std::tuple_element_t<I, inputs>>::load(cols[I], k)...) ? 1 : 0;
          if (on_fast_path == Group) {
            for (index_t k = g; k < g + Group; ++k)
              store_columns(sig::result::wrap(K::fast(columns<std::tuple_element_t<I, inputs>>::load(cols[I], k)...)), oc, k);
          } else {
            for (index_t k = g; k < g + Group; ++k)
              store_columns(sig::result::wrap(K::apply(columns<std::tuple_element_t<I, inputs>>::load(cols[I], k)...)), oc, k);
          }
        } else {
          for (index_t k = g; k < g + Group; ++k)
            store_columns(sig::result::wrap(K::apply(columns<std::tuple_element_t<I, inputs>>::load(cols[I], k)...)), oc, k);
        }
        if (streamed) streamed->step(out_rows, k0, Group);
      }
      if constexpr (output<0>::size > 1)
        columns<std::tuple_element_t<0, outputs>>::to_rows(out_rows[0] + k0 * output<0>::size, oc[0], n);
      if constexpr (nout == 2)
        if constexpr (output<1>::size > 1)
          columns<std::tuple_element_t<1, outputs>>::to_rows(out_rows[1] + k0 * output<1>::size, oc[1], n);
    }
    if (streamed) streamed->step(out_rows, m, m);
  }

  template <std::size_t First, std::size_t... I>
  static constexpr std::array<int, sizeof...(I) + 1> column_offsets(std::index_sequence<I...>) {
    std::array<int, sizeof...(I) + 1> offsets{};
    int at = 0, i = 0;
    ((offsets[i++] = at, at += input<First + I>::size == 1 ? 0 : input<First + I>::size * int(chunk)), ...);
    (void)i;
    return offsets;
  }

  static inline __attribute__((always_inline)) void store_columns(const outputs& r, scalar* const* oc, index_t k) {
    columns<std::tuple_element_t<0, outputs>>::store(oc[0], k, std::get<0>(r));
    if constexpr (nout == 2) columns<std::tuple_element_t<1, outputs>>::store(oc[1], k, std::get<1>(r));
  }

  template <index_t Group, class P>
  QUATKIT_FAST_LOOP static void prepared_loop_fast(const P& pre, const scalar* const* src, scalar* __restrict out0,
                                                   scalar* __restrict out1, index_t m, drain* streamed,
                                                   unsigned replicated) {
    by_columns<1, Group>(pre, src, out0, out1, m, streamed, replicated, std::make_index_sequence<nin - 1>{});
  }
  template <class P>
  QUATKIT_EXACT_LOOP static void prepared_loop_exact(const P& pre, const scalar* const* src, scalar* __restrict out0,
                                  scalar* __restrict out1, index_t m) {
    compute_prepared_each(pre, src, out0, out1, m, std::make_index_sequence<nin - 1>{});
  }
  template <class P>
  QUATKIT_ALONE_LOOP static void prepared_loop_alone(const P& pre, const scalar* const* src, scalar* __restrict out0,
                                                    scalar* __restrict out1) {
    compute_prepared_each(pre, src, out0, out1, 1, std::make_index_sequence<nin - 1>{});
  }

  template <class P, std::size_t... I>
  static inline __attribute__((always_inline)) void compute_prepared_each(const P& pre, const scalar* const* src,
                                                                           scalar* __restrict out0,
                                                                           scalar* __restrict out1, index_t m,
                                                                           std::index_sequence<I...>) {
    const P local = pre;
    const scalar* s[nin - 1 > 0 ? nin - 1 : 1] = {src[I + 1]...};
    for (index_t k = 0; k < m; ++k)
      store(sig::result::wrap(
                K::finish(local, layout<std::tuple_element_t<I + 1, inputs>>::load(s[I] + k * input<I + 1>::size)...)),
            out0, out1, k);
  }

  static inline __attribute__((always_inline)) void store(const outputs& r, scalar* __restrict out0,
                                                           scalar* __restrict out1, index_t k) {
    layout<std::tuple_element_t<0, outputs>>::store(out0 + k * output<0>::size, std::get<0>(r));
    if constexpr (nout == 2) layout<std::tuple_element_t<1, outputs>>::store(out1 + k * output<1>::size, std::get<1>(r));
    (void)out1;
  }
};

}  // namespace quatkit::loops
