// Small dense solvers in double: the top eigenvector of a symmetric 4×4 matrix and a
// 3×3 positive definite solve, for the statistics of rotations (motion.hpp: the
// chordal mean and Wahba's problem).
#pragma once

#include <cmath>

#include <glm/vec4.hpp>

namespace quatkit {

// The unit eigenvector of the largest eigenvalue of a symmetric 4×4 matrix m, by
// cyclic Jacobi rotations (Golub & Van Loan, Algorithm 8.5.2): each rotation zeroes
// one off-diagonal pair; convergence is quadratic, a few sweeps for 4×4. Eigenvectors
// come out orthonormal to rounding and accurate relative to the eigenvalue gaps.
inline glm::dvec4 top_eigenvector(double m[4][4]) {
  double v[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int sweep = 0; sweep < 32; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < 3; ++p)
      for (int q = p + 1; q < 4; ++q) {
        const double apq = m[p][q];
        // Negligible against the diagonal: leaving it changes no eigenvector digit.
        if (!(std::fabs(apq) > 1e-20 * (std::fabs(m[p][p]) + std::fabs(m[q][q])))) {
          if (!std::isnan(apq)) m[p][q] = m[q][p] = 0;
          continue;
        }
        rotated = true;
        const double theta = (m[q][q] - m[p][p]) / (2 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::hypot(1.0, theta));
        const double c = 1 / std::sqrt(1 + t * t), s = t * c;
        for (int k = 0; k < 4; ++k) {
          const double kp = m[k][p], kq = m[k][q];
          m[k][p] = c * kp - s * kq, m[k][q] = s * kp + c * kq;
        }
        for (int k = 0; k < 4; ++k) {
          const double pk = m[p][k], qk = m[q][k];
          m[p][k] = c * pk - s * qk, m[q][k] = s * pk + c * qk;
        }
        m[p][q] = m[q][p] = 0;
        for (int k = 0; k < 4; ++k) {
          const double kp = v[k][p], kq = v[k][q];
          v[k][p] = c * kp - s * kq, v[k][q] = s * kp + c * kq;
        }
      }
    if (!rotated) break;
  }
  int top = 0;
  for (int k = 1; k < 4; ++k)
    if (m[k][k] > m[top][top]) top = k;
  return glm::dvec4(v[0][top], v[1][top], v[2][top], v[3][top]);
}

// x = h⁻¹ b for symmetric h by Cholesky; false (x untouched) when a pivot is not
// above `floor`, i.e. h is indefinite or too close to singular to trust the step.
inline bool solve_positive_definite(const double h[3][3], const double b[3], double floor, double x[3]) {
  double l[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j <= i; ++j) {
      double s = h[i][j];
      for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
      if (i == j) {
        if (!(s > floor)) return false;
        l[i][i] = std::sqrt(s);
      } else {
        l[i][j] = s / l[j][j];
      }
    }
  double y[3];
  for (int i = 0; i < 3; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * y[k];
    y[i] = s / l[i][i];
  }
  for (int i = 2; i >= 0; --i) {
    double s = y[i];
    for (int k = i + 1; k < 3; ++k) s -= l[k][i] * x[k];
    x[i] = s / l[i][i];
  }
  return true;
}

}  // namespace quatkit
