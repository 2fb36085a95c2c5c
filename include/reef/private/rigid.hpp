// Small rigid-body helpers on raw arrays: quaternions (x y z w, body -> world).
#pragma once

#include <cmath>

namespace reef {

// Row-major rotation matrix of a unit quaternion.
inline void QuatToMatrix(const double q[4], double R[9])
{
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  R[0] = 1 - 2 * (y * y + z * z); R[1] = 2 * (x * y - z * w);     R[2] = 2 * (x * z + y * w);
  R[3] = 2 * (x * y + z * w);     R[4] = 1 - 2 * (x * x + z * z); R[5] = 2 * (y * z - x * w);
  R[6] = 2 * (x * z - y * w);     R[7] = 2 * (y * z + x * w);     R[8] = 1 - 2 * (x * x + y * y);
}
// b = R^T a
inline void MatTVec(const double R[9], const double a[3], double b[3])
{
  b[0] = R[0] * a[0] + R[3] * a[1] + R[6] * a[2];
  b[1] = R[1] * a[0] + R[4] * a[1] + R[7] * a[2];
  b[2] = R[2] * a[0] + R[5] * a[1] + R[8] * a[2];
}
// b = R a
inline void MatVec(const double R[9], const double a[3], double b[3])
{
  b[0] = R[0] * a[0] + R[1] * a[1] + R[2] * a[2];
  b[1] = R[3] * a[0] + R[4] * a[1] + R[5] * a[2];
  b[2] = R[6] * a[0] + R[7] * a[1] + R[8] * a[2];
}
// q <- exp(w dt) q: rotation by the world angular velocity w over dt.
inline void QuatRotateWorld(double q[4], const double w[3], double dt)
{
  const double wn = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (!(wn > 0)) return;
  const double th = wn * dt, s = std::sin(0.5 * th) / wn, c = std::cos(0.5 * th);
  const double r[3] = {w[0] * s, w[1] * s, w[2] * s};
  const double x = q[0], y = q[1], z = q[2], qw = q[3];
  // r x q: w = c qw - r.qv, v = c qv + qw r + r x qv
  q[0] = c * x + qw * r[0] + (r[1] * z - r[2] * y);
  q[1] = c * y + qw * r[1] + (r[2] * x - r[0] * z);
  q[2] = c * z + qw * r[2] + (r[0] * y - r[1] * x);
  q[3] = c * qw - (r[0] * x + r[1] * y + r[2] * z);
  const double nq = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int k = 0; k < 4; ++k) q[k] /= nq;
}

} // namespace reef
