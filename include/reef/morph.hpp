// Morphology descriptors of one particle from its voxels (paper section 2.2):
// volume, surface area, equivalent diameter, principal axes and aspect ratios
// (eq. 1-2), sphericity (eq. 3), Wadell roundness (eq. 4-5), internal porosity
// and pore sizes. Computed on the apparent (void-filled) shape unless stated.
#pragma once

#include <reef/image.hpp>

namespace reef {

struct MorphOptions {
  int    smooth_iters = 40;    // constrained-smoothing sweeps of the surface (0: raw signed distance)
  double band         = 3;     // half-width (voxels) of the band that is smoothed
  double slack        = 0.25;   // how far (voxels) the smoothed distance may leave the raw one
  double curv_sigma   = 2.5;   // Gaussian (voxels) applied before curvature is estimated ...
  double curv_rel     = 0.125; // ... or this fraction of r_ins if larger, so roundness does not depend on the resolution
  bool   roundness    = true;  // Wadell roundness (needs curvature at every surface vertex)
  bool   pores        = true;  // local-thickness pore sizes (needs the solid mask)
  double corner_tol   = 0.1;   // a corner needs 1/k < (1 - corner_tol) r_ins (eq. 5 with a margin for noise)
  int    curv_passes  = 4;     // one-ring averages of the curvature before corners are found
  double corner_min_area = 0;  // corner regions smaller than this (m^2) are ignored; 0: 2 voxel faces
};

struct Morphology {
  std::int64_t solid_voxels = 0, apparent_voxels = 0;
  double solid_volume = 0, apparent_volume = 0, porosity = 0; // m^3, m^3, -
  double volume = 0, area = 0;          // apparent shape, from its smoothed surface mesh (m^3, m^2)
  double equivalent_diameter = 0;       // (6 V_apparent / pi)^(1/3) (m)
  double centroid[3] = {0, 0, 0};       // of the apparent shape, m from the volume's first voxel corner
  double axes[3][3] = {{0}};            // principal directions, long, intermediate, short (rows)
  double L[3] = {0, 0, 0};              // bounding-box lengths in the principal frame, L[0] >= L[1] >= L[2]
  double a_yx = 0, a_zx = 0, sphericity = 0, roundness = 0;
  double r_ins = 0;                     // radius of the maximum inscribed sphere (m)
  int    ncorners = 0;                  // corner regions accepted by eq. 5
  // Pore sizes: bin edges (m), volume fraction of pore space per bin (local thickness),
  // and number of pore bodies (maximal balls) per bin.
  std::vector<double> pore_edges, pore_volume_fraction;
  std::vector<std::int64_t> pore_bodies;
  double pore_mean_thickness = 0; // volume-weighted mean local thickness (m)
};

// Zero level of a voxel shape made smooth: the signed distance (voxel units, > 0 inside) is
// relaxed in a band round the surface with every voxel kept on its side of the surface
// (constrained smoothing of binary volumes, Whitaker 2000), so staircase steps vanish and
// corners stay within half a voxel of the voxels.
PetscErrorCode MaskSmoothSurface(const Mask &m, int iters, double band, double slack, Field *phi);

// apparent: void-filled particle crop; solid: the particle's solid voxels on the same crop (or null).
// surface (may be null) returns the apparent shape's mesh (metres from the volume's first voxel corner).
PetscErrorCode MorphCompute(const Mask &apparent, const Mask *solid, const MorphOptions &opt, Morphology *m, Mesh *surface);

// Roundness of a surface mesh whose zero-level field phi (voxel units, > 0 inside) is given:
// corner regions are connected vertex sets where the largest principal curvature k exceeds
// 1/((1 - tol) r_ins) (tol: a margin against estimation noise, so that a sphere has no corner);
// curvature is averaged over `passes` one-rings first; each region contributes 1/k_max of the region (eq. 4-5). No corner: roundness 1.
PetscErrorCode MorphRoundness(const Field &phi, const Mesh &mesh, double r_ins, double min_area, double tol, int passes, double *roundness, int *ncorners);

} // namespace reef
