// The loop adapter for kernels with a core dimension of variable length n: keyframe
// tracks, integrated paths, means and alignments over n quaternions or vectors.
//
// A kernel's C++ signature says its gufunc signature, as for the fixed-shape kernels
// (adapters.hpp): a parameter of type
//   T, vec3<T>, quat<T>                 is an input of core shape (), (3), (4)
//   sequence<T>, sequence<vec3<T>>, ... is an input of core shape (n), (n,3), (n,4)
//   sequence_out<quat<T>>, ...          is an output of core shape (n,4), ...
// and a non-void return value is one more output (after the sequence_out ones), or one
// output per member of a returned std::tuple (a pose: quat<T> and vec3<T>). All
// sequences of one kernel share the one dimension n, so numpy checks that their
// lengths agree. For example
//   void integrate_path(quat<T>, sequence<vec3<T>>, sequence<T>, sequence_out<quat<T>>)
// is "(4),(n,3),(n)->(n,4)" and quat<T> mean(sequence<quat<T>>, sequence<T>) is
// "(n,4),(n)->(4)". The sequence views (quatkit/sequence_view.hpp) carry the strides;
// kernels only index.
#pragma once

#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "loops/layout.hpp"
#include "loops/pool.hpp"
#include "quatkit/sequence_view.hpp"

namespace quatkit::loops {

// How one kernel parameter maps to a numpy operand: its core dimensions, its piece of
// the gufunc signature, and the value the kernel receives for one outer iteration.
template <class A> struct operand {
  using scalar = typename strided<A>::scalar;
  static constexpr bool is_output = false;
  static constexpr bool is_sequence = false;
  static constexpr int core_ndim = strided<A>::core_ndim;
  static std::string signature() { return std::string("(") + strided<A>::shape + ")"; }
  static A make(char* p, index_t, const index_t* cs) { return strided<A>::load(p, cs); }
};

template <class V> struct operand<quatkit::sequence<V>> {
  using scalar = typename strided<V>::scalar;
  static constexpr bool is_output = false;
  static constexpr bool is_sequence = true;
  static constexpr int core_ndim = 1 + strided<V>::core_ndim;
  static std::string signature() { return std::string("(n") + (*strided<V>::shape ? "," : "") + strided<V>::shape + ")"; }
  static quatkit::sequence<V> make(char* p, index_t n, const index_t* cs) { return {p, n, cs[0], cs + 1}; }
};

template <class V> struct operand<quatkit::sequence_out<V>> {
  using scalar = typename strided<V>::scalar;
  static constexpr bool is_output = true;
  static constexpr bool is_sequence = true;
  static constexpr int core_ndim = 1 + strided<V>::core_ndim;
  static std::string signature() { return operand<quatkit::sequence<V>>::signature(); }
  static quatkit::sequence_out<V> make(char* p, index_t n, const index_t* cs) { return {p, n, cs[0], cs + 1}; }
};

// A kernel's return value as the tuple of its outputs: none for void, one for a value,
// the members of a std::tuple.
template <class R> struct results {
  using type = std::tuple<R>;
  static type wrap(R r) { return type(r); }
};
template <> struct results<void> {
  using type = std::tuple<>;
};
template <class... R> struct results<std::tuple<R...>> {
  using type = std::tuple<R...>;
  static type wrap(std::tuple<R...> r) { return r; }
};

template <class F> struct function_parts;
template <class R, class... A> struct function_parts<R (*)(A...)> {
  using result = R;
  using params = std::tuple<std::decay_t<A>...>;
};

// The gufunc side of a kernel signature F, a function pointer type R (*)(A...): its
// operand counts, scalar type and numpy signature string. sequence_gufunc adds the
// loop that calls a kernel of that signature; the keyframe tracks (track.hpp) take
// only the signature and evaluate through their segment kernel instead.
template <class F> struct sequence_signature {
  using parts = function_parts<F>;
  using params = typename parts::params;
  using result = typename parts::result;
  static constexpr int nparams = std::tuple_size_v<params>;
  static constexpr bool has_result = !std::is_void_v<result>;
  using result_tuple = typename results<result>::type;
  static constexpr int nresults = std::tuple_size_v<result_tuple>;

  template <std::size_t... I> static constexpr int count_outputs(std::index_sequence<I...>) {
    return (0 + ... + int(operand<std::tuple_element_t<I, params>>::is_output));
  }
  template <std::size_t... I> static constexpr bool outputs_last(std::index_sequence<I...>) {
    bool seen_output = false, ok = true;
    ((ok = ok && (operand<std::tuple_element_t<I, params>>::is_output || !seen_output),
      seen_output = seen_output || operand<std::tuple_element_t<I, params>>::is_output),
     ...);
    return ok;
  }
  template <std::size_t... I> static constexpr bool any_sequence(std::index_sequence<I...>) {
    return (false || ... || operand<std::tuple_element_t<I, params>>::is_sequence);
  }

  using all = std::make_index_sequence<nparams>;
  static constexpr int nout = count_outputs(all{}) + nresults;
  static constexpr int nin = nparams - count_outputs(all{});
  static constexpr int nargs = nin + nout;
  static_assert(outputs_last(all{}), "sequence_out parameters come after every input");
  static_assert(any_sequence(all{}), "a sequence kernel has a sequence operand (else use adapters.hpp)");
  static_assert(nin > 0 && nout > 0);
  using scalar = typename operand<std::tuple_element_t<0, params>>::scalar;

  // numpy's signature string, e.g. "(4),(n,3),(n)->(n,4)".
  static std::string signature() {
    std::string s = join_from<0>(std::make_index_sequence<nin>{}) + "->";
    std::string outs = join_from<nin>(std::make_index_sequence<nparams - nin>{});
    outs += join_results(std::make_index_sequence<nresults>{}, outs.empty());
    return s + outs;
  }

  // Where n falls among the signature's distinct dimension names, numpy's numbering.
  static int position_of_n(const std::string& sig) {
    std::vector<std::string> names;
    std::string name;
    for (char c : sig) {
      if (c == ',' || c == ')') {
        if (!name.empty()) {
          if (name == "n") break;
          bool seen = false;
          for (const std::string& known : names) seen = seen || known == name;
          if (!seen) names.push_back(name);
        }
        name.clear();
      } else if (c != '(' && c != '-' && c != '>') {
        name += c;
      }
    }
    return int(names.size());
  }

  // Offset of parameter K's core strides within steps[nargs:]; the result comes last.
  template <std::size_t... I> static constexpr int sum_core_ndim(std::index_sequence<I...>) {
    return (0 + ... + operand<std::tuple_element_t<I, params>>::core_ndim);
  }
  template <std::size_t K> static constexpr int core_offset() { return sum_core_ndim(std::make_index_sequence<K>{}); }
  // Offset of result R's core strides: after every parameter's and the results' before R.
  template <std::size_t... I> static constexpr int sum_result_core_ndim(std::index_sequence<I...>) {
    return (0 + ... + operand<std::tuple_element_t<I, result_tuple>>::core_ndim);
  }
  template <std::size_t R> static constexpr int result_core_offset() {
    return core_offset<nparams>() + sum_result_core_ndim(std::make_index_sequence<R>{});
  }

 private:
  // The signatures of parameters First, First + 1, ..., comma-separated.
  template <std::size_t First, std::size_t... I> static std::string join_from(std::index_sequence<I...>) {
    std::string s;
    ((s += (I ? "," : ""), s += operand<std::tuple_element_t<First + I, params>>::signature()), ...);
    return s;
  }
  template <std::size_t... R> static std::string join_results(std::index_sequence<R...>, bool first) {
    std::string s;
    ((s += (R || !first ? "," : ""), s += operand<std::tuple_element_t<R, result_tuple>>::signature()), ...);
    return s;
  }
};

template <auto Kernel> struct sequence_gufunc : sequence_signature<decltype(Kernel)> {
  using base = sequence_signature<decltype(Kernel)>;
  using typename base::params;
  using typename base::result;
  using base::has_result;
  using base::nargs;
  using base::nparams;
  using base::nresults;
  using typename base::result_tuple;

  // The ufunc inner loop: dims[0] outer iterations, then the size of each distinct
  // core dimension in the order of its first appearance in the signature (fixed sizes
  // such as 4 count too: "(4),(n,3)" gives dims = {outer, 4, n, 3}); steps[0:nargs]
  // are the outer strides, steps[nargs:] the core strides of each operand in order.
  static void loop(char** args, const index_t* dims, const index_t* steps, void*) {
    static const int n_index = 1 + base::position_of_n(base::signature());
    run(args, dims[0], dims[n_index], steps, steps + nargs, typename base::all{});
  }

 private:
  // Outer iterations are independent (a query of a track, a path of a batch), so they
  // are split over the pool like any other loop; each is computed alike whatever its part.
  template <std::size_t... I>
  static void run(char** args, index_t outer, index_t n, const index_t* step, const index_t* core,
                  std::index_sequence<I...> all_params) {
    parallel_for(outer, 64, [&](index_t begin, index_t end) { run_range(args, begin, end, n, step, core, all_params); });
  }

  template <std::size_t... I>
  static void run_range(char** args, index_t begin, index_t end, index_t n, const index_t* step, const index_t* core,
                        std::index_sequence<I...>) {
    for (index_t k = begin; k < end; ++k) {
      if constexpr (has_result) {
        const result_tuple r = results<result>::wrap(Kernel(operand<std::tuple_element_t<I, params>>::make(
            args[I] + k * step[I], n, core + base::template core_offset<I>())...));
        store_results(args, k, step, core, r, std::make_index_sequence<nresults>{});
      } else {
        Kernel(operand<std::tuple_element_t<I, params>>::make(args[I] + k * step[I], n,
                                                               core + base::template core_offset<I>())...);
      }
    }
  }

  // The results go to the last nresults operands, in order.
  template <std::size_t... R>
  static void store_results(char** args, index_t k, const index_t* step, const index_t* core, const result_tuple& r,
                            std::index_sequence<R...>) {
    constexpr int first = nargs - nresults;
    (strided<std::tuple_element_t<R, result_tuple>>::store(args[first + R] + k * step[first + R],
                                                           core + base::template result_core_offset<R>(),
                                                           std::get<R>(r)),
     ...);
  }
};

}  // namespace quatkit::loops
