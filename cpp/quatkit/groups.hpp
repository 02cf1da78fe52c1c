// Reduction by symmetry groups: of the products l ⊗ q ⊗ r, l from a left group L and r
// from a right group R, the one of the smallest rotation angle (SciPy's Rotation.reduce).
//
// The angle θ of a unit product p is 2 acos(|p.w|), so the smallest angle is the largest
// |w|. With l and r unit, |l ⊗ q ⊗ r| = |q| for every pair, so |w| ranks the products as
// it ranks their normalized forms, whatever |q|. The group elements are normalized
// once; q is taken as it comes, and the result keeps its norm and the product's sign
// (no w >= 0 rule: the product as it comes, as in SciPy).
//
// The real part is invariant under cyclic shifts, Re(l ⊗ q ⊗ r) = Re(r ⊗ l ⊗ q), and
// Re(p ⊗ q) = p.w q.w − p.v·q.v = conj(p)·q, so each pair's score is the 4-D dot product
// |c·q| with its candidate c = conj(r ⊗ l), made once per pair of groups. Pairs of the
// same candidate up to sign tie exactly (for two groups, L·R pairs have only as many
// candidates as the group they generate has elements: 24 for the octahedral group on
// both sides, not 576); the table keeps each candidate once, with its first pair in l-major
// order, so that a tie goes to that pair whatever the rounding of the products. Two
// candidates are the same when they agree within 256 ε (per component, either sign):
// farther apart than rounding can take one product, closer than distinct rotations of a
// group ever are.
//
// The choice is np.argmax's over the grid of pairs flattened l major: the first pair, in
// that order, of the largest score. Scores are compared as integers (common.hpp's
// magnitude_bits of |c·q|, which orders like the value), which raises no "invalid" flag
// and orders NaN above every number, as argmax does (it returns the first NaN): a NaN q
// makes every score NaN and picks pair (0, 0), whose product is NaN. An empty group
// leaves nothing to choose from: NaN and indices −1.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "quatkit/algebra.hpp"
#include "quatkit/common.hpp"
#include "quatkit/sequence_view.hpp"

namespace quatkit {

// The reduced quaternion l ⊗ q ⊗ r and the indices of l and r.
template <class T> struct reduction {
  quat<T> q;
  std::ptrdiff_t left, right;
};

// A pair of groups, prepared: their normalized elements and the distinct candidates
// conj(r ⊗ l) as four component arrays, each with its first pair (l, r).
template <class T> class reduction_table {
 public:
  reduction_table(sequence<quat<T>> left, sequence<quat<T>> right) {
    for (std::ptrdiff_t i = 0; i < left.size(); ++i) left_.push_back(normalize(left[i]));
    for (std::ptrdiff_t j = 0; j < right.size(); ++j) right_.push_back(normalize(right[j]));
    for (std::size_t i = 0; i < left_.size(); ++i)
      for (std::size_t j = 0; j < right_.size(); ++j) add(conjugate(multiply(right_[j], left_[i])), i, j);
  }

  reduction<T> reduce(quat<T> q) const {
    if (w_.empty()) return {nan_quat<T>(), -1, -1};
    std::size_t best = 0;
    typename float_bits<T>::uint best_score = -1;  // below every score (scores are >= 0)
    for (std::size_t k = 0; k < w_.size(); ++k) {
      const typename float_bits<T>::uint s = magnitude_bits(x_[k] * q.x + y_[k] * q.y + z_[k] * q.z + w_[k] * q.w);
      if (s > best_score) best_score = s, best = k;
    }
    const std::size_t i = l_[best], j = r_[best];
    return {multiply(multiply(left_[i], q), right_[j]), std::ptrdiff_t(i), std::ptrdiff_t(j)};
  }

 private:
  // c, unless it is an earlier candidate up to sign (NaN never is one).
  void add(quat<T> c, std::size_t i, std::size_t j) {
    const typename float_bits<T>::uint tolerance = magnitude_bits(T(256) * std::numeric_limits<T>::epsilon());
    for (std::size_t k = 0; k < w_.size(); ++k) {
      const quat<T> d = make_quat(x_[k], y_[k], z_[k], w_[k]);
      if (largest(c - d) <= tolerance || largest(c + d) <= tolerance) return;
    }
    x_.push_back(c.x), y_.push_back(c.y), z_.push_back(c.z), w_.push_back(c.w);
    l_.push_back(i), r_.push_back(j);
  }

  // The largest |component| of a, as magnitude bits (NaN above every number).
  static typename float_bits<T>::uint largest(quat<T> a) {
    const typename float_bits<T>::uint x = magnitude_bits(a.x), y = magnitude_bits(a.y);
    const typename float_bits<T>::uint z = magnitude_bits(a.z), w = magnitude_bits(a.w);
    const typename float_bits<T>::uint xy = x > y ? x : y, zw = z > w ? z : w;
    return xy > zw ? xy : zw;
  }

  std::vector<quat<T>> left_, right_;
  std::vector<T> x_, y_, z_, w_;
  std::vector<std::size_t> l_, r_;
};

}  // namespace quatkit
