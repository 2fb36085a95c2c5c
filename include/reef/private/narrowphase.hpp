// Narrow-phase kernels: surface nodes of one body tested against the SDF of
// the other. One template instantiation per SDF kind; the core calls each
// kind's kernel once per step with all of that kind's jobs (no per-node or
// per-contact virtual call).
//
// An evaluator type for a kind provides, over its template data:
//   explicit Eval(const ShapeTemplate &t);
//   double Sdf(const double p[3], double g[3]) const;   // Phi (> 0 inside) and grad Phi, body frame
//   bool   BallOutside(const double c[3], double r) const; // ball (c, r) certainly outside
#pragma once

#include <reef/contact.hpp>

#include <cmath>

namespace reef {

// Job j of a step: pair k = jobs[j] >> 1, direction jobs[j] & 1
// (0: nodes of B in the SDF of A; 1: nodes of A in the SDF of B).
struct NarrowInput {
  std::vector<ContactPair>     *pairs;
  const std::vector<BodyState> *state; // 2 per pair: A, B
};

using IntrudeKernelFn = void (*)(const NarrowInput &in, const PetscInt *jobs, PetscInt njobs, Intrusions &out);
// Registers the kernel that tests nodes against the SDF of shapes of this kind.
PetscErrorCode NarrowPhaseRegisterKernel(ShapeKind kind, IntrudeKernelFn fn);
IntrudeKernelFn NarrowPhaseGetKernel(ShapeKind kind);

template <class Eval>
void IntrudeKernel(const NarrowInput &in, const PetscInt *jobs, PetscInt njobs, Intrusions &out)
{
  std::vector<ContactPair> &pairs = *in.pairs;
  for (PetscInt j = 0; j < njobs; ++j) {
    const PetscInt     k   = jobs[j] >> 1;
    const int          dir = (int)(jobs[j] & 1);
    const BodyState   &O   = (*in.state)[2 * k + dir];     // owner of the SDF
    const BodyState   &I   = (*in.state)[2 * k + 1 - dir]; // owner of the nodes
    const ShapeTemplate &to = *O.shape, &ti = *I.shape;
    const Eval         e(to);
    // q_O = M q_I + t with M = R_O^T R_I, t = R_O^T (x_I - x_O)
    double M[9], t[3];
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) M[3 * a + b] = O.R[0 + a] * I.R[0 + b] + O.R[3 + a] * I.R[3 + b] + O.R[6 + a] * I.R[6 + b];
      t[a] = O.R[0 + a] * (I.x[0] - O.x[0]) + O.R[3 + a] * (I.x[1] - O.x[1]) + O.R[6 + a] * (I.x[2] - O.x[2]);
    }
    const double sgn = dir == 0 ? -1.0 : 1.0; // normal from A to B: outward of A, or inward of B
    pairs[k].begin[dir] = out.size();
    const SurfaceNodes &nd = ti.nodes;
    for (const NodeCluster &cl : nd.clusters) {
      const double c[3] = {M[0] * cl.c[0] + M[1] * cl.c[1] + M[2] * cl.c[2] + t[0], M[3] * cl.c[0] + M[4] * cl.c[1] + M[5] * cl.c[2] + t[1],
                           M[6] * cl.c[0] + M[7] * cl.c[1] + M[8] * cl.c[2] + t[2]};
      if (e.BallOutside(c, cl.r)) continue;
      for (PetscInt i = cl.begin; i < cl.end; ++i) {
        const double x = nd.x[i], y = nd.y[i], z = nd.z[i];
        const double q[3] = {M[0] * x + M[1] * y + M[2] * z + t[0], M[3] * x + M[4] * y + M[5] * z + t[1], M[6] * x + M[7] * y + M[8] * z + t[2]};
        double       g[3];
        const double phi = e.Sdf(q, g);
        if (!(phi > 0)) continue;
        const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if (!(gn > 0)) continue; // a stationary point of the SDF gives no direction
        const double s = sgn / gn;
        const double nw[3] = {s * (O.R[0] * g[0] + O.R[1] * g[1] + O.R[2] * g[2]), s * (O.R[3] * g[0] + O.R[4] * g[1] + O.R[5] * g[2]),
                              s * (O.R[6] * g[0] + O.R[7] * g[1] + O.R[8] * g[2])};
        const double pw[3] = {I.R[0] * x + I.R[1] * y + I.R[2] * z + I.x[0], I.R[3] * x + I.R[4] * y + I.R[5] * z + I.x[1],
                              I.R[6] * x + I.R[7] * y + I.R[8] * z + I.x[2]};
        out.push(dir == 0 ? i : -1 - i, phi, nw, pw, nd.w[i], gn);
      }
    }
    pairs[k].end[dir] = out.size();
  }
}

// Sphere evaluator: Phi = R - |p|.
struct SphereEval {
  double R;
  explicit SphereEval(const ShapeTemplate &t) : R(static_cast<const SphereGeometry *>(t.geometry.get())->radius) {}
  double Sdf(const double p[3], double g[3]) const
  {
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (r > 0) { g[0] = -p[0] / r; g[1] = -p[1] / r; g[2] = -p[2] / r; }
    else { g[0] = g[1] = g[2] = 0; }
    return R - r;
  }
  bool BallOutside(const double c[3], double r) const { return std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) - r > R; }
};

} // namespace reef
