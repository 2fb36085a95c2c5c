// Node patches (-contact_node_patches): a surface node that stands for a small
// curved patch of the surface, not for a point.
//
// A node carries the osculating sphere of the surface around it (centre c_i,
// curvature kappa_i = 1/R_i, fitted to the SDF of its template) and a weight of
// a partition of unity over the surface: psi_i(q) = (1 - |q - x_i|^2 / h_i^2)^3
// over its support radius h_i, normalised by the psi_j of the nodes whose
// supports overlap it. Against a wall the patch's depth is that of its sphere,
// delta_i = R_i - (height of c_i), at the sphere's deepest point q_i, and it
// carries the weight omega_i(q_i) of the closed-form cap energy of a sphere on a
// plane (docs/contact.md). On a sphere every node has the same sphere and the
// weights at the one deepest point add to 1: the wall sees the exact sphere
// whatever the orientation, instead of a polyhedron of nodes. Only nodes whose
// sphere fits the SDF around them to 1e-6 of the grain size are patches (a
// sphere's LS grid, an SH fit of a sphere); elsewhere neighbouring spheres differ
// by microns, far more than a resting depth, and the nodes stay points. Two
// grains that are whole spheres touch as the analytic sphere pair (PairJobs).
#pragma once

#include <reef/shape.hpp>

#include <vector>

namespace reef {

struct NodePatches {
  std::vector<double>   cx, cy, cz; // centre of the node's osculating sphere (body frame)
  std::vector<double>   kappa;      // 1/R_i > 0: a patch; 0: a point node
  std::vector<double>   h2inv;      // 1/h_i^2, h_i the support radius of the node's weight
  std::vector<PetscInt> off, nbr;   // CSR: the nodes j != i with |x_i - x_j| < h_i + h_j
  double   margin = 0;              // max over patches of delta_i - (node depth) where omega_i > 0: nodes farther out than this have no patch record
  PetscInt npatch = 0;              // nodes that are patches
  double   rms_fit = 0;             // rms over patches of the fit's residual near the surface (m)
  // Every node a patch of one sphere (centre and radius agree to 1e-9 of the radius):
  // two such grains touch as the analytic sphere pair, not through their nodes.
  bool   whole_sphere = false;
  double sphere_c[3] = {0, 0, 0}, sphere_R = 0; // body frame
};

// Fits the patches of a template's surface nodes (LS: to the grid's node values
// around each node; other kinds: to the SDF on a small lattice).
PetscErrorCode NodePatchesBuild(const ShapeTemplate &t, NodePatches *p);

// The sum of the psi_j at a point and its gradient, kept for the next patch of
// the same pair side: on a sphere every patch has the same deepest point, so
// the sum over the ~30 neighbours is made once per contact, not once per patch.
struct NodePatchSum {
  bool   valid = false;
  double q[3] = {0, 0, 0}, sum = 0, grad[3] = {0, 0, 0};
};

// omega_i(q), node i's share of the partition of unity at q (body frame), and its
// gradient in q. A sum kept in `memo` for a point within
// 1e-9 h_i of q is used as it is (a relative change of the weights of ~1e-9).
inline double NodePatchWeightGrad(const NodePatches &P, const SurfaceNodes &nd, PetscInt i, const double q[3], double grad[3], NodePatchSum *memo = nullptr)
{
  if (memo) {
    const double dx = q[0] - nd.x[i], dy = q[1] - nd.y[i], dz = q[2] - nd.z[i];
    const double u  = 1 - (dx * dx + dy * dy + dz * dz) * P.h2inv[i];
    if (!(u > 0)) return grad[0] = grad[1] = grad[2] = 0, 0.0;
    const double e0 = q[0] - memo->q[0], e1 = q[1] - memo->q[1], e2 = q[2] - memo->q[2];
    if (memo->valid && (e0 * e0 + e1 * e1 + e2 * e2) * P.h2inv[i] < 1e-18) {
      const double v = u * u * u, dv = -6 * u * u * P.h2inv[i], om = v / memo->sum;
      grad[0] = (dv * dx - om * memo->grad[0]) / memo->sum, grad[1] = (dv * dy - om * memo->grad[1]) / memo->sum, grad[2] = (dv * dz - om * memo->grad[2]) / memo->sum;
      return om;
    }
  }
  double gs[3] = {0, 0, 0}, gi[3] = {0, 0, 0}, sum = 0, self = 0;
  auto   add = [&](PetscInt j, bool me) {
    const double dx = q[0] - nd.x[j], dy = q[1] - nd.y[j], dz = q[2] - nd.z[j];
    const double u  = 1 - (dx * dx + dy * dy + dz * dz) * P.h2inv[j];
    if (!(u > 0)) return;
    const double v = u * u * u, dv = -6 * u * u * P.h2inv[j]; // d psi / dq = dv (q - x_j)
    sum += v, gs[0] += dv * dx, gs[1] += dv * dy, gs[2] += dv * dz;
    if (me) self = v, gi[0] = dv * dx, gi[1] = dv * dy, gi[2] = dv * dz;
  };
  add(i, true);
  if (!(self > 0)) return grad[0] = grad[1] = grad[2] = 0, 0.0;
  for (PetscInt k = P.off[i]; k < P.off[i + 1]; ++k) add(P.nbr[k], false);
  const double om = self / sum;
  for (int a = 0; a < 3; ++a) grad[a] = (gi[a] - om * gs[a]) / sum;
  if (memo) {
    memo->valid = true, memo->sum = sum;
    for (int a = 0; a < 3; ++a) memo->q[a] = q[a], memo->grad[a] = gs[a];
  }
  return om;
}

} // namespace reef
