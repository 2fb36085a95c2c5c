// RF-SH virtual grains (paper section 4, docs/rfsh.md): spherical-harmonic
// coefficient vectors of scanned grains, put in their principal frame and
// normalised by size, give a mean and a covariance; new vectors mean + L z
// (z standard normal) are new grains with the same statistics. Sizes come from
// the source size distribution. Descriptors are measured with reef-ct's
// definitions (MorphCompute on a voxelisation of each surface).
#pragma once

#include <reef/morph.hpp>
#include <reef/sh.hpp>
#include <reef/shapelib.hpp>

#include <Eigen/Dense>

#include <random>

namespace reef {

struct RFSHOptions {
  int         degree = 10;            // -shape_sh_degree: fit degree (meshes) or truncation (library; never above its degree)
  bool        degree_set = false;
  double      shrink = 1;             // -rfsh_shrink: 1 none, 0 auto (median minor/major of the source), k in (0, 1)
  std::string covariance = "pca";     // -rfsh_covariance pca | shrinkage | cholesky
  double      pca_energy = 1;         // -rfsh_pca_energy: share of the variance the kept components carry (1: every nonzero one)
  std::string draw = "kde";           // -rfsh_draw kde (smoothed bootstrap around a source grain; docs/rfsh.md) | gaussian (mean + L z, the paper)
  double      kde_bandwidth = 0.5;    // -rfsh_kde_bandwidth h: kernel covariance h^2 S, draws rescaled by 1/sqrt(1 + h^2)
  std::string size_dist = "source";   // -rfsh_size_dist source | lognormal:MEDIAN,SIGMA | uniform:DMIN,DMAX (m)
  double      min_radius = 0.05;      // -rfsh_min_radius: smallest r(u) allowed, as a fraction of the mean radius
  int         morph_voxels = 40;      // -rfsh_morph_voxels: voxels across the equivalent diameter for the descriptors
  bool        morph = true;
  double      mesh_scale = 1;         // -rfsh_mesh_scale: length unit of source meshes (m per file unit)
  PetscInt    nodes = 400;            // surface nodes of the generated templates (-shape_sh_nodes)
  bool        skip_invalid = false;   // -rfsh_skip_invalid: leave out (and list) source grains without SH coefficients instead of failing
  std::vector<std::string> skipped;   // the grains left out
};

// One grain, source or generated.
struct RFSHGrain {
  std::string     name;
  Eigen::VectorXd v;          // normalised coefficient vector (unit equivalent radius, canonical principal frame, shrunk)
  double          d_eq = 0;   // equivalent diameter of the SH surface (m)
  std::shared_ptr<ShapeTemplate> t; // the grain at its size, principal frame
  Morphology      m;          // reef-ct descriptors
};

struct RFSHModel {
  int             degree = 0;
  double          shrink = 1;
  Eigen::VectorXd mean;
  Eigen::MatrixXd L;              // K x r factor: covariance = L L^T
  std::string     covariance;
  int             rank = 0;       // columns of L
  double          shrinkage = 0;  // weight of the diagonal target (shrinkage)
  std::vector<double> sizes;      // source equivalent diameters (m)
  Eigen::MatrixXd centred;        // source vectors minus the mean, one per column (-rfsh_draw kde)
  double          log_bandwidth = 0; // kernel width of the size distribution in log d
};

// Sources: every SH group of a shape library, or every .stl/.ply/.obj/.off of a folder (metres).
PetscErrorCode RFSHReadSource(const std::string &src, const RFSHOptions &opt, std::vector<RFSHGrain> *grains, RFSHOptions *used);
// Mean, covariance factor and size distribution of the sources.
PetscErrorCode RFSHBuildModel(const std::vector<RFSHGrain> &src, const RFSHOptions &opt, RFSHModel *model);
// n new grains (each rejected draw is counted in *rejected); names prefix00000...
PetscErrorCode RFSHSample(const RFSHModel &model, const RFSHOptions &opt, PetscInt n, std::uint64_t seed, const std::string &prefix, std::vector<RFSHGrain> *out,
                          PetscInt *rejected);
// Template of a normalised vector at equivalent diameter d (principal frame); false in *ok when r(u) drops below opt.min_radius.
PetscErrorCode RFSHGrainFromVector(const RFSHModel &model, const RFSHOptions &opt, const Eigen::VectorXd &v, double d, RFSHGrain *g, bool *ok);
// reef-ct descriptors of a template's surface (MorphCompute on a voxelisation, opt.morph_voxels across d_eq).
PetscErrorCode RFSHMorphology(const ShapeTemplate &t, int voxels, Morphology *m);
// Two-sample Kolmogorov-Smirnov statistic and asymptotic p-value (Stephens' small-sample correction).
void KolmogorovSmirnov(std::vector<double> a, std::vector<double> b, double *D, double *p);
// Nearest-neighbour distances: from each of `from` to the closest of `to` (self: excluding itself).
std::vector<double> RFSHNearest(const std::vector<RFSHGrain> &from, const std::vector<RFSHGrain> &to, bool self);
// Library entry of a grain (type sh, its coefficients and map, mass properties, descriptors).
PetscErrorCode RFSHEntry(const RFSHGrain &g, const std::string &source, long long seed, ShapeLibraryEntry *e);
// Reads the -rfsh_* options (and -shape_sh_degree) under prefix.
PetscErrorCode RFSHOptionsFromOptions(MPI_Comm comm, const char prefix[], RFSHOptions *opt);

// RF-SH's types: the generator rfsh, the LS template cache of a library (builder of
// many), -generator_rfsh_source; ReefInitializePackage calls it.
PetscErrorCode RFSHRegisterAll();
// Generator "rfsh": virtual grains drawn from a source (-generator_rfsh_source), placed on a lattice.
inline constexpr const char *GENERATOR_RFSH = "rfsh";
class Generator;
PetscErrorCode GeneratorCreate_RFSH(std::unique_ptr<Generator> *);

} // namespace reef
