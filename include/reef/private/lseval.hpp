// The level-set kind's narrow phase: the evaluator IntrudeKernel<LSEval<T>> runs
// over a template's grid (concept in reef/private/narrowphase.hpp), and the kernel
// the kind registers. Private: the kernel's inputs are the pair pipeline's.
#pragma once

#include <reef/ls.hpp>
#include <reef/private/narrowphase.hpp>

namespace reef {

// Narrow-phase evaluator of a level-set template stored with values of type T.
template <class T>
struct LSEval {
  const LSGrid<T>                 *g;
  typename LSGrid<T>::Box          box;
  explicit LSEval(const ShapeTemplate &t) : g(&LSGeometryGrid<T>(*static_cast<const LSGeometry *>(t.geometry.get()))), box(g->Bounds()) {}
  double Sdf(const double p[3], double gr[3]) const { return g->Eval(box, p, gr); }
  bool   BallOutside(const double c[3], double r) const { return g->BallOutside(box, c, r); }
  double OutsideRadius(const double c[3]) const { return g->OutsideRadius(box, c); }
  bool   BallOutsideClear(const double c[3], double r, double *rc) const { return g->BallOutside(box, c, r, rc); }
  double SdfClear(const double p[3], double gr[3], double *clear) const { return g->Eval(box, p, gr, clear); } // bit for bit Sdf and OutsideRadius
  // SdfClear where p is in the grid box (bit for bit); off it, only OffBox's clearance.
  double SdfClearOff(const double p[3], double gr[3], double *clear, bool *off) const
  {
    if ((*off = LSGrid<T>::OffBox(box, p, clear))) return -1;
    return g->Eval(box, p, gr, clear);
  }
};

// The kernel registered for the level-set kind: splits the jobs by the storage
// precision of the SDF owner and runs IntrudeKernel<LSEval<T>> on each group.
void LSIntrudeKernel(const NarrowInput &in, const PetscInt *jobs, PetscInt njobs, Intrusions &out);

} // namespace reef
