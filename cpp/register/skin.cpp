// The skin family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "quatkit/skin.hpp"

namespace quatkit::registry {

void add_skin_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // skin.hpp
      bones_row<quatkit::dual_quaternion_skin_kernel>("skin", "q, t, bones, weights, points",
                                                      "Dual-quaternion linear blending of bone poses at points."),
      bones_row<quatkit::linear_skin_kernel>("skin_linear", "q, t, bones, weights, points",
                                             "Linear blend skinning Σ w (rotate(q, p) + t) / Σ w at points."),
  });
}

}  // namespace quatkit::registry
