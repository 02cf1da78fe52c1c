// The loop adapter for reduction by symmetry groups (quatkit/groups.hpp): each
// quaternion against a left and a right group, of their own lengths l and r.
//
// The gufunc signature is "(4),(l,4),(r,4)->(4)", or "(4),(l,4),(r,4)->(4),(),()" with
// the indices of the chosen elements (npy_intp outputs) when Indices is true. Each outer
// iteration is one q. Where the groups are the same for every q of the call (outer
// stride 0, the usual broadcast) their table is made once, before the q are split over
// the pool; otherwise each q's is made as it comes (once for a run of q that share it).
// A result does not depend on the part of the split it falls in.
#pragma once

#include <memory>
#include <string>

#include "loops/layout.hpp"
#include "loops/pool.hpp"
#include "quatkit/groups.hpp"
#include "quatkit/sequence_view.hpp"

namespace quatkit::loops {

template <class T, bool Indices> struct reduce_gufunc {
  using scalar = T;
  static constexpr int nin = 3, nout = Indices ? 3 : 1, nargs = nin + nout;
  // The operands that hold indices (npy_intp); the others are T.
  static constexpr int first_index_operand = 4;
  static std::string signature() { return Indices ? "(4),(l,4),(r,4)->(4),(),()" : "(4),(l,4),(r,4)->(4)"; }

  // dims = {outer, 4, l, r}; core strides: q (4), left (l, 4), right (r, 4), out (4).
  static void loop(char** args, const index_t* dims, const index_t* steps, void*) {
    const index_t outer = dims[0];
    const index_t* cs = steps + nargs;
    if (outer == 0) return;
    const auto table = [&](index_t k) {
      return reduction_table<T>(sequence<quat<T>>(args[1] + k * steps[1], dims[2], cs[1], cs + 2),
                                sequence<quat<T>>(args[2] + k * steps[2], dims[3], cs[3], cs + 4));
    };
    if (steps[1] == 0 && steps[2] == 0) {
      const reduction_table<T> shared = table(0);
      parallel_for(outer, 256, [&](index_t begin, index_t end) {
        for (index_t k = begin; k < end; ++k) one(args, steps, cs, shared, k);
      });
    } else {
      parallel_for(outer, 64, [&](index_t begin, index_t end) {
        std::unique_ptr<reduction_table<T>> own;
        const char *l = nullptr, *r = nullptr;
        for (index_t k = begin; k < end; ++k) {
          const char *lk = args[1] + k * steps[1], *rk = args[2] + k * steps[2];
          if (k == begin || lk != l || rk != r) own = std::make_unique<reduction_table<T>>(table(k)), l = lk, r = rk;
          one(args, steps, cs, *own, k);
        }
      });
    }
  }

 private:
  static void one(char** args, const index_t* steps, const index_t* cs, const reduction_table<T>& table, index_t k) {
    const reduction<T> got = table.reduce(strided<quat<T>>::load(args[0] + k * steps[0], cs));
    strided<quat<T>>::store(args[3] + k * steps[3], cs + 5, got.q);
    if constexpr (Indices) {
      set(args[4] + k * steps[4], got.left);
      set(args[5] + k * steps[5], got.right);
    }
  }
};

}  // namespace quatkit::loops
