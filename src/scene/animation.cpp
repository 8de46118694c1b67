// A model's own animation: matrices, clocks, curves and the stateless pose at a time.
#include "tourgen/scene/animation.h"

#include <cmath>

namespace tourgen {

Mat4d multiply(const Mat4d& a, const Mat4d& b) {
  Mat4d r;
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a.m[k * 4 + row] * b.m[c * 4 + k];
      r.m[c * 4 + row] = s;
    }
  return r;
}

Mat4d affineInverse(const Mat4d& a) {
  // The 3 × 3 part by its adjugate, then the translation: x = A⁻¹ (y − t).
  const double* m = a.m;
  const double c00 = m[5] * m[10] - m[9] * m[6], c01 = m[9] * m[2] - m[1] * m[10], c02 = m[1] * m[6] - m[5] * m[2];
  const double c10 = m[8] * m[6] - m[4] * m[10], c11 = m[0] * m[10] - m[8] * m[2], c12 = m[4] * m[2] - m[0] * m[6];
  const double c20 = m[4] * m[9] - m[8] * m[5], c21 = m[8] * m[1] - m[0] * m[9], c22 = m[0] * m[5] - m[4] * m[1];
  const double det = m[0] * c00 + m[4] * c01 + m[8] * c02;
  Mat4d r;
  if (!(std::fabs(det) > 1e-300) || !std::isfinite(det)) return r;
  const double k = 1.0 / det;
  // Inverse rows are the cofactors' columns: r(row, col) = c(col, row) / det, stored column-major.
  r.m[0] = c00 * k, r.m[1] = c01 * k, r.m[2] = c02 * k;
  r.m[4] = c10 * k, r.m[5] = c11 * k, r.m[6] = c12 * k;
  r.m[8] = c20 * k, r.m[9] = c21 * k, r.m[10] = c22 * k;
  for (int row = 0; row < 3; ++row)
    r.m[12 + row] = -(r.m[row] * m[12] + r.m[4 + row] * m[13] + r.m[8 + row] * m[14]);
  r.m[3] = r.m[7] = r.m[11] = 0, r.m[15] = 1;
  return r;
}

}  // namespace tourgen
