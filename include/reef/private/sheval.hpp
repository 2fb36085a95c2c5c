// The spherical-harmonic kind's narrow phase: the evaluator IntrudeKernel<SHEval>
// runs over a template's SH geometry (concept in reef/private/narrowphase.hpp).
#pragma once

#include <reef/private/narrowphase.hpp>
#include <reef/sh.hpp>

#include <algorithm>
#include <cmath>

namespace reef {

// Narrow-phase evaluator (see reef/private/narrowphase.hpp for the concept).
struct SHEval {
  const SHGeometry *G;
  explicit SHEval(const ShapeTemplate &t) : G(static_cast<const SHGeometry *>(t.geometry.get())) {}
  double Sdf(const double p[3], double g[3]) const { return SHSdf(*G, p, g); }
  // Sdf(p, g) and OutsideRadius(p) from one radial evaluation (the series or the
  // table, the costly part), each bit for bit what the two calls give.
  double SdfClear(const double p[3], double g[3], double *clear) const
  {
    double       ry, rad;
    const double phi = SHSdf(*G, p, g, &ry, &rad);
    *clear           = ry > 0 ? ClearanceOf(p, ry, rad) : OutsideRadius(p); // at o: its own call
    return phi;
  }
  // OutsideRadius at c from |y_c| and the radius r(y_c/|y_c|) there (the cone bound
  // only where ry > 0).
  double ClearanceOf(const double c[3], double ry, double rad) const
  {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double e = c[a] < G->lo[a] ? G->lo[a] - c[a] : c[a] > G->hi[a] ? c[a] - G->hi[a] : 0.0;
      d2 += e * e;
    }
    double r = std::max(std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) - G->rbound, std::sqrt(d2));
    if (ry > 0 && G->anorm > 0) r = std::max(r, (ry - rad) / (1 + G->lip * 1.5707963267948966 / ry) / G->anorm);
    return std::max(0.0, r * (1 - 1e-9));
  }
  // A radius below which BallOutside holds: the larger of what its bounding sphere,
  // box and cone tests allow; for the cone, asin x <= (pi/2) x on [0, 1] gives
  // |A| r < (|y_c| - r(u)) / (1 + lip pi / (2 |y_c|)).
  double OutsideRadius(const double c[3]) const
  {
    const double q[3] = {c[0] - G->o[0], c[1] - G->o[1], c[2] - G->o[2]};
    double       y[3], rad = 0;
    for (int a = 0; a < 3; ++a) y[a] = G->affine ? G->A[3 * a] * q[0] + G->A[3 * a + 1] * q[1] + G->A[3 * a + 2] * q[2] : q[a];
    const double ry = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
    if (ry > 0 && G->anorm > 0) rad = SHRadiusAt(*G, y, ry);
    return ClearanceOf(c, ry, rad);
  }
  // Certainly outside when the ball misses the bounding sphere or the bounding box
  // (both hold for every direction, SHGeometryCreate), or when, seen from o in the
  // fit space, the ball (centre y_c, radius |A| r) lies beyond the surface over the
  // whole cone of directions it subtends: |y_c| - |A| r > r(y_c/|y_c|) + lip * asin(|A| r / |y_c|),
  // since r varies by at most lip per radian on the sphere. None of them drops a node inside.
  bool BallOutside(const double c[3], double r) const
  {
    if (std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) - r > G->rbound) return true;
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double e = c[a] < G->lo[a] ? G->lo[a] - c[a] : c[a] > G->hi[a] ? c[a] - G->hi[a] : 0.0;
      d2 += e * e;
    }
    if (d2 > r * r) return true;
    const double q[3] = {c[0] - G->o[0], c[1] - G->o[1], c[2] - G->o[2]};
    double       y[3];
    for (int a = 0; a < 3; ++a) y[a] = G->affine ? G->A[3 * a] * q[0] + G->A[3 * a + 1] * q[1] + G->A[3 * a + 2] * q[2] : q[a];
    const double ry = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]), rr = r * G->anorm;
    if (!(ry > rr)) return false;
    return ry - rr > SHRadiusAt(*G, y, ry) + G->lip * std::asin(rr / ry);
  }
};

} // namespace reef
