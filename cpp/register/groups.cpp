// The groups family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "loops/reduce.hpp"

namespace quatkit::registry {

namespace {

// A reduction row (loops/reduce.hpp): float32 and float64 loops whose index outputs,
// if any, are npy_intp in both.
template <bool Indices> ufunc_row reduce_row(const char* name, const char* arguments, const char* doc) {
  using F = quatkit::loops::reduce_gufunc<float, Indices>;
  using D = quatkit::loops::reduce_gufunc<double, Indices>;
  ufunc_row r = row_of<F, D>(name, arguments, doc);
  for (int i = F::first_index_operand; i < F::nargs; ++i) r.types[i] = r.types[F::nargs + i] = NPY_INTP;
  return r;
}

}  // namespace

void add_groups_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // groups.hpp
      reduce_row<false>("reduce", "q, left, right", "Of the products l ⊗ q ⊗ r, the one of the smallest angle."),
      reduce_row<true>("reduce_indices", "q, left, right",
                       "reduce's product and the indices of its l in left and r in right."),
  });
}

}  // namespace quatkit::registry
