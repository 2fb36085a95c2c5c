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
// whatever the orientation, instead of a polyhedron of nodes. Nodes of a flat
// region (fitted radius beyond 4 bounding radii), of a concave one, or where no
// sphere fits the SDF near the surface within 1% of the grain size (edges,
// corners) stay points.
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
};

// Fits the patches of a template's surface nodes (LS: to the grid's node values
// around each node; other kinds: to the SDF on a small lattice).
PetscErrorCode NodePatchesBuild(const ShapeTemplate &t, NodePatches *p);

// omega_i(q): node i's share of the partition of unity at q (body frame).
inline double NodePatchWeight(const NodePatches &P, const SurfaceNodes &nd, PetscInt i, const double q[3])
{
  auto psi = [&](PetscInt j) {
    const double dx = q[0] - nd.x[j], dy = q[1] - nd.y[j], dz = q[2] - nd.z[j];
    const double u  = 1 - (dx * dx + dy * dy + dz * dz) * P.h2inv[j];
    return u > 0 ? u * u * u : 0.0;
  };
  const double self = psi(i);
  if (!(self > 0)) return 0;
  double sum = self;
  for (PetscInt k = P.off[i]; k < P.off[i + 1]; ++k) sum += psi(P.nbr[k]);
  return self / sum;
}

} // namespace reef
