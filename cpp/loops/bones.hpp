// The loop adapter for skinning kernels (quatkit/skin.hpp): a table of B bone poses
// shared by vertices that each pick K of them by index.
//
// The gufunc signature is "(b,4),(b,3),(k),(k),(3)->(3)": the bones' q and t, one
// vertex's bone indices (an integer operand, npy_intp) and weights, its rest position,
// and its skinned position. Each outer iteration is a vertex. Where the bone table is
// the same for every vertex of the call (q and t of outer stride 0, the usual
// broadcast), each bone is prepared once, before the vertices are split over the pool;
// otherwise each vertex's table is prepared as it comes (once for a run of vertices
// that share it). An index outside [0, B), negative ones included, makes that vertex
// NaN and reads nothing (the façade refuses such indices before calling). A vertex's
// result does not depend on the part of the split it falls in.
#pragma once

#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "loops/layout.hpp"
#include "loops/pool.hpp"
#include "quatkit/sequence_view.hpp"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(QUATKIT_NO_CLONES)
#if defined(QUATKIT_NO_AVX512)
#define QUATKIT_BONES_LOOP __attribute__((target_clones("arch=x86-64-v3", "default"), flatten))
#else
#define QUATKIT_BONES_LOOP __attribute__((target_clones("avx512f", "arch=x86-64-v3", "default"), flatten))
#endif
#else
#define QUATKIT_BONES_LOOP
#endif

namespace quatkit::loops {

template <class Kernel, class T> struct bones_gufunc {
  using scalar = T;
  using bone = typename Kernel::bone;
  static constexpr int nin = 5, nout = 1, nargs = 6;
  // The operand that holds bone indices (npy_intp); the others are T.
  static constexpr int index_operand = 2;
  static std::string signature() { return "(b,4),(b,3),(k),(k),(3)->(3)"; }

  // dims = {outer, b, 4, 3, k} (core dimensions in the order of first appearance);
  // core strides: q (b, 4), t (b, 3), bones (k), weights (k), points (3), out (3).
  static void loop(char** args, const index_t* dims, const index_t* steps, void*) {
    const index_t outer = dims[0], nb = dims[1], k = dims[4];
    const index_t* cs = steps + nargs;
    if (steps[0] == 0 && steps[1] == 0) {
      const std::vector<bone> table = prepare(args[0], args[1], nb, cs);
      parallel_for(outer, 256, [&](index_t begin, index_t end) { vertices(args, steps, cs, table, nb, k, begin, end); });
    } else {
      parallel_for(outer, 64, [&](index_t begin, index_t end) {
        std::vector<bone> table;
        const char *q = nullptr, *t = nullptr;
        for (index_t v = begin; v < end; ++v) {
          const char *qv = args[0] + v * steps[0], *tv = args[1] + v * steps[1];
          if (v == begin || qv != q || tv != t) table = prepare(q = qv, t = tv, nb, cs);
          vertex(args, steps, cs, table, nb, k, v);
        }
      });
    }
  }

 private:
  // The vertices [begin, end) over one table: one clone per instruction set, as the fast
  // loops of adapters.hpp, but with trapping maths as written, so every clone computes
  // the same operations (no contraction, no reordering) and gives the same bits.
  QUATKIT_BONES_LOOP static void vertices(char** args, const index_t* steps, const index_t* cs,
                                          const std::vector<bone>& table, index_t nb, index_t k, index_t begin,
                                          index_t end) {
    for (index_t v = begin; v < end; ++v) vertex(args, steps, cs, table, nb, k, v);
  }

  static std::vector<bone> prepare(const char* q, const char* t, index_t nb, const index_t* cs) {
    std::vector<bone> table;
    table.reserve(static_cast<std::size_t>(nb));
    for (index_t i = 0; i < nb; ++i)
      table.push_back(Kernel::prepare(strided<quat<T>>::load(q + i * cs[0], cs + 1),
                                      strided<vec3<T>>::load(t + i * cs[2], cs + 3)));
    return table;
  }

  static void vertex(char** args, const index_t* steps, const index_t* cs, const std::vector<bone>& table, index_t nb,
                     index_t k, index_t v) {
    const char* bones = args[2] + v * steps[2];
    const char* weights = args[3] + v * steps[3];
    const vec3<T> p = strided<vec3<T>>::load(args[4] + v * steps[4], cs + 6);
    char* out = args[5] + v * steps[5];
    const auto index = [&](index_t j) { return strided_index(bones + j * cs[4]); };
    bool in_range = true;
    for (index_t j = 0; j < k; ++j)
      in_range &= static_cast<std::make_unsigned_t<index_t>>(index(j)) < static_cast<std::make_unsigned_t<index_t>>(nb);
    if (!in_range) {
      strided<vec3<T>>::store(out, cs + 7, vec3<T>(std::numeric_limits<T>::quiet_NaN()));
      return;
    }
    const auto influence = [&](index_t j) {
      return std::pair<const bone&, T>(table[static_cast<std::size_t>(index(j))],
                                       strided<T>::load(weights + j * cs[5]));
    };
    strided<vec3<T>>::store(out, cs + 7, Kernel::apply(k, influence, p));
  }

  static index_t strided_index(const char* p) {
    index_t i;
    std::memcpy(&i, p, sizeof(i));
    return i;
  }
};

}  // namespace quatkit::loops
