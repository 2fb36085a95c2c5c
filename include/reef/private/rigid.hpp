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
// sin x and cos x. A step turns a grain by far less than 1/32 rad, where the Taylor
// series to x^7 and x^8 are exact to rounding (the first terms left out are below
// 8e-20 and 3e-22); this spares the library's sincos, once a third of a flowing LS
// bed's instructions (ten calls per grain and step in FreeRotate). Split in two
// halves (Estrin) so that the latency on a chain of rotations stays short.
inline void SinCos(double x, double *s, double *c)
{
  if (std::fabs(x) <= 0.03125) {
    const double x2 = x * x, x4 = x2 * x2;
    *s = x + (x * x2) * ((-1.0 / 6 + x2 * (1.0 / 120)) + x4 * (-1.0 / 5040));
    *c = (1 - 0.5 * x2) + x4 * ((1.0 / 24 - x2 * (1.0 / 720)) + x4 * (1.0 / 40320));
  } else {
    *s = std::sin(x);
    *c = std::cos(x);
  }
}
// q <- exp(w dt) q: rotation by the world angular velocity w over dt.
inline void QuatRotateWorld(double q[4], const double w[3], double dt)
{
  const double wn = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (!(wn > 0)) return;
  double       s, c;
  SinCos(0.5 * wn * dt, &s, &c);
  s /= wn;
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

// q <- q * rotation about body axis `ax` by the angle 2 x; pi <- R_ax(2 x)^T pi.
// The half-angle gives both: sin 2x = 2 sin x cos x, cos 2x = 1 - 2 sin^2 x.
template <int ax>
inline void AxisFlow(double x, double pi[3], double q[4])
{
  constexpr int a = (ax + 1) % 3, b = (ax + 2) % 3;
  double        sh, ch;
  SinCos(x, &sh, &ch);
  const double c = 1 - 2 * sh * sh, s = 2 * sh * ch;
  const double pa = pi[a], pb = pi[b];
  pi[a] = c * pa + s * pb;
  pi[b] = -s * pa + c * pb;
  const double w = q[3], qa[3] = {q[0], q[1], q[2]};
  // (q x r) with r = (sh e_ax, ch): w = qw ch - qv.rv, v = qw rv + ch qv + qv x rv
  q[ax] = w * sh + ch * qa[ax];
  q[a]  = ch * qa[a] + sh * qa[b];
  q[b]  = ch * qa[b] - sh * qa[a];
  q[3]  = w * ch - qa[ax] * sh;
}

// Free rotation over dt of a body with principal moments I, body angular
// momentum pi (updated) and orientation q (x y z w, updated): the symmetric
// splitting of Dullweber, Leimkuhler and McLachlan (1997), which conserves
// angular momentum exactly and energy without drift. Inline: each flow waits on
// the one before, so the loop over grains must let the next grain's chain overlap.
inline void FreeRotate(const double I[3], double pi[3], double q[4], double dt)
{
  const double h0 = 0.25 * dt / I[0], h1 = 0.25 * dt / I[1], h2 = 0.5 * dt / I[2]; // half-angles per unit momentum
  AxisFlow<0>(h0 * pi[0], pi, q);
  AxisFlow<1>(h1 * pi[1], pi, q);
  AxisFlow<2>(h2 * pi[2], pi, q);
  AxisFlow<1>(h1 * pi[1], pi, q);
  AxisFlow<0>(h0 * pi[0], pi, q);
  const double inq = 1 / std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int k = 0; k < 4; ++k) q[k] *= inq;
}

} // namespace reef
