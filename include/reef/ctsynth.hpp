// Synthetic coral-sand CT volumes whose truth is known exactly.
//
// Lump-like and stick-like particles (star-shaped superellipsoids with smooth
// random bumps) hold chambers joined by throats, some throats open to the
// surface, and many small pores, placed apart in a gel-filled cylinder as in
// the paper's scan. Every voxel's solid fraction is the partial-volume ramp of
// the CSG signed distance (solid = envelope minus pores), so the truth written
// with the volume is the exact volume of the phantom as rendered:
// solid = sum of solid fractions, apparent = sum of envelope fractions.
// Grey = level(air | wall | gel) + contrast * (Gaussian-blurred solid fraction) + noise.
#pragma once

#include <reef/image.hpp>

namespace reef {

struct SynthOptions {
  PetscInt  nlump = 2, nstick = 1;
  double    voxel = 40e-6;               // m
  double    cylinder_diameter = 0;       // m; 0: just wide enough for the particles
  double    height = 0;                  // m; 0: just tall enough
  double    dmin = 7e-3, dmax = 11e-3;   // equivalent (apparent) diameter range, m
  double    porosity = 0.3;              // target internal porosity (each particle draws +-0.04)
  double    chamber_share = 0.75;        // share of pore volume in chambers (the rest: small pores)
  double    pore_rmin = 20e-6, pore_rmax = 120e-6; // small pores: radius range (diameters 40-240 um)
  double    chamber_rmin = 250e-6, chamber_rmax = 600e-6;
  double    throat_r = 60e-6;            // throats joining chambers, and chambers to the surface
  double    gap = 1.5e-3;                // smallest gap between bounding spheres, m
  double    wall = 1e-3;                 // container wall thickness, m
  double    grey_air = 0.08, grey_wall = 0.30, grey_gel = 0.22, grey_solid = 0.80; // fractions of 65535
  double    blur = 0.6;                  // Gaussian PSF sigma, voxels
  double    noise = 0.04;                // Gaussian noise sigma, fraction of 65535
  bool      check_ranges = true;         // redraw shapes until their descriptors fall in the paper's ranges
  unsigned long seed = 1;
};

struct SynthParticle {
  std::uint32_t label = 0;
  std::string   type; // "lump" | "stick"
  double        center[3] = {0, 0, 0}; // m from the volume's first voxel corner (envelope's origin)
  double        centroid[3] = {0, 0, 0}; // apparent centroid, m from the first voxel corner
  double        quat[4] = {0, 0, 0, 1};  // body -> world, x y z w
  double        solid_volume = 0, apparent_volume = 0, porosity = 0, equivalent_diameter = 0;
  // Descriptors of the envelope, measured on a check grid of about 100 voxels across when check_ranges is on.
  double        a_yx = 0, a_zx = 0, sphericity = 0, roundness = 0;
  int           attempts = 0; // shapes drawn until one fell in range
  std::int64_t  chambers = 0, throats = 0, open_throats = 0, pores = 0;
};

// Generates the grey volume and, if labels is non-null, the truth labels of the apparent shapes.
PetscErrorCode SynthGenerate(const SynthOptions &opt, Volume *grey, Grid<std::uint16_t> *labels, std::vector<SynthParticle> *truth);
// Reads SynthOptions from the options database (-ctgen_* under prefix).
PetscErrorCode SynthOptionsFromOptions(const char prefix[], SynthOptions *opt);
// Writes PREFIX.json/.raw (grey), PREFIX_labels.json/.raw (truth labels, uint16), PREFIX_truth.json.
PetscErrorCode SynthWrite(const std::string &prefix, const Volume &grey, const Grid<std::uint16_t> *labels, const std::vector<SynthParticle> &truth,
                          const SynthOptions &opt);

} // namespace reef
