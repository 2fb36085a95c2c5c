// Private helpers of the SH shape shared by its source files.
#pragma once

#include <reef/sh.hpp>

namespace reef {

// Radial function with the gradient and Hessian of its polynomial extension R(u).
double SHRadialHessian(const SHGeometry &G, const double u[3], double gR[3], double H[9]);
// Unit direction of angles (theta, phi).
inline void SHDirection(double th, double ph, double u[3])
{
  const double s = std::sin(th);
  u[0] = s * std::cos(ph), u[1] = s * std::sin(ph), u[2] = std::cos(th);
}
inline void Mat3Vec(const double M[9], const double v[3], double out[3])
{
  for (int a = 0; a < 3; ++a) out[a] = M[3 * a] * v[0] + M[3 * a + 1] * v[1] + M[3 * a + 2] * v[2];
}
inline void Mat3TVec(const double M[9], const double v[3], double out[3])
{
  for (int a = 0; a < 3; ++a) out[a] = M[a] * v[0] + M[3 + a] * v[1] + M[6 + a] * v[2];
}
inline double Norm3(const double v[3]) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

} // namespace reef
