// A shape kind added from outside the core: the rounded box, the points within r of
// a box of half extents h (a Minkowski sum), with an analytic SDF. Everything the
// pipeline needs of it is registered by one call, RoundBoxRegister: its kind (the
// node kernel IntrudeKernel<RoundBoxEval>), its shape-library type (how a group of
// type "roundbox" stores its parameters) and its library builder
// (-shape_library_as roundbox). No file of the core names it.
#pragma once

#include <reef/private/narrowphase.hpp>
#include <reef/shapelib.hpp>

#include <memory>

namespace roundbox {

inline constexpr const char *TYPE = "roundbox";

struct Geometry {
  double h[3]; // half extents of the inner box (m), h[0] >= h[1] >= h[2]: long x, short z
  double r;    // rounding radius (m)
};

// Distance from p to the inner box (> 0 outside, <= 0 inside) and its gradient.
inline double BoxDistance(const Geometry &G, const double p[3], double g[3])
{
  double q[3], o2 = 0;
  int    amax = 0;
  for (int a = 0; a < 3; ++a) {
    q[a] = std::fabs(p[a]) - G.h[a];
    if (q[a] > q[amax]) amax = a;
    if (q[a] > 0) o2 += q[a] * q[a];
  }
  if (o2 > 0) {
    const double o = std::sqrt(o2);
    for (int a = 0; a < 3; ++a) g[a] = q[a] > 0 ? std::copysign(q[a] / o, p[a]) : 0.0;
    return o;
  }
  for (int a = 0; a < 3; ++a) g[a] = a == amax ? std::copysign(1.0, p[a]) : 0.0;
  return q[amax];
}

// The narrow-phase evaluator (concept in reef/private/narrowphase.hpp): Phi = r - d_box,
// an exact distance outside, so a ball is outside when d_box(c) - r exceeds its radius.
struct RoundBoxEval {
  const Geometry *G;
  explicit RoundBoxEval(const reef::ShapeTemplate &t) : G(static_cast<const Geometry *>(t.geometry.get())) {}
  double Sdf(const double p[3], double g[3]) const
  {
    const double d = BoxDistance(*G, p, g);
    for (int a = 0; a < 3; ++a) g[a] = -g[a];
    return G->r - d;
  }
  bool BallOutside(const double c[3], double r) const
  {
    double g[3];
    return BoxDistance(*G, c, g) - G->r > r;
  }
  double OutsideRadius(const double c[3]) const
  {
    double g[3];
    return std::max(0.0, (BoxDistance(*G, c, g) - G->r) * (1 - 1e-9));
  }
};

// A template in its principal frame: surface nodes about `spacing` apart (faces, edges,
// corners, each weighted by the area it stands for), mass properties by quadrature.
PetscErrorCode TemplateCreate(const double h[3], double r, double spacing, std::shared_ptr<reef::ShapeTemplate> *t);
// Registers the kind, the library type and the builder; returns the kind's id.
PetscErrorCode RoundBoxRegister(reef::ShapeKind *kind = nullptr);
// The kind's id (valid after RoundBoxRegister).
reef::ShapeKind Kind();
// A library entry of a rounded box (parameters in ShapeLibraryEntry::params).
reef::ShapeLibraryEntry Entry(const std::string &name, const double h[3], double r);

} // namespace roundbox
